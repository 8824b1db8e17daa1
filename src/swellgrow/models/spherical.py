"""Spherically symmetric swelling-growth with diffusion-consumption (section 5.3).

The body is a sphere of dry reference radius ``R0`` (the length scale, so
``0 <= R <= 1``) in a bath at the reference chemical potential, under a uniform
pressure on its surface (a :mod:`swellgrow.models.loading`): free, constant, a
history, a fraction of the homeostatic pressure ``P_h`` of the fast-diffusion
incompressible limit (section 5.5) or a confining Mooney-Rivlin shell with contact
and burst (eq:Tb_shell, eq:lama_confine).  Time is in units of ``tau_g``.

The discretisation is :mod:`swellgrow.numerics.spherical_fv` (finite volumes on a
mesh graded towards the surface, mixed form for near incompressibility) and the
time integration :class:`swellgrow.numerics.bdf.BDF` (implicit, adaptive,
error-controlled, exact Jacobians).  The equilibrated diffusion-consumption
equation (eq:reacdiff_spherical) is the default; ``transient = true`` keeps the
time derivative of eq:reacdiff_dimlss.  :class:`SphericalDriver` runs one
scenario: the initial state, the events of the loading, the recorded rows and the
checkpoints with their restart.  Its helpers have modules of their own: the
consistent states (:mod:`swellgrow.models.spherical_states`), the check of a
checkpoint to resume from (:mod:`swellgrow.models.spherical_resume`) and the
``[stability]`` check (:mod:`swellgrow.models.stability_check`, on one BLAS thread,
:mod:`swellgrow.models.blas_threads`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from swellgrow.errors import ConvergenceError, ParameterError, RunInterrupted
from swellgrow.models.base import MAX_CHECKPOINTS, Result, checkpoint_times
from swellgrow.models.blas_threads import one_blas_thread
from swellgrow.models.loading import Loading, build_loading
from swellgrow.models.material_groups import growth_groups
from swellgrow.models.spherical_resume import check_resume
from swellgrow.models.spherical_states import consistent_state, initialising, uniform_guess
from swellgrow.models.stability_check import (
    estimate_events,
    first_crossing,
    instability_note,
    lowest_margins,
    stability_modes,
    state_margins,
)
from swellgrow.numerics import spherical_fv as fv
from swellgrow.numerics.bdf import BDF, BDFOptions, IntegratorState
from swellgrow.numerics.events import find_crossings
from swellgrow.numerics.mesh import RadialMesh
from swellgrow.physics import limits as L
from swellgrow.physics.law import NEO_HOOKEAN, free_swelling_logit
from swellgrow.physics.special import expit
from swellgrow.scenario.model_rules import MODEL_RULES
from swellgrow.scenario.schema import Scenario

__all__ = [
    "MAX_CHECKPOINTS",
    "SphericalDriver",
    "SphericalModel",
    "SphericalResult",
    "checkpoint_times",
    "STABILITY_COLUMNS",
    "consistent_state",
    "one_blas_thread",
    "solve_spherical",
    "spherical_parameters",
    "stability_modes",
    "uniform_guess",
]

#: Default local error tolerances of the spherical model.  The differential unknowns
#: are logarithms (``ln lambda^g``, and ``ln Js`` for transient diffusion), whose
#: absolute error is the relative error of the stretches: ``ATOL`` is the main control.
RTOL, ATOL = 1e-6, 1e-5
#: Highest BDF order (variable order 1 -> 3 after each start; see numerics.bdf).
ORDER = 3
#: ``solver.rtol`` of a fit (the model's default is tighter than the data need).
FIT_RTOL = 1e-6

PROFILE_FIELDS = ("Jg", "Js", "Je", "T_r", "T_theta", "anisotropy", "mu", "Gamma", "r")
#: The scalars recorded at each output time (with the profiles, all a result needs).
ROW_SCALARS = ("J_bar", "Js_bar", "Jg_bar", "pressure", "mass_balance")

#: What each time-series column means (all dimensionless).
SERIES_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "J_bar": "volume averaged J = body volume / dry reference volume (eq:spatialaverage)",
    "J_over_J0": "J_bar / J_bar(t = 0)",
    "Js_mean": "volume averaged swelling ratio Js over the dry reference sphere",
    "Jg_mean": "volume averaged growth volume ratio Jg",
    "pressure": "applied pressure P_b / G",
    "growth_rate_mean": "growth rate of the total grown volume, tau_g dln(Jg_bar)/dt",
    "mass_balance": "|surface influx - consumption| / consumption at Gamma_bar = 1, "
    "the algebraic residual of the conservative scheme "
    "(nan for transient or infinitely fast diffusion)",
}

#: The time series a ``[stability]`` table adds (and only then: a run without one writes
#: exactly the columns of :data:`SERIES_COLUMNS`).
STABILITY_COLUMNS: dict[str, str] = {
    "stability_margin": "smallest stability margin over the [stability] degrees l: the "
    "least eigenvalue of the incremental stiffness of the frozen-growth state against "
    "Y_l modes, in G/R0^2 (< 0: the spherical state is unstable)",
    "critical_mode": "the degree l of that smallest margin",
}

#: What each profile column means (all dimensionless).
PROFILE_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "R": "dry reference radius / R0 (cell centre)",
    "r": "current radius / R0",
    "Jg": "growth volume ratio",
    "Js": "swelling ratio",
    "Je": "elastic volume ratio",
    "T_r": "radial Cauchy stress / G",
    "T_theta": "hoop Cauchy stress / G",
    "anisotropy": "lambda_r^g / lambda_theta^g - 1",
    "mu": "(mu - mu_0^f) / mu*",
    "Gamma": "growth rate Gamma_bar",
}


@dataclass
class SphericalResult(Result):
    """Time series (volume averages, eq:spatialaverage) and profiles at the output times.

    ``t`` in units of ``tau_g``; ``J_bar``, ``Js_mean``, ``Jg_mean`` the volume
    averages of ``J``, ``Js``, ``Jg`` over the dry reference sphere, ``J_over_J0`` is
    ``J_bar/J_bar0``; ``pressure`` is ``P_b/G``; ``growth_rate_mean`` the growth rate
    of the total grown volume ``d ln Jg_bar / dt``.  ``profiles[name]`` has shape
    ``(n_times, n_cells)`` at the cell centres ``R`` (fields: ``Jg, Js, Je, T_r,
    T_theta`` (over G), ``anisotropy = lr^g/lt^g - 1``, ``mu`` (over mu*), ``Gamma``,
    ``r``).  ``mass_balance`` is the mismatch between surface influx and total
    consumption at each output time (equilibrated diffusion), relative to the
    consumption at the free growth rate ``Gamma_bar = 1``. The finite volumes conserve
    mass by construction, so it measures how well the algebraic equations were solved,
    not the discretisation error.
    """

    t: np.ndarray
    J_bar: np.ndarray
    J_over_J0: np.ndarray
    Js_mean: np.ndarray
    Jg_mean: np.ndarray
    pressure: np.ndarray
    growth_rate_mean: np.ndarray
    mass_balance: np.ndarray
    R: np.ndarray
    profiles: dict[str, np.ndarray]
    parameters: dict[str, Any]
    stats: dict[str, Any]
    events: dict[str, float | None] = field(default_factory=dict)
    complete: bool = True
    message: str = ""
    last_state: np.ndarray | None = None
    stability_margin: np.ndarray | None = None
    critical_mode: np.ndarray | None = None

    MODEL: ClassVar[str] = "spherical"
    SERIES: ClassVar[tuple[str, ...]] = (
        "J_bar",
        "J_over_J0",
        "Js_mean",
        "Jg_mean",
        "pressure",
        "growth_rate_mean",
        "mass_balance",
    )
    COLUMNS: ClassVar[dict[str, str]] = SERIES_COLUMNS
    PROFILE_COLUMNS: ClassVar[dict[str, str]] = PROFILE_COLUMNS

    def __post_init__(self) -> None:
        # a run with [stability] reports two more series: the instance's SERIES and
        # COLUMNS, which the generic Result machinery (to_dict, to_xarray) reads
        if self.stability_margin is not None:
            self.SERIES = (*type(self).SERIES, *STABILITY_COLUMNS)
            self.COLUMNS = {**type(self).COLUMNS, **STABILITY_COLUMNS}

    def _profile_dict(self) -> dict[str, Any]:
        return {
            "R": self.R.tolist(),
            "profiles": {k: v.tolist() for k, v in self.profiles.items()},
        }

    def _meta(self) -> dict[str, Any]:
        return dict(
            parameters=self.parameters,
            stats=self.stats,
            events=self.events,
            complete=self.complete,
            message=self.message,
        )


def spherical_parameters(scn: Scenario) -> tuple[fv.SphericalParameters, dict[str, Any]]:
    """The discretisation's parameters and the derived groups of a spherical scenario.

    Parameters
    ----------
    scn : Scenario
        A parsed scenario; its ``[material]``, ``[diffusion]``, ``[loading]`` and
        ``[mesh]`` tables are read (not the model name: the fem model derives its law
        from the same scenario, :func:`swellgrow.models.fem.fem_parameters`).

    Returns
    -------
    p : swellgrow.numerics.spherical_fv.SphericalParameters
        ``chi``, ``G/mu*``, ``K/G``, ``Delta mu_0/mu*``, ``f_g*``, ``eps = tau_d/tau_g``
        (0: infinitely fast diffusion), ``alpha``, mobility, transient flag, solid and
        surface tension.
    derived : dict
        What a result reports as its ``parameters``: the growth groups (and a nonzero
        ``surface_tension``), the diffusion and solid settings, the free solid fraction
        ``phi_free``, the homeostatic pressure ``P_homeostatic`` of the fast-diffusion
        incompressible limit (section 5.5; ``None`` for a solid without that closed
        form) and the mesh settings.

    Raises
    ------
    ParameterError
        For an infinite conversion energy, ``diffusion.transient`` with infinitely fast
        diffusion, or ``loading.pressure_over_Ph`` with a solid that has no ``P_h``.
    GrowthInfeasibleError
        When growth is never feasible (``eta >= 1``) or free growth is arrested (see
        :func:`swellgrow.models.material_groups.growth_groups`).
    """
    from swellgrow.models.material_groups import material_solid, surface_groups

    m = scn.material
    g, k, chi = m.G_over_mustar, m.K_over_G, m.chi
    groups = growth_groups(m, any_solid=True)
    dmu0, fstar = groups["dmu0_bar"], groups["f_star"]
    if math.isinf(dmu0):
        raise ParameterError("material: the spherical model needs a finite conversion energy")
    ratio = scn.diffusion.tau_g_over_tau_d
    eps = 0.0 if math.isinf(ratio) else 1.0 / ratio
    if scn.diffusion.transient and eps == 0.0:
        raise ParameterError("diffusion.transient: needs a finite tau_g_over_tau_d")
    p = fv.SphericalParameters(
        chi=chi,
        g=g,
        k=k,
        dmu0=dmu0,
        f_star=fstar,
        eps=eps,
        alpha=m.alpha,
        mobility=m.mobility,
        transient=scn.diffusion.transient,
        solid=material_solid(m),
        surface_tension=m.surface_tension,
    )
    if p.solid is NEO_HOOKEAN:
        phi_f = L.phi_free(chi, g)
        p_h: float | None = L.p_homeostatic(chi, dmu0, g)
        p_h_definition = "fast-diffusion limit, perfectly incompressible (sec. 5.5)"
    else:  # the closed forms of sec. 5 are neo-Hookean: the law's own free state instead
        phi_f = float(expit(free_swelling_logit(p.law.with_(k=math.inf))))
        p_h = None
        p_h_definition = f"not available: no closed form for the {m.solid} solid"
        if scn.loading.pressure_over_Ph is not None:
            raise ParameterError(
                f"loading.pressure_over_Ph: needs the homeostatic pressure P_h, a closed form "
                f"of the neo-Hookean solid only (material.solid = {m.solid!r}); give "
                "loading.pressure_over_G instead"
            )
    derived = dict(
        groups | surface_groups(m),
        tau_g_over_tau_d=ratio,
        alpha=m.alpha,
        mobility=m.mobility,
        transient=scn.diffusion.transient,
        solid=m.solid,
        solid_n=m.solid_n,
        phi_free=phi_f,
        P_homeostatic=p_h,
        P_homeostatic_definition=p_h_definition,
        n_cells=scn.mesh.n_cells,
        grading=scn.mesh.grading,
    )
    return p, derived


#: The former private name of :func:`spherical_parameters`, kept for the callers that
#: still import it (``benchmarks/run.py``, tests/fem); new code calls the public name.
_parameters = spherical_parameters


@dataclass(frozen=True)
class _Row:
    """What was recorded at one output time: ``ROW_SCALARS`` and ``PROFILE_FIELDS`` rows."""

    t: float
    scalars: np.ndarray  # (len(ROW_SCALARS),)
    profiles: np.ndarray  # (len(PROFILE_FIELDS), n_cells)


class SphericalDriver:
    """One run of a spherical scenario, its state in named fields.

    Built from the scenario: the discretisation ``model`` (never modified), the
    integrator ``bdf``, the ``loading`` (with its state: a shell's contact volume,
    burst and contact time), the output and checkpoint times.  :meth:`run` finds the
    initial state (or restores a checkpoint), integrates, and fills ``rows`` (what
    each output time recorded, as the result reports it), ``saved`` (the states
    there) and ``J0``.

    ``checkpoint_every`` (units of ``tau_g``) makes the integrator stop at those
    times (:func:`checkpoint_times`) and hands ``on_checkpoint`` a snapshot: ``state``
    (plain arrays and numbers: the integrator's history, the loading's state and the
    rows recorded so far) and ``partial`` (the result so far).
    """

    def __init__(
        self,
        scn: Scenario,
        progress: Callable[[float], None] | None = None,
        *,
        checkpoint_every: float | None = None,
        on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        if scn.model != SphericalModel.name:
            raise ParameterError(
                f"model: solve_spherical needs model = 'spherical', got {scn.model!r}"
            )
        self.scn = scn
        self.progress = progress
        self.on_checkpoint = on_checkpoint
        self.p, self.derived = spherical_parameters(scn)
        self.mesh = RadialMesh.graded(scn.mesh.n_cells, scn.mesh.grading)
        self.loading: Loading = build_loading(scn.loading, self.derived["P_homeostatic"])
        self.model = fv.SphericalFV(self.p, self.mesh, self.loading.pressure)
        opt = BDFOptions(
            order=scn.solver.order or ORDER,
            rtol=scn.solver.rtol or RTOL,
            atol=scn.solver.atol or ATOL,
            fixed_step=scn.solver.fixed_step,
        )
        # equilibrated diffusion: xdot enters the growth rows only, with coefficient one
        self.bdf = BDF(
            self.model.residual,
            self.model.n,
            self.model.differential,
            fv.LOWER,
            fv.UPPER,
            opt,
            batched=True,
            constant_mass=not self.p.transient,
        )
        # what a checkpoint must share with the run that resumes it (see check_resume)
        self.numerics = dict(
            n_cells=self.mesh.n_cells,
            grading=float(scn.mesh.grading),
            order=opt.order,
            rtol=opt.rtol,
            atol=opt.atol,
            fixed_step=opt.fixed_step,
        )
        self.t_out = np.asarray(scn.time.output, dtype=float)
        self.checkpoints = checkpoint_times(checkpoint_every, scn.time.t_end)
        # planned checkpoints, reported in the result's stats (0 when the interval is not
        # shorter than the run: the caller can warn that nothing will be saved)
        self.n_checkpoints = None if checkpoint_every is None else len(self.checkpoints)
        # what was recorded at each output time, exactly as the result reports it: a
        # resumed run restores these rows verbatim instead of recomputing them (the
        # loading's state, e.g. the shell's contact volume or its burst, is that of the
        # checkpoint, not of the output time)
        self.rows: list[_Row] = []
        self.saved: list[tuple[float, np.ndarray]] = []
        self.last_x: np.ndarray | None = None
        self.J0: float | None = None
        # the last accepted step (t, Jbar): the loading's events are located between steps
        self.prev_t, self.prev_J = 0.0, math.nan
        # [stability]: the degrees, and the margins of each saved state once computed
        # (the result is asked for at every checkpoint: each state is analysed once)
        self.ells = None if scn.stability is None else stability_modes(scn.stability)
        self.margins: list[np.ndarray] = []

    # ------------------------------------------------------------------ the run
    def run(self, resume: dict[str, Any] | None = None) -> SphericalResult:
        """Integrate to ``t_end`` (from the checkpoint state ``resume`` when given).

        Raises as :func:`solve_spherical` documents.
        """
        t_end = self.scn.time.t_end
        for ev in self.loading.pending_events():
            if ev.at is not None and ev.at <= 0:
                self.loading.record_event(ev.name, ev.at)  # the shell is gone before anything
        self.derived["J0"] = None  # until the initial state is known
        if resume is None:
            x0, start = self._initial(), None
        else:
            x0, start = self._restore(resume)
        self.derived["J0"] = self.J0
        # the integrator lands on the events at prescribed times (the burst) and restarts
        restarts = tuple(
            ev.at for ev in self.loading.pending_events() if ev.at is not None and ev.at < t_end
        )
        try:
            self.bdf.integrate(
                0.0,
                x0,
                t_end,
                self.t_out,
                restarts=restarts,
                on_restart=self._on_restart,
                record=self._record,
                progress=self.progress,
                on_step=self._on_step,
                stops=self.checkpoints,
                on_stop=self._on_stop,
                start=start,
            )
        except ConvergenceError as exc:
            msg = (
                f"spherical model failed at t = {exc.time:.6g} tau_g: {exc}. Hints: a finer "
                "mesh ([mesh] n_cells), tighter or looser [solver] rtol, or parameters outside "
                "the validated range"
            )
            partial = self.result(complete=False, message=msg)
            raise ConvergenceError(
                msg, time=exc.time, residual=exc.residual, partial=partial
            ) from exc
        except KeyboardInterrupt:
            t_last = self.rows[-1].t if self.rows else 0.0
            msg = f"interrupted after the output at t = {t_last:.6g} tau_g"
            raise RunInterrupted(msg, time=t_last, partial=self.result(False, msg)) from None
        return self.result(complete=True, message="")

    def _initial(self) -> np.ndarray:
        """Consistent state at t = 0: Fg = I, diffusion equilibrated (or at the initial mu).

        The initial conditions eq:initialconds with ``F^g_0 = I``.  Sets ``J0`` and the
        shell's contact volume ``Jc = Jc_over_J0 J0``.
        """
        model, p, loading = self.model, self.p, self.loading
        p0 = float(np.real(loading.pressure(0.0, 1.0))) if loading.shell is None else 0.0
        guess = uniform_guess(model, p, p0)
        # a shell does not load the body at t = 0 (J_c >= J0): its contact volume stays
        # out of reach (inf) until J0 is known
        init = initialising(model, self.scn.diffusion.initial_mu_bar) if p.transient else model
        try:
            x0 = consistent_state(init, self.bdf, guess, 0.0, np.zeros(model.n))
        except ConvergenceError as exc:
            msg = f"spherical model: no consistent initial state ({exc})"
            # nothing computed, but the caller can still write the scenario and the reason
            partial = self.result(complete=False, message=msg)
            raise ConvergenceError(msg, time=0.0, residual=exc.residual, partial=partial) from exc
        self.J0 = float(model.fields(0.0, x0)["J_bar"])
        loading.set_contact_volume(self.J0)  # a body that fills the shell: contact at 0
        self.prev_t, self.prev_J = 0.0, self.J0
        return x0

    def _restore(self, resume: dict[str, Any]) -> tuple[np.ndarray, IntegratorState]:
        """The state of a checkpoint: rows, loading, ``J0`` and the integrator's history."""
        check_resume(
            resume,
            self.model.n,
            self.numerics,
            self.t_out,
            self.scn.time.t_end,
            series=ROW_SCALARS,
            profiles=PROFILE_FIELDS,
        )
        x0 = np.array(resume["hist_x"][-1], dtype=float)
        self.J0 = float(resume["J0"])
        self.loading.restore(resume)
        series, profiles = np.asarray(resume["out_series"]), np.asarray(resume["out_profiles"])
        for i, (t, x) in enumerate(zip(resume["out_t"], resume["out_x"], strict=True)):
            self.rows.append(_Row(float(t), series[i].copy(), profiles[i].copy()))
            self.saved.append((float(t), np.array(x, dtype=float)))
            self.last_x = self.saved[-1][1]
        self.loading.set_contact_volume(self.J0)
        self.prev_t, self.prev_J = float(resume["hist_t"][-1]), float(x0[fv.R - fv.NVAR] ** 3)
        return x0, IntegratorState.from_dict(resume, self.model.n)

    # ------------------------------------------------------------------ integrator hooks
    def _record(self, t: float, x: np.ndarray) -> None:
        model, p = self.model, self.p
        f = model.fields(t, x)
        if p.transient or p.eps == 0:
            mb = math.nan
        else:
            # relative to the consumption at the free growth rate, which, unlike the
            # consumption itself, does not vanish when growth is arrested (P_b >= P_h)
            influx, used = model.surface_influx(x), model.consumption(x, f)
            mb = abs(influx - used) / model.consumption(x, f, free_rate=True)
        scalars = np.array([float(np.real(f[k])) for k in ROW_SCALARS[:-1]] + [mb])
        profiles = np.array([np.real(f[k]) for k in PROFILE_FIELDS], dtype=float)
        n_cells = self.mesh.n_cells
        self.rows.append(_Row(t, scalars, profiles.reshape(len(PROFILE_FIELDS), n_cells)))
        self.saved.append((t, x.copy()))
        self.last_x = x

    def _on_restart(self, t: float, x: np.ndarray) -> np.ndarray:
        # the shell has burst (recorded by _on_step): mechanics re-equilibrates at once;
        # so does the swelling unless the diffusion is transient (Js continuous in time)
        return consistent_state(self.model, self.bdf, x, t, x, hold_swelling=self.p.transient)

    def _on_step(self, t: float, x: np.ndarray) -> None:
        # the loading's events in the step (contact with the shell, eq:lama_confine, and
        # the burst the integrator lands on), located on Jbar linear between the steps;
        # the integrator's error control handles the kink at contact.  A burst at t_end
        # is not in the run (no restart there: the last row is before it)
        jbar = float(x[fv.R - fv.NVAR] ** 3)
        t_end = self.scn.time.t_end
        watched = [ev for ev in self.loading.pending_events() if ev.at is None or ev.at < t_end]
        if watched:
            g_lo = [ev.fun(self.prev_t, self.prev_J) for ev in watched]
            g_hi = [ev.fun(t, jbar) for ev in watched]
            for crossing in find_crossings(watched, self.prev_t, t, g_lo, g_hi):
                self.loading.record_event(crossing.name, crossing.t)
        self.prev_t, self.prev_J = t, jbar

    def _on_stop(self, t: float, integrator: IntegratorState) -> None:
        if self.on_checkpoint is None:
            return
        n_out, n, n_cells = len(self.saved), self.model.n, self.mesh.n_cells
        state = dict(
            integrator.as_dict(),
            numerics=dict(self.numerics),  # the caller may keep or edit it
            **self.loading.state(),
            J0=self.J0,
            out_t=[t for t, _ in self.saved],
            out_x=np.array([x for _, x in self.saved]).reshape(n_out, n),
            out_fields=dict(series=list(ROW_SCALARS), profiles=list(PROFILE_FIELDS)),
            out_series=np.array([r.scalars for r in self.rows]).reshape(
                len(self.rows), len(ROW_SCALARS)
            ),
            out_profiles=np.array([r.profiles for r in self.rows]).reshape(
                len(self.rows), len(PROFILE_FIELDS), n_cells
            ),
        )
        partial = self.result(
            complete=False,
            message=f"checkpoint at t = {state['hist_t'][-1]:.6g} tau_g",
            last_state=state["hist_x"][-1],
        )
        self.on_checkpoint(dict(state=state, partial=partial))

    # ------------------------------------------------------------------ the result
    def result(
        self, complete: bool, message: str, *, last_state: np.ndarray | None = None
    ) -> SphericalResult:
        """The result from the rows recorded so far (any number, zero included).

        The growth rate of the total grown volume is ``sum 3 V Jg Gamma / Jg_bar``
        (eq:spatialaverage of ``Jg Gamma``).  ``last_state``: the state to report
        (default: the last recorded one).
        """
        mesh, rows = self.mesh, self.rows
        n, nc = len(rows), mesh.n_cells
        t = np.array([r.t for r in rows], dtype=float)
        scalars = np.array([r.scalars for r in rows], dtype=float).reshape(n, len(ROW_SCALARS))
        prof = np.array([r.profiles for r in rows], dtype=float)
        prof = prof.reshape(n, len(PROFILE_FIELDS), nc)

        def series(key: str) -> np.ndarray:
            return scalars[:, ROW_SCALARS.index(key)].copy()

        jbar = series("J_bar")
        jg_bar = series("Jg_bar")
        profiles = {k: prof[:, i, :].copy() for i, k in enumerate(PROFILE_FIELDS)}
        growth = np.array(
            [
                float(
                    np.sum(3 * mesh.volume * profiles["Jg"][i] * profiles["Gamma"][i]) / jg_bar[i]
                )
                for i in range(n)
            ],
            dtype=float,
        )
        stats = dict(self.bdf.stats.as_dict(), n_cells=nc, unknowns=fv.NVAR * nc)
        if self.n_checkpoints is not None:
            stats["checkpoints"] = self.n_checkpoints
        J0 = self.J0
        events = self.loading.events()
        extra: dict[str, Any] = {}
        if self.ells is not None:
            values = self._stability_margins(n)
            low, mode = lowest_margins(values, self.ells)
            extra = dict(stability_margin=low, critical_mode=mode)
            t_c, ell_c = first_crossing(t, values, self.ells)
            estimates, notes = estimate_events(t, profiles, mesh.centre, self.p.solid)
            events = dict(events, instability_time=t_c, instability_mode=ell_c, **estimates)
            if t_c is not None:
                drained = self.scn.stability.drained
                note = instability_note(t_c, ell_c, t, profiles["r"][:, -1], drained=drained)
                message = _join_messages(message, note)
            for note in notes:
                message = _join_messages(message, note)
        return SphericalResult(
            t=t,
            J_bar=jbar,
            J_over_J0=jbar / J0 if J0 is not None else np.full(n, math.nan),
            Js_mean=series("Js_bar"),
            Jg_mean=jg_bar,
            pressure=series("pressure"),
            growth_rate_mean=growth,
            mass_balance=series("mass_balance"),
            R=mesh.centre,
            profiles=profiles,
            parameters=self.derived,
            stats=stats,
            events=events,
            complete=complete,
            message=message,
            last_state=self.last_x if last_state is None else last_state,
            **extra,
        )

    def _stability_margins(self, n: int) -> np.ndarray:
        """Margins ``(n, n_ells)`` of the first ``n`` saved states (computed once each)."""
        ip = ROW_SCALARS.index("pressure")
        todo = range(len(self.margins), n)
        states = [(*self.saved[i], float(self.rows[i].scalars[ip])) for i in todo]
        drained = self.scn.stability.drained
        self.margins.extend(state_margins(self.model, states, self.ells, drained=drained))
        return np.array(self.margins[:n], dtype=float).reshape(n, self.ells.size)


