"""The event locator every model uses (numerics.events): roots, directions, terminal stops."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swellgrow.errors import ConvergenceError
from swellgrow.numerics.events import Crossing, Event, crossed, find_crossings, locate


def cubic(t: float) -> float:
    """A cubic with its one real root at t = 2^(1/3) (a dense interpolant in closed form)."""
    return t**3 - 2.0


def test_a_polynomial_crossing_is_located_to_round_off_on_a_dense_interpolant():
    ev = Event("cubic", lambda t, y: y)
    lo, hi = 0.5, 1.7
    root = locate(ev, lo, hi, cubic(lo), cubic(hi), value=cubic)
    assert root == pytest.approx(2.0 ** (1.0 / 3.0), rel=4e-15)
    # through find_crossings: the interpolant is built once, only for a crossed step
    built = []

    def interpolant():
        built.append(1)
        return cubic

    found = find_crossings([ev], lo, hi, [cubic(lo)], [cubic(hi)], interpolant)
    assert found == [Crossing("cubic", root, False)] and built == [1]
    assert find_crossings([ev], 0.1, 0.5, [cubic(0.1)], [cubic(0.5)], interpolant) == []
    assert built == [1]


@pytest.mark.parametrize(("a", "b", "lo", "hi"), [(3.0, -2.0, 0.1, 1.3), (0.7, -5.0, 6.0, 9.0)])
def test_linear_interpolation_is_exact_for_linear_data(a, b, lo, hi):
    """The secant root is exact for ``g`` linear in t, up to the rounding of its formula."""
    ev = Event("line", lambda t, y: a * t + b)
    root = locate(ev, lo, hi, a * lo + b, a * hi + b)
    assert root == pytest.approx(-b / a, rel=2e-15)


def test_the_linear_root_is_the_classic_interpolation_of_the_crossed_quantity():
    """``g = J - Jc``: the root is ``t0 + (Jc - J0) / (J1 - J0) (t1 - t0)``, bit for bit
    when the differences to ``Jc`` are exact (Sterbenz), as in the spherical model."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        jc = float(rng.uniform(1.0, 50.0))
        j0, j1 = jc * (1 - rng.uniform(0, 0.4)), jc * (1 + rng.uniform(0, 0.4))
        t0 = float(rng.uniform(0, 5))
        t1 = t0 + float(rng.uniform(1e-4, 0.5))
        ev = Event("contact", lambda t, J, jc=jc: J - jc)
        classic = t0 + min(max((jc - j0) / (j1 - j0), 0.0), 1.0) * (t1 - t0)
        assert locate(ev, t0, t1, j0 - jc, j1 - jc) == classic


def test_a_root_at_the_step_end_is_the_step_end_exactly():
    tb = 0.1 + 0.2  # a prescribed time the stepper lands on
    ev = Event("burst", lambda t, y: t - tb, terminal=True, at=tb)
    assert locate(ev, 0.1, tb, 0.1 - tb, 0.0) == tb
    assert locate(ev, 0.1, tb, 0.1 - tb, 0.0, value=lambda t: t - tb) == tb


def test_directions():
    up, down, both = (Event("e", lambda t, y: y, direction=d) for d in (1, -1, 0))
    assert crossed(up, -1.0, 0.0) and crossed(up, -1.0, 2.0) and not crossed(up, 0.0, 1.0)
    assert not crossed(up, 1.0, -1.0)
    assert crossed(down, 1.0, 0.0) and crossed(down, 1.0, -2.0) and not crossed(down, -1.0, 1.0)
    assert crossed(both, -1.0, 1.0) and crossed(both, 1.0, -1.0) and not crossed(both, 1.0, 2.0)
    # a falling crossing is located as well, linear and dense
    assert locate(down, 0.0, 1.0, 1.0, -3.0) == 0.25
    root = locate(down, 0.0, 2.0, 2.0, -6.0, value=lambda t: 2.0 - t**2)
    assert root == pytest.approx(math.sqrt(2.0), rel=4e-15)
    found = find_crossings([up, down, both], 0.0, 1.0, [1.0, 1.0, 1.0], [-1.0, -1.0, -1.0])
    assert [c.name for c in found] == ["e", "e"] and [c.t for c in found] == [0.5, 0.5]


def test_crossings_come_in_time_order_up_to_the_first_terminal_one():
    events = [
        Event("late", lambda t, y: t - 0.9),
        Event("stop", lambda t, y: t - 0.6, terminal=True),
        Event("early", lambda t, y: t - 0.2),
        Event("tie", lambda t, y: t - 0.6),
        Event("never", lambda t, y: -1.0),
    ]
    g_lo = [ev.fun(0.0, None) for ev in events]
    g_hi = [ev.fun(1.0, None) for ev in events]
    found = find_crossings(events, 0.0, 1.0, g_lo, g_hi)
    assert [c.name for c in found] == ["early", "stop", "tie"]  # "late" is beyond the stop
    assert [c.terminal for c in found] == [False, True, False]
    assert found[1].t == pytest.approx(0.6, rel=1e-15)


def test_an_interpolant_without_the_nodes_sign_change_is_a_convergence_error():
    ev = Event("noisy", lambda t, y: y)
    with pytest.raises(ConvergenceError, match="not on the dense output") as info:
        locate(ev, 0.0, 1.0, -1.0, 1.0, value=lambda t: -1.0, partial="so far")
    assert info.value.time == 0.0 and info.value.partial == "so far"


def test_a_non_finite_event_value_is_a_convergence_error():
    ev = Event("nan", lambda t, y: math.nan if t > 0.5 else t - 0.7)
    with pytest.raises(ConvergenceError, match="its function is nan"):
        find_crossings([ev], 0.0, 1.0, [-0.7], [1.0], lambda: lambda t: None)
