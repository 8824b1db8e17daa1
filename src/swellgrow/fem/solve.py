"""Solve the swelling-growth problem on a mesh: adaptive BDF steps, SNES Newton, MUMPS.

:func:`solve_fem` is the one entry point.  Each time step solves the whole coupled
residual of :mod:`swellgrow.fem.forms` (equilibrium, volume constraint, chemical
potential, mass balance, growth) by Newton's method with its exact Jacobian
(``ufl.derivative``), PETSc SNES with a full step (``linesearch basic``: a feasibility
prototype found backtracking to stall where the full step converges quadratically)
and the direct solver MUMPS.

The problem's data are in :mod:`swellgrow.fem.problem` (:class:`FemProblem`,
:class:`FemOptions`, :class:`Wall`), its spaces, forms and Newton solves in
:mod:`swellgrow.fem.solver` (:class:`FemSolver`); both are re-exported here.

Time stepping: variable-step BDF1 then BDF2 on the differential unknowns (the growth
tensor, and the swelling for transient diffusion), by the controller the 1D models'
integrator uses (:mod:`swellgrow.numerics.step_control`): its difference quotient, its
polynomial predictor, Milne's error constant for the actual step ratios and its step
policy.  The error is measured in the weighted RMS norm ``atol + rtol |x|`` over all
ranks; a step is accepted when it is at most 1, and the next step size follows the
``0.9 err^(-1/(p+1))`` rule within the zero-stable ratio of BDF2 (2); a failed Newton
solve retries at a quarter of the step.  The first step, without history to estimate
its error, is ``dt_first``.

The initial state (eq:initialconds, ``F^g = I``) is the consistent state at ``t = 0``:
the equilibrated diffusion (or, transient, the given initial chemical potential)
under the load at ``t = 0``; Newton starts from the uniform free-swelling state and
the consumption and pressure are ramped (continuation) when it does not converge
directly.

Stability: after each accepted step the inertia of the frozen-growth tangent
(:mod:`swellgrow.fem.stability`); at a flip the onset is bisected and the run stops,
goes on along the symmetric branch, or (``after_instability = "branch"``) is switched
to the bifurcated branch and integrated again from the last stable state
(:mod:`swellgrow.fem.branch`).

Checkpoints: the stepper's whole state between two steps (:mod:`swellgrow.fem.resume`)
is handed to ``on_checkpoint`` after the first step past each multiple of
``checkpoint_every``; ``resume`` continues from such a state, bit for bit in serial.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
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
from mpi4py import MPI

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem import forms
from swellgrow.fem import resume as resume_state
from swellgrow.fem.branch import BranchSwitcher
from swellgrow.fem.forms import Medium
from swellgrow.fem.kinematics import Kinematics
from swellgrow.fem.problem import (
    AFTER_INSTABILITY,
    ELEMENT_PAIRS,
    FemOptions,
    FemProblem,
    Wall,
    element_pair,
    free_swelling_stretch,
)
from swellgrow.fem.solver import FemSolver
from swellgrow.numerics import step_control as steps
from swellgrow.physics.cavitation import ISOCHORIC_POSITIVITY_TENSION, tension_over_threshold

__all__ = [
    "AFTER_INSTABILITY",
    "ELEMENT_PAIRS",
    "SERIES",
    "FemOptions",
    "FemOutput",
    "FemProblem",
    "FemRun",
    "FemSolver",
    "Medium",
    "Wall",
    "element_pair",
    "free_swelling_stretch",
    "solve_fem",
]

#: The time series of a run, one value per output time (volume averages, eq:spatialaverage).
SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")


@dataclass
class FemOutput:
    """The state at one output time (given to ``on_output``; the call is collective)."""

    t: float
    row: dict[str, float]
    fields: dict[str, Any]
    body: Any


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


#: The highest BDF order of the finite elements' time stepping (the residual's rates
#: take the state and its last two: BDF2).
MAX_ORDER = 2


def solve_fem(
    problem: FemProblem,
    body: Any,
    loading: Any,
    *,
    t_end: float,
    output_times: Sequence[float],
    options: FemOptions | None = None,
    progress: Callable[[float], None] | None = None,
    on_output: Callable[[FemOutput], None] | None = None,
    checkpoint_every: float | None = None,
    on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
    resume: dict[str, Any] | None = None,
) -> FemRun:
    """Integrate a finite-element run from ``t = 0`` to ``t_end`` (units of ``tau_g``).

    Parameters
    ----------
    problem
        Material, diffusion and walls (:class:`FemProblem`).
    body
        The mesh (:class:`swellgrow.fem.meshes.BodyMesh`).
    loading
        ``pressure(t, J) -> P_b/G`` (:mod:`swellgrow.models.loading`); a confining
        shell (``loading.shell``) follows the body volume ratio ``J``.
    t_end, output_times
        End time and the times at which the series are recorded (``t = 0`` is always
        recorded first).
    options
        :class:`FemOptions`.
    progress, on_output
        Called with the time after each accepted step, and with a :class:`FemOutput`
        at each output time.
    checkpoint_every, on_checkpoint
        After the first accepted step at or past each multiple of ``checkpoint_every``,
        ``on_checkpoint(dict(state=..., partial=...))`` gets the stepper's state
        (:func:`swellgrow.fem.resume.capture`) and the run so far (on every rank).
    resume
        Such a ``state``: the run continues from it, bit for bit as if never stopped
        (same number of ranks; :func:`swellgrow.fem.resume.restore` refuses others).

    Returns
    -------
    FemRun

    Raises
    ------
    ConvergenceError
        When a step cannot be completed; ``partial`` holds the :class:`FemRun` so far.
    """
    options = options or FemOptions()
    if not (math.isfinite(t_end) and t_end > 0):
        raise ParameterError(f"t_end must be finite and > 0, got {t_end!r}")
    outs = sorted({float(t) for t in output_times if 0.0 < float(t) <= t_end} | {float(t_end)})
    if options.after_instability not in AFTER_INSTABILITY:
        raise ParameterError(
            f"after_instability must be one of {AFTER_INSTABILITY}, got "
            f"{options.after_instability!r}"
        )
    wall0 = _time.perf_counter()
    sol = FemSolver(problem, body, loading, options)
    try:
        return _march(
            sol,
            loading,
            options,
            t_end,
            outs,
            progress,
            on_output,
            wall0,
            (checkpoint_every, on_checkpoint),
            resume,
        )
    finally:
        sol.destroy()  # on every rank here, not whenever each rank's collector runs


def _march(
    sol: FemSolver,
    loading: Any,
    options: FemOptions,
    t_end: float,
    outs: list[float],
    progress: Callable[[float], None] | None,
    on_output: Callable[[FemOutput], None] | None,
    wall0: float,
    checkpointing: tuple[float | None, Callable[[dict[str, Any]], None] | None],
    resume: dict[str, Any] | None,
) -> FemRun:
    """:func:`solve_fem`'s time integration by ``sol``, from ``t = 0`` or from ``resume``."""
    checkpoint_every, on_checkpoint = checkpointing
    rec = _Records(sol, loading, on_output, wall0)
    switcher = None
    if options.check_stability and options.after_instability == "branch":
        switcher = BranchSwitcher(sol, options.branch_amplitude, rec.state, rec.events)
    settings = resume_state.numerics(sol, t_end, outs)
    checkpoints = resume_state.Checkpoints(checkpoint_every, on_checkpoint, sol, settings, SERIES)
    if resume is None:
        try:
            sol.initial_state()
        except ConvergenceError as exc:
            raise ConvergenceError(str(exc), time=0.0, partial=rec.run(False, str(exc))) from exc
        rec.state["J0"] = sol.averages()["J_bar"]
        if loading.shell is not None:
            loading.set_contact_volume(rec.state["J0"])
            sol.pressure.value = float(np.real(loading.pressure(0.0, rec.state["J0"])))
        rec.record(0.0)
        # the first step has no history to estimate its error: keep its BDF1 error
        # h^2/2 |x''| (|x''| ~ Gamma^2 ~ 1) near rtol/100
        h = min(options.dt_first, 0.1 * math.sqrt(options.rtol), outs[0])
        t, i_out, hist_t, hist_x = 0.0, 0, [0.0], [sol.w.x.array.copy()]
    else:
        on = resume_state.restore(sol, resume, settings, SERIES)
        _adopt(on, sol, loading, rows=rec.rows, times=rec.times, events=rec.events, notes=rec.state)
        t, h, i_out, hist_t, hist_x = on.t, on.h, on.i_out, on.hist_t, on.hist_x
        rec.wall0 -= rec.stats["wall_time"]  # the wall time of the run so far goes on
    checkpoints.start(t)
    stats = rec.stats
    burst_time = None if loading.shell is None else loading.shell.burst_time
    while i_out < len(outs):
        if stats["steps"] >= options.max_steps:
            msg = f"fem: {options.max_steps} steps reached at t = {t:.6g} before t_end"
            partial = rec.run(False, msg)
            raise ConvergenceError(partial.message, time=t, partial=partial)
        target = outs[i_out]
        if burst_time is not None and not loading.burst and t < burst_time < target:
            target = burst_time
        h = min(h, options.dt_max, target - t)
        h = steps.landing_time(t, h, target) - t
        order = steps.order_of(len(hist_t), MAX_ORDER)
        ok, err = _attempt(sol, t, hist_t, hist_x, h, order)
        if not (ok and err <= 1.0):  # a NaN error included
            if not ok:
                stats["newton_failures"] += 1
            else:
                stats["rejected"] += 1
            sol.w.x.array[:] = hist_x[-1]
            h *= steps.FAILURE_SHRINK if not ok else steps.rejected_factor(err, order)
            if h < steps.step_floor(t):
                msg = (
                    f"fem: the step size fell below {h:.3g} at t = {t:.6g} tau_g "
                    f"({'Newton did not converge' if not ok else 'local error too large'})"
                    + _stop_diagnosis(sol, rec.events)
                )
                partial = rec.run(False, msg)  # its message adds a passed instability's note
                raise ConvergenceError(partial.message, time=t, partial=partial)
            continue
        stats["steps"] += 1
        t = t + h
        hist_t.append(t)
        hist_x.append(sol.w.x.array.copy())
        if len(hist_t) > 3:
            hist_t.pop(0)
            hist_x.pop(0)
        if _shell_events(sol, loading, hist_t[-2], t, burst_time):
            hist_t, hist_x = [t], [sol.w.x.array.copy()]  # the load jumps: restart at BDF1
        h_next = h * steps.accepted_factor(err, order, steps.order_of(len(hist_t), MAX_ORDER))
        if options.check_stability and "unstable_note" not in rec.state:
            t_prev = hist_t[-2] if len(hist_t) > 1 else 0.0
            restart = _check_stability(sol, rec, switcher, hist_x, t, t_prev)
            if restart is not None:  # switched to a branch: BDF1 from its settled state
                t, h_next = restart
                hist_t, hist_x = [t], [sol.w.x.array.copy()]
        if progress is not None:
            progress(t)
        if abs(t - outs[i_out]) <= 1e-12 * max(1.0, t):
            rec.record(t)
            i_out += 1
        h = h_next
        here = (t, h, i_out, hist_t, hist_x, stats, rec.events, rec.state, rec.times, rec.rows)
        pressure = float(sol.pressure.value)
        on = resume_state.StepperState(*here, loading.state(), pressure)
        checkpoints.after_step(on, lambda message: rec.run(False, message))
    return rec.run(True, rec.state.get("unstable_note") or rec.state.get("branch_note", ""))


