"""The variable-step BDF controller every time integrator of the package shares.

One history rule, one difference quotient, one predictor, one error estimate and one
step policy, for the banded integrator of the 1D models (:class:`swellgrow.numerics.
bdf.BDF`) and the finite elements' time stepping (:func:`swellgrow.fem.solve.
solve_fem`), which differ only in how they solve a step and take a norm.

- **Order.** A history of ``n`` accepted points allows order ``min(max_order, n - 1)``,
  at least 1: BDF1 after every (re)start, rising as points accumulate.
- **Difference quotient.** ``x'(t_new) = sum_j a_j x_j`` over ``x_new`` and the last
  ``k`` points: the derivative at ``t_new`` of the polynomial through them
  (variable-coefficient BDF of order ``k``).
- **Predictor.** The polynomial through the last ``k + 1`` points, at ``t_new``.
- **Error.** Milne's device: the local error is ``C |x_new - x_pred|``, with ``C`` for
  the actual step ratios (``1/3`` for BDF1 and ``2/11`` for BDF2 at equal steps).
- **Policy.** An accepted step's successor grows by ``SAFETY err^(-1/(k+1))``, at
  least :data:`MIN_GROWTH`, at most :data:`MAX_RATIO` of the next order (zero-stable
  ratios); a rejected step shrinks by the same rule, by a factor no smaller than
  :data:`MIN_SHRINK`;
  a step whose nonlinear solve failed by :data:`FAILURE_SHRINK`; a step within
  :data:`LANDING` of a mark (an output, a restart, a stop) lands on it; below
  :func:`step_floor` the integration gives up.

Times are in the integrator's units; the functions take plain sequences of the
accepted times so that each integrator keeps its history as it likes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "FAILURE_SHRINK",
    "LANDING",
    "MAX_RATIO",
    "MIN_GROWTH",
    "MIN_SHRINK",
    "SAFETY",
    "STEP_FLOOR",
    "VERSION",
    "accepted_factor",
    "derivative_weights",
    "difference_weights",
    "error_constant",
    "lagrange_weights",
    "landing_time",
    "local_error_constant",
    "order_of",
    "predict",
    "predictor_weights",
    "rejected_factor",
    "step_floor",
]

#: Largest step-size ratio per order, applied to the order of the next step.  BDF1 is
#: a one-step method; variable-step BDF2 is zero-stable for constant ratios below
#: 1 + sqrt(2) (Grigorieff 1983).  For BDF3 the spurious roots at a sustained ratio r
#: leave the unit circle near r = 1.62 (modulus 1.43 at r = 2), and the start-up ramp
#: does sustain the cap for a dozen steps: 1.5 stays inside.
MAX_RATIO = {1: 2.0, 2: 2.0, 3: 1.5}

#: Safety factor of the step-size rule ``h_new = SAFETY h err^(-1/(k+1))``.
SAFETY = 0.9
#: Smallest factor of an accepted step's successor (its error was within tolerance).
MIN_GROWTH = 0.5
#: Smallest factor of a step retried after its error was too large (or not finite).
MIN_SHRINK = 0.2
#: Factor of a step retried after its nonlinear solve failed.
FAILURE_SHRINK = 0.25
#: A step that would end within this fraction of itself before a mark ends on the mark.
LANDING = 0.1
#: Smallest step, relative to ``max(1, |t|)``.
STEP_FLOOR = 1e-12
#: Names this controller in a checkpoint: a state saved by another controller would not
#: continue as the run it came from (a change of the rules above changes the name).
VERSION = "swellgrow.numerics.step_control 1"


def order_of(n_points: int, max_order: int) -> int:
    """The order of the next step with ``n_points`` accepted points (BDF1 at a start)."""
    return max(1, min(max_order, n_points - 1))


def lagrange_weights(nodes: np.ndarray, t: float) -> np.ndarray:
    """Weights ``w`` with ``p(t) = sum w_j p(nodes_j)`` for the interpolating polynomial."""
    w = np.ones(nodes.size)
    for j in range(nodes.size):
        for m in range(nodes.size):
            if m != j:
                w[j] *= (t - nodes[m]) / (nodes[j] - nodes[m])
    return w


def derivative_weights(nodes: np.ndarray) -> np.ndarray:
    """Weights ``a`` with ``p'(nodes_0) = sum a_j p(nodes_j)`` (the BDF difference quotient)."""
    t0 = nodes[0]
    a = np.empty(nodes.size)
    a[0] = sum(1.0 / (t0 - tm) for tm in nodes[1:])
    for j in range(1, nodes.size):
        others = [tm for m, tm in enumerate(nodes) if m not in (0, j)]
        a[j] = math.prod((t0 - tm) / (nodes[j] - tm) for tm in others) / (nodes[j] - t0)
    return a


