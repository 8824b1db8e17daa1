"""The runs of the walls study: a tumor spheroid growing against rigid walls.

Each finite-element run is a ``model = "fem"`` scenario (:func:`walls_scenario`: tumor
case A, the body and its walls in ``[geometry]``, the penalty and the tolerances in
``[solver]``) solved by the public :func:`swellgrow.models.fem.solve_fem_scenario`; its
outputs are post-processed by :mod:`swellgrow.fem.contact` (contact area, mean contact
pressure of the same penalty law, the surface outline) and converted to days, um and
``G``.  The spherical model gives the free reference (:func:`spherical_run`) and the
cavity's, in a capsule far stiffer than the tumor (:func:`capsule_run`).  The tables
and panels are made from these runs by :mod:`swellgrow.figures.walls_tables` and
:mod:`swellgrow.figures.fem_walls`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swellgrow.errors import ConvergenceError, ParameterError, RunInterrupted
from swellgrow.figures.tumor import SECONDS_PER_DAY, tumor_groups, tumor_scenario
from swellgrow.physics.walls import rounded_box_volume
from swellgrow.scenario.load import parse_scenario
from swellgrow.scenario.schema import Scenario

__all__ = [
    "CASES",
    "WALLS_PARAMETERS",
    "CapsuleRun",
    "WallsRun",
    "capsule_run",
    "output_days",
    "run_walls",
    "spherical_run",
    "walls_scenario",
]

#: the runs of the study, by name: their id in the CSV files and their dimension
CASES: dict[str, tuple[int, str]] = {
    "spherical": (0, "spherical"),
    "free": (1, "axisymmetric"),
    "plates": (2, "axisymmetric"),
    "box": (3, "3d"),
    "cavity": (4, "axisymmetric"),
}

WALLS_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "tumor case A: parameter set 'tumor' (Table 2 Table:tumor_matparms, "
        "subsec:tumorresults) converted with swellgrow.physics.groups.groups_from_values as "
        "for swellgrow reproduce tumor; the walls (their gap, the mirror-image set-up), the "
        "meshes, the penalty, the end time and the output days are our choices"
    ),
    "parameter_set": "tumor",
    "gap": 0.3,
    "t_end_days": 4.0,
    "box_t_end_days": 1.85,
    "box_dt_days": 0.05,
    "dt_days": 0.25,
    "level_axisymmetric": 1,
    "level_box": 0,
    "penalty": 1.5e3,
    "box_smoothing": 1e-3,
    "box_dt_max": None,
    "box_petsc_options": {},
    "level_cavity": 2,
    "cavity_t_end_days": 3.0,
    "cavity_dt_days": 0.05,
    "cavity_penalty": 3e3,
    "capsule_Gc_over_G": 1e4,
    "capsule_B_over_A": 2.0,
    "rtol": 1e-5,
    "shape_days": (0.0, 1.0, 2.0, 3.0, 4.0),
    "convergence_day": 2.0,
    "convergence_levels": (0, 1, 2),
    "convergence_mesh_penalty": 1.5e3,
    "convergence_penalties": (375.0, 750.0, 1500.0),
    "convergence_level": 1,
    "spherical_cells": 200,
}
"""The study's runs: gap over ``r_0``, days, mesh levels, penalty (``G/R0`` per ``R0``),
the box's blend width of the penalty law (``R0``), its output step (days), largest step
(``tau_g``) and PETSc options (``{}``: the solver's full Newton step; a backtracking line
search was measured to get no further, docs/fem_studies.md); the spherical cavity's mesh
level, end, output step and penalty, and the stiff capsule of its spherical-model
reference (``G_c/G``, ``B/A``)."""


@dataclass
class WallsRun:
    """One finite-element run of the study, in physical units (days, um, Pa).

    ``contact_area`` in um^2 (the whole body), ``mean_pressure`` over ``G`` (``nan``
    without contact), ``clearance`` the distance (um) from the body to the nearest wall,
    negative when it penetrates (the penalty's penetration); ``outlines`` the current
    surface outline (um) at the days of ``shape_days`` (axisymmetric: ``(r, z)``; 3D:
    the section ``y = 0`` as ``(x, z)``); ``Jg_mean``, ``Js_mean`` the volume averages of
    ``J^g`` and ``J^s``; ``smoothing`` the penalty law's blend width (``R0``);
    ``rounding_um`` the radius of the box's rounded edges and corners (um).
    """

    case: str
    level: int
    penalty: float
    days: np.ndarray
    J_over_J0: np.ndarray
    growth_rate_mean: np.ndarray
    contact_area: np.ndarray
    mean_pressure: np.ndarray
    clearance: np.ndarray
    Jg_mean: np.ndarray = field(default_factory=lambda: np.zeros(0))
    Js_mean: np.ndarray = field(default_factory=lambda: np.zeros(0))
    smoothing: float = 0.0
    rounding_um: float = 0.0
    outlines: dict[float, np.ndarray] = field(default_factory=dict)
    complete: bool = True
    message: str = ""
    events: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    P_h: float = math.nan
    wall_um: float = math.nan
    tau_g_days: float = math.nan
    R0_um: float = math.nan
    #: the body's volume at t = 0 over the dry one (the consistent initial state)
    J0: float = math.nan

    def cube_bound(self) -> float:
        """The box's (or cavity's) volume over the body's at ``t = 0``: the largest ``J/J0``
        in it but for the penalty's penetration (``nan`` for the other runs)."""
        if self.case not in ("box", "cavity"):
            return math.nan
        box = rounded_box_volume((self.wall_um,) * 3, self.rounding_um)
        return box / (self.J0 * 4.0 * math.pi / 3.0 * self.R0_um**3)

    def at(self, day: float, key: str) -> float:
        """The value of series ``key`` at output day ``day`` (``nan`` if not reached)."""
        hit = np.flatnonzero(np.abs(self.days - day) < 1e-9)
        return float(getattr(self, key)[hit[0]]) if hit.size else math.nan

    def contact_day(self) -> float:
        """First day a surface *node* reaches a wall: the clearance's zero, linear between
        outputs.  The curved facets between the nodes can touch earlier: the contact area,
        integrated at quadrature points, can be positive at earlier outputs."""
        c = self.clearance
        for i in range(1, len(c)):
            if c[i - 1] > 0.0 >= c[i]:
                return float(
                    self.days[i - 1]
                    + (self.days[i] - self.days[i - 1]) * c[i - 1] / (c[i - 1] - c[i])
                )
        return math.nan


