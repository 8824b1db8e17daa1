"""Old import path of the spherical-model figures, now :mod:`~swellgrow.figures.fig7_fig10`,
:mod:`~swellgrow.figures.fig8_fig9` and :mod:`~swellgrow.figures.tumor`; kept only for
existing imports, use those modules instead.
"""

from swellgrow.figures.fig7_fig10 import FIG7_PARAMETERS, FIG10_PARAMETERS, build_fig7, build_fig10
from swellgrow.figures.fig8_fig9 import FIG8_PARAMETERS, FIG9_PARAMETERS, build_fig8, build_fig9
from swellgrow.figures.tumor import (
    SECONDS_PER_DAY,
    TUMOR_PARAMETERS,
    build_tumor,
    tumor_groups,
    tumor_scenario,
)

__all__ = [
    "FIG7_PARAMETERS",
    "FIG8_PARAMETERS",
    "FIG9_PARAMETERS",
    "FIG10_PARAMETERS",
    "SECONDS_PER_DAY",
    "TUMOR_PARAMETERS",
    "build_fig7",
    "build_fig8",
    "build_fig9",
    "build_fig10",
    "build_tumor",
    "tumor_groups",
    "tumor_scenario",
]
