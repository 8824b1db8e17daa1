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
by a bracketed root solve in the logit of ``phi``, so the constraint holds to
round-off.  The integration is split at contact and at the burst, where the
right-hand side is not smooth, so the error control is not spoiled by a kink.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from swellgrow.errors import ConvergenceError, ParameterError, RunInterrupted
from swellgrow.models.material_groups import growth_groups
from swellgrow.numerics import ode
from swellgrow.physics import confinement
from swellgrow.physics import limits as L
from swellgrow.scenario.schema import Scenario

#: Growth counts as arrested once ``Gamma_bar`` falls to this value.
ARREST_RATE = 1e-6
#: Default tolerances of the time integration of ``ln Jg``.
RTOL, ATOL = 1e-10, 1e-12


@dataclass
class UniformResult:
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

    SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "Je", "phi", "pressure", "growth_rate_mean")

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"model": "uniform", "t": self.t.tolist()}
        for key in self.SERIES:
            out[key] = getattr(self, key).tolist()
        out.update(
            events=self.events,
            homeostatic=self.homeostatic,
            parameters=self.parameters,
            stats=self.stats,
            complete=self.complete,
            message=self.message,
        )
        return out


class _Loading:
    """Pressure ``P_b/G`` as a function of the body volume ratio ``J`` (all of them)."""

    def __init__(self, pressure: float = 0.0, shell=None, Jc: float = 1.0) -> None:
        self.constant = pressure
        self.shell = shell
        self.Jc = Jc

    def pressure(self, J: np.ndarray) -> np.ndarray:
        if self.shell is None:
            return np.full_like(J, self.constant)
        s = self.shell
        return confinement.confinement_pressure(J / self.Jc, s.Gc_over_G, s.B_over_A, s.n)


#: Convergence of the swelling root in logit ``s``, as for Brent's method.
XTOL, RTOL_ROOT = 1e-15, 4 * np.finfo(float).eps
SECANT_STEPS = 8
SECANT_XTOL = 1e-14  # relative, in 1 + |s|: near the noise floor of the residual


class _Equilibrium:
    """Equilibrium swelling (logit ``s``) at a growth state ``ln Jg`` under a loading."""

    def __init__(self, chi: float, g: float, k: float) -> None:
        self.chi, self.g, self.k = chi, g, k
        self.solves = 0
        self.residual_evaluations = 0
        self._slope: float | None = None  # d residual / d s at the last root found

    def _state(self, s: np.ndarray, ln_jg: float):
        """``(x, ln Je, J)`` at logit ``s``: the pieces both the volume and the residual need."""
        x = L.LogitState.at(s)
        ln_je = L.ln_je_logit(x, self.chi, self.g, self.k)
        return x, ln_je, np.exp(ln_jg + ln_je - x.lnphi)

    def volume(self, s: np.ndarray, ln_jg: float) -> np.ndarray:
        return self._state(s, ln_jg)[2]

    def residual(self, s, ln_jg: float, loading: _Loading) -> np.ndarray:
        x, ln_je, J = self._state(np.asarray(s, dtype=float), ln_jg)
        pb = loading.pressure(J)
        return L.equilibrium_residual_logit(x, pb, self.chi, self.g, self.k, ln_je=ln_je)

    def solve(self, ln_jg: float, loading: _Loading, guess: float | None) -> float:
        """Logit of the stable equilibrium; local bracketing from ``guess`` when given."""
        self.solves += 1

        def h(s: float) -> float:
            self.residual_evaluations += 1
            return float(self.residual(np.array([s]), ln_jg, loading)[0])

        if guess is None or not math.isfinite(guess):
            s = L.largest_root_logit(lambda s: self.residual(s, ln_jg, loading), 40.0)
            if s is None:
                raise ConvergenceError(f"no swelling equilibrium at ln Jg = {ln_jg:.6g}")
            self._remember_slope(h, s)
            return s
        h0 = h(guess)
        if h0 == 0.0:
            return guess
        root = self._secant(h, guess, h0)
        if root is not None:
            return root
        # the residual decreases through the stable root: move up if positive, down if not
        direction = 1.0 if h0 > 0 else -1.0
        step, a = 1e-3, guess
        for _ in range(80):
            b = guess + direction * step
            hb = h(b)
            if (hb < 0) == (h0 > 0) or hb == 0.0:
                lo, hi = (a, b) if a < b else (b, a)
                root = float(brentq(h, lo, hi, xtol=XTOL, rtol=RTOL_ROOT))
                self._remember_slope(h, root)
                return root
            a, step = b, step * 2.0
        raise ConvergenceError(f"equilibrium swelling not bracketed at ln Jg = {ln_jg:.6g}")

    def _remember_slope(self, h, root: float) -> None:
        """Slope at a root found by bracketing, for the next solve's secant steps."""
        d = 1e-7 * (1.0 + abs(root))
        self._slope = (h(root + d) - h(root - d)) / (2.0 * d)

    def _secant(self, h, s0: float, h0: float) -> float | None:
        """The root near ``s0`` by secant steps from the last root's slope, or ``None``.

        Successive solves (the stages of one time step) move the root very little, so
        two or three secant steps replace a bracketing search and ~10 Brent steps.
        ``None`` (the caller brackets instead) as soon as a step does not halve the
        residual or the slope turns non-negative: only the stable root, where the
        residual decreases, is accepted.
        """
        slope = self._slope
        for _ in range(SECANT_STEPS):
            if slope is None or not slope < 0.0:
                return None
            s1 = s0 - h0 / slope
            if abs(s1 - s0) <= SECANT_XTOL * (1.0 + abs(s1)):
                # superlinear convergence: the error is far below this last step
                self._slope = slope
                return s1
            h1 = h(s1)
            if h1 == 0.0:
                self._slope = slope
                return s1
            if not math.isfinite(h1) or abs(h1) > 0.5 * abs(h0):
                return None
            slope = (h1 - h0) / (s1 - s0)
            s0, h0 = s1, h1
        return None


