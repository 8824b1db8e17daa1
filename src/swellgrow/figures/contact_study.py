"""Exact contact against the penalty: the tumor spheroid between plates, in a box and in a
spherical cavity (FEM).

The set-ups of the walls study (:mod:`swellgrow.figures.fem_walls`: tumor case A, walls
at ``(1 + gap) r_0`` from the centre, ``r_0`` the free-swollen radius): ``"plates"``, the
axisymmetric half-disc between the walls ``z = +-L``, and ``"box"``, the 3D octant in
the cube ``x, y, z <= L``, and ``"cavity"``, the half-disc in the walls ``z = +-L``,
``r = L`` rounded to ``L`` (the ball of radius ``L``; no bounds: the penalty or the
augmented Lagrangian of :mod:`swellgrow.fem.augmented`).  Each runs with the contact of
:class:`~swellgrow.fem.problem.FemOptions` ``wall_contact``: ``"vi"``, the exact bounds
of :mod:`swellgrow.fem.wall_bounds` (post-processed by
:func:`~swellgrow.fem.contact.bound_contact`, the force as the nodal reaction), or
``"penalty"`` (:func:`~swellgrow.fem.contact.wall_contact`, the force of the penalty
law) or ``"augmented"`` (the same with the residual's traction, shifted by the output's
multipliers: :func:`~swellgrow.fem.contact.output_multipliers`).  ``penetration`` is
the largest ``-g`` over the surface nodes, so that the methods compare alike.
:func:`richardson` is the penalty's ``k -> infinity`` limit from two penalties (its error
first order in ``1/k``).  ``benchmarks/contact.py`` prints the table of docs/fem.md from
these runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.figures.tumor import SECONDS_PER_DAY, tumor_groups, tumor_scenario
from swellgrow.scenario.load import parse_scenario

__all__ = ["CONTACT_CASES", "ContactRun", "richardson", "run_contact"]

#: the cases and their mesh dimension
CONTACT_CASES = {"plates": "axisymmetric", "box": "3d", "cavity": "axisymmetric"}

#: the contact methods (``FemOptions.wall_contact``)
METHODS = ("vi", "penalty", "augmented")


@dataclass
class ContactRun:
    """One run: series at the output days, in units of ``R0`` and ``G`` (days for time).

    ``contact_area`` is the whole body's current contact area (``R0^2``),
    ``mean_pressure`` its mean contact pressure (``G``, ``nan`` without contact),
    ``penetration`` the largest ``-g`` over the surface nodes (``R0``; ``< 0``: clear of
    every wall), ``reaction_force`` the walls' force as the nodal reaction of the
    surface nodes within ``1e-9`` of a wall (:func:`~swellgrow.fem.contact.bound_contact`,
    either method; ``G R0^2``); ``P_h`` the homeostatic pressure (``G``), ``bound`` the
    walls' volume over the body's at ``t = 0`` (``nan`` for the plates).
    """

    case: str
    method: str
    penalty: float | None
    level: int
    days: np.ndarray
    J_over_J0: np.ndarray
    growth_rate_mean: np.ndarray
    contact_area: np.ndarray
    mean_pressure: np.ndarray
    penetration: np.ndarray
    reaction_force: np.ndarray
    P_h: float
    bound: float
    complete: bool
    message: str
    stats: dict[str, Any] = field(default_factory=dict)
    wall_time: float = math.nan

    def at(self, day: float, key: str) -> float:
        """Series ``key`` at output day ``day`` (``nan`` if not reached)."""
        hit = np.flatnonzero(np.abs(self.days - day) < 1e-9)
        return float(getattr(self, key)[hit[0]]) if hit.size else math.nan


def richardson(coarse: float, fine: float, ratio: float = 2.0) -> float:
    """The ``k -> infinity`` limit of values at penalties ``k`` and ``ratio k``.

    First order in ``1/k``: ``v(k) = v_inf + c/k`` gives
    ``v_inf = (ratio v(ratio k) - v(k)) / (ratio - 1)``.
    """
    if not (math.isfinite(ratio) and ratio > 1.0):
        raise ParameterError(f"richardson: ratio must be finite and > 1, got {ratio!r}")
    return (ratio * fine - coarse) / (ratio - 1.0)


def _walls(case: str, L: float) -> tuple[Any, ...]:
    from swellgrow.fem.solve import Wall

    if case == "plates":
        return (Wall((0.0, -L), (0.0, 1.0)), Wall((0.0, L), (0.0, -1.0)))
    if case == "cavity":
        return (
            Wall((0.0, -L), (0.0, 1.0)),
            Wall((0.0, L), (0.0, -1.0)),
            Wall((L, 0.0), (-1.0, 0.0)),
        )
    return tuple(
        Wall(tuple(L * (j == i) for j in range(3)), tuple(-1.0 * (j == i) for j in range(3)))
        for i in range(3)
    )


def run_contact(
    case: str,
    method: str,
    *,
    penalty: float | None = None,
    level: int = 0,
    t_end_days: float = 2.0,
    dt_days: float = 0.25,
    gap: float = 0.3,
    smoothing: float = 0.0,
    rtol: float = 1e-5,
    petsc_options: Mapping[str, Any] | None = None,
    check_stability: bool = True,
    after_instability: str = "stop",
    wall_tolerance: float = 1e-6,
    name: str = "tumor",
) -> ContactRun:
    """One plates, box or cavity run of tumor case A with the given contact method.

    Parameters
    ----------
    case
        ``"plates"``, ``"box"`` or ``"cavity"`` (:data:`CONTACT_CASES`).
    method
        One of :data:`METHODS` (``FemOptions.wall_contact``).
    penalty
        The penalty (``G/R0`` per ``R0``) of a ``"penalty"`` or ``"augmented"`` run (the
        latter's starting one); ``None``: the solver's default.  Must be ``None`` for
        ``"vi"``.
    level, t_end_days, dt_days, gap, smoothing, rtol, petsc_options, check_stability
        Mesh level, end and output step (days), the walls' gap over ``r_0``, the penalty
        law's blend width, the step tolerance, PETSc options and the per-step check.
    after_instability, wall_tolerance
        ``FemOptions.after_instability`` and the augmented Lagrangian's closing
        tolerance (``R0``).
    name
        The parameter set of :func:`swellgrow.figures.tumor.tumor_groups`.

    Raises
    ------
    ParameterError
        For an unknown case or method, a penalty with ``"vi"``, or bad days.
    """
    from swellgrow.fem.contact import bound_contact, output_multipliers, wall_contact
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, solve_fem
    from swellgrow.models.fem import fem_parameters
    from swellgrow.models.loading import ConstantPressure
    from swellgrow.physics.walls import rounded_box_volume

    if case not in CONTACT_CASES:
        raise ParameterError(f"contact: case must be one of {sorted(CONTACT_CASES)}, got {case!r}")
    if method not in METHODS:
        raise ParameterError(f"contact: method must be one of {METHODS}, got {method!r}")
    if method == "vi" and (penalty is not None or smoothing != 0.0):
        raise ParameterError("contact: 'vi' takes no penalty and no smoothing")
    if not (math.isfinite(t_end_days) and math.isfinite(dt_days) and 0 < dt_days <= t_end_days):
        raise ParameterError("contact: t_end_days and dt_days must be finite, 0 < dt <= t_end")
    ps, grp = tumor_groups(name)
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    n = int(round(t_end_days / dt_days))
    days = [k * dt_days for k in range(1, n + 1)]
    src = tumor_scenario("A", [0.0] + [d / tau_day for d in days], name=name)
    src.pop("mesh", None)
    src["model"] = "fem"
    src["geometry"] = {"shape": "sphere", "dimension": CONTACT_CASES[case], "refinement": level}
    scn = parse_scenario(src)
    law, eps, derived = fem_parameters(scn)
    r0 = (1.0 / float(derived["phi_free"])) ** (1.0 / 3.0)
    L = (1.0 + gap) * r0
    walls = _walls(case, L)
    rho = L if case == "cavity" else 0.0
    body = build_mesh(**scn.geometry.mesh_arguments())
    rows: list[tuple[float, ...]] = []

    def on_output(out: Any) -> None:
        u = out.fields["u"]
        b = bound_contact(u, out.fields["stress"], body, walls)
        c = b
        if method != "vi":  # the penalty's traction, shifted by the multipliers if any
            lams, k_used = output_multipliers(out, default=k)
            c = wall_contact(u, body, walls, k_used, smoothing, rho, lams)
        row = out.row
        rows.append(
            (
                out.t * tau_day,
                row["J_over_J0"],
                row["growth_rate_mean"] / tau_day,
                c.area,
                c.mean_pressure,
                c.max_penetration,
                b.force,
            )
        )

    options = FemOptions(
        rtol=rtol,
        wall_contact=method,
        wall_penalty=None if penalty is None else float(penalty),
        wall_smoothing=float(smoothing),
        petsc_options=dict(petsc_options or {}),
        check_stability=check_stability,
        after_instability=after_instability,
        wall_tolerance=wall_tolerance,
    )
    if method != "vi":
        from swellgrow.fem.contact import default_wall_penalty

        k = default_wall_penalty(body) if penalty is None else float(penalty)
    complete, message, stats = True, "", {}
    start = time.perf_counter()
    try:
        run = solve_fem(
            FemProblem(law, eps, walls=walls, wall_rounding=rho),
            body,
            ConstantPressure(0.0),
            t_end=days[-1] / tau_day,
            output_times=[d / tau_day for d in days],
            options=options,
            on_output=on_output,
        )
        stats, message, J0 = dict(run.stats), run.message, float(run.J0)
    except ConvergenceError as exc:
        complete, message = False, str(exc)
        partial = exc.partial
        stats = dict(partial.stats) if partial is not None else {}
        J0 = float(getattr(partial, "J0", math.nan))
    arr = np.array(rows, dtype=float).reshape(-1, 7)
    bound = math.nan
    if case != "plates":
        bound = rounded_box_volume((L,) * 3, rho) / (J0 * 4.0 * math.pi / 3.0)
    return ContactRun(
        case=case,
        method=method,
        penalty=None if method == "vi" else k,
        level=level,
        days=arr[:, 0],
        J_over_J0=arr[:, 1],
        growth_rate_mean=arr[:, 2],
        contact_area=arr[:, 3],
        mean_pressure=arr[:, 4],
        penetration=arr[:, 5],
        reaction_force=arr[:, 6],
        P_h=float(derived["P_homeostatic"]),
        bound=bound,
        complete=complete,
        message=message,
        stats=stats,
        wall_time=time.perf_counter() - start,
    )


def summary(runs: Sequence[ContactRun]) -> list[dict[str, Any]]:
    """One row per run: case, method, penalty, end day, J/J0, penetration, P/P_h, Newton."""
    out = []
    for r in runs:
        p = r.mean_pressure[np.isfinite(r.mean_pressure)]
        out.append(
            dict(
                case=r.case,
                method=r.method,
                penalty=r.penalty,
                # an augmented Lagrangian's penalty may grow (augmented.PENALTY_GROWTH)
                penalty_in_use=r.stats.get("wall_penalty", r.penalty),
                level=r.level,
                complete=r.complete,
                day=float(r.days[-1]) if r.days.size else math.nan,
                J_over_J0=float(r.J_over_J0[-1]) if r.days.size else math.nan,
                J_over_bound=float(r.J_over_J0[-1] / r.bound) if r.days.size else math.nan,
                penetration=float(np.max(r.penetration)) if r.days.size else math.nan,
                P_over_Ph=float(p.max() / r.P_h) if p.size else math.nan,
                steps=r.stats.get("steps"),
                solves=r.stats.get("solves"),
                newton=r.stats.get("newton_iterations"),
                failures=r.stats.get("newton_failures"),
                wall_time=r.wall_time,
            )
        )
    return out
