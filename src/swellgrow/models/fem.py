"""The finite-element model as a plug-in: any body of ``[geometry]``, the spherical physics.

``model = "fem"`` solves the governing equations of section 3 (mechanical
equilibrium, the mass balance eq:summ_massbal or its equilibrated form
eq:reac_diff_eqbtd, the growth laws eq:volgrowthlaw and eq:spec_gr_direc) on a
body described by the scenario's ``[geometry]`` table
(:mod:`swellgrow.scenario.geometry`): an axisymmetric, plane-strain or 3D sphere,
ellipsoid, slab or gmsh mesh, possibly against rigid walls.  ``[material]``,
``[diffusion]``, ``[loading]``, ``[time]`` and ``[solver]`` (``rtol``, ``atol``)
mean what they mean for ``model = "spherical"``: the law and ``tau_d/tau_g`` are
derived by the spherical model's own code, so the two models cannot disagree on
the parameters.

The finite elements are :mod:`swellgrow.fem` (DOLFINx, the ``fem`` extra).  It is
imported only when a run starts, so ``import swellgrow`` and the model registry
work without DOLFINx; a run without it stops with the install hint.  The time
series are volume averages over the body (eq:spatialaverage); the fields go to
``on_output`` (the ParaView writers), not into the result.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from swellgrow.errors import ConvergenceError, ParameterError, RunInterrupted, SwellgrowError
from swellgrow.models.base import Result, checkpoint_times
from swellgrow.models.loading import Loading, build_loading
from swellgrow.physics.law import Law
from swellgrow.scenario.model_rules import MODEL_RULES
from swellgrow.scenario.schema import Scenario

__all__ = [
    "INSTALL_HINT",
    "OPTIONAL_EVENT_NAMES",
    "SERIES",
    "SERIES_COLUMNS",
    "FemModel",
    "FemResult",
    "fem_modules",
    "fem_parameters",
    "solve_fem_scenario",
]

#: How to install what ``model = "fem"`` needs (DOLFINx, gmsh).
INSTALL_HINT = 'pip install "swellgrow[fem]"'

#: The time series after ``t`` (the keys of ``swellgrow.fem.solve.SERIES``).
SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")

#: What each time-series column means (all dimensionless; the spherical model's keys).
SERIES_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "J_over_J0": "body volume / body volume at t = 0 (J_bar / J_bar(t = 0), eq:spatialaverage)",
    "Js_mean": "volume averaged swelling ratio Js over the dry reference body",
    "Jg_mean": "volume averaged growth volume ratio Jg over the dry reference body",
    "pressure": "applied pressure P_b / G",
    "growth_rate_mean": "growth rate of the total grown volume, tau_g dln(Jg_bar)/dt",
}

#: The events a fem result reports (``None``: did not happen).
EVENT_NAMES = ("instability_time", "contact_time", "burst_time")

#: The events a fem result adds where the stability check flipped: the last stable time
#: before the flip (``tau_g``) and the Legendre degree of the mode (``None`` off the axis);
#: the time of the first switch to a bifurcated branch (``None`` but with
#: ``after_instability = "branch"``).
OPTIONAL_EVENT_NAMES = ("stable_until", "instability_mode", "branch_time")

#: The ``[solver]`` keys that set the :class:`swellgrow.fem.solve.FemOptions` field of
#: the same name (unset: the fem default).
SOLVER_KEYS = (
    "rtol",
    "atol",
    "dt_max",
    "check_stability",
    "after_instability",
    "branch_amplitude",
    "element_pair",
    "wall_penalty",
    "wall_smoothing",
    "wall_contact",
    "linear",
)

#: The options :meth:`FemModel.solve` takes.
OPTIONS = (
    "on_output",
    "petsc_options",
    "fem_options",
    "checkpoint_every",
    "on_checkpoint",
    "resume",
)


@dataclass
class FemResult(Result):
    """Time series (volume averages over the body, eq:spatialaverage) at the output times.

    ``t`` in units of ``tau_g``; ``J_over_J0`` the body volume over its value at
    ``t = 0`` (the state equilibrated then, not the free-swollen one); ``Js_mean``
    and ``Jg_mean`` the averages of ``Js`` and ``Jg`` over the dry reference body;
    ``pressure`` is ``P_b/G``; ``growth_rate_mean`` the growth rate of the grown
    volume.  ``parameters`` holds the derived material groups (as the spherical
    model's) and the body: ``geometry`` (the scenario's table, resolved),
    ``mesh_description``, ``symmetry_fraction`` and ``dofs``; ``stats`` the
    solver's statistics; ``events`` the times of :data:`EVENT_NAMES` (and
    :data:`OPTIONAL_EVENT_NAMES` after a flip of the stability check).  No profiles:
    the fields are written for ParaView by the ``on_output`` callback.
    """

    t: np.ndarray
    J_over_J0: np.ndarray
    Js_mean: np.ndarray
    Jg_mean: np.ndarray
    pressure: np.ndarray
    growth_rate_mean: np.ndarray
    parameters: dict[str, Any]
    stats: dict[str, Any]
    events: dict[str, float | None] = field(default_factory=dict)
    complete: bool = True
    message: str = ""
    profiles: dict[str, np.ndarray] = field(default_factory=dict)

    MODEL: ClassVar[str] = "fem"
    SERIES: ClassVar[tuple[str, ...]] = SERIES
    COLUMNS: ClassVar[dict[str, str]] = SERIES_COLUMNS
    PROFILE_COLUMNS: ClassVar[dict[str, str]] = {}

    def _meta(self) -> dict[str, Any]:
        return dict(
            parameters=self.parameters,
            stats=self.stats,
            events=self.events,
            complete=self.complete,
            message=self.message,
        )


def fem_parameters(scn: Scenario) -> tuple[Law, float, dict[str, Any]]:
    """The law, ``eps = tau_d/tau_g`` and the derived groups of a fem scenario.

    The derivation is the spherical model's (``swellgrow.models.spherical``): the
    material groups (eq:exact_uniform, eq:gammabar_dimlss), ``P_h`` of section 5.5,
    ``eps = 0`` for infinitely fast diffusion, so both models run one law from one
    scenario.  Its ``[mesh]`` entries are left out (the body is ``[geometry]``).

    Raises
    ------
    ParameterError
        For a material or diffusion setting the model cannot run.
    """
    # the spherical model's derivation, not a copy of it (see the module docstring)
    from swellgrow.models.spherical import spherical_parameters as _parameters

    m = scn.material
    if m.eta == -math.inf or m.dmu0_bar == math.inf:
        raise ParameterError("material: the fem model needs a finite conversion energy")
    p, derived = _parameters(scn)
    for key in ("n_cells", "grading"):  # the spherical [mesh]
        derived.pop(key, None)
    return p.law, p.eps, derived


def fem_modules() -> tuple[Any, Any]:
    """``swellgrow.fem.meshes`` and ``swellgrow.fem.solve``, imported at run time."""
    try:
        # these import dolfinx_solver before dolfinx themselves (the PyPI wheel needs it)
        from swellgrow.fem import meshes, solve
    except ImportError as exc:
        if (exc.name or "").startswith("swellgrow"):
            raise  # a bug or an incomplete checkout of swellgrow, not a missing extra
        raise SwellgrowError(
            f'model = "fem" needs DOLFINx and gmsh, which are not installed '
            f"({exc.name or exc}): {INSTALL_HINT}"
        ) from None
    return meshes, solve


def _geometry_record(scn: Scenario) -> dict[str, Any]:
    g = scn.geometry
    assert g is not None  # parse_scenario requires [geometry] of model fem
    return dict(
        shape=g.shape,
        dimension=g.dimension,
        refinement=g.refinement,
        grading=g.grading,
        semi_axes=list(g.semi_axes) if g.semi_axes is not None else None,
        size=list(g.size) if g.size is not None else None,
        path=g.path,
        walls=[dict(point=list(w.point), normal=list(w.normal)) for w in g.walls],
        wall_rounding=g.wall_rounding,
        surface_cells=g.surface_cells,
        surface_mu_bar=g.surface_mu_bar,
        surface_flux=g.surface_flux,
        options=dict(g.options) if g.options is not None else None,
        medium=(dict(Gc_over_G=g.medium.Gc_over_G, n=g.medium.n) if g.medium is not None else None),
    )


class _Recorder:
    """Keeps each output's row (for a partial result) and passes the output on."""

    def __init__(
        self, on_output: Callable[[Any], None] | None, resume: Mapping[str, Any] | None = None
    ) -> None:
        self.on_output = on_output
        self.t: list[float] = []
        self.rows: list[dict[str, float]] = []
        if resume is not None:  # the rows a resumed run recorded before its checkpoint
            self.t = [float(t) for t in resume["out_t"]]
            fields = list(resume["out_fields"])
            self.rows = [
                {key: float(row[fields.index(key)]) for key in SERIES}
                for row in np.asarray(resume["out_rows"], dtype=float)
            ]

    def __call__(self, out: Any) -> None:
        self.t.append(float(out.t))
        self.rows.append({key: float(out.row[key]) for key in SERIES})
        if self.on_output is not None:
            self.on_output(out)

    def series(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        t = np.array(self.t, dtype=float)
        return t, {key: np.array([r[key] for r in self.rows], dtype=float) for key in SERIES}


def _events(loading: Loading, found: Mapping[str, Any] | None) -> dict[str, float | None]:
    """:data:`EVENT_NAMES`: the solver's times, else the loading's (a shell's contact, burst).

    A shell's ``contact_time`` is located inside the step in which ``J_bar`` reaches
    ``Jc``, with ``J_bar`` linear between the step's ends
    (:func:`swellgrow.numerics.events.find_crossings`, as in the spherical model), and is
    0 for a body that fills the shell at ``t = 0``; it is not the time of a step's end.
    And :data:`OPTIONAL_EVENT_NAMES` where the solver's stability check flipped.
    """
    events: dict[str, float | None] = {name: None for name in EVENT_NAMES}
    for source in (loading.events(), found or {}):
        for name in EVENT_NAMES:
            value = source.get(name)
            if value is not None:
                events[name] = float(value)
    if found and found.get("stable_until") is not None:  # the check flipped
        mode = found.get("instability_mode")
        events["stable_until"] = float(found["stable_until"])
        events["instability_mode"] = None if mode is None else int(mode)
        switched = found.get("branch_time")  # None but after a switch to a branch
        events["branch_time"] = None if switched is None else float(switched)
    return events


def _scenario_times(t: np.ndarray, output: Sequence[float]) -> np.ndarray:
    """Indices of the recorded times ``t`` that are output times of the scenario."""
    wanted = np.asarray(output, dtype=float)
    if not t.size or not wanted.size:
        return np.zeros(0, dtype=int)
    close = np.abs(t[:, None] - wanted[None, :]) <= 1e-12 * np.maximum(1.0, np.abs(wanted))
    return np.flatnonzero(close.any(axis=1))


def _result(
    t: np.ndarray,
    series: Mapping[str, np.ndarray],
    parameters: dict[str, Any],
    stats: dict[str, Any],
    events: dict[str, float | None],
    complete: bool,
    message: str,
) -> FemResult:
    n = len(t)
    cols = {key: np.asarray(series.get(key, np.full(n, math.nan)), dtype=float) for key in SERIES}
    for key, values in cols.items():
        if values.shape != (n,):
            raise ValueError(f"fem solver returned {values.shape} values of {key} for {n} times")
    return FemResult(
        t=np.asarray(t, dtype=float),
        **cols,
        parameters=parameters,
        stats=stats,
        events=events,
        complete=complete,
        message=message,
    )


def solve_fem_scenario(
    scn: Scenario,
    progress: Callable[[float], None] | None = None,
    *,
    on_output: Callable[[Any], None] | None = None,
    petsc_options: Mapping[str, Any] | None = None,
    fem_options: Mapping[str, Any] | None = None,
    checkpoint_every: float | None = None,
    on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
    resume: Mapping[str, Any] | None = None,
) -> FemResult:
    """Run a ``model = "fem"`` scenario with :func:`swellgrow.fem.solve.solve_fem`.

    The mesh is ``swellgrow.fem.meshes.build_mesh`` of ``[geometry]``, the loading
    :func:`swellgrow.models.loading.build_loading` (``pressure_over_Ph`` in units of
    the spherical model's ``P_h``), the walls ``[[geometry.walls]]``, the tolerances
    ``[solver] rtol, atol`` (unset: the fem defaults).  ``progress(t)`` is called
    after each accepted step, ``on_output`` with each output's fields (collective
    under MPI: every rank calls it), ``petsc_options`` merged over the solver's
    PETSc defaults, ``fem_options`` any other field of
    :class:`swellgrow.fem.solve.FemOptions` (e.g. ``dt_max``, ``check_stability``).

    ``checkpoint_every`` (units of ``tau_g``): after the first accepted step at or past
    each multiple of it, ``on_checkpoint`` gets ``dict(state=..., partial=...)``, the
    stepper's state (:func:`swellgrow.fem.resume.capture`) and the :class:`FemResult`
    so far; the result's ``stats["checkpoints"]`` counts them.  ``resume``: such a
    state (of this scenario, on as many MPI ranks): the run continues from it and
    ends with the result of the run never stopped (but for ``stats["wall_time"]``).

    Raises
    ------
    ParameterError
        For a scenario the model cannot run.
    SwellgrowError
        Without DOLFINx (the message gives :data:`INSTALL_HINT`).
    ConvergenceError
        With ``partial``, the :class:`FemResult` up to the last output reached
        (``complete = False``), e.g. at an instability (``events["instability_time"]``).
    RunInterrupted
        On ``KeyboardInterrupt``, with the outputs reached so far.
    """
    if scn.model != FemModel.name:
        raise ParameterError(f"model: the fem model needs model = 'fem', got {scn.model!r}")
    if scn.geometry is None:
        raise ParameterError("geometry: missing table [geometry] (required by the fem model)")
    law, eps, derived = fem_parameters(scn)  # bad input is reported without DOLFINx too
    checkpoint_times(checkpoint_every, scn.time.t_end)  # refuses a bad interval
    if petsc_options is not None and not isinstance(petsc_options, Mapping):
        raise ParameterError(
            "petsc_options: expected a mapping of PETSc options, got "
            f"{type(petsc_options).__name__}"
        )
    meshes, fem_solve = fem_modules()
    loading = build_loading(scn.loading, derived["P_homeostatic"])
    body = meshes.build_mesh(**scn.geometry.mesh_arguments())
    problem = fem_solve.FemProblem(
        law=law,
        eps=eps,
        transient=scn.diffusion.transient,
        mu_surface=scn.geometry.surface_mu_bar,  # None: a given flux instead (eq:flux_Bc)
        mu_initial=scn.diffusion.initial_mu_bar,
        walls=tuple(fem_solve.Wall(point=w.point, normal=w.normal) for w in scn.geometry.walls),
        wall_rounding=scn.geometry.wall_rounding,
        surface_tension=scn.material.surface_tension,
        fluxes=(
            (("surface", scn.geometry.surface_flux),)
            if scn.geometry.surface_flux not in (None, 0.0)
            else ()
        ),
        medium=(
            None
            if scn.geometry.medium is None
            else fem_solve.Medium(scn.geometry.medium.Gc_over_G, scn.geometry.medium.n)
        ),
    )
    options = _fem_options(fem_solve, scn, fem_options, petsc_options)
    parameters = dict(
        derived,
        geometry=_geometry_record(scn),
        mesh_description=body.description,
        symmetry_fraction=body.symmetry_fraction,
        rtol=options.rtol,
        atol=options.atol,
    )
    recorder = _Recorder(on_output, resume)

    def finish(run: Any, complete: bool, message: str) -> FemResult:
        if run is not None:
            t, series = np.asarray(run.t, dtype=float), run.series
            stats, found = dict(run.stats), run.events
        else:  # no partial run from the solver: the outputs it reached
            (t, series), stats, found = recorder.series(), {}, None
        # the solver also records t = 0 and t_end; the result has the scenario's times
        keep = _scenario_times(t, scn.time.output)
        t, series = t[keep], {key: np.asarray(v)[keep] for key, v in series.items()}
        parameters["dofs"] = stats.get("dofs")
        if run is not None and np.isfinite(getattr(run, "J0", np.nan)):
            parameters["J0"] = float(run.J0)  # body volume ratio of the initial state
        return _result(t, series, parameters, stats, _events(loading, found), complete, message)

    def checkpoint(snapshot: dict[str, Any]) -> None:
        assert on_checkpoint is not None
        partial = snapshot["partial"]
        on_checkpoint(dict(snapshot, partial=finish(partial, False, partial.message)))

    try:
        run = fem_solve.solve_fem(
            problem,
            body,
            loading,
            t_end=scn.time.t_end,
            output_times=scn.time.output,
            options=options,
            progress=progress,
            on_output=recorder,
            checkpoint_every=checkpoint_every,
            on_checkpoint=checkpoint if on_checkpoint is not None else None,
            resume=None if resume is None else dict(resume),
        )
    except ConvergenceError as exc:
        partial_run = exc.partial if isinstance(exc.partial, fem_solve.FemRun) else None
        where = f" at t = {exc.time:.6g} tau_g" if exc.time is not None else ""
        msg = f"fem model failed{where}: {exc}"
        partial = finish(partial_run, False, msg)
        raise ConvergenceError(msg, time=exc.time, residual=exc.residual, partial=partial) from exc
    except KeyboardInterrupt:
        t_last = recorder.t[-1] if recorder.t else 0.0
        msg = f"interrupted after the output at t = {t_last:.6g} tau_g"
        raise RunInterrupted(msg, time=t_last, partial=finish(None, False, msg)) from None
    return finish(run, bool(run.complete), run.message)


def _fem_options(
    fem_solve: Any,
    scn: Scenario,
    fem_options: Mapping[str, Any] | None,
    petsc_options: Mapping[str, Any] | None,
) -> Any:
    """The run's :class:`~swellgrow.fem.solve.FemOptions`: ``[solver]``, then the caller's.

    ``[solver]`` keys the scenario sets, overridden by ``fem_options`` (any other field of
    ``FemOptions``; an unknown one is a ParameterError), with ``petsc_options``.
    """
    sv = scn.solver
    tolerances = {k: getattr(sv, k) for k in SOLVER_KEYS if getattr(sv, k) is not None}
    extra = dict(fem_options or {})
    known = {f.name for f in dataclasses.fields(fem_solve.FemOptions)} - {"petsc_options"}
    unknown = sorted(set(extra) - known)
    if unknown:
        raise ParameterError(
            f"fem_options: unknown {', '.join(unknown)}; FemOptions has {', '.join(sorted(known))}"
        )
    options = fem_solve.FemOptions(
        **{**tolerances, **extra}, petsc_options=dict(petsc_options or {})
    )
    return options


class FemModel:
    """The finite-element model as a plug-in (see :mod:`swellgrow.models.registry`)."""

    name = "fem"
    has_profiles = False  # the fields go to ParaView files (on_output)
    #: ``solve`` takes ``on_output`` to write fields (``run --out`` passes a writer)
    field_output = True
    supports_checkpoint = True
    reports_progress = True
    resolves_diffusion = MODEL_RULES["fem"].resolves_diffusion
    uses_mesh = False  # its body is [geometry], not the spherical [mesh]
    scenario_keys = MODEL_RULES["fem"].optional_keys
    event_names = EVENT_NAMES
    #: ``stable_until`` and ``instability_mode`` only where the stability check flipped
    optional_event_names = OPTIONAL_EVENT_NAMES
    default_fit_rtol: float | None = None
    fit_atol_follows_rtol = False  # its unknowns are fields, not logarithms
    series_columns = SERIES_COLUMNS
    profile_columns: ClassVar[dict[str, str]] = {}
    optional_series_columns: ClassVar[dict[str, str]] = {}
    result_type = FemResult

    def solve(
        self, scenario: Scenario, progress: Callable[[float], None] | None = None, **options: Any
    ) -> FemResult:
        """:func:`solve_fem_scenario` with the options of :data:`OPTIONS`."""
        unknown = sorted(set(options) - set(OPTIONS))
        if unknown:
            raise ParameterError(
                f"{', '.join(unknown)}: not available for the fem model (it takes "
                f"{', '.join(OPTIONS)})"
            )
        return solve_fem_scenario(scenario, progress, **options)
