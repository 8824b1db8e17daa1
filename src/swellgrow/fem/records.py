"""What a finite-element run records: its series, outputs, events and the run it makes.

:class:`Records` is the time stepper's memory of a run (:mod:`swellgrow.fem.stepper`):
the rows of :data:`SERIES` at the output times, the events and notes, and the
:class:`FemRun` the run so far makes; :func:`output_fields` the fields of a state that
an output hands to ``on_output`` (:class:`FemOutput`).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import numpy as np
import ufl
from dolfinx import fem

from swellgrow.fem import forms
from swellgrow.fem.kinematics import Kinematics
from swellgrow.fem.solver import FemSolver

__all__ = ["SERIES", "FemOutput", "FemRun", "Records", "output_fields"]

#: The time series of a run, one value per output time (volume averages, eq:spatialaverage).
SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")


@dataclass
class FemOutput:
    """The state at one output time (given to ``on_output``; the call is collective).

    ``fields`` holds ``dolfinx.fem.Function`` objects only (:func:`output_fields`);
    ``wall_penalty`` is the augmented Lagrangian's penalty ``k`` in use (``G/R0`` per
    unit gap), ``None`` for another contact method or none.
    """

    t: float
    row: dict[str, float]
    fields: dict[str, Any]
    body: Any
    wall_penalty: float | None = None


@dataclass
class FemRun:
    """What a run computed: the series at the output times, statistics and events."""

    t: np.ndarray
    series: dict[str, np.ndarray]
    stats: dict[str, Any]
    events: dict[str, Any]
    complete: bool
    message: str
    #: the body volume ratio at t = 0 (the consistent initial state), nan before it
    J0: float = math.nan


class Records:
    """What a run has recorded: its rows and times, events, notes, and the run it makes.

    ``state`` holds the notes (``J0``, the note of a passed instability, a branch's
    state); ``stats`` is the solver's statistics.
    """

    def __init__(
        self,
        sol: FemSolver,
        loading: Any,
        on_output: Callable[[FemOutput], None] | None,
        wall0: float,
    ) -> None:
        self.sol, self.loading, self.on_output, self.wall0 = sol, loading, on_output, wall0
        self.stats = sol.stats
        self.events: dict[str, Any] = {"instability_time": None}
        if loading.shell is not None:
            self.events.update(contact_time=None, burst_time=None)
        self.rows: list[dict[str, float]] = []
        self.times: list[float] = []
        self.state: dict[str, Any] = {}

    def run(self, complete: bool, message: str) -> FemRun:
        """The :class:`FemRun` so far, ending with ``message``."""
        self.stats["wall_time"] = _time.perf_counter() - self.wall0
        note = self.state.get("unstable_note") or self.state.get("branch_note")
        if note and note not in message:
            # a failure after a passed instability: on the unstable branch, say so
            message = f"{message}; before that, {note.removeprefix('fem: ')}"
        series = {k: np.array([r[k] for r in self.rows]) for k in SERIES}
        ev = dict(self.events)
        if self.loading.shell is not None:
            ev.update({k: v for k, v in self.loading.events().items()})
        j0 = self.state.get("J0", math.nan)
        return FemRun(np.array(self.times), series, dict(self.stats), ev, complete, message, j0)

    def record(self, t: float) -> None:
        """Record the output at ``t`` (and hand it to ``on_output``)."""
        sol = self.sol
        avg = sol.averages()
        row = dict(
            J_over_J0=avg["J_bar"] / self.state["J0"],
            Js_mean=avg["Js_mean"],
            Jg_mean=avg["Jg_mean"],
            pressure=float(sol.pressure.value),
            growth_rate_mean=avg["growth_rate_mean"],
        )
        self.rows.append(row)
        self.times.append(t)
        if self.on_output is not None:
            mult = sol.multipliers
            k = None if mult is None else float(mult.k.value)
            self.on_output(FemOutput(t, dict(row), output_fields(sol), sol.body, k))


def output_fields(sol: FemSolver) -> dict[str, fem.Function]:
    """Fields of the current state for output: P1 scalars, the P2 displacement, DG stress
    (and an augmented Lagrangian's multipliers, ``wall_multiplier_<i>``, P2; the penalty
    they go with is ``FemOutput.wall_penalty``)."""
    mesh = sol.body.mesh
    cst = sol.cst
    if sol.kin.dimension == "axisymmetric":
        # the nodes on the axis: the hoop stretch there is the limit, not 0/0
        kin = Kinematics(sol.kin.dimension, sol.kin.x, sol.kin.out_of_plane_stretch, on_axis=True)
        u_, q_, s_, _, G_ = ufl.split(sol.w)[: len(forms.FIELDS)]
        cst = forms.constitutive(sol.law, kin, u_, q_, s_, G_)
    u = sol.w.sub(forms.field_index("u")).collapse()
    u.name = "u"
    P1 = fem.functionspace(mesh, ("Lagrange", 1))
    T1 = fem.functionspace(mesh, ("Discontinuous Lagrange", 1, (3, 3)))
    out: dict[str, Any] = {"u": u}
    Fg = cst.Fg
    dev = Fg - ufl.tr(Fg) / 3.0 * ufl.Identity(3)
    exprs = {
        "Js": (cst.Js, P1),
        "Jg": (cst.Jg, P1),
        "Je": (cst.Je, P1),
        "mu": (cst.mu_bar, P1),
        "q": (sol.w.sub(forms.field_index("q")), P1),
        "anisotropy": (ufl.sqrt(ufl.inner(dev, dev)) / (ufl.tr(Fg) / 3.0), P1),
        "stress": (cst.T, T1),
    }
    for name, (expr, space) in exprs.items():
        f = fem.Function(space, name=name)
        f.interpolate(fem.Expression(expr, space.element.interpolation_points))
        out[name] = f
    if sol.multipliers is not None:  # the augmented Lagrangian's contact multipliers
        for lam in sol.multipliers.fields:
            out[lam.name] = lam.copy()
            out[lam.name].name = lam.name
    return out
