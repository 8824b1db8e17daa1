"""Spherically symmetric swelling-growth with diffusion-consumption (section 5.3).

The body is a sphere of dry reference radius ``R0`` (the length scale, so
``0 <= R <= 1``) in a bath at the reference chemical potential, under a uniform
pressure on its surface: free, constant, a history, a fraction of the homeostatic
pressure ``P_h`` of the fast-diffusion incompressible limit (section 5.5) or a
confining Mooney-Rivlin shell with contact and burst (eq:Tb_shell,
eq:lama_confine).  Time is in units of ``tau_g``.

The discretisation is :mod:`swellgrow.numerics.spherical_fv` (finite volumes on a
mesh graded towards the surface, mixed form for near incompressibility) and the
time integration :class:`swellgrow.numerics.bdf.BDF` (implicit, adaptive,
error-controlled, exact Jacobians).  The equilibrated diffusion-consumption
equation (eq:reacdiff_spherical) is the default; ``transient = true`` keeps the
time derivative of eq:reacdiff_dimlss.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swellgrow.errors import (
    ConvergenceError,
    ParameterError,
    RunInterrupted,
)
from swellgrow.models.material_groups import growth_groups
from swellgrow.numerics import spherical_fv as fv
from swellgrow.numerics.bdf import BDF, BDFOptions
from swellgrow.numerics.mesh import RadialMesh
from swellgrow.physics import confinement
from swellgrow.physics import limits as L
from swellgrow.physics.mixing import mu_mix_bar
from swellgrow.scenario.schema import Scenario

#: Default local error tolerances of the spherical model.  The differential unknowns
#: are logarithms (``ln lambda^g``, and ``ln Js`` for transient diffusion), whose
#: absolute error is the relative error of the stretches: ``ATOL`` is the main control.
RTOL, ATOL = 1e-6, 1e-5
#: Highest BDF order (variable order 1 -> 3 after each start; see numerics.bdf).
ORDER = 3

PROFILE_FIELDS = ("Jg", "Js", "Je", "T_r", "T_theta", "anisotropy", "mu", "Gamma", "r")
#: The scalars recorded at each output time (with the profiles, all a result needs).
ROW_SCALARS = ("J_bar", "Js_bar", "Jg_bar", "pressure", "mass_balance")

#: Most checkpoints one run may write: each rewrites the result files, so more would
#: spend the run writing files instead of integrating.
MAX_CHECKPOINTS = 1000


@dataclass
class SphericalResult:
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

    SERIES = (
        "J_bar",
        "J_over_J0",
        "Js_mean",
        "Jg_mean",
        "pressure",
        "growth_rate_mean",
        "mass_balance",
    )

    def to_dict(self, profiles: bool = True) -> dict[str, Any]:
        out: dict[str, Any] = {"model": "spherical", "t": self.t.tolist()}
        for key in self.SERIES:
            out[key] = getattr(self, key).tolist()
        if profiles:
            out["R"] = self.R.tolist()
            out["profiles"] = {k: v.tolist() for k, v in self.profiles.items()}
        out.update(
            parameters=self.parameters,
            stats=self.stats,
            events=self.events,
            complete=self.complete,
            message=self.message,
        )
        return out


class _Pressure:
    """``P_b/G`` as a function of time and ``Jbar`` (complex-safe in ``Jbar``)."""

    def __init__(self, kind: str, value: float = 0.0, history=None, shell=None, Jc: float = 1.0):
        self.kind, self.value, self.history, self.shell, self.Jc = kind, value, history, shell, Jc
        self.burst = False

    def __call__(self, t: float, jbar):
        if self.kind == "constant":
            return self.value + 0.0 * jbar
        if self.kind == "history":
            ts, ps = self.history
            return float(np.interp(t, ts, ps)) + 0.0 * jbar
        if self.burst:
            return 0.0 * jbar
        s = self.shell
        return confinement.confinement_pressure(jbar / self.Jc, s.Gc_over_G, s.B_over_A, s.n)


def _parameters(scn: Scenario) -> tuple[fv.SphericalParameters, dict[str, Any]]:
    m = scn.material
    g, k, chi = m.G_over_mustar, m.K_over_G, m.chi
    groups = growth_groups(m)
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
    )
    derived = dict(
        groups,
        tau_g_over_tau_d=ratio,
        alpha=m.alpha,
        mobility=m.mobility,
        transient=scn.diffusion.transient,
        phi_free=L.phi_free(chi, g),
        P_homeostatic=L.p_homeostatic(chi, dmu0, g),
        P_homeostatic_definition="fast-diffusion limit, perfectly incompressible (sec. 5.5)",
        n_cells=scn.mesh.n_cells,
        grading=scn.mesh.grading,
    )
    return p, derived


@dataclass(frozen=True)
class _Row:
    """What was recorded at one output time: ``ROW_SCALARS`` and ``PROFILE_FIELDS`` rows."""

    t: float
    scalars: np.ndarray  # (len(ROW_SCALARS),)
    profiles: np.ndarray  # (len(PROFILE_FIELDS), n_cells)


def checkpoint_times(checkpoint_every: float | None, t_end: float) -> tuple[float, ...]:
    """The checkpoint times of a run to ``t_end`` (units of ``tau_g``): ``every, 2 every, ...``.

    Empty for ``None`` and for an interval not shorter than the run (no checkpoint is
    written: the result's ``stats["checkpoints"]`` is then 0).

    Raises
    ------
    ParameterError
        For a non-finite or non-positive interval, or one so short that the run would
        write more than ``MAX_CHECKPOINTS`` checkpoints.
    """
    if checkpoint_every is None:
        return ()
    real = isinstance(checkpoint_every, numbers.Real) and not isinstance(checkpoint_every, bool)
    every = float(checkpoint_every) if real else math.nan
    if not (math.isfinite(every) and every > 0):
        raise ParameterError(
            "checkpoint_every: must be a finite positive time (units of tau_g), "
            f"got {checkpoint_every!r}"
        )
    smallest = t_end / MAX_CHECKPOINTS
    if every < smallest:
        raise ParameterError(
            f"checkpoint_every: {every:g} would write about {t_end / every:.3g} checkpoints "
            f"before t_end = {t_end:g} tau_g; at most {MAX_CHECKPOINTS} are allowed (each "
            f"rewrites the result files, so more would spend the run writing): the smallest "
            f"interval for this t_end is {smallest:.6g} tau_g"
        )
    return tuple(float(t) for t in np.arange(every, t_end, every) if 0.0 < t < t_end)


def consistent_state(
    model: fv.SphericalFV,
    bdf: BDF,
    x_guess: np.ndarray,
    t: float,
    fixed: np.ndarray,
    depth: int = 0,
    *,
    reuse_jacobian: bool = False,
    hold_swelling: bool = False,
) -> np.ndarray:
    """Solve the algebraic equations at time ``t`` with the growth state ``fixed`` held.

    If Newton fails from ``x_guess``, the consumption is switched on gradually
    (continuation in ``tau_d/tau_g`` from the uniform fast-diffusion state).
    ``reuse_jacobian`` keeps the solver's last factorisation as a start (for many
    nearby solves, as in the benchmark of the paper's explicit scheme).
    ``hold_swelling`` also keeps ``ln Js`` (a differential state of the transient
    diffusion equation, continuous in time) and solves mechanics alone.
    """
    ia, ib = slice(fv.A, None, fv.NVAR), slice(fv.B, None, fv.NVAR)
    i_s, i_q = slice(fv.S, None, fv.NVAR), slice(fv.Q, None, fv.NVAR)

    def fun(x):
        out = model.residual(t, x, np.zeros_like(x))
        out[..., ia] = x[..., ia] - fixed[ia]
        out[..., ib] = x[..., ib] - fixed[ib]
        if hold_swelling:
            out[..., i_q] = x[..., i_s] - fixed[i_s]
        return out

    if not reuse_jacobian:
        bdf.invalidate()
    try:
        return bdf.solve_newton(fun, x_guess, t)
    except ConvergenceError:
        eps = model.p.eps
        if depth >= 12 or eps == 0.0:
            raise
    model.p = dataclasses.replace(model.p, eps=0.5 * eps)
    try:
        x_half = consistent_state(
            model, bdf, x_guess, t, fixed, depth + 1, hold_swelling=hold_swelling
        )
    finally:
        model.p = dataclasses.replace(model.p, eps=eps)
    bdf.invalidate()
    return bdf.solve_newton(fun, x_half, t)


def solve_spherical(
    scn: Scenario,
    progress: Callable[[float], None] | None = None,
    *,
    checkpoint_every: float | None = None,
    on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
    resume: dict[str, Any] | None = None,
) -> SphericalResult:
    """Run a ``model = "spherical"`` scenario.

    ``checkpoint_every`` (units of ``tau_g``) makes the integrator stop at those
    times (:func:`checkpoint_times`) and hand ``on_checkpoint`` a snapshot: ``state``
    (plain arrays and numbers: the integrator's history, the states and the rows
    recorded at the output times so far) and ``partial`` (the result so far).  Passing
    a ``state`` as ``resume`` continues the run and gives, bit for bit, the result of a
    run that was never stopped (with the same checkpoint times): the rows before the
    checkpoint are restored as recorded, not recomputed.  With ``checkpoint_every``
    the result's ``stats["checkpoints"]`` is the number of checkpoint times (0 when
    the interval is not shorter than ``t_end``).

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
    if scn.model != "spherical":
        raise ParameterError(f"model: solve_spherical needs model = 'spherical', got {scn.model!r}")
    p, derived = _parameters(scn)
    mesh = RadialMesh.graded(scn.mesh.n_cells, scn.mesh.grading)
    ld = scn.loading
    if ld.shell is not None:
        pressure = _Pressure("shell", shell=ld.shell)
    elif ld.pressure_history is not None:
        ts, ps = zip(*ld.pressure_history, strict=True)
        pressure = _Pressure("history", history=(np.array(ts), np.array(ps)))
    else:
        value = (
            ld.pressure_over_Ph * derived["P_homeostatic"]
            if ld.pressure_over_Ph is not None
            else (ld.pressure_over_G or 0.0)
        )
        pressure = _Pressure("constant", value=value)
    model = fv.SphericalFV(p, mesh, pressure)
    opt = BDFOptions(
        order=scn.solver.order or ORDER,
        rtol=scn.solver.rtol or RTOL,
        atol=scn.solver.atol or ATOL,
        fixed_step=scn.solver.fixed_step,
    )
    # equilibrated diffusion: xdot enters the growth rows only, with coefficient one
    bdf = BDF(
        model.residual,
        model.n,
        model.differential,
        fv.LOWER,
        fv.UPPER,
        opt,
        batched=True,
        constant_mass=not p.transient,
    )
    # what a checkpoint must share with the run that resumes it (see _check_resume)
    numerics = dict(
        n_cells=mesh.n_cells,
        grading=float(scn.mesh.grading),
        order=opt.order,
        rtol=opt.rtol,
        atol=opt.atol,
        fixed_step=opt.fixed_step,
    )
    t_out = np.asarray(scn.time.output, dtype=float)
    checkpoints = checkpoint_times(checkpoint_every, scn.time.t_end)
    # planned checkpoints, reported in the result's stats (0 when the interval is not
    # shorter than the run: the caller can warn that nothing will be saved)
    n_checkpoints = None if checkpoint_every is None else len(checkpoints)
    # what was recorded at each output time, exactly as the result reports it: a resumed
    # run restores these rows verbatim instead of recomputing them (the loading's state,
    # e.g. the shell's contact volume or its burst, is that of the checkpoint, not of the
    # output time)
    rows: list[_Row] = []
    saved: list[tuple[float, np.ndarray]] = []
    last: dict[str, np.ndarray | None] = {"x": None}

    def record(t: float, x: np.ndarray) -> None:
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
        rows.append(_Row(t, scalars, profiles.reshape(len(PROFILE_FIELDS), mesh.n_cells)))
        saved.append((t, x.copy()))
        last["x"] = x

    burst = ld.shell.burst_time if ld.shell is not None else None
    if burst is not None and burst <= 0:
        pressure.burst = True  # the shell is gone before anything happens
    if resume is None:
        try:
            x0 = _initial_state(model, bdf, scn, pressure, p)
        except ConvergenceError as exc:
            # nothing computed, but the caller can still write the scenario and the reason
            partial = _assemble(
                rows,
                mesh,
                dict(derived, J0=None),
                bdf,
                {"burst_time": burst, "contact_time": None},
                complete=False,
                message=str(exc),
                last_state=None,
                checkpoints=n_checkpoints,
            )
            raise ConvergenceError(
                str(exc), time=exc.time, residual=exc.residual, partial=partial
            ) from exc
        J0 = float(model.fields(0.0, x0)["J_bar"])
    else:
        _check_resume(resume, model.n, numerics, t_out, scn.time.t_end)
        x0 = np.array(resume["hist_x"][-1], dtype=float)
        J0 = float(resume["J0"])
        pressure.burst = bool(resume["burst"])
        contact_resumed = resume.get("contact_time")
        series, profiles = np.asarray(resume["out_series"]), np.asarray(resume["out_profiles"])
        for i, (t, x) in enumerate(zip(resume["out_t"], resume["out_x"], strict=True)):
            rows.append(_Row(float(t), series[i].copy(), profiles[i].copy()))
            saved.append((float(t), np.array(x, dtype=float)))
            last["x"] = saved[-1][1]
    if ld.shell is not None:
        pressure.Jc = ld.shell.Jc_over_J0 * J0
    derived["J0"] = J0

    def on_restart(t: float, x: np.ndarray) -> np.ndarray:
        # the shell bursts: mechanics re-equilibrates at once; so does the swelling
        # unless the diffusion is transient (then Js is continuous in time)
        pressure.burst = True
        return consistent_state(model, bdf, x, t, x, hold_swelling=p.transient)

    restarts: tuple[float, ...] = ()
    if burst is not None and 0 < burst < scn.time.t_end:
        restarts = (burst,)
    events: dict[str, float | None] = {"burst_time": burst, "contact_time": None}
    prev = {"t": 0.0, "J": J0}

    def on_step(t: float, x: np.ndarray) -> None:
        # contact with the shell (eq:lama_confine): located by linear interpolation of
        # Jbar between accepted steps; the integrator's error control handles the kink
        if ld.shell is None or events["contact_time"] is not None:
            return
        jbar = float(x[fv.R - fv.NVAR] ** 3)
        if jbar >= pressure.Jc and not pressure.burst:
            j0, t0 = prev["J"], prev["t"]
            frac = (pressure.Jc - j0) / (jbar - j0) if jbar > j0 else 1.0
            events["contact_time"] = t0 + min(max(frac, 0.0), 1.0) * (t - t0)
        prev.update(t=t, J=jbar)

    if ld.shell is not None and ld.shell.Jc_over_J0 == 1.0:
        events["contact_time"] = 0.0
    if resume is not None:
        events["contact_time"] = contact_resumed
        prev.update(t=float(resume["hist_t"][-1]), J=float(x0[fv.R - fv.NVAR] ** 3))

    def checkpoint(state: dict[str, Any]) -> None:
        if on_checkpoint is None:
            return
        state = dict(
            state,
            numerics=dict(numerics),  # the caller may keep or edit it
            contact_time=events["contact_time"],
            J0=J0,
            burst=pressure.burst,
            out_t=[t for t, _ in saved],
            out_x=np.array([x for _, x in saved]).reshape(len(saved), model.n),
            out_fields=dict(series=list(ROW_SCALARS), profiles=list(PROFILE_FIELDS)),
            out_series=np.array([r.scalars for r in rows]).reshape(len(rows), len(ROW_SCALARS)),
            out_profiles=np.array([r.profiles for r in rows]).reshape(
                len(rows), len(PROFILE_FIELDS), mesh.n_cells
            ),
        )
        partial = _assemble(
            rows,
            mesh,
            derived,
            bdf,
            events,
            complete=False,
            message=f"checkpoint at t = {state['hist_t'][-1]:.6g} tau_g",
            last_state=state["hist_x"][-1],
            checkpoints=n_checkpoints,
        )
        on_checkpoint(dict(state=state, partial=partial))

    try:
        bdf.integrate(
            0.0,
            x0,
            scn.time.t_end,
            t_out,
            restarts=restarts,
            on_restart=on_restart,
            record=record,
            progress=progress,
            on_step=on_step,
            checkpoints=checkpoints,
            on_checkpoint=checkpoint,
            resume=resume,
        )
    except ConvergenceError as exc:
        msg = (
            f"spherical model failed at t = {exc.time:.6g} tau_g: {exc}. Hints: a finer mesh "
            "([mesh] n_cells), tighter or looser [solver] rtol, or parameters outside the "
            "validated range"
        )
        partial = _assemble(
            rows,
            mesh,
            derived,
            bdf,
            events,
            complete=False,
            message=msg,
            last_state=last["x"],
            checkpoints=n_checkpoints,
        )
        raise ConvergenceError(msg, time=exc.time, residual=exc.residual, partial=partial) from exc
    except KeyboardInterrupt:
        t_last = rows[-1].t if rows else 0.0
        msg = f"interrupted after the output at t = {t_last:.6g} tau_g"
        partial = _assemble(
            rows,
            mesh,
            derived,
            bdf,
            events,
            complete=False,
            message=msg,
            last_state=last["x"],
            checkpoints=n_checkpoints,
        )
        raise RunInterrupted(msg, time=t_last, partial=partial) from None
    return _assemble(
        rows,
        mesh,
        derived,
        bdf,
        events,
        complete=True,
        message="",
        last_state=last["x"],
        checkpoints=n_checkpoints,
    )