def error_constant(corrector: np.ndarray, predictor: np.ndarray) -> float:
    """``C`` with local error ~ ``C |x - x_pred|`` for the actual (scaled) step ratios.

    On ``y = (t - t_new)^(k+1)`` (the leading error term) the corrector's error is
    ``e_c = -sum_{j>=1} a_j y_j / a_0`` and the predictor's ``e_p = sum w_i y_i``; the
    local error is ``e_c`` and the corrector-predictor distance ``e_c - e_p``.
    Nodes are in units of the step, ``corrector[0] = 0`` being the new time.
    """
    k = corrector.size - 1
    a = derivative_weights(corrector)
    e_c = -float(np.dot(a[1:], corrector[1:] ** (k + 1))) / a[0]
    e_p = float(np.dot(lagrange_weights(predictor, 0.0), predictor ** (k + 1)))
    return abs(e_c / (e_c - e_p))


def difference_weights(times: Sequence[float], t_new: float, order: int) -> np.ndarray:
    """``a`` with ``x'(t_new) = a_0 x_new + a_1 x(times[-1]) + ... + a_k x(times[-k])``.

    ``times`` are the accepted points, oldest first (at least ``order`` of them).
    """
    h = t_new - times[-1]
    nodes = np.array([t_new, *times[-1 : -order - 1 : -1]])
    return derivative_weights((nodes - t_new) / h) / h


def predictor_weights(times: Sequence[float], t_new: float, order: int) -> np.ndarray:
    """``w`` with ``x_pred = sum_i w_i x(times[-m + i])``, ``m = min(len(times), order + 1)``.

    One point (a start) gives ``w = [1]``: the last state.
    """
    m = min(len(times), order + 1)
    if m == 1:
        return np.ones(1)
    h = t_new - times[-1]
    return lagrange_weights((np.array(times[-m:]) - t_new) / h, 0.0)


def predict(
    times: Sequence[float], states: Sequence[np.ndarray], t_new: float, order: int
) -> np.ndarray:
    """The predictor at ``t_new``: :func:`predictor_weights` applied to ``states`` (a new array).

    ``states[i]`` is the state at ``times[i]``, oldest first; one point gives a copy of it.
    """
    w = predictor_weights(times, t_new, order)
    m = w.size
    if m == 1:
        return states[-1].copy()
    pred = w[0] * states[-m]
    for i in range(1, m):
        pred = pred + w[i] * states[-m + i]
    return pred


def local_error_constant(times: Sequence[float], t_new: float, order: int) -> float:
    """Milne's ``C`` of a step of ``order`` to ``t_new`` after ``times`` (``order + 1`` of them)."""
    h = t_new - times[-1]
    past = (np.array(times[-order - 1 :]) - t_new) / h
    return error_constant(np.concatenate([[0.0], past[::-1][:order]]), past)


def accepted_factor(err: float, order: int, next_order: int) -> float:
    """The next step over an accepted one of ``order`` with error norm ``err <= 1``."""
    factor = math.inf if err == 0 else max(MIN_GROWTH, SAFETY * err ** (-1.0 / (order + 1)))
    return min(factor, MAX_RATIO[next_order])


def rejected_factor(err: float, order: int) -> float:
    """The retried step over one of ``order`` whose error norm ``err`` exceeded 1 (or NaN)."""
    if not math.isfinite(err):
        return MIN_SHRINK
    return max(MIN_SHRINK, SAFETY * err ** (-1.0 / (order + 1)))


def landing_time(t: float, h: float, mark: float) -> float:
    """The end of a step of ``h`` from ``t`` towards ``mark``: ``mark`` itself when near."""
    t_new = t + h
    return mark if t_new + LANDING * h >= mark else t_new


def step_floor(t: float) -> float:
    """The smallest step at ``t``: below it an integrator gives up."""
    return STEP_FLOOR * max(1.0, abs(t))
