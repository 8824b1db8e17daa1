"""Issue 12, study 3: a tumor spheroid growing against rigid walls (finite elements).

No physics lives here: every curve is one run of :func:`swellgrow.fem.solve.solve_fem`
(the governing equations on a mesh, the rigid frictionless walls by the solver's penalty
law) or of the spherical model, post-processed by :mod:`swellgrow.fem.contact` (contact
area and mean contact pressure of the same penalty law).  This module chooses the runs
and the output days, converts to physical units and describes the panels.

The material is tumor case A (Table 2, parameter set ``tumor``: ``G/mu* = 4.0e-5``,
``K/G = 1e6``, ``tau_g/tau_d = 1011``), free of any capsule.  A single wall cannot load
a free body in quasi-static equilibrium (the body would translate away from it; the
solver pins the axial rigid translation at the node nearest the centroid, which would
turn a one-wall contact into a point load through that node), so the wall is given a
mirror image:

* ``plates``: the axisymmetric half-disc between two walls ``z = +-(1 + gap) r_0``, the
  sphere's mirror images holding it (a sphere touching one wall, with the symmetry plane
  ``z = 0`` of the two-wall problem);
* ``box``: the 3D octant (symmetry planes ``x, y, z = 0``) with walls
  ``x, y, z = (1 + gap) r_0``: a rigid cube of side ``2 (1 + gap) r_0``;
* ``cavity``: the axisymmetric half-disc in the ball of radius ``(1 + gap) r_0`` (the
  plates ``z = +-L`` and the cylinder ``r = L`` rounded to the radius ``L``), where the
  pressure can reach ``P_h``; its reference is the spherical model in a capsule far stiffer
  than the tumor (:func:`capsule_run`);
* ``free``: the axisymmetric sphere without walls, the finite-element reference; and the
  spherical model (``model = "spherical"``) with the same groups.

``r_0`` is the swollen radius of the free-swelling state at ``t = 0``, ``(1/phi_f)^(1/3)
R0``.  Every run keeps the solver's per-step stability check on (against walls its
tangent includes the penalty's stiffness) and stops where it flips, with the
``instability_time`` in its events; the cavity's flips at contact in the shortest surface
wave its mesh carries, and it goes on along the symmetric branch
(``after_instability = "continue"``), as its notes say.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.figures.output import SOLVER_ERRORS, Column, FigureData, Layer, Panel, Table
from swellgrow.figures.tumor import SECONDS_PER_DAY, tumor_groups, tumor_scenario
from swellgrow.physics.walls import rounded_box_volume
from swellgrow.scenario.load import parse_scenario

__all__ = [
    "CASES",
    "WALLS_PARAMETERS",
    "CapsuleRun",
    "WallsRun",
    "build_walls",
    "capsule_run",
    "run_walls",
    "spherical_run",
]

#: the runs of the study, by name: their id in the CSV files and their dimension
CASES: dict[str, tuple[int, str]] = {
    "spherical": (0, "spherical"),
    "free": (1, "axisymmetric"),
    "plates": (2, "axisymmetric"),
    "box": (3, "3d"),
    "cavity": (4, "axisymmetric"),
}
_NAMES = {i: name for name, (i, _) in CASES.items()}
_LABELS = {
    0: "spherical model",
    1: "FEM, free",
    2: "FEM, between plates",
    3: "FEM, in a box",
    4: "FEM, in a spherical cavity",
    5: "spherical model, rigid capsule",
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


def _days(t_end: float, dt: float) -> list[float]:
    if not (math.isfinite(t_end) and math.isfinite(dt) and t_end > 0 and dt > 0):
        raise ParameterError("walls: t_end_days and dt_days must be finite and > 0")
    n = int(round(t_end / dt))
    days = [k * dt for k in range(n + 1)]
    if days[-1] < t_end - 1e-12:
        days.append(t_end)
    return days


def _fem_scenario(name: str, dimension: str, level: int, t_out: Sequence[float]) -> Any:
    src = tumor_scenario("A", t_out, name=name)
    src.pop("mesh", None)
    src["model"] = "fem"
    src["geometry"] = {"shape": "sphere", "dimension": dimension, "refinement": int(level)}
    return parse_scenario(src)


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
    """Run ``case`` (``'free'``, ``'plates'`` or ``'box'``) of the study to ``t_end_days``.

    Parameters
    ----------
    case
        ``'free'`` (axisymmetric, no walls), ``'plates'`` (axisymmetric, walls at
        ``z = +-(1 + gap) r_0``) or ``'box'`` (3D octant, walls at
        ``x, y, z = (1 + gap) r_0``).
    level
        Mesh level (:func:`swellgrow.fem.meshes.build_mesh`).
    penalty
        Wall penalty in ``G/R0`` per unit penetration (``FemOptions.wall_penalty``);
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
        (``FemOptions.wall_smoothing``; 0: the plain penalty).
    dt_max
        The solver's largest step, units of ``tau_g`` (``None``: its default).
    rounding
        The radius of the box's rounded edges and corners over ``r_0``
        (``FemProblem.wall_rounding``; 0: a sharp cube).
    check_stability
        The solver's per-step stability check (``FemOptions.check_stability``); off, a
        run goes on along the symmetric branch past a flip.
    after_instability
        ``FemOptions.after_instability``: ``"stop"`` at a flip of the check, or
        ``"continue"`` along the symmetric branch (the onset in ``events``).

    Returns
    -------
    WallsRun
        Up to ``t_end_days``, or, when the solver stops (a ``ConvergenceError``, e.g. the
        free run's stability check), up to its last output, ``complete = False`` and the
        solver's message.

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
    from swellgrow.fem.contact import (
        default_wall_penalty,
        surface_outline,
        surface_points,
        wall_contact,
    )
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, Wall, solve_fem
    from swellgrow.models.fem import fem_parameters
    from swellgrow.models.loading import ConstantPressure

    ps, grp = tumor_groups(name)
    values = ps.values()
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    R0_um = float(values["R0"]) * 1e6
    days = _days(float(t_end_days), float(dt_days))
    t_out = [d / tau_day for d in days]
    dimension = CASES[case][1]
    scn = _fem_scenario(name, dimension, level, t_out)
    law, eps, derived = fem_parameters(scn)
    r0 = (1.0 / float(derived["phi_free"])) ** (1.0 / 3.0)
    L = (1.0 + gap) * r0
    if case == "plates":
        walls = (Wall((0.0, -L), (0.0, 1.0)), Wall((0.0, L), (0.0, -1.0)))
    elif case == "cavity":
        # the walls z = +-L and the cylinder r = L, rounded to L: the ball of radius L
        walls = (
            Wall((0.0, -L), (0.0, 1.0)),
            Wall((0.0, L), (0.0, -1.0)),
            Wall((L, 0.0), (-1.0, 0.0)),
        )
        rounding = 1.0 + gap
    elif case == "box":
        walls = tuple(
            Wall(tuple(L * (j == i) for j in range(3)), tuple(-1.0 * (j == i) for j in range(3)))
            for i in range(3)
        )
    else:
        walls = ()
    rho = float(rounding) * r0
    body = build_mesh(**scn.geometry.mesh_arguments())
    penalty = default_wall_penalty(body) if penalty is None else float(penalty)
    keep = {round(float(d), 9) for d in shape_days}
    rows: list[tuple[float, ...]] = []
    outlines: dict[float, np.ndarray] = {}

    def on_output(out: Any) -> None:
        day = float(out.t) * tau_day
        u = out.fields["u"]
        pts = surface_points(u, body)
        if walls:
            c = wall_contact(u, body, walls, penalty, smoothing, rho)
            area, mean, clear = c.area, c.mean_pressure, -c.max_penetration
        else:
            area, mean = 0.0, math.nan
            clear = math.nan if not len(pts) else float(L - np.max(np.abs(pts)))
        rows.append(
            (
                day,
                out.row["J_over_J0"],
                out.row["growth_rate_mean"],
                area,
                mean,
                clear,
                out.row["Jg_mean"],
                out.row["Js_mean"],
            )
        )
        if round(day, 9) in keep:
            outlines[round(day, 9)] = surface_outline(u, body) * R0_um

    extra = {} if dt_max is None else {"dt_max": float(dt_max)}
    options = FemOptions(
        rtol=rtol,
        wall_penalty=float(penalty),
        wall_smoothing=float(smoothing),
        petsc_options=dict(petsc_options or {}),
        check_stability=bool(check_stability),
        after_instability=after_instability,
        **extra,
    )
    complete, message, events, stats = True, "", {}, {}
    try:
        run = solve_fem(
            FemProblem(law, eps, walls=walls, wall_rounding=rho),
            body,
            ConstantPressure(0.0),
            t_end=t_out[-1],
            output_times=t_out[1:],
            options=options,
            on_output=on_output,
        )
        events, stats, message = dict(run.events), dict(run.stats), run.message
        J0 = float(run.J0)
    except ConvergenceError as exc:
        complete, message, J0 = False, str(exc), math.nan
        if exc.partial is not None:
            events, stats = dict(exc.partial.events), dict(exc.partial.stats)
            J0 = float(getattr(exc.partial, "J0", math.nan))
    arr = np.array(rows, dtype=float).reshape(-1, 8)
    # the solver records t_end and the first unstable state too: keep the output days
    on_day = np.array([np.min(np.abs(np.array(days) - d)) < 1e-9 for d in arr[:, 0]], bool)
    arr = arr[on_day] if arr.size else arr
    return WallsRun(
        case=case,
        level=int(level),
        penalty=float(penalty),
        days=arr[:, 0],
        J_over_J0=arr[:, 1],
        growth_rate_mean=arr[:, 2] / tau_day,  # per day
        contact_area=arr[:, 3] * R0_um**2,
        mean_pressure=arr[:, 4],
        clearance=arr[:, 5] * R0_um,
        Jg_mean=arr[:, 6],
        Js_mean=arr[:, 7],
        smoothing=float(smoothing),
        rounding_um=rho * R0_um,
        outlines=outlines,
        complete=complete,
        message=message,
        events=events,
        stats=stats,
        P_h=float(derived["P_homeostatic"]),
        wall_um=L * R0_um,
        tau_g_days=tau_day,
        R0_um=R0_um,
        J0=J0,
    )


def _stability_note(instability_time: float | None, checks: int, tau_day: float) -> str:
    """What a run's per-step stability check found, for a table's notes."""
    if instability_time is not None:
        return f", instability_time {instability_time * tau_day:.4g} day"
    return f", stable ({checks} checks)" if checks else ", stability not checked"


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


def _legend(key: tuple[float, ...]) -> str:
    return _LABELS[int(key[0])]


def _day_legend(key: tuple[float, ...]) -> str:
    return f"day {key[0]:g}"


def build_walls(params: Mapping[str, Any] = WALLS_PARAMETERS) -> FigureData:
    """Growth against rigid walls: J/J0, contact area, contact pressure, shapes (issue 12.3).

    Parameters
    ----------
    params
        By default :data:`WALLS_PARAMETERS`; a coarser set (levels, days) gives a quick
        figure.

    Returns
    -------
    FigureData
        Panels (a) ``J/J0`` against days, (b) contact area, (c) mean contact pressure over
        ``P_h``, (d) growth rate of the body volume against ``P/P_h``, (e) outlines between
        the plates, (f) the box's section ``y = 0``, (g) ``J/J0`` and contact area at
        ``convergence_day`` against the mesh level, (h) against the penalty, (i) the
        box's ``J/J0`` with its bound, mean ``J^g`` and ``J^s``, (j) the box's mean contact
        pressure over ``P_h`` and mean growth rate, (k) the spherical cavity's and the
        capsule's (spherical model) pressure against days, (l) the mean growth
        rate against the mean contact pressure over ``P_h`` in the cavity, the capsule
        and the box.  Tables ``walls_series``, ``walls_shape_plates``, ``walls_shape_box``,
        ``walls_box``, ``walls_cavity``, ``walls_growth_pressure``,
        ``walls_convergence_mesh``, ``walls_convergence_penalty``.
    """
    p = dict(WALLS_PARAMETERS, **dict(params))
    gap = float(p["gap"])
    penalty = None if p["penalty"] is None else float(p["penalty"])
    t_end, dt = float(p["t_end_days"]), float(p["dt_days"])
    shape_days = tuple(float(d) for d in p["shape_days"])
    common = dict(gap=gap, dt_days=dt, rtol=float(p["rtol"]), name=str(p["parameter_set"]))
    lev_ax, lev_box = int(p["level_axisymmetric"]), int(p["level_box"])
    runs = {
        "free": run_walls("free", level=lev_ax, penalty=penalty, t_end_days=t_end, **common),
        "plates": run_walls(
            "plates",
            level=lev_ax,
            penalty=penalty,
            t_end_days=t_end,
            shape_days=shape_days,
            **common,
        ),
        "box": run_walls(
            "box",
            level=lev_box,
            penalty=penalty,
            t_end_days=float(p["box_t_end_days"]),
            shape_days=shape_days,
            smoothing=float(p["box_smoothing"]),
            dt_max=None if p["box_dt_max"] is None else float(p["box_dt_max"]),
            petsc_options=dict(p["box_petsc_options"] or {}),
            **dict(common, dt_days=float(p["box_dt_days"])),
        ),
    }
    # the sphere in a rigid spherical cavity: its pressure reaches towards P_h; the run
    # goes on past its stability check's flip (a short wave the mesh sets, in the notes)
    runs["cavity"] = run_walls(
        "cavity",
        level=int(p["level_cavity"]),
        penalty=float(p["cavity_penalty"]),
        t_end_days=float(p["cavity_t_end_days"]),
        smoothing=float(p["box_smoothing"]),
        after_instability="continue",
        **dict(common, dt_days=float(p["cavity_dt_days"])),
    )
    ref = runs["plates"]
    P_h, R0, tau_day = ref.P_h, ref.R0_um, ref.tau_g_days
    G_pa = float(tumor_groups(str(p["parameter_set"]))[0].values()["G"])
    base = (
        f"tumor case A groups: tau_g = {tau_day:.5g} day, R0 = {R0:.5g} um, G = {G_pa:g} Pa, "
        f"P_h = {P_h:.5g} G = {P_h * G_pa:.5g} Pa (swellgrow.physics.limits.p_homeostatic, "
        "as the spherical model derives it)",
        f"walls at {ref.wall_um:.5g} um from the centre = (1 + {gap:g}) r_0, r_0 the swollen "
        "radius at t = 0; rigid, frictionless, penalty (G/R0 per R0 of penetration) "
        f"{runs['plates'].penalty:.4g} (plates), {runs['box'].penalty:.4g} (box), "
        f"{runs['cavity'].penalty:.4g} (cavity: the walls z = +-L, r = L rounded to L, the "
        "ball of radius L)"
        + (" = the solver's default 1e3/h_min" if penalty is None else "")
        + f"; the box's penalty law blended C1 over a penetration {runs['box'].smoothing:g} R0",
        f"meshes: axisymmetric level {lev_ax}, box (3D octant) level {lev_box}, cavity "
        f"(axisymmetric) level {int(p['level_cavity'])}; rtol {p['rtol']:g}",
    )
    series = Table(
        stem="walls_series",
        figure="walls",
        panel="a-d",
        title="Tumor spheroid against rigid walls: volume, contact area and pressure over days",
        columns=(
            Column("case", "0 spherical model, 1 FEM free, 2 FEM plates, 3 FEM box, 4 FEM cavity"),
            Column("day", "time", "day", "t"),
            Column("J_over_J0", "body volume over its value at t = 0", symbol=r"J/J_0"),
            Column("growth_rate", "d ln(J/J0)/dt by central differences of the outputs", "1/day"),
            Column("contact_area", "current area in contact with the walls, whole body", "um^2"),
            Column("P_over_Ph", "mean contact pressure (normal force / contact area) over P_h"),
            Column("P_Pa", "mean contact pressure", "Pa"),
        ),
        parameters=base,
        equations=("eq:summ_massbal", "eq:reac_diff_eqbtd", "eq:volgrowthlaw", "eq:Th_sol"),
        provenance=str(p["provenance"]),
    )
    try:
        d_s, j_s = spherical_run(
            _days(t_end, dt), n_cells=int(p["spherical_cells"]), name=str(p["parameter_set"])
        )
        rate = np.gradient(np.log(j_s), d_s) if len(d_s) > 2 else np.zeros_like(d_s)
        for d, j, r in zip(d_s, j_s, rate, strict=True):
            series.add_row(0, d, j, r, 0.0, 0.0, 0.0)
    except SOLVER_ERRORS as exc:
        series.skip("spherical model", exc)
    for name, run in runs.items():
        cid = CASES[name][0]
        rate = np.gradient(np.log(run.J_over_J0), run.days) if len(run.days) > 2 else 0 * run.days
        for i, d in enumerate(run.days):
            pm = run.mean_pressure[i]
            pm = 0.0 if not math.isfinite(pm) else pm
            series.add_row(
                cid, d, run.J_over_J0[i], rate[i], run.contact_area[i], pm / P_h, pm * G_pa
            )
        if not run.complete:
            series.skip(f"{name} after day {run.days[-1]:g}", run.message)
    for name, run in runs.items():
        contact = run.contact_day()
        ev = run.events.get("instability_time")
        series.notes.append(
            f"{name}: {len(run.days)} outputs to day {run.days[-1]:g}, complete {run.complete}, "
            f"J/J0 at the end {run.J_over_J0[-1]:.5g}"
            + (
                (
                    f", a surface node reaches a wall at day {contact:.4g}"
                    if name != "free"
                    else f", would reach the walls' position at day {contact:.4g}"
                )
                if math.isfinite(contact)
                else ""
            )
            + _stability_note(ev, run.stats.get("stability_checks", 0), tau_day)
            + f", {run.stats.get('dofs', 0)} dofs, {run.stats.get('steps', 0)} steps, "
            f"{run.stats.get('wall_time', 0.0):.3g} s"
        )

    box = runs["box"]
    box_tab = Table(
        stem="walls_box",
        figure="walls",
        panel="i-j",
        title="Tumor spheroid in the rigid box: volume, growth and contact pressure over days",
        columns=(
            Column("day", "time", "day", "t"),
            Column("J_over_J0", "body volume over its value at t = 0", symbol=r"J/J_0"),
            Column("J_bound", "the cube's volume over the body's at t = 0", symbol=r"J/J_0"),
            Column("Jg_mean", "volume average of J^g (reference volume)", symbol=r"J^g"),
            Column("Js_mean", "volume average of J^s (reference volume)", symbol=r"J^s"),
            Column("growth_rate_mean", "J^g-weighted mean growth rate Gamma (solver)", "1/day"),
            Column("P_over_Ph", "mean contact pressure (normal force / contact area) over P_h"),
        ),
        parameters=base,
        equations=("eq:volgrowthlaw", "eq:gammabar_dimlss", "eq:Th_sol"),
        provenance=str(p["provenance"]),
    )
    # the cube over the consistent initial body: V(0) = J0 V_dry, J/J0 = V / V(0)
    j_bound = box.cube_bound()
    for i, d in enumerate(box.days):
        pm = box.mean_pressure[i]
        box_tab.add_row(
            d,
            box.J_over_J0[i],
            j_bound,
            box.Jg_mean[i],
            box.Js_mean[i],
            box.growth_rate_mean[i],
            (0.0 if not math.isfinite(pm) else pm) / P_h,
        )
    if not box.complete:
        box_tab.skip(f"box after day {box.days[-1] if len(box.days) else 0:g}", box.message)
    st = box.stats
    box_tab.notes.append(
        f"J_bound = (2 L)^3 / (J0 4 pi R0^3 / 3) with L = {box.wall_um:.5g} um the wall "
        f"distance and J0 = {box.J0:.6g} the initial body's volume over the dry one (J/J0 "
        "passes it by the penalty's penetration); solver: "
        f"{st.get('dofs', 0)} "
        f"dofs, {st.get('steps', 0)} steps, {st.get('rejected', 0)} rejected, "
        f"{st.get('newton_failures', 0)} Newton failures, {st.get('newton_iterations', 0)} "
        f"Newton iterations, {st.get('wall_time', 0.0):.4g} s"
    )

    cav = runs["cavity"]
    cav_tab = Table(
        stem="walls_cavity",
        figure="walls",
        panel="k",
        title="Tumor spheroid in a rigid spherical cavity: FEM and the spherical model",
        columns=(
            Column("case", "4 FEM cavity (penalty walls), 5 spherical model in a stiff capsule"),
            Column("day", "time", "day", "t"),
            Column("J_over_J0", "body volume over its value at t = 0", symbol=r"J/J_0"),
            Column("J_bound", "the cavity's volume over the body's at t = 0", symbol=r"J/J_0"),
            Column("P_over_Ph", "mean contact pressure on the body over P_h"),
            Column("growth_rate_mean", "J^g-weighted mean growth rate Gamma (solver)", "1/day"),
        ),
        parameters=base,
        equations=("eq:volgrowthlaw", "eq:gammabar_dimlss", "eq:Th_sol", "eq:Tb_shell"),
        provenance=str(p["provenance"]),
    )
    growth_tab = Table(
        stem="walls_growth_pressure",
        figure="walls",
        panel="l",
        title="Mean growth rate against the mean contact pressure over P_h, after contact",
        columns=(
            Column("case", "3 FEM box, 4 FEM cavity, 5 spherical model in a stiff capsule"),
            Column("P_over_Ph", "mean contact pressure on the body over P_h"),
            Column("growth_rate_mean", "J^g-weighted mean growth rate Gamma (solver)", "1/day"),
        ),
        parameters=base,
        equations=("eq:volgrowthlaw", "eq:gammabar_dimlss", "eq:Th_sol"),
        provenance=str(p["provenance"]),
    )
    for i, d in enumerate(cav.days):
        pm = cav.mean_pressure[i]
        pm = 0.0 if not math.isfinite(pm) else pm / P_h
        cav_tab.add_row(4, d, cav.J_over_J0[i], cav.cube_bound(), pm, cav.growth_rate_mean[i])
        if pm > 0.0:
            growth_tab.add_row(4, pm, cav.growth_rate_mean[i])
    if not cav.complete:
        cav_tab.skip(f"cavity after day {cav.days[-1] if len(cav.days) else 0:g}", cav.message)
    for i in range(len(box.days)):
        pm = box.mean_pressure[i]
        if math.isfinite(pm) and pm > 0.0:
            growth_tab.add_row(3, pm / P_h, box.growth_rate_mean[i])
    try:
        cap = capsule_run(
            _days(float(p["cavity_t_end_days"]), float(p["cavity_dt_days"])),
            gap=gap,
            Gc_over_G=float(p["capsule_Gc_over_G"]),
            B_over_A=float(p["capsule_B_over_A"]),
            n_cells=int(p["spherical_cells"]),
            name=str(p["parameter_set"]),
        )
        for i, d in enumerate(cap.days):
            cav_tab.add_row(
                5, d, cap.J_over_J0[i], cap.J_bound, cap.P_over_Ph[i], cap.growth_rate_mean[i]
            )
            if cap.P_over_Ph[i] > 0.0:
                growth_tab.add_row(5, cap.P_over_Ph[i], cap.growth_rate_mean[i])
        cav_tab.notes.append(
            f"capsule: G_c/G = {cap.Gc_over_G:g}, B/A = {cap.B_over_A:g}, neo-Hookean, touched "
            f"at day {cap.contact_day:.4g} (J/J0 = {cap.J_bound:.5g}); its pressure at the "
            f"last day {cap.days[-1]:g}: {cap.P_over_Ph[-1]:.4g} P_h"
        )
    except SOLVER_ERRORS as exc:
        cav_tab.skip("spherical model in the capsule", exc)
    ev = cav.events
    cst = cav.stats
    cav_tab.notes.append(
        f"FEM cavity: {cst.get('dofs', 0)} dofs, {cst.get('steps', 0)} steps, "
        f"{cst.get('newton_failures', 0)} Newton failures, {cst.get('wall_time', 0.0):.4g} s; "
        + (
            f"the stability check flipped at t = {ev['instability_time']:.5g} tau_g (day "
            f"{ev['instability_time'] * tau_day:.4g}, mode l = {ev.get('instability_mode')}); "
            "the run went on along the spherically symmetric branch (after_instability = "
            "'continue'), so the later rows are on that branch"
            if ev.get("instability_time") is not None
            else "stable at every step"
        )
        + (f"; stopped: {cav.message}" if not cav.complete else "")
    )

    shapes = {}
    for name, label in (("plates", "r, z"), ("box", "x, z (section y = 0)")):
        tab = Table(
            stem=f"walls_shape_{name}",
            figure="walls",
            panel="e" if name == "plates" else "f",
            title=f"Surface outline ({label}) at chosen days, {name}",
            columns=(
                Column("day", "time", "day"),
                Column("x1", "first in-plane coordinate (r or x)", "um", "r"),
                Column("x2", "axial coordinate z", "um", "z"),
            ),
            parameters=base,
            provenance=str(p["provenance"]),
        )
        run = runs[name]
        for d in shape_days:
            pts = run.outlines.get(round(d, 9))
            if pts is None:
                tab.skip(f"day {d:g}", "not reached by the run")
                continue
            for a, b in pts:
                tab.add_row(d, a, b)
        tab.notes.append(f"wall at {run.wall_um:.5g} um")
        shapes[name] = tab

    cday = float(p["convergence_day"])
    conv = {}
    for study, what in ((0, "mesh"), (1, "penalty")):
        conv[what] = Table(
            stem=f"walls_convergence_{what}",
            figure="walls",
            panel="g" if study == 0 else "h",
            title=(
                f"Plates: J/J0 and contact area at day {cday:g} against the "
                + ("mesh level at a fixed penalty" if study == 0 else "penalty on a fixed mesh")
            ),
            columns=(
                Column("level", "mesh level"),
                Column("penalty", "wall penalty", "G/R0 per R0"),
                Column("J_over_J0", "body volume over its value at t = 0", symbol=r"J/J_0"),
                Column("contact_area", "contact area, whole body", "um^2"),
            ),
            parameters=base,
            provenance=str(p["provenance"]),
        )
    cruns = [
        (
            "mesh",
            run_walls(
                "plates",
                level=int(lev),
                penalty=float(p["convergence_mesh_penalty"]),
                t_end_days=cday,
                **common,
            ),
        )
        for lev in p["convergence_levels"]
    ] + [
        (
            "penalty",
            run_walls(
                "plates",
                level=int(p["convergence_level"]),
                penalty=float(pen),
                t_end_days=cday,
                **common,
            ),
        )
        for pen in p["convergence_penalties"]
    ]
    for what, run in cruns:
        j, a = run.at(cday, "J_over_J0"), run.at(cday, "contact_area")
        if math.isfinite(j) and math.isfinite(a):
            conv[what].add_row(run.level, run.penalty, j, a)
        else:
            conv[what].skip(
                f"level {run.level}, penalty {run.penalty:g}", run.message or "day not reached"
            )
    for what, tab in conv.items():
        if len(tab.rows) >= 2:
            fin = tab.rows[-1]
            diffs = ", ".join(
                f"{what} {r[0] if what == 'mesh' else r[1]:g}: "
                f"J/J0 {abs(r[2] - fin[2]) / fin[2]:.2e}, "
                f"area {abs(r[3] - fin[3]) / max(fin[3], 1e-300):.2e}"
                for r in tab.rows[:-1]
            )
            tab.notes.append(f"relative differences to the finest {what}: {diffs}")

    day_label = "time (days)"
    panels = (
        Panel(
            "a",
            (Layer(series, "day", "J_over_J0", ("case",), legend=_legend),),
            day_label,
            r"$J/J_0$",
            yscale="log",
            title="body volume",
        ),
        Panel(
            "b",
            (Layer(series, "day", "contact_area", ("case",), legend=_legend),),
            day_label,
            r"contact area ($\mu$m$^2$)",
            title="contact area",
        ),
        Panel(
            "c",
            (Layer(series, "day", "P_over_Ph", ("case",), legend=_legend),),
            day_label,
            r"mean contact pressure / $P_h$",
            title=f"$P_h$ = {P_h * G_pa / 1e3:.3g} kPa",
        ),
        Panel(
            "d",
            (Layer(series, "day", "growth_rate", ("case",), legend=_legend),),
            day_label,
            r"d ln$(J/J_0)$/dt (1/day)",
            title="growth rate of the volume",
        ),
        Panel(
            "e",
            (Layer(shapes["plates"], "x1", "x2", ("day",), legend=_day_legend),),
            r"$r$ ($\mu$m)",
            r"$z$ ($\mu$m)",
            title="between plates",
        ),
        Panel(
            "f",
            (Layer(shapes["box"], "x1", "x2", ("day",), legend=_day_legend),),
            r"$x$ ($\mu$m)",
            r"$z$ ($\mu$m)",
            title="in the box, section $y = 0$",
        ),
        Panel(
            "g",
            (
                # lines (the axis colours C0 and C1): ungrouped markers would both be black
                Layer(conv["mesh"], "level", "J_over_J0", label=r"$J/J_0$"),
                Layer(conv["mesh"], "level", "contact_area", label="area", axis="right"),
            ),
            "mesh level",
            r"$J/J_0$",
            title=f"mesh, day {cday:g}",
            ylabel_right=r"contact area ($\mu$m$^2$)",
        ),
        Panel(
            "h",
            (
                # lines (the axis colours C0 and C1): ungrouped markers would both be black
                Layer(conv["penalty"], "penalty", "J_over_J0", label=r"$J/J_0$"),
                Layer(conv["penalty"], "penalty", "contact_area", label="area", axis="right"),
            ),
            r"penalty ($G/R_0^2$)",
            r"$J/J_0$",
            xscale="log",
            title=f"penalty, day {cday:g}",
            ylabel_right=r"contact area ($\mu$m$^2$)",
        ),
    )
    panels = panels + (
        Panel(
            "i",
            (
                Layer(box_tab, "day", "J_over_J0", label=r"$J/J_0$"),
                Layer(box_tab, "day", "J_bound", label=r"cube / body at $t = 0$"),
                Layer(box_tab, "day", "Jg_mean", label=r"mean $J^g$"),
                Layer(box_tab, "day", "Js_mean", label=r"mean $J^s$"),
            ),
            day_label,
            "volume ratios",
            title="in the box: volume and growth",
        ),
        Panel(
            "j",
            (
                Layer(box_tab, "day", "P_over_Ph", label=r"$P/P_h$"),
                Layer(box_tab, "day", "growth_rate_mean", label=r"mean $\Gamma$", axis="right"),
            ),
            day_label,
            r"mean contact pressure / $P_h$",
            title="in the box: pressure and growth rate",
            ylabel_right=r"mean growth rate $\Gamma$ (1/day)",
        ),
        Panel(
            "k",
            (Layer(cav_tab, "day", "P_over_Ph", ("case",), legend=_legend),),
            day_label,
            r"mean contact pressure / $P_h$",
            title="in a spherical cavity",
        ),
        Panel(
            "l",
            (
                # the cavity's and the capsule's curves lie on top of each other: own styles
                Layer(
                    growth_tab,
                    "P_over_Ph",
                    "growth_rate_mean",
                    ("case",),
                    legend=_legend,
                    distinct=True,
                ),
            ),
            r"mean contact pressure / $P_h$",
            r"mean growth rate $\Gamma$ (1/day)",
            title="growth slows as the pressure nears $P_h$",
        ),
    )
    return FigureData("walls", "Tumor spheroid growing against rigid walls (FEM)", panels, ncols=2)