class _Records:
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
            self.on_output(FemOutput(t, dict(row), output_fields(sol), sol.body))


def _attempt(
    sol: FemSolver, t: float, hist_t: list[float], hist_x: list[np.ndarray], h: float, order: int
) -> tuple[bool, float]:
    """One BDF step from ``t`` of size ``h``: ``(Newton converged, error norm)``.

    The difference quotient, the predictor (the polynomial through the last
    ``order + 1`` states) and Milne's error constant ``C`` for the actual step ratios
    are :mod:`swellgrow.numerics.step_control`'s; the error is ``C |x - pred|`` in the
    weighted RMS norm of the differential unknowns over all ranks (``0`` without
    history).  ``sol.w`` holds the step's solution.
    """
    options = sol.options
    t_new = t + h
    _set_rates(sol, steps.difference_weights(hist_t, t_new, order), hist_x)
    weights = steps.predictor_weights(hist_t, t_new, order)
    pred = hist_x[-1].copy() if weights.size == 1 else weights[0] * hist_x[-weights.size]
    for i in range(1, weights.size):
        pred = pred + weights[i] * hist_x[-weights.size + i]
    sol.w.x.array[:] = pred
    ok = sol._solve_loaded(sol.step_problem, t_new)
    err = 0.0
    if ok and weights.size >= 2:
        const = steps.local_error_constant(hist_t, t_new, order)
        d = sol.diff_dofs
        x_new = sol.w.x.array
        scale = options.atol + options.rtol * np.abs(x_new[d])
        local = float(np.sum(((x_new[d] - pred[d]) * const / scale) ** 2))
        err = math.sqrt(sol.comm.allreduce(local, op=MPI.SUM) / max(sol.n_diff, 1))
    return ok, err