def _derived(scn: Scenario) -> dict[str, float]:
    m = scn.material
    if m.alpha != 1.0:
        raise ParameterError(
            "material.alpha: the uniform model implements isochoric conversion (alpha = 1) only"
        )
    par = growth_groups(m)
    chi, g, k, dmu0 = par["chi"], par["G_over_mustar"], par["K_over_G"], par["dmu0_bar"]
    return dict(
        par,
        phi_free=L.phi_free(chi, g, k),
        phi_crit=L.phi_crit(chi, dmu0, g, k),
        P_homeostatic=L.p_homeostatic(chi, dmu0, g, k),
        P_homeostatic_definition="uniform body with this K/G (eq:Th_sol)",
    )


def solve_uniform(scn: Scenario) -> UniformResult:
    """Integrate uniform swelling-growth for a ``model = "uniform"`` scenario.

    Raises
    ------
    GrowthInfeasibleError
        For ``eta >= 1`` or arrested free growth.
    ConvergenceError
        If the integrator fails; ``partial`` holds the result up to the failure.
    """
    if scn.model != "uniform":
        raise ParameterError(f"model: solve_uniform needs model = 'uniform', got {scn.model!r}")
    par = _derived(scn)
    chi, g, k = par["chi"], par["G_over_mustar"], par["K_over_G"]
    dmu0, fstar = par["dmu0_bar"], par["f_star"]
    eq = _Equilibrium(chi, g, k)
    rtol = scn.solver.rtol if scn.solver.rtol is not None else RTOL
    atol = scn.solver.atol if scn.solver.atol is not None else ATOL
    shell = scn.loading.shell
    if scn.loading.pressure_over_Ph is not None:
        pressure = scn.loading.pressure_over_Ph * par["P_homeostatic"]
    else:
        pressure = scn.loading.pressure_over_G or 0.0
    # J0 = J(t = 0) of the equilibrated body; a shell does not load it yet (Jc >= J0)
    s0 = eq.solve(0.0, _Loading(pressure), None)
    J0 = float(eq.volume(np.array([s0]), 0.0)[0])
    loaded = _Loading(pressure, shell, Jc=shell.Jc_over_J0 * J0 if shell else 1.0)
    par.update(J0=J0, pressure_over_G=pressure)
    burst = shell.burst_time if shell is not None else None
    t_end = scn.time.t_end
    phases = [(0.0, t_end, loaded)]
    if burst is not None:
        phases = [(0.0, burst, loaded), (burst, t_end, _Loading(0.0))]

    t_out = np.asarray(scn.time.output, dtype=float)
    rows: dict[float, tuple[float, float, float]] = {}  # output time -> (ln Jg, logit phi, P_b/G)
    events_at: dict[str, float | None] = dict(contact_time=None, burst_time=burst, arrest_time=None)
    stats = dict(
        steps=0, rhs_evaluations=0, equilibrium_solves=0, equilibrium_residuals=0, segments=0
    )
    last = {"s": s0}

    def s_at(ln_jg: float, ld: _Loading) -> float:
        last["s"] = eq.solve(ln_jg, ld, last["s"])
        return last["s"]

    def gamma(s: float) -> float:
        fg = float(L.fg_uniform_logit(L.LogitState.at(np.array([s])), chi, dmu0, g, k)[0])
        return max(fg, 0.0) / fstar

    if gamma(s0) <= ARREST_RATE:  # e.g. a constant pressure above P_h: no growth at all
        events_at["arrest_time"] = 0.0
    if (
        shell is not None
        and shell.Gc_over_G > 0
        and loaded.Jc <= J0
        and (burst is None or burst > 0)
    ):
        events_at["contact_time"] = 0.0  # the shell touches the body from the start

    def result(msg: str, *, complete: bool = False) -> UniformResult:
        stats["equilibrium_solves"] = eq.solves
        stats["equilibrium_residuals"] = eq.residual_evaluations
        return _assemble(rows, par, events_at, stats, shell, complete=complete, message=msg)

    try:
        _integrate_phases(
            phases, t_out, rtol, atol, rows, events_at, stats, eq, gamma, s_at, J0, result
        )
    except KeyboardInterrupt:
        done = max(rows) if rows else 0.0
        msg = f"interrupted after the output at t = {done:.6g} tau_g"
        raise RunInterrupted(msg, time=done, partial=result(msg)) from None
    return result("", complete=True)


