"""Old import path of the uniform-model figures, now :mod:`~swellgrow.figures.fig6` and
:mod:`~swellgrow.figures.fig11`; kept only for existing imports, use those modules instead.
"""

from swellgrow.figures.fig6 import FIG6_PARAMETERS, build_fig6
from swellgrow.figures.fig11 import (
    FIG11_DATA_COLUMNS,
    FIG11_PARAMETERS,
    Fig11Data,
    biofilm_groups,
    build_fig11,
    read_fig11_data,
)

__all__ = [
    "FIG6_PARAMETERS",
    "FIG11_DATA_COLUMNS",
    "FIG11_PARAMETERS",
    "Fig11Data",
    "biofilm_groups",
    "build_fig6",
    "build_fig11",
    "read_fig11_data",
]