def _set_rates(sol: FemSolver, a: np.ndarray, hist_x: Sequence[np.ndarray]) -> None:
    """Set the residual's rates ``c0 x + c1 x_n + c2 x_{n-1}`` to the BDF weights ``a``.

    BDF1 has two weights (``c2 = 0``); ``hist_x`` are the accepted states, oldest first.
    """
    c = [*a, 0.0, 0.0][:3]
    for ci, val in zip(sol.c, c, strict=True):
        ci.value = val
    sol.w_n.x.array[:] = hist_x[-1]
    if a.size > 2:
        sol.w_nm1.x.array[:] = hist_x[-2]


def _shell_events(
    sol: FemSolver, loading: Any, t_lo: float, t: float, burst_time: float | None
) -> bool:
    """The loading's events in the step just accepted, ``t_lo`` to ``t``; ``True`` if it burst.

    The events of :meth:`~swellgrow.models.loading.Loading.pending_events` (a shell's
    contact ``J - Jc`` and its burst ``t - burst_time``, on which the stepper lands) are
    located by :func:`swellgrow.numerics.events.find_crossings` on ``J_bar`` linear in
    ``t`` over the step, and recorded on the loading.  The step's start is the state
    ``sol.w_n`` it was solved from; ``J_bar`` there is only evaluated when an event's
    value at ``t`` shows that it may have been crossed.
    """
    from swellgrow.numerics.events import crossed, find_crossings

    events = loading.pending_events()
    if not events:
        return False
    was_burst = loading.burst
    j_hi = sol.averages()["J_bar"]
    g_hi = [ev.fun(t, j_hi) for ev in events]
    # a pending event was below zero at the last step (else it would have been recorded):
    # only a value >= 0 now can be an upward crossing, the start's value is needed then
    if not any(ev.direction <= 0 or g >= 0.0 for ev, g in zip(events, g_hi, strict=True)):
        return False
    x_hi = sol.w.x.array.copy()
    sol.w.x.array[:] = sol.w_n.x.array
    j_lo = sol.averages()["J_bar"]
    sol.w.x.array[:] = x_hi
    g_lo = [ev.fun(t_lo, j_lo) for ev in events]
    if any(crossed(ev, lo, hi) for ev, lo, hi in zip(events, g_lo, g_hi, strict=True)):
        for crossing in find_crossings(events, t_lo, t, g_lo, g_hi):
            loading.record_event(crossing.name, crossing.t)
    return loading.burst and not was_burst


