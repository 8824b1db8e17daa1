"""A shell's contact and burst in the finite-element stepper, located by numerics.events.

``_shell_events`` gets the step's two times and reads its start state ``w_n`` from the
solver; the contact time is the linear interpolation of ``J_bar`` between the step's
ends, as in the spherical model, not the time of the step that first saw contact.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from swellgrow.fem import stepper as fem_stepper
from swellgrow.models.fem import solve_fem_scenario
from swellgrow.models.loading import ShellLoading
from swellgrow.models.spherical import solve_spherical
from swellgrow.scenario import parse_scenario

SHELL_SPEC = SimpleNamespace(Gc_over_G=250.0, B_over_A=1.12, n=0.9, Jc_over_J0=1.1, burst_time=0.4)


class FakeSolver:
    """What ``_shell_events`` reads of a FemSolver: ``w``, ``w_n`` and ``averages``."""

    def __init__(self, x_lo: float, x_hi: float) -> None:
        self.w = SimpleNamespace(x=SimpleNamespace(array=np.array([x_hi, 7.0])))
        self.w_n = SimpleNamespace(x=SimpleNamespace(array=np.array([x_lo, 7.0])))

    def averages(self) -> dict[str, float]:
        return {"J_bar": float(self.w.x.array[0])}


@pytest.mark.parametrize("h", [0.02, 0.013, 0.5])
def test_contact_is_located_between_the_steps_ends(h):
    shell = ShellLoading(SHELL_SPEC)
    shell.set_contact_volume(1.0)  # Jc = 1.1
    t = 0.25
    sol = FakeSolver(1.09, 1.12)
    assert fem_stepper._shell_events(sol, shell, t - h, t, 0.4) is False
    # J = 1.1 a third of the way through the step
    assert shell.contact_time == pytest.approx(t - h + h / 3.0, rel=1e-13, abs=1e-15)
    assert sol.w.x.array[0] == 1.12  # the step's state is left as it was


def test_no_contact_before_jc_and_the_burst_at_the_step_end():
    shell = ShellLoading(SHELL_SPEC)
    shell.set_contact_volume(1.0)
    assert fem_stepper._shell_events(FakeSolver(1.0, 1.05), shell, 0.25, 0.3, 0.4) is False
    assert shell.contact_time is None and not shell.burst
    assert fem_stepper._shell_events(FakeSolver(1.05, 1.08), shell, 0.35, 0.4, 0.4) is True
    assert shell.burst and shell.contact_time is None
    assert fem_stepper._shell_events(FakeSolver(1.08, 1.2), shell, 0.4, 0.45, 0.4) is False
    assert shell.contact_time is None  # a burst shell is never touched


def test_fem_contact_time_is_the_located_one_close_to_the_spherical_model():
    """The shell of the checkpoint tests: the contact located inside the step that sees it
    is within 1 % of the spherical model's (0.26 % with the shared step controller)."""
    common = {
        "material": {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.9},
        "diffusion": {"tau_g_over_tau_d": 100.0},
        "loading": {"shell": dict(vars(SHELL_SPEC))},
        "time": {"t_end": 0.6, "output": [0.0, 0.25, 0.5, 0.6]},
    }
    geometry = {"shape": "sphere", "dimension": "axisymmetric", "refinement": 0}
    fem = solve_fem_scenario(parse_scenario(dict(common, model="fem", geometry=geometry)))
    sph = solve_spherical(parse_scenario(dict(common, model="spherical")))
    assert fem.events["burst_time"] == 0.4
    assert fem.events["contact_time"] == pytest.approx(0.134039349519393, rel=1e-6)
    assert fem.events["contact_time"] == pytest.approx(sph.events["contact_time"], rel=0.01)