def _check_resume(
    resume: dict[str, Any],
    n: int,
    numerics: dict[str, Any],
    t_out: np.ndarray,
    t_end: float,
) -> None:
    """Refuse a checkpoint that would not continue this very run.

    One written with another mesh or other solver settings would give a result that
    is neither the uninterrupted one nor says so.  Defaults count too (they may change
    between versions), so the settings in effect are compared, not the scenario text.
    The recorded outputs must be exactly this scenario's output times up to the
    checkpoint, in the layout this version records.
    """
    width = np.shape(resume["hist_x"])[-1]
    if width != n:
        raise ParameterError(
            f"resume: the checkpoint has {width} unknowns, this scenario {n} "
            f"({n // fv.NVAR} cells): it was written with another mesh"
        )
    # a state without numerics continues with the scenario's settings: a caller's
    # deliberate choice (e.g. fixed steps from an accurate history); the checkpoint
    # files always record them (swellgrow.io.checkpoint refuses one that does not)
    saved = resume.get("numerics")
    if saved is not None and not isinstance(saved, dict):
        raise ParameterError(f"resume: the checkpoint's numerics are not a dict: {saved!r}")
    diff = [
        f"{key} {saved.get(key)!r} -> {value!r}"
        for key, value in numerics.items()
        if saved is not None and saved.get(key) != value
    ]
    if diff:
        raise ParameterError(
            "resume: the checkpoint was written with other numerics (" + ", ".join(diff) + "); "
            "set them in the scenario's [mesh] and [solver] to continue it"
        )
    hist_t = np.asarray(resume["hist_t"], dtype=float)
    t_ck = float(hist_t[-1]) if hist_t.ndim == 1 and hist_t.size else math.nan
    if not 0.0 < t_ck < t_end:
        raise ParameterError(
            f"resume: the checkpoint time {t_ck!r} is not inside this run (0, {t_end:g})"
        )
    expected = sorted({float(t) for t in t_out if 0.0 <= t <= t_ck})
    out_t = [float(t) for t in resume["out_t"]]
    if out_t != expected:
        raise ParameterError(
            f"resume: the checkpoint at t = {t_ck:.6g} holds outputs at {out_t}, this "
            f"scenario has {expected} up to then"
        )
    layout = dict(series=list(ROW_SCALARS), profiles=list(PROFILE_FIELDS))
    if resume.get("out_fields") != layout:
        raise ParameterError(
            f"resume: the checkpoint records the fields {resume.get('out_fields')!r}, "
            f"this version {layout!r}"
        )
    n_cells = n // fv.NVAR
    shapes = {
        "out_x": (len(out_t), n),
        "out_series": (len(out_t), len(ROW_SCALARS)),
        "out_profiles": (len(out_t), len(PROFILE_FIELDS), n_cells),
    }
    for key, shape in shapes.items():
        got = np.shape(resume[key])
        if got != shape:
            raise ParameterError(f"resume: the checkpoint's {key} has shape {got}, not {shape}")


