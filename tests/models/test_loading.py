"""Loadings shared by the models: pressure(t, J), complex safety, events and state."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from swellgrow.models import loading as ld
from swellgrow.physics import confinement


def spec(**kw):
    base = dict(shell=None, pressure_history=None, pressure_over_Ph=None, pressure_over_G=None)
    return SimpleNamespace(**{**base, **kw})


SHELL = SimpleNamespace(Gc_over_G=2.0, B_over_A=1.2, n=0.3, Jc_over_J0=1.5, burst_time=3.0)


def test_build_loading_picks_the_kind():
    assert ld.build_loading(spec(), 10.0).pressure(0.0, 1.0) == 0.0
    assert ld.build_loading(spec(pressure_over_G=0.7), 10.0).pressure(1.0, 2.0) == 0.7
    assert ld.build_loading(spec(pressure_over_Ph=0.5), 10.0).pressure(1.0, 2.0) == 5.0
    hist = ld.build_loading(spec(pressure_history=[(0.0, 0.0), (2.0, 1.0)]), 10.0)
    assert isinstance(hist, ld.PressureHistory) and hist.pressure(1.0, 3.0) == 0.5
    shell = ld.build_loading(spec(shell=SHELL), 10.0)
    assert isinstance(shell, ld.ShellLoading)
    for loading in (hist, shell):
        assert isinstance(loading, ld.Loading)


def test_pressures_are_complex_safe_in_J():
    J = np.array([1.0 + 1e-30j, 2.0 + 1e-30j])
    shell = ld.ShellLoading(SHELL)
    shell.set_contact_volume(1.0)
    for loading in (ld.ConstantPressure(0.3), ld.PressureHistory([0, 1], [0, 1]), shell):
        p = loading.pressure(0.5, J)
        assert np.iscomplexobj(p) and p.shape == J.shape


def test_shell_pressure_contact_volume_burst_and_state():
    shell = ld.ShellLoading(SHELL)
    assert shell.Jc == math.inf and shell.pressure(0.0, 5.0) == 0.0  # out of reach until J0
    shell.set_contact_volume(2.0)
    assert shell.Jc == 3.0
    want = confinement.confinement_pressure(4.0 / 3.0, 2.0, 1.2, 0.3)
    assert shell.pressure(0.0, 4.0) == want
    assert float(shell.pressure_ln(np.array([math.log(4.0)]))[0]) == pytest.approx(want, 1e-14)
    assert shell.events() == {"burst_time": 3.0, "contact_time": None}
    shell.record_event("contact_time", 1.25)
    shell.record_event("burst_time", 3.0)
    assert shell.pressure(0.0, 4.0) == 0.0
    other = ld.ShellLoading(SHELL)
    other.restore(shell.state())
    assert other.state() == {"burst": True, "contact_time": 1.25}
    # prescribed pressures store the same keys, with nothing happened
    assert ld.ConstantPressure(1.0).state() == {"burst": False, "contact_time": None}


def test_a_shell_declares_contact_and_burst_as_events_and_records_them():
    shell = ld.ShellLoading(SHELL)
    # before the contact volume is placed only the burst can happen
    assert [ev.name for ev in shell.pending_events()] == ["burst_time"]
    shell.set_contact_volume(2.0)  # Jc = 3
    contact, burst = shell.pending_events()
    assert (contact.name, contact.direction, contact.terminal, contact.at) == (
        "contact_time",
        1,
        True,
        None,
    )
    assert contact.fun(0.7, 2.5) == -0.5 and contact.fun(0.7, 3.0) == 0.0
    (ln_contact, _) = shell.pending_events(log=True)
    assert ln_contact.fun(0.7, math.log(3.0)) == math.log(3.0) - shell.ln_jc
    assert (burst.name, burst.at, burst.terminal) == ("burst_time", 3.0, True)
    assert burst.fun(2.0, 100.0) == -1.0 and burst.fun(3.0, 0.0) == 0.0
    shell.record_event("contact_time", 1.5)
    shell.record_event("contact_time", 2.5)  # the first contact is the one kept
    assert shell.contact_time == 1.5
    assert [ev.name for ev in shell.pending_events()] == ["burst_time"]
    shell.record_event("burst_time", 3.0)
    assert shell.burst and shell.pending_events() == ()
    with pytest.raises(ValueError, match="no event"):
        shell.record_event("arrest_time", 1.0)


def test_a_body_that_fills_the_shell_is_in_contact_from_the_start_unless_it_bursts_then():
    full = SimpleNamespace(**{**vars(SHELL), "Jc_over_J0": 1.0})
    shell = ld.ShellLoading(full)
    shell.set_contact_volume(2.0)
    assert shell.contact_time == 0.0 and [e.name for e in shell.pending_events()] == ["burst_time"]
    gone = ld.ShellLoading(SimpleNamespace(**{**vars(full), "burst_time": 0.0}))
    gone.set_contact_volume(2.0)
    assert gone.contact_time is None
    roomy = ld.ShellLoading(SHELL)
    roomy.set_contact_volume(2.0)
    assert roomy.contact_time is None


def test_prescribed_pressures_have_no_events():
    for loading in (ld.ConstantPressure(1.0), ld.PressureHistory(np.zeros(2), np.zeros(2))):
        loading.set_contact_volume(2.0)
        assert loading.pending_events() == () and loading.Jc == math.inf
        with pytest.raises(ValueError, match="no event"):
            loading.record_event("contact_time", 1.0)
