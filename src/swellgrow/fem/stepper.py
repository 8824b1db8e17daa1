"""The finite elements' time stepper: adaptive BDF steps of a :class:`FemSolver`.

:class:`FemStepper` has the shape of SciPy's ``OdeSolver``: a ``status``, the time
``t`` reached, and :meth:`FemStepper.step`, which advances by one accepted step
(retrying rejected and failed attempts with smaller steps) and returns
``(ok, message)``.  The problem (spaces, forms, Newton solves) is the
:class:`~swellgrow.fem.solver.FemSolver` it is given, the stability check that of
:mod:`swellgrow.fem.stability`, and the order, predictor, error constant and step
policy those of :mod:`swellgrow.numerics.step_control`, shared with the 1D models.
What the run records is a :class:`~swellgrow.fem.records.Records`.

After each accepted step: the loading's events (a shell's contact and burst, which
restart the history at BDF1), the stability check (at a flip the onset is bisected
and the run stops, goes on along the symmetric branch, or is switched to the
bifurcated one), the output and the checkpoint.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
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

from swellgrow.errors import ConvergenceError
from swellgrow.fem import resume as resume_state
from swellgrow.fem.branch import BranchSwitcher
from swellgrow.fem.problem import FemOptions
from swellgrow.fem.records import SERIES, FemOutput, FemRun, Records
from swellgrow.fem.solver import FemSolver
from swellgrow.fem.stability import StabilityChecker
from swellgrow.numerics import step_control as steps
from swellgrow.physics.cavitation import ISOCHORIC_POSITIVITY_TENSION, tension_over_threshold

__all__ = ["MAX_ORDER", "FemStepper", "tension_over_two_mu"]

#: The highest BDF order of the finite elements' time stepping (the residual's rates
#: take the state and its last two: BDF2).
MAX_ORDER = 2


class FemStepper:
    """Adaptive BDF1/BDF2 steps of ``sol`` from ``t = 0`` (or ``resume``) to ``outs[-1]``.

    Parameters
    ----------
    sol
        The problem: spaces, forms and Newton solves (:class:`FemSolver`).
    checker
        Its :class:`~swellgrow.fem.stability.StabilityChecker`, which keeps its forms
        and factorisation between the steps' checks (the caller destroys it).
    loading
        ``pressure(t, J)``, its events and state (:mod:`swellgrow.models.loading`).
    options
        The run's :class:`~swellgrow.fem.problem.FemOptions` (``sol.options``).
    t_end, outs
        The end time and the sorted output times (the last is ``t_end``).
    progress, on_output
        Called with the time after each accepted step, and with a
        :class:`~swellgrow.fem.records.FemOutput` at each output time.
    wall0
        ``time.perf_counter()`` at the start of the run (its wall time).
    checkpoint_every, on_checkpoint
        As :func:`swellgrow.fem.solve.solve_fem`'s.
    resume
        A checkpoint's state to continue from, or ``None``: the consistent initial
        state, whose failure raises :class:`ConvergenceError` (``partial`` the run).

    Attributes
    ----------
    status
        ``"running"``, ``"finished"`` (the last output reached) or ``"failed"``.
    t
        The time of the last accepted step.
    message
        Why the run failed, or ``""``.
    """

    def __init__(
        self,
        sol: FemSolver,
        checker: StabilityChecker,
        loading: Any,
        options: FemOptions,
        t_end: float,
        outs: list[float],
        *,
        progress: Callable[[float], None] | None = None,
        on_output: Callable[[FemOutput], None] | None = None,
        wall0: float = 0.0,
        checkpoint_every: float | None = None,
        on_checkpoint: Callable[[dict[str, Any]], None] | None = None,
        resume: dict[str, Any] | None = None,
    ) -> None:
        if options is not sol.options or checker.solver is not sol:
            raise ValueError("FemStepper: options and checker must be those of sol")
        self.sol, self.checker = sol, checker
        self.loading, self.options, self.outs = loading, options, outs
        self.progress = progress
        self.rec = rec = Records(sol, loading, on_output, wall0)
        self.switcher = None
        if options.check_stability and options.after_instability == "branch":
            amplitude = options.branch_amplitude
            self.switcher = BranchSwitcher(sol, checker, amplitude, rec.state, rec.events)
        settings = resume_state.numerics(sol, t_end, outs)
        self.checkpoints = resume_state.Checkpoints(
            checkpoint_every, on_checkpoint, sol, settings, SERIES
        )
        if resume is None:
            self._start()
        else:
            on = resume_state.restore(sol, resume, settings, SERIES)
            _adopt(
                on, sol, loading, rows=rec.rows, times=rec.times, events=rec.events, notes=rec.state
            )
            self.t, self.h, self.i_out = on.t, on.h, on.i_out
            self.hist_t, self.hist_x = on.hist_t, on.hist_x
            rec.wall0 -= rec.stats["wall_time"]  # the wall time of the run so far goes on
        self.checkpoints.start(self.t)
        self.burst_time = None if loading.shell is None else loading.shell.burst_time
        self.status = "running" if self.i_out < len(outs) else "finished"
        self.message = ""

    def _start(self) -> None:
        """The consistent state at ``t = 0``, recorded, and the first step's size."""
        sol, loading, rec, options = self.sol, self.loading, self.rec, self.options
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
        self.h = min(options.dt_first, 0.1 * math.sqrt(options.rtol), self.outs[0])
        self.t, self.i_out = 0.0, 0
        self.hist_t, self.hist_x = [0.0], [sol.w.x.array.copy()]

    def result(self) -> FemRun:
        """The run so far: complete once finished, else ending with the failure's message."""
        rec = self.rec
        if self.status == "finished":
            return rec.run(True, rec.state.get("unstable_note") or rec.state.get("branch_note", ""))
        return rec.run(False, self.message)

    def _fail(self, message: str) -> tuple[bool, str]:
        self.status, self.message = "failed", message
        return False, message

    def step(self) -> tuple[bool, str]:
        """One accepted step (rejected and failed attempts retried): ``(ok, message)``.

        ``ok`` is ``False`` when the run cannot go on (``status`` becomes ``"failed"``,
        ``message`` says why; the results so far are :meth:`result`): the step size
        fell below the floor, ``max_steps`` were taken, or the stability check stopped
        the run at a flip.
        """
        if self.status != "running":
            raise RuntimeError(f"step() of a stepper that is {self.status}")
        sol, options, loading, rec = self.sol, self.options, self.loading, self.rec
        stats = rec.stats
        if stats["steps"] >= options.max_steps:
            steps_msg = f"fem: {options.max_steps} steps reached at t = {self.t:.6g} before t_end"
            return self._fail(steps_msg)
        t, h, hist_t, hist_x = self.t, self.h, self.hist_t, self.hist_x
        contact = sol.contact_snapshot()  # an augmented Lagrangian's multipliers
        while True:
            target = self.outs[self.i_out]
            burst_time = self.burst_time
            if burst_time is not None and not loading.burst and t < burst_time < target:
                target = burst_time
            h = min(h, options.dt_max, target - t)
            # land on the mark when near it, unless that step would pass dt_max
            h = min(steps.landing_time(t, h, target) - t, options.dt_max)
            order = steps.order_of(len(hist_t), MAX_ORDER)
            ok, err = _attempt(sol, t, hist_t, hist_x, h, order)
            if ok and err <= 1.0:
                break
            # rejected (a NaN error included) or Newton failed: retry smaller
            stats["newton_failures" if not ok else "rejected"] += 1
            sol.w.x.array[:] = hist_x[-1]
            sol.restore_contact(contact)
            h *= steps.FAILURE_SHRINK if not ok else steps.rejected_factor(err, order)
            if h < steps.step_floor(t):
                self.h = h
                return self._fail(
                    f"fem: the step size fell below {h:.3g} at t = {t:.6g} tau_g "
                    f"({'Newton did not converge' if not ok else 'local error too large'})"
                    + _stop_diagnosis(sol, self.checker, rec.events)
                )
        stats["steps"] += 1
        t_prev, t = t, t + h
        hist_t.append(t)
        hist_x.append(sol.w.x.array.copy())
        if len(hist_t) > MAX_ORDER + 1:
            hist_t.pop(0)
            hist_x.pop(0)
        if _shell_events(sol, loading, hist_t[-2], t, self.burst_time):
            hist_t, hist_x = [t], [sol.w.x.array.copy()]  # the load jumps: restart at BDF1
        h_next = h * steps.accepted_factor(err, order, steps.order_of(len(hist_t), MAX_ORDER))
        self.t, self.hist_t, self.hist_x = t, hist_t, hist_x
        if options.check_stability and "unstable_note" not in rec.state:
            # the step's start, also after a restart of the history (a burst)
            verdict = _check_stability(self.checker, rec, self.switcher, hist_x, t, t_prev)
            if isinstance(verdict, str):
                return self._fail(verdict)
            if verdict is not None:  # switched to a branch: BDF1 from its settled state
                t, h_next = verdict
                self.t, self.hist_t, self.hist_x = t, [t], [sol.w.x.array.copy()]
        if self.progress is not None:
            self.progress(t)
        if abs(t - self.outs[self.i_out]) <= 1e-12 * max(1.0, t):
            rec.record(t)
            self.i_out += 1
        self.h = h_next
        self._checkpoint()
        if self.i_out == len(self.outs):
            self.status = "finished"
        return True, ""

    def _checkpoint(self) -> None:
        """Hand the state between two steps to the checkpoints (when one is due)."""
        rec = self.rec
        on = resume_state.StepperState(
            self.t,
            self.h,
            self.i_out,
            self.hist_t,
            self.hist_x,
            rec.stats,
            rec.events,
            rec.state,
            rec.times,
            rec.rows,
            self.loading.state(),
            float(self.sol.pressure.value),
        )
        self.checkpoints.after_step(on, lambda message: rec.run(False, message))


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
    pred = steps.predict(hist_t, hist_x, t_new, order)
    sol.w.x.array[:] = pred
    ok = sol._solve_loaded(sol.step_problem, t_new)
    err = 0.0
    if ok and len(hist_t) >= 2:  # a history to extrapolate: an error estimate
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
    checker: StabilityChecker,
    rec: Records,
    switcher: BranchSwitcher | None,
    hist_x: list[np.ndarray],
    t: float,
    t_prev: float,
) -> tuple[float, float] | str | None:
    """Inertia of the tangent after a step; at a flip, stop, continue or switch.

    Returns the restart ``(t, h)`` of a branch switch (``sol.w`` its state), the message
    of a run that stops there (its first unstable state recorded), or ``None``.
    """
    sol = checker.solver
    rec.stats["stability_checks"] += 1
    count = checker.check(count_only=True).n_negative
    if not (switcher.flipped(count) if switcher else count > 0):
        return None
    x_end, contact_end = sol.w.x.array.copy(), sol.contact_snapshot()
    x_lo = hist_x[-2].copy() if len(hist_x) > 1 else None
    if switcher is not None:
        onset = _locate_onset(checker, x_lo, t_prev, t, x_end, baseline=switcher.baseline)
        lo, hi, x_lo, x_hi = onset
        restart = switcher.switch(t=t, lo=lo, hi=hi, x_lo=x_lo, x_hi=x_hi, x_end=x_end,
                                  lost=_lost)  # fmt: skip
        if restart is None:  # passed: the step's own state (x_end) and its multipliers
            sol.restore_contact(contact_end, penalty=True)
        return restart
    try:
        rep = checker.check(n=1)
    except ConvergenceError:
        # SLEPc found no eigenpair: the inertia is the evidence, the mode unknown
        rep = checker.check(count_only=True)
    prev, t_unstable, _, _ = _locate_onset(checker, x_lo, t_prev, t, x_end)
    sol.w.x.array[:] = x_end  # the step's own state is the one recorded
    sol.restore_contact(contact_end, penalty=True)  # and what it was solved with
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
    return (
        f"{lost}; the results up to t = {t:.6g} are kept, the last one on the unstable "
        "symmetric branch"
    )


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


def _stop_diagnosis(sol: FemSolver, checker: StabilityChecker, events: dict[str, Any]) -> str:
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
    rep = checker.check(n=1)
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
    checker: StabilityChecker,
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
    sol = checker.solver
    if x_lo is None:
        return lo, hi, x_lo, x_hi
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        _set_rates(sol, steps.difference_weights([lo], mid, 1), [x_lo])
        sol.w.x.array[:] = 0.5 * (x_lo + x_hi)
        if not sol._solve_loaded(sol.step_problem, mid):
            break
        sol.stats["stability_checks"] += 1
        if checker.check(count_only=True).n_negative <= baseline:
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