def _join_messages(*parts: str) -> str:
    return "; ".join(p for p in parts if p)


def solve_spherical(
    scn: Scenario,
    progress: Callable[[float], None] | None = None,
    *,
    checkpoint_every: float | None = None,
    on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
    resume: dict[str, Any] | None = None,
) -> SphericalResult:
    """Run a ``model = "spherical"`` scenario (see :class:`SphericalDriver`).

    ``progress(t)`` is called after each accepted step.  ``checkpoint_every`` (units
    of ``tau_g``) makes the integrator stop at those times and hand ``on_checkpoint``
    a snapshot (``state`` and ``partial``).  Passing a ``state`` as ``resume``
    continues the run and gives, bit for bit, the result of a run that was never
    stopped (with the same checkpoint times): the rows before the checkpoint are
    restored as recorded, not recomputed.  With ``checkpoint_every`` the result's
    ``stats["checkpoints"]`` is the number of checkpoint times (0 when the interval is
    not shorter than ``t_end``).

    Raises
    ------
    ParameterError
        For an invalid scenario, ``checkpoint_every`` (see :func:`checkpoint_times`)
        or a ``resume`` state that is not a checkpoint of this run.
    ConvergenceError
        With ``time``, ``residual`` and ``partial`` (the result up to the last good
        output time, ``complete = False``, its ``last_state`` the last converged state;
        with no rows when no consistent initial state was found).
    RunInterrupted
        On ``KeyboardInterrupt`` (Ctrl-C, or SIGTERM turned into one by the CLI), with
        the partial result.
    """
    driver = SphericalDriver(
        scn, progress, checkpoint_every=checkpoint_every, on_checkpoint=on_checkpoint
    )
    return driver.run(resume)


class SphericalModel:
    """The spherical model as a plug-in (see :mod:`swellgrow.models.registry`)."""

    name = "spherical"
    has_profiles = True
    supports_checkpoint = True
    reports_progress = True
    resolves_diffusion = MODEL_RULES["spherical"].resolves_diffusion
    uses_mesh = True
    scenario_keys = MODEL_RULES["spherical"].optional_keys
    #: ``instability_time`` and ``instability_mode`` only with ``[stability]``
    event_names = ("burst_time", "contact_time")
    optional_event_names = ("instability_time", "instability_mode")
    #: series a result has only when its scenario asked for them (``[stability]``)
    optional_series_columns = STABILITY_COLUMNS
    default_fit_rtol: float | None = FIT_RTOL
    fit_atol_follows_rtol = True
    series_columns = SERIES_COLUMNS
    profile_columns = PROFILE_COLUMNS
    field_output = False
    result_type = SphericalResult

    def solve(
        self, scenario: Scenario, progress: Callable[[float], None] | None = None, **options: Any
    ) -> SphericalResult:
        """:func:`solve_spherical` (options ``checkpoint_every``, ``on_checkpoint``, ``resume``)."""
        return solve_spherical(scenario, progress, **options)
