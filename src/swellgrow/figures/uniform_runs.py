"""What the figures of the uniform model (Figs. 6 and 11) share: columns and runs.

The columns of a uniform run's time series and of its steady states, the
equation labels of the uniform model, and :func:`uniform_scenario`, the scenario
mapping of one run against a Mooney-Rivlin confinement.  No physics lives here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from swellgrow.figures.builders import JS, TBAR, scaled, scenario
from swellgrow.figures.output import Column

__all__ = [
    "AB",
    "GAMMA",
    "GAMMA_H",
    "GC",
    "JG",
    "JH",
    "JJ0",
    "JS",
    "PB",
    "PH",
    "PHI",
    "TBAR",
    "TH",
    "UNIFORM_EQUATIONS",
    "uniform_scenario",
]

GC = Column("Gc_over_G", "stiffness ratio G_c/G of confinement to body", symbol="G_c/G")
AB = Column(
    "A_over_B",
    "inner over outer radius A/B of the shell (0 = confining medium, B/A -> inf)",
    symbol="A/B",
)
JJ0 = Column("J_over_J0", "volume ratio over its initial value J/J_0", symbol="J/J_0")
JG = Column("Jg", "growth volume ratio J^g", symbol="J^g")
PHI = Column("phi", "solid volume fraction phi", symbol=r"\phi")
PB = scaled("Pb_over_G", "pressure P_b/G exerted by the confinement", "G", r"\bar{P}_b")
GAMMA = Column(
    "Gamma_bar", "dimensionless volumetric growth rate Gamma_bar", symbol=r"\bar{\Gamma}"
)
PH = scaled("Ph_over_G", "homeostatic pressure P_h/G (eq:Th_sol)", "G")
JH = Column(
    "J_over_J0_h",
    "analytic homeostatic volume ratio J/J_0 at which the confinement pressure equals P_h",
    symbol="J_h/J_0",
)
TH = Column("time_h", "time t = t_bar tau_g", unit="h", symbol="t")
GAMMA_H = Column(
    "Gamma_per_h", "volumetric growth rate Gamma = Gamma_bar/tau_g", unit="1/h", symbol=r"\Gamma"
)

UNIFORM_EQUATIONS = (
    "eq:uniformsol",
    "eq:eqb_sol_incomp",
    "eq:gammabar_dimlss",
    "eq:exact_fg",
    "eq:Tb_shell",
    "eq:lamb_confine",
)


def uniform_scenario(
    material: Mapping[str, float], shell: Mapping[str, float] | None, t_out: Sequence[float]
) -> dict[str, Any]:
    """The scenario mapping of one uniform run; ``shell = None`` is free growth."""
    return scenario("uniform", material, t_out, loading=None if shell is None else {"shell": shell})