def _check_stability(
    sol: FemSolver,
    rec: _Records,
    switcher: BranchSwitcher | None,
    hist_x: list[np.ndarray],
    t: float,
    t_prev: float,
) -> tuple[float, float] | None:
    """Inertia of the tangent after a step; at a flip, stop, continue or switch.

    Returns the restart ``(t, h)`` of a branch switch (``sol.w`` its state), or ``None``.
    """
    from swellgrow.fem.stability import stability_check

    rec.stats["stability_checks"] += 1
    count = stability_check(sol, count_only=True).n_negative
    if not (switcher.flipped(count) if switcher else count > 0):
        return None
    x_end = sol.w.x.array.copy()
    x_lo = hist_x[-2].copy() if len(hist_x) > 1 else None
    if switcher is not None:
        onset = _locate_onset(sol, x_lo, t_prev, t, x_end, baseline=switcher.baseline)
        lo, hi, x_lo, x_hi = onset
        return switcher.switch(t=t, lo=lo, hi=hi, x_lo=x_lo, x_hi=x_hi, x_end=x_end,
                               lost=_lost)  # fmt: skip
    try:
        rep = stability_check(sol, n=1)
    except ConvergenceError:
        # SLEPc found no eigenpair: the inertia is the evidence, the mode unknown
        rep = stability_check(sol, count_only=True)
    prev, t_unstable, _, _ = _locate_onset(sol, x_lo, t_prev, t, x_end)
    sol.w.x.array[:] = x_end  # the step's own state is the one recorded
    events = rec.events
    events["instability_time"] = t_unstable
    events["stable_until"] = prev
    events["instability_mode"] = rep.mode_l  # Legendre degree (axisymmetric bodies)
    lost = _lost(rep, prev, t_unstable, t)
    if sol.options.after_instability == "continue":
        rec.state["unstable_note"] = (
            f"{lost}; the run went on along the symmetric branch (after_instability = "
            f"'continue'): its results after t = {prev:.6g} are on that branch, unstable"
        )
        return None
    if not rec.times or rec.times[-1] != t:
        rec.record(t)  # the first unstable state is kept, marked by the message
    msg = (
        f"{lost}; the results up to t = {t:.6g} are kept, the last one on the unstable "
        "symmetric branch"
    )
    raise ConvergenceError(msg, time=t, partial=rec.run(False, msg))