def uniform_guess(model: fv.SphericalFV, p: fv.SphericalParameters, pb: float = 0.0) -> np.ndarray:
    """The uniform incompressible equilibrium at pressure ``pb`` with ``Fg = I``.

    ``phi_eq(pb)`` (eq:eqb_sol_incomp) and the volumetric stress ``q`` that puts
    ``mu = 0`` there; a starting point for :func:`consistent_state`.
    """
    phi0 = L.phi_eq(pb, p.chi, p.g)
    return model.uniform_state(1.0 / phi0, float(mu_mix_bar(phi0, p.chi)) / (p.g * phi0))


def _initial_state(model, bdf, scn, pressure, p) -> np.ndarray:
    """Consistent state at t = 0: Fg = I, diffusion equilibrated (or at the initial mu).

    The initial conditions eq:initialconds with ``F^g_0 = I``.
    """
    p0 = float(np.real(pressure(0.0, 1.0))) if pressure.kind != "shell" else 0.0
    guess = uniform_guess(model, p, p0)
    try:
        if p.transient:
            model.mu_init = scn.diffusion.initial_mu_bar
            model.initialising = True
        # a shell does not load the body at t = 0 (J_c >= J0): keep it out of reach
        pressure.Jc = math.inf
        return consistent_state(model, bdf, guess, 0.0, np.zeros(model.n))
    except ConvergenceError as exc:
        raise ConvergenceError(
            f"spherical model: no consistent initial state ({exc})",
            time=0.0,
            residual=exc.residual,
        ) from exc
    finally:
        model.initialising = False