def output_days(t_end: float, dt: float) -> list[float]:
    """The output days ``0, dt, 2 dt, ...`` up to ``t_end`` (which is always the last).

    Raises
    ------
    ParameterError
        Unless both are finite and ``> 0``.
    """
    if not (math.isfinite(t_end) and math.isfinite(dt) and t_end > 0 and dt > 0):
        raise ParameterError("walls: t_end_days and dt_days must be finite and > 0")
    n = int(round(t_end / dt))
    days = [k * dt for k in range(n + 1)]
    if days[-1] < t_end - 1e-12:
        days.append(t_end)
    return days


def _walls(case: str, L: float) -> list[dict[str, list[float]]]:
    """The ``[[geometry.walls]]`` of ``case`` at the distance ``L`` (``R0``) from the centre."""
    if case == "plates":
        return [dict(point=[0.0, -L], normal=[0.0, 1.0]), dict(point=[0.0, L], normal=[0.0, -1.0])]
    if case == "cavity":
        # the walls z = +-L and the cylinder r = L, rounded to L: the ball of radius L
        return [
            dict(point=[0.0, -L], normal=[0.0, 1.0]),
            dict(point=[0.0, L], normal=[0.0, -1.0]),
            dict(point=[L, 0.0], normal=[-1.0, 0.0]),
        ]
    if case == "box":
        return [
            dict(point=[L * (j == i) for j in range(3)], normal=[-1.0 * (j == i) for j in range(3)])
            for i in range(3)
        ]
    return []