def _lost(rep: Any, prev: float, t_unstable: float, t: float) -> str:
    """The sentence that names an onset bisected to ``(prev, t_unstable]`` in a step to ``t``."""
    mode = ""
    if rep.mode_l is not None:
        # l = 0 (radial) has no wavelength
        where = (
            ""
            if rep.wavelength is None
            else f" (wavelength {rep.wavelength:.3g} R0 on the surface)"
        )
        mode = f", mode l = {rep.mode_l}{where}"
    limited = (
        "; the mode is the shortest wave this mesh carries along the surface, so this is a "
        "discretisation limit until a mesh refined along the surface confirms it"
        if rep.mesh_limited
        else ""
    )
    smallest = (
        f", smallest {float(rep.eigenvalues[0]):.4g} G/R0^2"
        if len(rep.eigenvalues)
        else " (the eigensolver found none of them: mode unknown)"
    )
    return (
        f"fem: the symmetric solution lost stability between t = {prev:.6g} and "
        f"t = {t_unstable:.6g} tau_g (bisected in the step to t = {t:.6g}; "
        f"{rep.response} tangent at frozen growth: {rep.n_negative} "
        f"negative eigenvalue(s){smallest}{mode}){limited}"
    )


def tension_over_two_mu(sol: FemSolver) -> float:
    """The body's largest hydrostatic tension over ``2 mu`` (at cell midpoints; all ranks).

    ``mu = G/lambda`` is the network's current shear modulus, ``lambda = (Je Js)^(1/3)``
    (:func:`swellgrow.physics.cavitation.tension_over_threshold`). Past 1 the mixed
    pair's tangents have spurious singular points and negative eigenvalues (docs/fem.md,
    "Element pair and stability check"). Collective under MPI.
    """
    c = sol.cst
    ratio = tension_over_threshold(ufl.tr(c.T) / 3.0, c.Je, c.Js, ISOCHORIC_POSITIVITY_TENSION)
    D0 = fem.functionspace(sol.body.mesh, ("Discontinuous Lagrange", 0))
    f = fem.Function(D0)
    f.interpolate(fem.Expression(ratio, D0.element.interpolation_points))
    n = D0.dofmap.index_map.size_local
    cells = np.arange(n)
    if sol.has_medium:  # the growing body's cells only
        cells = sol.body.cell_tags.find(sol.body.regions["body"])
        cells = cells[cells < n]
    local = float(f.x.array[cells].max()) if cells.size else -math.inf
    return float(sol.comm.allreduce(local, op=MPI.MAX))