def _assemble(
    rows: list[_Row],
    mesh: RadialMesh,
    derived: dict[str, Any],
    bdf: BDF,
    events: dict[str, float | None],
    *,
    complete: bool,
    message: str,
    last_state: np.ndarray | None,
    checkpoints: int | None = None,
) -> SphericalResult:
    """The result from the recorded rows (any number, zero included).

    The growth rate of the total grown volume is ``sum 3 V Jg Gamma / Jg_bar``
    (eq:spatialaverage of ``Jg Gamma``).  ``checkpoints``: how many checkpoint times
    the run has (reported in ``stats``; ``None`` when it was not checkpointed).
    """
    n, nc = len(rows), mesh.n_cells
    t = np.array([r.t for r in rows], dtype=float)
    scalars = np.array([r.scalars for r in rows], dtype=float).reshape(n, len(ROW_SCALARS))
    prof = np.array([r.profiles for r in rows], dtype=float).reshape(n, len(PROFILE_FIELDS), nc)

    def series(key: str) -> np.ndarray:
        return scalars[:, ROW_SCALARS.index(key)].copy()

    jbar = series("J_bar")
    jg_bar = series("Jg_bar")
    profiles = {k: prof[:, i, :].copy() for i, k in enumerate(PROFILE_FIELDS)}
    growth = np.array(
        [
            float(np.sum(3 * mesh.volume * profiles["Jg"][i] * profiles["Gamma"][i]) / jg_bar[i])
            for i in range(n)
        ],
        dtype=float,
    )
    stats = dict(bdf.stats.as_dict(), n_cells=nc, unknowns=fv.NVAR * nc)
    if checkpoints is not None:
        stats["checkpoints"] = checkpoints
    J0 = derived.get("J0")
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
        parameters=derived,
        stats=stats,
        events=events,
        complete=complete,
        message=message,
        last_state=last_state,
    )