def walls_scenario(
    case: str,
    t_out: Sequence[float],
    *,
    level: int,
    gap: float = WALLS_PARAMETERS["gap"],
    name: str = WALLS_PARAMETERS["parameter_set"],
    rounding: float = 0.0,
    solver: Mapping[str, Any] | None = None,
) -> tuple[Scenario, dict[str, float]]:
    """The ``model = "fem"`` scenario of one run of the study, and its walls' size.

    Parameters
    ----------
    case
        ``'free'``, ``'plates'``, ``'box'`` or ``'cavity'`` (see :func:`run_walls`).
    t_out
        Output times, units of ``tau_g`` (the first 0, the last the end).
    level
        Mesh level (``[geometry] refinement``).
    gap
        Distance from the initial surface to a wall, over ``r_0``.
    name
        The tumor parameter set.
    rounding
        The radius of the box's rounded edges and corners over ``r_0`` (the cavity's is
        ``1 + gap``: its box is the ball of radius ``L``).
    solver
        The ``[solver]`` table (e.g. ``rtol``, ``wall_penalty``); a key set to ``None`` is
        left out (the solver's default).

    Returns
    -------
    tuple
        The scenario, and ``L`` (the walls' distance from the centre) and ``rounding``
        (the radius of the rounded box), both in units of ``R0``, with the derived groups
        ``phi_free`` and ``P_homeostatic`` of the free scenario.
    """
    from swellgrow.models.fem import fem_parameters

    src = tumor_scenario("A", t_out, name=name)
    src.pop("mesh", None)
    src["model"] = "fem"
    src["geometry"] = {"shape": "sphere", "dimension": CASES[case][1], "refinement": int(level)}
    _, _, derived = fem_parameters(parse_scenario(src))
    r0 = (1.0 / float(derived["phi_free"])) ** (1.0 / 3.0)
    L = (1.0 + gap) * r0
    if case == "cavity":
        rounding = 1.0 + gap
    rho = float(rounding) * r0
    walls = _walls(case, L)
    if walls:
        src["geometry"]["walls"] = walls
        if rho > 0.0:
            src["geometry"]["wall_rounding"] = rho
    solver = {key: value for key, value in (solver or {}).items() if value is not None}
    if solver:
        src["solver"] = solver
    sizes = dict(
        L=L,
        rounding=rho,
        phi_free=float(derived["phi_free"]),
        P_homeostatic=float(derived["P_homeostatic"]),
    )
    return parse_scenario(src), sizes


class _Contact:
    """The ``on_output`` of a run: each output's row (day, series, contact) and outline.

    ``walls`` the scenario's, ``L`` their distance from the centre, ``penalty``,
    ``smoothing`` and ``rounding`` the penalty law's (``None``: the solver's default
    penalty, read off the body at the first output), ``keep`` the days (rounded to 1e-9)
    whose outline is kept.
    """

    def __init__(
        self,
        walls: Sequence[Any],
        L: float,
        *,
        penalty: float | None,
        smoothing: float,
        rounding: float,
        keep: set[float],
        tau_day: float,
        R0_um: float,
    ) -> None:
        self.walls, self.L, self.penalty = tuple(walls), L, penalty
        self.smoothing, self.rounding, self.keep = smoothing, rounding, keep
        self.tau_day, self.R0_um = tau_day, R0_um
        self.rows: list[tuple[float, ...]] = []
        self.outlines: dict[float, np.ndarray] = {}

    def __call__(self, out: Any) -> None:
        from swellgrow.fem.contact import (
            default_wall_penalty,
            output_multipliers,
            surface_outline,
            surface_points,
            wall_contact,
        )

        body = out.body
        if self.penalty is None:
            self.penalty = default_wall_penalty(body)  # the solver's default
        day = float(out.t) * self.tau_day
        u = out.fields["u"]
        pts = surface_points(u, body)
        if self.walls:
            lams, k = output_multipliers(out, default=self.penalty)
            c = wall_contact(u, body, self.walls, k, self.smoothing, self.rounding, lams)
            area, mean, clear = c.area, c.mean_pressure, -c.max_penetration
        else:
            area, mean = 0.0, math.nan
            clear = math.nan if not len(pts) else float(self.L - np.max(np.abs(pts)))
        row = out.row
        self.rows.append(
            (
                day,
                row["J_over_J0"],
                row["growth_rate_mean"],
                area,
                mean,
                clear,
                row["Jg_mean"],
                row["Js_mean"],
            )
        )
        if round(day, 9) in self.keep:
            self.outlines[round(day, 9)] = surface_outline(u, body) * self.R0_um

    def on_days(self, days: Sequence[float]) -> np.ndarray:
        """The rows at ``days``: the solver records ``t_end`` and the first unstable state too."""
        arr = np.array(self.rows, dtype=float).reshape(-1, 8)
        on_day = np.array([np.min(np.abs(np.array(days) - d)) < 1e-9 for d in arr[:, 0]], bool)
        return arr[on_day] if arr.size else arr