def _integrate_phases(
    phases, t_out, rtol, atol, rows, events_at, stats, eq, gamma, s_at, J0, partial
) -> None:
    """Integrate ``ln Jg`` through the loading phases, splitting at contact."""
    y = np.zeros(1)  # ln Jg(0) = 0: Fg = I at t = 0
    for t_a, t_b, ld in phases:
        t_start = t_a
        while True:
            stats["segments"] += 1

            def rhs(t, yy, ld=ld):
                return np.array([gamma(s_at(float(yy[0]), ld))])

            events: list[ode.Event] = []
            if ld.shell is not None and events_at["contact_time"] is None and ld.Jc > J0:

                def contact(t, yy, ld=ld):
                    ln_jg = float(yy[0])
                    return float(eq.volume(np.array([s_at(ln_jg, ld)]), ln_jg)[0]) / ld.Jc - 1.0

                events.append(ode.Event("contact_time", contact, terminal=True))
            if events_at["arrest_time"] is None:
                events.append(
                    ode.Event(
                        "arrest_time",
                        lambda t, yy, ld=ld: ARREST_RATE - gamma(s_at(float(yy[0]), ld)),
                    )
                )
            try:
                seg = ode.integrate(
                    rhs,
                    t_start,
                    y,
                    t_b,
                    rtol=rtol,
                    atol=atol,
                    t_out=t_out,
                    events=tuple(events),
                )
            except ConvergenceError as exc:
                msg = f"uniform model failed at t = {exc.time:g}: {exc}"
                raise ConvergenceError(msg, time=exc.time, partial=partial(msg)) from exc
            stats["steps"] += seg.steps
            stats["rhs_evaluations"] += seg.nfev
            for ti, yi in zip(seg.t, seg.y, strict=True):
                ln_jg = float(yi[0])
                s = s_at(ln_jg, ld)
                rows[ti] = (ln_jg, s, float(ld.pressure(eq.volume(np.array([s]), ln_jg))[0]))
            y = seg.y_final
            events_at.update(seg.event_times)
            if seg.event_time is None:
                break
            t_start = seg.event_time


def _assemble(rows, par, events, stats, shell, *, complete: bool, message: str) -> UniformResult:
    t = np.array(sorted(rows))
    lnjg = np.array([rows[ti][0] for ti in t])
    x = L.LogitState.at(np.array([rows[ti][1] for ti in t]))
    chi, g, k = par["chi"], par["G_over_mustar"], par["K_over_G"]
    ln_je = L.ln_je_logit(x, chi, g, k)
    rate = np.maximum(L.fg_uniform_logit(x, chi, par["dmu0_bar"], g, k), 0.0) / par["f_star"]
    # the same expression as J0 in solve_uniform, so that J/J0 = 1 exactly at t = 0
    J = np.exp(lnjg + ln_je - x.lnphi)
    return UniformResult(
        t=t,
        J_over_J0=J / par["J0"],
        Js_mean=1.0 / x.phi,
        Jg_mean=np.exp(lnjg),
        Je=np.exp(ln_je),
        phi=x.phi,
        pressure=np.array([rows[ti][2] for ti in t]),
        growth_rate_mean=rate,
        events=events,
        homeostatic=_homeostatic(par, shell),
        parameters=par,
        stats=stats,
        complete=complete,
        message=message,
    )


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