def _stop_diagnosis(sol: FemSolver, events: dict[str, Any]) -> str:
    """The tangent at the last accepted state, for a run whose steps collapsed.

    A Newton failure that no step size cures, with the inertia still stable, is what
    the approach to a bifurcation looks like (the tangent turning singular): say how
    close the smallest eigenvalue is to zero, so the failure is not a bare one.  Past
    a hydrostatic tension of ``2 mu`` (:func:`tension_over_two_mu`) the discrete
    tangent also turns singular spuriously: say so.
    """
    ratio = tension_over_two_mu(sol)
    events["tension_over_2mu_at_stop"] = ratio
    spurious = (
        f"; its largest hydrostatic tension is {ratio:.3g} times 2 mu (mu the network's "
        "current shear modulus), past which the element pair's tangent has spurious "
        "singular points (docs/fem.md, known limits)"
        if ratio > 1.0
        else ""
    )
    if not sol.options.check_stability:
        return spurious
    from swellgrow.fem.stability import stability_check

    rep = stability_check(sol, n=1)
    if not len(rep.eigenvalues):
        return spurious
    value = float(rep.eigenvalues[0])
    events["stability_margin_at_stop"] = value
    mode = f", mode l = {rep.mode_l}" if rep.mode_l is not None else ""
    return (
        f"; the frozen-growth tangent there is {'un' if not rep.stable else ''}stable, "
        f"its smallest eigenvalue {value:.4g} G/R0^2{mode} (near 0: the symmetric path "
        "is at a bifurcation; of order one: the discrete step failed where the "
        "continuum is stable, docs/fem.md, known limits)" + spurious
    )


def _locate_onset(
    sol: FemSolver,
    x_lo: np.ndarray | None,
    lo: float,
    hi: float,
    x_hi: np.ndarray,
    n: int = 5,
    baseline: int = 0,
) -> tuple[float, float, np.ndarray | None, np.ndarray]:
    """Bisect the step ``(lo, hi]`` on which the inertia flipped: the onset to ``2^-n``.

    Each trial is one implicit Euler step from the (stable) state at ``lo``; a trial
    whose Newton fails ends the bisection (the bracket found so far is kept).  Stable
    means at most ``baseline`` negative eigenvalues.  Returns the bracket and its two
    states (``x_lo`` as given when there is none before the step).
    """
    from swellgrow.fem.stability import stability_check

    if x_lo is None:
        return lo, hi, x_lo, x_hi
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        _set_rates(sol, steps.difference_weights([lo], mid, 1), [x_lo])
        sol.w.x.array[:] = 0.5 * (x_lo + x_hi)
        if not sol._solve_loaded(sol.step_problem, mid):
            break
        sol.stats["stability_checks"] += 1
        if stability_check(sol, count_only=True).n_negative <= baseline:
            lo, x_lo = mid, sol.w.x.array.copy()
        else:
            hi, x_hi = mid, sol.w.x.array.copy()
    return lo, hi, x_lo, x_hi


def _adopt(
    on: resume_state.StepperState,
    sol: FemSolver,
    loading: Any,
    *,
    rows: list[dict[str, float]],
    times: list[float],
    events: dict[str, Any],
    notes: dict[str, Any],
) -> None:
    """Set a restored state into a fresh run: its solver, loading and records.

    The statistics go into ``sol.stats``; ``rows``, ``times``, ``events`` and ``notes``
    are the (empty) records of the run, filled with those of the checkpoint.
    """
    sol.stats.update(on.stats)
    loading.restore(on.loading)
    if loading.shell is not None:
        loading.set_contact_volume(on.notes["J0"])
    sol.pressure.value = on.pressure
    sol.w.x.array[:] = on.hist_x[-1]
    rows.extend(on.rows)
    times.extend(on.times)
    events.update(on.events)
    notes.update(on.notes)


def output_fields(sol: FemSolver) -> dict[str, Any]:
    """Fields of the current state for output: P1 scalars, the P2 displacement, DG stress."""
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
    return out
