"""Uniform swelling-growth with infinitely fast diffusion (sections 5.2, 5.2.1).

With ``tau_g/tau_d -> inf`` (eq:app_reac_diff_eqbtd) and a uniform pressure on
the boundary all fields are uniform (eq:uniformsol).  The swelling is always in
diffusion equilibrium with the current pressure (eq:eqb_sol_incomp, or the
compressible pair of equations above it), and the growth volume ratio obeys
``d ln Jg / dt = Gamma_bar`` with ``Gamma_bar = max(f_g, 0) / f_g^*``
(eq:gammabar_dimlss, eq:exact_fg).  The pressure is constant or exerted by a
confining shell through eq:Tb_shell, eq:lamb_confine and the contact condition
eq:lama_confine; the shell may burst.

The one state variable ``ln Jg`` is integrated with an adaptive, error-controlled
Runge-Kutta method (DOP853).  At each evaluation the equilibrium swelling is found
by a bracketed root solve in the logit of ``phi``
(:mod:`swellgrow.models.uniform_equilibrium`), so the constraint holds to round-off.
The integration is split at contact and at the burst, where the right-hand side is
not smooth, so the error control is not spoiled by a kink.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from swellgrow.errors import ConvergenceError, NoEquilibriumError, ParameterError, RunInterrupted
from swellgrow.models.base import Result
from swellgrow.models.loading import ConstantPressure, Loading, build_loading, constant_pressure
from swellgrow.models.material_groups import growth_groups
from swellgrow.models.uniform_equilibrium import S_DRY, SECANT_STEPS, SECANT_XTOL, Equilibrium
from swellgrow.numerics import ode
from swellgrow.physics import confinement
from swellgrow.physics import limits as L
from swellgrow.physics.growth_laws import PositivePartGrowth
from swellgrow.physics.ops import TENSOR
from swellgrow.scenario.model_rules import MODEL_RULES
from swellgrow.scenario.schema import Scenario

__all__ = [
    "ARREST_RATE",
    "LN_DBL_MAX",
    "MAX_RATE_NOISE",
    "SECANT_STEPS",
    "SECANT_XTOL",
    "SERIES_COLUMNS",
    "SQRT_EPS",
    "S_DRY",
    "UniformModel",
    "UniformResult",
    "solve_uniform",
]

#: The volumetric growth law (eq:volgrowthlaw), the one object every model uses.
_GROWTH = PositivePartGrowth()
#: Growth counts as arrested once ``Gamma_bar`` falls to this value.
ARREST_RATE = 1e-6
#: Default tolerances of the time integration of ``ln Jg``.
RTOL, ATOL = 1e-10, 1e-12
#: ``ln`` of the largest double: a volume ratio beyond it is not representable.
LN_DBL_MAX = math.log(sys.float_info.max)
#: Largest round-off of the growth rate ``Gamma_bar`` (relative) accepted; see
#: ``_free_rate_scale``.  Beyond it eta is refused as too close to the feasibility limit.
MAX_RATE_NOISE = 1e-6
#: A shell this much stiffer than needed is rigid to double precision (see ``_rigid_limit``).
SQRT_EPS = math.sqrt(np.finfo(float).eps)


#: What each time-series column means (all dimensionless).
SERIES_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "J_over_J0": "body volume / initial volume",
    "Js_mean": "swelling ratio Js",
    "Jg_mean": "growth volume ratio Jg",
    "Je": "elastic volume ratio Je",
    "phi": "solid volume fraction 1/Js",
    "pressure": "applied pressure P_b / G",
    "growth_rate_mean": "growth rate Gamma_bar = tau_g dlnJg/dt",
}


@dataclass
class UniformResult(Result):
    """Time series of a uniform simulation at the requested output times.

    All arrays are dimensionless: ``t`` in units of ``tau_g``, ``J_over_J0`` the
    volume over its initial value, ``Js_mean`` and ``Jg_mean`` the swelling and
    growth volume ratios, ``Je`` the elastic volume ratio, ``phi`` the solid
    fraction, ``pressure`` ``P_b/G`` and ``growth_rate_mean`` ``Gamma_bar``.
    ``events`` holds contact, burst and arrest times (``None`` if they did not
    happen), ``homeostatic`` the analytic limits, ``parameters`` the derived
    groups and ``stats`` the solver statistics (ODE ``steps`` and
    ``rhs_evaluations``, ``equilibrium_solves`` of the swelling and the
    ``equilibrium_residuals`` they evaluated, integration ``segments``).
    """

    t: np.ndarray
    J_over_J0: np.ndarray
    Js_mean: np.ndarray
    Jg_mean: np.ndarray
    Je: np.ndarray
    phi: np.ndarray
    pressure: np.ndarray
    growth_rate_mean: np.ndarray
    events: dict[str, float | None]
    homeostatic: dict[str, float | None]
    parameters: dict[str, float]
    stats: dict[str, int]
    complete: bool = True
    message: str = ""

    MODEL: ClassVar[str] = "uniform"
    SERIES: ClassVar[tuple[str, ...]] = (
        "J_over_J0",
        "Js_mean",
        "Jg_mean",
        "Je",
        "phi",
        "pressure",
        "growth_rate_mean",
    )
    COLUMNS: ClassVar[dict[str, str]] = SERIES_COLUMNS

    @property
    def profiles(self) -> dict[str, np.ndarray]:
        """None: all fields are uniform (an empty dict, as for every result without)."""
        return {}

    def _meta(self) -> dict[str, Any]:
        return dict(
            events=self.events,
            homeostatic=self.homeostatic,
            parameters=self.parameters,
            stats=self.stats,
            complete=self.complete,
            message=self.message,
        )


def _derived(scn: Scenario) -> dict[str, float]:
    m = scn.material
    if m.alpha != 1.0:
        raise ParameterError(
            "material.alpha: the uniform model implements isochoric conversion (alpha = 1) only"
        )
    par = growth_groups(m)
    chi, g, k, dmu0 = par["chi"], par["G_over_mustar"], par["K_over_G"], par["dmu0_bar"]
    with np.errstate(over="ignore"):
        ph = L.p_homeostatic(chi, dmu0, g, k)
    if not math.isfinite(ph) and math.isfinite(dmu0):
        # a finite conversion energy so favourable that P_h ~ dmu0_bar / g overflows: an
        # output beyond the largest double, refused like any other overflow
        raise ParameterError(
            f"material.eta = {par['eta']:.6g}: the homeostatic pressure P_h/G exceeds the "
            f"largest double (1.8e308) (Delta mu_0/mu* = {dmu0:.3g}, G/mu* = {g:g}); "
            "give a smaller |eta|"
        )
    return dict(
        par,
        phi_free=L.phi_free(chi, g, k),
        phi_crit=L.phi_crit(chi, dmu0, g, k),
        P_homeostatic=ph,
        P_homeostatic_definition="uniform body with this K/G (eq:Th_sol)",
    )


def solve_uniform(scn: Scenario) -> UniformResult:
    """Integrate uniform swelling-growth for a ``model = "uniform"`` scenario.

    Raises
    ------
    GrowthInfeasibleError
        For ``eta >= 1`` or arrested free growth.
    NoEquilibriumError
        If the loading admits no swelling equilibrium at t = 0 (a tension beyond what
        the mixing free energy sustains, or a compression that squeezes the body dry).
    ConvergenceError
        If the integrator fails, or a volume ratio exceeds the largest double; ``partial``
        always holds the result up to the failure (possibly no rows, ``complete = False``).
    """
    if scn.model != UniformModel.name:
        raise ParameterError(f"model: solve_uniform needs model = 'uniform', got {scn.model!r}")
    par = _derived(scn)
    chi, g, k = par["chi"], par["G_over_mustar"], par["K_over_G"]
    dmu0, fstar = par["dmu0_bar"], par["f_star"]
    eq = Equilibrium(chi, g, k)
    rtol = scn.solver.rtol if scn.solver.rtol is not None else RTOL
    atol = scn.solver.atol if scn.solver.atol is not None else ATOL
    shell = scn.loading.shell
    pressure = constant_pressure(scn.loading, par["P_homeostatic"])
    if scn.loading.pressure_over_Ph is not None:
        key, value = "loading.pressure_over_Ph", scn.loading.pressure_over_Ph
    else:
        key, value = "loading.pressure_over_G", pressure
    par.update(pressure_over_G=pressure)
    # J0 = J(t = 0) of the equilibrated body; a shell does not load it yet (Jc >= J0)
    s0 = _initial_swelling(eq, pressure, key, value, par)
    eq.constant_roots[pressure] = s0
    ln_j0 = float(eq.ln_volume(np.array([s0]), 0.0)[0])
    J0 = math.exp(ln_j0)
    notes = []
    fstar, rtol, atol = _free_rate_scale(eq, dmu0, par, rtol, atol, notes)
    rigid = False
    if shell is not None and shell.Gc_over_G > 0:
        rigid, gc_rigid = _rigid_limit(shell, par["P_homeostatic"])
        if math.isfinite(gc_rigid):  # else (P_h near the largest double) no shell is rigid
            par.update(shell_rigid_above_Gc_over_G=gc_rigid)
        if rigid:
            notes.append(
                f"loading.shell.Gc_over_G = {shell.Gc_over_G:.6g} is above {gc_rigid:.3g}, "
                "beyond which the shell's pressure is not resolved in double precision: "
                "the shell is treated as rigid (the body volume is held at contact)"
            )
    # the pressure a constant loading exerts is ``pressure`` (its root is cached above)
    loaded = build_loading(scn.loading, par["P_homeostatic"], rigid=rigid)
    loaded.set_contact_volume(J0)  # a body that fills the shell is in contact from t = 0
    par.update(J0=J0, ln_J0=ln_j0)
    burst = shell.burst_time if shell is not None else None
    t_end = scn.time.t_end
    phases = [_Phase(0.0, t_end, loaded)]
    if burst is not None:
        phases = [_Phase(0.0, burst, loaded), _Phase(burst, t_end, ConstantPressure(0.0))]
    run = _UniformRun(
        eq=eq,
        phases=phases,
        t_out=np.asarray(scn.time.output, dtype=float),
        rtol=rtol,
        atol=atol,
        par=par,
        shell=shell,
        loading=loaded,
        ln_j0=ln_j0,
        f_star=fstar,
        s_last=s0,
        events=dict(contact_time=None, burst_time=burst, arrest_time=None),
    )
    if run.gamma(s0) <= ARREST_RATE:  # e.g. a constant pressure above P_h: no growth at all
        run.events["arrest_time"] = 0.0
    try:
        run.integrate()
    except KeyboardInterrupt:
        done = max(run.rows) if run.rows else 0.0
        msg = f"interrupted after the output at t = {done:.6g} tau_g"
        raise RunInterrupted(msg, time=done, partial=run.result(msg)) from None
    except ConvergenceError as exc:
        if exc.partial is not None:
            raise
        # a failure outside the time integration proper (e.g. an equilibrium at an output)
        done = max(run.rows) if run.rows else 0.0
        t_fail = exc.time if exc.time is not None else done
        msg = f"uniform model failed at t = {t_fail:g}: {exc}"
        raise ConvergenceError(msg, time=t_fail, partial=run.result(msg)) from exc
    return _checked(run.result("; ".join(notes), complete=True))


def _free_rate_scale(eq: Equilibrium, dmu0: float, par, rtol: float, atol: float, notes):
    """``f_g^*`` evaluated as the growth rate is, and the tolerances it permits.

    ``Gamma_bar = f_g / f_g^*`` (eq:gammabar_dimlss) with both from the same expression
    at the same free state, so that free growth has ``Gamma_bar = 1`` exactly.  ``f_g`` is
    a sum of O(1) terms; near the feasibility limit ``f_g^* -> 0`` its round-off, relative
    to ``f_g^*``, can exceed ``rtol``, and the step size control then collapses on noise
    (18000 steps for a run of 20 tau_g).  The tolerances are raised to 10x that noise
    floor, and the result says so.
    """
    chi, g, k = eq.chi, eq.g, eq.k
    x = L.LogitState.at(np.array([eq.solve(0.0, ConstantPressure(0.0), None)]))
    fstar = float(L.fg_uniform_logit(x, chi, dmu0, g, k)[0])
    if not fstar > 0.0:  # the material check passed on the same state: round-off only
        fstar = par["f_star"]
    terms = abs(dmu0) + 1.0 + abs(float(x.l1m[0])) + abs(chi)
    floor = 10.0 * np.finfo(float).eps * terms / fstar
    par.update(f_star=fstar)
    if floor > MAX_RATE_NOISE * 10.0:
        raise ParameterError(
            f"material.eta = {par['eta']:.12g}: within round-off of the feasibility limit "
            f"(f_g* = {fstar:.3g} mu*, a sum of terms of order {terms:.2g}): the growth rate "
            f"Gamma = f_g/f_g* would be resolved to ~{floor / 10:.1g} only (at most "
            f"{MAX_RATE_NOISE:g} is accepted); take eta a little further from the limit"
        )
    if floor > rtol:
        notes.append(
            f"f_g* = {fstar:.3g} mu* (eta = {par['eta']:.12g}, close to the feasibility limit): "
            f"the growth rate is resolved to ~{floor / 10:.1g} only, so solver.rtol is raised "
            f"from {rtol:.3g} to {floor:.3g}"
        )
        atol, rtol = atol * floor / rtol, floor
    par.update(rtol_effective=rtol)
    return fstar, rtol, atol


def _initial_swelling(eq: Equilibrium, pressure: float, key: str, value: float, par) -> float:
    """Logit of the equilibrium at t = 0 under the constant pressure, or bad input.

    A loading with no equilibrium at t = 0 is a property of the input, not a numerical
    failure: :class:`NoEquilibriumError` naming the key, the value and the limit.
    """
    ld = ConstantPressure(pressure)
    g = par["G_over_mustar"]
    if float(eq.residual(np.array([S_DRY]), 0.0, ld)[0]) >= 0.0:
        # the residual only turns negative beyond logit phi = S_DRY: for an incompressible
        # body the root lies near s = g P_b/G (ln(1 - phi) ~ -g P_b/G)
        hint = f" (at most about {S_DRY / g:.3g} here)" if math.isinf(par["K_over_G"]) else ""
        raise NoEquilibriumError(
            f"{key} = {value:.6g}: a compression this large squeezes the body dry beyond what "
            f"double precision resolves (the equilibrium 1 - phi is below exp(-{S_DRY:.0e})); "
            f"give a smaller pressure{hint}"
        )
    s0 = eq.largest_root(0.0, ld)
    if s0 is None:
        limit, s_min = _tensile_limit(eq)
        if pressure >= limit:
            # a tension just short of the limit: the two roots on either side of the
            # pressure minimum are nearly double and the global grid misses them; from
            # the minimum, where the residual is >= 0, the crossing is certain
            s0 = eq.largest_root(0.0, ld, s_start=s_min)
            if s0 is not None:
                return s0
        raise NoEquilibriumError(
            f"{key} = {value:.6g}: no swelling equilibrium under this tension (P_b/G = "
            f"{pressure:.6g}); the mixing free energy sustains P_b/G >= {limit:.6g} at most "
            f"(chi = {eq.chi:g}, G/mu* = {g:g})"
        )
    return s0


def _tensile_limit(eq: Equilibrium) -> tuple[float, float]:
    """Most negative ``P_b/G`` with a uniform equilibrium, and the logit where it is.

    The minimum over ``phi`` of the equilibrium pressure (eq:eqb_sol_incomp solved for
    ``P_b``, ``limits.pressure_logit``); the residual is ``g Je (P_b - P(phi))``.
    """
    from scipy.optimize import minimize_scalar

    def p(s):
        return L.pressure_logit(L.LogitState.at(np.asarray(s, dtype=float)), eq.chi, eq.g, eq.k)

    grid = np.linspace(-60.0, 40.0, 2001)
    with np.errstate(over="ignore", invalid="ignore"):
        vals = p(grid)
    i = int(np.nanargmin(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = minimize_scalar(lambda s: float(p(np.array([s]))[0]), bounds=(lo, hi), method="bounded")
    if best.fun < vals[i]:
        return float(best.fun), float(best.x)
    return float(vals[i]), float(grid[i])


def _rigid_limit(shell, p_homeostatic: float) -> tuple[bool, float]:
    """Whether a shell is rigid to double precision, and the ``G_c/G`` beyond which it is.

    In contact the shell pressure is ``P_b ~ G_c kappa ln(J/Jc)`` (kappa from
    ``confinement.contact_stiffness``).  ``ln(J/Jc)`` is a difference of O(1) logarithms,
    known to ~eps only, so the pressure is resolved to ``G_c kappa eps``: relative error
    ``G_c kappa eps / P``.  Treating the shell as rigid (``J = Jc``) instead errs by the
    volume change ``P / (G_c kappa)`` it neglects.  The two errors cross at
    ``G_c kappa = P / sqrt(eps)``, both ~sqrt(eps) = 1.5e-8 there, with ``P`` the largest
    pressure growth reaches, ``P_h`` (at least 1).  Above that the rigid limit is the
    more accurate one, and the finite shell's pressure becomes a staircase in which the
    equilibrium solve and the event location fail.
    """
    kappa = confinement.contact_stiffness(shell.B_over_A)
    scale = abs(p_homeostatic) if math.isfinite(p_homeostatic) else 1.0
    with np.errstate(over="ignore"):
        gc_rigid = float(np.float64(max(scale, 1.0)) / (kappa * SQRT_EPS))
    return shell.Gc_over_G > gc_rigid, gc_rigid


def _big_logs(eq: Equilibrium, s: float, ln_jg: float, ln_j0: float, ld: Loading):
    """``ln`` of the volume ratios the model forms: Jg, J/J0, Je and J/Jc."""
    x = L.LogitState.at(np.array([s]))
    ln_je = float(L.ln_je_logit(x, eq.chi, eq.g, eq.k)[0])
    ln_j = ln_jg + ln_je - float(x.lnphi[0])
    out = {"J/J0": ln_j - ln_j0, "Jg": ln_jg, "Je": ln_je}
    if ld.shell is not None:
        out["J/Jc"] = ln_j - ld.ln_jc
    return out


@dataclass(frozen=True)
class _Phase:
    """A time interval ``[t_a, t_b]`` under one loading (before and after a burst)."""

    t_a: float
    t_b: float
    loading: Loading


def _no_stats() -> dict[str, int]:
    return dict(
        steps=0, rhs_evaluations=0, equilibrium_solves=0, equilibrium_residuals=0, segments=0
    )


@dataclass
class _UniformRun:
    """The time integration of ``ln Jg`` through the loading phases, splitting at contact.

    ``rows`` maps each output time to ``(ln Jg, logit phi, P_b/G)``; ``events`` the
    reported events in their order (the arrest time is the run's own; contact and
    burst are the ``loading``'s, which records them as the integrator locates them);
    ``s_last`` the last swelling root (the next solve's guess).  A terminal
    ``overflow`` event stops the run where a volume ratio would exceed the largest
    double: a :class:`ConvergenceError` with the rows so far, never an inf.
    """

    eq: Equilibrium
    phases: list[_Phase]
    t_out: np.ndarray
    rtol: float
    atol: float
    par: dict[str, Any]
    shell: Any
    loading: Loading
    ln_j0: float
    f_star: float
    s_last: float
    events: dict[str, float | None]
    rows: dict[float, tuple[float, float, float]] = field(default_factory=dict)
    stats: dict[str, int] = field(default_factory=_no_stats)
    #: the last failure of the swelling equilibrium inside a trial stage (for the message)
    inner_error: ConvergenceError | None = None

    def s_at(self, ln_jg: float, ld: Loading) -> float:
        """The equilibrium swelling at ``ln Jg``, from the last root."""
        self.s_last = self.eq.solve(ln_jg, ld, self.s_last)
        return self.s_last

    def gamma(self, s: float) -> float:
        """``Gamma_bar = max(f_g, 0)/f_g^*`` at logit ``s`` (eq:gammabar_dimlss)."""
        eq = self.eq
        x = L.LogitState.at(np.array([s]))
        fg = L.fg_uniform_logit(x, eq.chi, self.par["dmu0_bar"], eq.g, eq.k)[0]
        return float(_GROWTH.rate(TENSOR, fg, self.f_star))

    def result(self, msg: str, *, complete: bool = False) -> UniformResult:
        """The result from the rows so far."""
        self.stats["equilibrium_solves"] = self.eq.solves
        self.stats["equilibrium_residuals"] = self.eq.residual_evaluations
        events = {**self.events, **self.loading.events()}
        return _assemble(
            self.rows, self.par, events, self.stats, self.shell, complete=complete, message=msg
        )

    def _record(self, seg: ode.Segment, ld: Loading) -> None:
        for ti, yi in zip(seg.t, seg.y, strict=True):
            ln_jg = float(yi[0])
            s = self.s_at(ln_jg, ld)
            self.rows[ti] = (ln_jg, s, self.eq.pressure(s, ln_jg, ld))

    def integrate(self) -> None:
        """Integrate every phase, from ``ln Jg(0) = 0`` (``Fg = I`` at t = 0)."""
        y = np.zeros(1)
        for i, phase in enumerate(self.phases):
            if i > 0:  # a later phase starts at the burst, a time the loading prescribed
                self.loading.record_event("burst_time", phase.t_a)
            t_start = phase.t_a
            while True:
                seg = self._segment(t_start, y, phase)
                y = seg.y_final
                if seg.event_time is None:
                    break
                t_start = seg.event_time

    def _events(self, ld: Loading) -> tuple[ode.Event, ...]:
        eq, ln_j0 = self.eq, self.ln_j0

        def overflow(t, yy):
            ln_jg = float(yy[0])
            return max(_big_logs(eq, self.s_at(ln_jg, ld), ln_jg, ln_j0, ld).values()) - LN_DBL_MAX

        events: list[ode.Event] = [ode.Event("overflow", overflow, terminal=True)]
        for ev in ld.pending_events(log=True):
            if ev.at is not None:
                continue  # a prescribed time (the burst): the phases end there
            events.append(replace(ev, fun=self._of_ln_jg(ev, ld)))  # of the state [ln Jg]
        if self.events["arrest_time"] is None:
            events.append(
                ode.Event(
                    "arrest_time",
                    lambda t, yy: ARREST_RATE - self.gamma(self.s_at(float(yy[0]), ld)),
                )
            )
        return tuple(events)

    def _of_ln_jg(self, ev: ode.Event, ld: Loading) -> Callable[[float, np.ndarray], float]:
        """A loading's event of ``(t, ln J)`` as a function of ``(t, [ln Jg])``."""
        eq = self.eq

        def fun(t: float, yy: np.ndarray) -> float:
            ln_jg = float(yy[0])
            return ev.fun(t, eq.event_ln_volume(ln_jg, ld, self.s_at(ln_jg, ld)))

        return fun

    def _segment(self, t_start: float, y: np.ndarray, phase: _Phase) -> ode.Segment:
        """One integration from ``t_start`` to the end of ``phase`` or a terminal event."""
        ld = phase.loading
        self.stats["segments"] += 1

        def rhs(t, yy):
            try:
                return np.array([self.gamma(self.s_at(float(yy[0]), ld))])
            except ConvergenceError as exc:
                # a trial stage of a long step can land far outside the solution (ln Jg
                # ~ 6000 for a shell out of reach for 500 tau_g, where no equilibrium is
                # resolved): NaN makes DOP853 reject the step and retry a shorter one;
                # if it cannot, its failure below says why
                self.inner_error = exc
                return np.array([np.nan])

        try:
            seg = ode.integrate(
                rhs,
                t_start,
                y,
                phase.t_b,
                rtol=self.rtol,
                atol=self.atol,
                t_out=self.t_out,
                events=self._events(ld),
            )
        except ConvergenceError as exc:
            if isinstance(exc.partial, ode.Segment):  # its outputs before the failure
                self._record(exc.partial, ld)
            msg = f"uniform model failed at t = {exc.time:g}: {exc}"
            if self.inner_error is not None:
                msg += f" (the swelling equilibrium failed in trial steps: {self.inner_error})"
            raise ConvergenceError(msg, time=exc.time, partial=self.result(msg)) from exc
        self.stats["steps"] += seg.steps
        self.stats["rhs_evaluations"] += seg.nfev
        self._record(seg, ld)
        over = seg.event_times.pop("overflow", None)
        arrest = seg.event_times.pop("arrest_time", None)
        if arrest is not None:
            self.events["arrest_time"] = arrest
        for name, t_event in seg.event_times.items():  # the loading's (contact)
            ld.record_event(name, t_event)
        if over is not None:
            ln_jg = float(seg.y_final[0])
            logs = _big_logs(self.eq, self.s_at(ln_jg, ld), ln_jg, self.ln_j0, ld)
            # the first (J/J0 before Jg) of those at the limit: in free growth they
            # are equal up to round-off
            name = next(
                (n for n, v in logs.items() if v >= LN_DBL_MAX - 1e-6), max(logs, key=logs.get)
            )
            msg = (
                f"{name} exceeds the largest double ({sys.float_info.max:.2g}) at "
                f"t = {over:.6g}; the run stops there"
            )
            raise ConvergenceError(msg, time=over, partial=self.result(msg))
        return seg


def _assemble(rows, par, events, stats, shell, *, complete: bool, message: str) -> UniformResult:
    t = np.array(sorted(rows), dtype=float)
    lnjg = np.array([rows[ti][0] for ti in t], dtype=float)
    x = L.LogitState.at(np.array([rows[ti][1] for ti in t], dtype=float))
    chi, g, k = par["chi"], par["G_over_mustar"], par["K_over_G"]
    ln_je = L.ln_je_logit(x, chi, g, k)
    rate = _GROWTH.rate(TENSOR, L.fg_uniform_logit(x, chi, par["dmu0_bar"], g, k), par["f_star"])
    # the same expression as ln J0 in solve_uniform, so that J/J0 = 1 exactly at t = 0;
    # the overflow event keeps every ratio finite, errstate only keeps a miss from warning
    # (_checked then refuses it)
    with np.errstate(over="ignore"):
        J_over_J0 = np.exp(lnjg + ln_je - x.lnphi - par["ln_J0"])
        Jg, Je = np.exp(lnjg), np.exp(ln_je)
    return UniformResult(
        t=t,
        J_over_J0=J_over_J0,
        Js_mean=1.0 / x.phi,
        Jg_mean=Jg,
        Je=Je,
        phi=x.phi,
        pressure=np.array([rows[ti][2] for ti in t], dtype=float),
        growth_rate_mean=rate,
        events=events,
        homeostatic=_homeostatic(par, shell),
        parameters=par,
        stats=stats,
        complete=complete,
        message=message,
    )


def _checked(res: UniformResult) -> UniformResult:
    """``res`` if every series is finite; else a ConvergenceError with the finite rows."""
    finite = np.ones(res.t.size, dtype=bool)
    for key in res.SERIES:
        finite &= np.isfinite(getattr(res, key))
    if finite.all():
        return res
    i = int(np.argmin(finite))
    bad = [key for key in res.SERIES if not np.isfinite(getattr(res, key)[i])]
    msg = f"{', '.join(bad)} not finite at t = {res.t[i]:.6g}; the run stops there"
    t_bad = float(res.t[i])
    keep = np.arange(res.t.size) < i
    for key in ("t", *res.SERIES):
        setattr(res, key, getattr(res, key)[keep])
    res.complete, res.message = False, msg
    raise ConvergenceError(msg, time=t_bad, partial=res)


def _homeostatic(par: dict[str, float], shell) -> dict[str, float | None]:
    """Analytic homeostatic state: ``P_b = P_h`` (eq:Th_sol) and, against a shell that does
    not burst, the volume at which the shell pressure reaches ``P_h`` (section 5.2.1)."""
    out: dict[str, float | None] = dict(
        P_homeostatic=par["P_homeostatic"], phi_crit=par["phi_crit"], J_over_J0=None
    )
    if shell is not None and shell.Gc_over_G > 0 and shell.burst_time is None:
        lam = confinement.stretch_at_pressure(
            par["P_homeostatic"] / shell.Gc_over_G, shell.B_over_A, shell.n
        )
        out["J_over_J0"] = None if lam is None else lam**3 * shell.Jc_over_J0
    return out


class UniformModel:
    """The uniform model as a plug-in (see :mod:`swellgrow.models.registry`)."""

    name = "uniform"
    has_profiles = False
    supports_checkpoint = False
    reports_progress = False
    resolves_diffusion = MODEL_RULES["uniform"].resolves_diffusion
    uses_mesh = False
    scenario_keys: frozenset[str] = MODEL_RULES["uniform"].optional_keys
    event_names = ("contact_time", "burst_time", "arrest_time")
    default_fit_rtol: float | None = None
    fit_atol_follows_rtol = False
    series_columns = SERIES_COLUMNS
    profile_columns: dict[str, str] = {}
    optional_series_columns: dict[str, str] = {}
    field_output = False
    result_type = UniformResult

    def solve(
        self, scenario: Scenario, progress: Callable[[float], None] | None = None, **options: Any
    ) -> UniformResult:
        """:func:`solve_uniform`; it takes no ``progress`` calls and no options (it is fast)."""
        if options:
            raise ParameterError(
                f"{', '.join(sorted(options))}: not available for the uniform model (it is fast)"
            )
        return solve_uniform(scenario)
