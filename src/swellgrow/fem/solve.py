"""Solve the swelling-growth problem on a mesh: adaptive BDF steps, SNES Newton, MUMPS.

:func:`solve_fem` is the one entry point: it builds the problem (:class:`FemSolver`)
and its stability checker (:class:`swellgrow.fem.stability.StabilityChecker`), and runs
the time stepper (:class:`swellgrow.fem.stepper.FemStepper`) to the end.  Each time step
solves the whole coupled residual of :mod:`swellgrow.fem.forms` (equilibrium, volume
constraint, chemical potential, mass balance, growth) by Newton's method with its exact
Jacobian (``ufl.derivative``), PETSc SNES with a full step (``linesearch basic``: a
feasibility prototype found backtracking to stall where the full step converges
quadratically) and the direct solver MUMPS.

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
solve retries at a quarter of the step.  A step within 10 % of an output time (or a
burst) is stretched to land on it, never past ``dt_max``.  The first step, without
history to estimate its error, is ``min(dt_first, 0.1 rtol^(1/2))``, or the first
output time if that is earlier.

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
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem.forms import Medium
from swellgrow.fem.problem import (
    AFTER_INSTABILITY,
    ELEMENT_PAIRS,
    FemOptions,
    FemProblem,
    Wall,
    element_pair,
    free_swelling_stretch,
)
from swellgrow.fem.records import SERIES, FemOutput, FemRun, output_fields
from swellgrow.fem.solver import FemSolver
from swellgrow.fem.stability import StabilityChecker
from swellgrow.fem.stepper import FemStepper, tension_over_two_mu

__all__ = [
    "AFTER_INSTABILITY",
    "ELEMENT_PAIRS",
    "SERIES",
    "FemOptions",
    "FemOutput",
    "FemProblem",
    "FemRun",
    "FemSolver",
    "FemStepper",
    "Medium",
    "Wall",
    "element_pair",
    "free_swelling_stretch",
    "output_fields",
    "solve_fem",
    "tension_over_two_mu",
]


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
    checker = None
    try:
        checker = StabilityChecker(sol)
        stepper = FemStepper(
            sol,
            checker,
            loading,
            options,
            t_end,
            outs,
            progress=progress,
            on_output=on_output,
            wall0=wall0,
            checkpoint_every=checkpoint_every,
            on_checkpoint=on_checkpoint,
            resume=resume,
        )
        while stepper.status == "running":
            stepper.step()
        run = stepper.result()  # a failure's message adds a passed instability's note
        if stepper.status == "failed":
            raise ConvergenceError(run.message, time=stepper.t, partial=run)
        return run
    finally:
        # on every rank here, not whenever each rank's collector runs
        try:
            if checker is not None:
                checker.destroy()
        finally:
            sol.destroy()