def run_walls(
    case: str,
    *,
    level: int,
    penalty: float | None = None,
    gap: float = WALLS_PARAMETERS["gap"],
    t_end_days: float = WALLS_PARAMETERS["t_end_days"],
    dt_days: float = WALLS_PARAMETERS["dt_days"],
    shape_days: Sequence[float] = (),
    rtol: float = WALLS_PARAMETERS["rtol"],
    name: str = WALLS_PARAMETERS["parameter_set"],
    petsc_options: Mapping[str, Any] | None = None,
    smoothing: float = 0.0,
    dt_max: float | None = None,
    rounding: float = 0.0,
    check_stability: bool = True,
    after_instability: str = "stop",
) -> WallsRun:
    """Run ``case`` (``'free'``, ``'plates'``, ``'box'`` or ``'cavity'``) to ``t_end_days``.

    The run is :func:`walls_scenario` solved by
    :func:`swellgrow.models.fem.solve_fem_scenario`, each output post-processed by
    :func:`swellgrow.fem.contact.wall_contact`.

    Parameters
    ----------
    case
        ``'free'`` (axisymmetric, no walls), ``'plates'`` (axisymmetric, walls at
        ``z = +-(1 + gap) r_0``), ``'box'`` (3D octant, walls at
        ``x, y, z = (1 + gap) r_0``) or ``'cavity'`` (axisymmetric, the ball of radius
        ``(1 + gap) r_0``).
    level
        Mesh level (:func:`swellgrow.fem.meshes.build_mesh`).
    penalty
        Wall penalty in ``G/R0`` per unit penetration (``[solver] wall_penalty``);
        ``None``: the solver's default, ``1e3`` over the mesh's smallest cell
        (:func:`swellgrow.fem.contact.default_wall_penalty`).
    gap
        Distance from the initial surface to a wall, over ``r_0``.
    t_end_days, dt_days
        End and output step, days.
    shape_days
        Output days at which the surface outline is kept.
    rtol
        The solver's local error tolerance.
    name
        The tumor parameter set.
    petsc_options
        Merged over the solver's PETSc options (``FemOptions.petsc_options``).
    smoothing
        The blend width ``delta`` of the penalty law, units of ``R0``
        (``[solver] wall_smoothing``; 0: the plain penalty).
    dt_max
        The solver's largest step, units of ``tau_g`` (``None``: its default).
    rounding
        The radius of the box's rounded edges and corners over ``r_0``
        (``[geometry] wall_rounding``; 0: a sharp cube).
    check_stability
        The solver's per-step stability check (``[solver] check_stability``); off, a
        run goes on along the symmetric branch past a flip.
    after_instability
        ``[solver] after_instability``: ``"stop"`` at a flip of the check, or
        ``"continue"`` along the symmetric branch (the onset in ``events``).

    Returns
    -------
    WallsRun
        Up to ``t_end_days``, or, when the solver stops (a ``ConvergenceError``, e.g. the
        free run's stability check), up to its last output, ``complete = False`` and the
        model's message.

    Raises
    ------
    ParameterError
        For an unknown case or a gap that is not positive.
    """
    if case not in ("free", "plates", "box", "cavity"):
        raise ParameterError(
            f"walls: case must be 'free', 'plates', 'box' or 'cavity', got {case!r}"
        )
    if not (math.isfinite(gap) and gap > 0):
        raise ParameterError(f"walls: gap must be finite and > 0, got {gap!r}")
    # the finite elements are imported on use: the figure registry needs no DOLFINx
    from swellgrow.models.fem import solve_fem_scenario

    ps, grp = tumor_groups(name)
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    R0_um = float(ps.values()["R0"]) * 1e6
    days = output_days(float(t_end_days), float(dt_days))
    solver = dict(
        rtol=rtol,
        wall_smoothing=float(smoothing),
        check_stability=bool(check_stability),
        after_instability=after_instability,
        wall_penalty=None if penalty is None else float(penalty),
        dt_max=None if dt_max is None else float(dt_max),
    )
    t_out = [d / tau_day for d in days]
    scn, sizes = walls_scenario(
        case, t_out, level=level, gap=gap, name=name, rounding=rounding, solver=solver
    )
    assert scn.geometry is not None  # a fem scenario
    contact = _Contact(
        scn.geometry.walls,
        sizes["L"],
        penalty=penalty,
        smoothing=float(smoothing),
        rounding=sizes["rounding"],
        keep={round(float(d), 9) for d in shape_days},
        tau_day=tau_day,
        R0_um=R0_um,
    )
    complete, message, events, stats, J0 = True, "", {}, {}, math.nan
    try:
        res = solve_fem_scenario(scn, on_output=contact, petsc_options=dict(petsc_options or {}))
    except ConvergenceError as exc:
        complete, message, res = False, str(exc), exc.partial
    except RunInterrupted:
        raise KeyboardInterrupt from None  # Ctrl-C stops the figure, not just this run
    if res is not None:
        events, stats = dict(res.events), dict(res.stats)
        message = message or res.message
        J0 = float(res.parameters.get("J0", math.nan))
    arr = contact.on_days(days)
    return WallsRun(
        case=case,
        level=int(level),
        penalty=math.nan if contact.penalty is None else float(contact.penalty),
        days=arr[:, 0],
        J_over_J0=arr[:, 1],
        growth_rate_mean=arr[:, 2] / tau_day,  # per day
        contact_area=arr[:, 3] * R0_um**2,
        mean_pressure=arr[:, 4],
        clearance=arr[:, 5] * R0_um,
        Jg_mean=arr[:, 6],
        Js_mean=arr[:, 7],
        smoothing=float(smoothing),
        rounding_um=sizes["rounding"] * R0_um,
        outlines=contact.outlines,
        complete=complete,
        message=message,
        events=events,
        stats=stats,
        P_h=sizes["P_homeostatic"],
        wall_um=sizes["L"] * R0_um,
        tau_g_days=tau_day,
        R0_um=R0_um,
        J0=J0,
    )


def spherical_run(
    days: Sequence[float], *, n_cells: int = 200, name: str = "tumor"
) -> tuple[np.ndarray, np.ndarray]:
    """The spherical model of tumor case A at ``days``: ``(days, J/J0)`` (as reached)."""
    from swellgrow.solve import solve

    _, grp = tumor_groups(name)
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    src = tumor_scenario("A", [d / tau_day for d in days], name=name)
    src["mesh"]["n_cells"] = int(n_cells)
    res = solve(parse_scenario(src))
    return np.asarray(res.t) * tau_day, np.asarray(res.J_over_J0)


@dataclass
class CapsuleRun:
    """The spherical model in a nearly rigid capsule of the cavity's size (days, over ``P_h``).

    ``J_over_J0`` the body volume over its initial value, ``P_over_Ph`` the capsule's
    pressure on the body over ``P_h`` (the spherical model's ``pressure``),
    ``growth_rate_mean`` the mean growth rate ``Gamma`` (1/day), ``J_bound`` the cavity's
    volume over the body's at ``t = 0``; ``contact_day`` the first contact.
    """

    days: np.ndarray
    J_over_J0: np.ndarray
    P_over_Ph: np.ndarray
    growth_rate_mean: np.ndarray
    J_bound: float
    contact_day: float
    Gc_over_G: float
    B_over_A: float


def capsule_run(
    days: Sequence[float],
    *,
    gap: float = WALLS_PARAMETERS["gap"],
    Gc_over_G: float = WALLS_PARAMETERS["capsule_Gc_over_G"],
    B_over_A: float = WALLS_PARAMETERS["capsule_B_over_A"],
    n_cells: int = 200,
    name: str = "tumor",
) -> CapsuleRun:
    """Tumor case A (spherical model) in a neo-Hookean capsule of inner radius ``(1 + gap) r_0``.

    The 1D reference of the ``cavity`` run: a capsule far stiffer than the tumor
    (``G_c/G = 1e4``, ``B/A = 2``: its inner radius gives way by about ``P/(4 G_c)``,
    0.1 % at ``P_h``) touched when the body's volume reaches the cavity's
    (``[loading.shell] Jc_over_J0``: ``(1 + gap)^3 / phi_f`` dry volumes over the model's
    own initial volume).
    """
    from swellgrow.solve import solve

    _, grp = tumor_groups(name)
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    src = tumor_scenario("A", [d / tau_day for d in days], name=name)
    src["mesh"]["n_cells"] = int(n_cells)
    free = solve(parse_scenario(dict(src, time={"t_end": 1e-3, "output": [0.0, 1e-3]})))
    J0 = float(free.J_bar[0])
    cavity = (1.0 + float(gap)) ** 3 / float(free.parameters["phi_free"])
    src["loading"] = {
        "shell": {
            "Gc_over_G": float(Gc_over_G),
            "B_over_A": float(B_over_A),
            "n": 0.0,
            "Jc_over_J0": cavity / J0,
        }
    }
    res = solve(parse_scenario(src))
    P_h = float(res.parameters["P_homeostatic"])
    contact = res.events.get("contact_time")
    return CapsuleRun(
        days=np.asarray(res.t) * tau_day,
        J_over_J0=np.asarray(res.J_over_J0),
        P_over_Ph=np.asarray(res.pressure) / P_h,
        growth_rate_mean=np.asarray(res.growth_rate_mean) / tau_day,
        J_bound=cavity / J0,
        contact_day=math.nan if contact is None else float(contact) * tau_day,
        Gc_over_G=float(Gc_over_G),
        B_over_A=float(B_over_A),
    )
