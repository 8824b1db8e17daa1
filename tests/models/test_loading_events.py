"""A shell's contact and burst in the uniform and spherical models: declared by the
loading, located by numerics.events, recorded on the loading.

The event times are those the models gave before the locator was shared (the uniform
model's root on the dense output, the spherical model's linear interpolation of
``J_bar`` between steps), pinned here on the examples; and one rule for a body that
fills its shell at ``t = 0``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MATERIAL = {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.9}


def example(name: str):
    return solve(parse_scenario(tomllib.loads((EXAMPLES / name).read_text())))


@pytest.mark.parametrize(
    ("name", "contact", "burst"),
    [
        ("uniform_shell_burst.toml", 0.6931471803855711, 3.0),  # ln 2 to 3e-10
        ("tumor_case_B.toml", 5.2151163385622885, None),
        ("tumor_case_D.toml", 0.1437791341214315, 10.031986042454202),
        ("tumor_case_C.toml", 0.0, None),  # fills its capsule at t = 0
        ("tumor_case_A.toml", None, None),
    ],
)
def test_event_times_of_the_examples_are_unchanged(name, contact, burst):
    res = example(name)
    if contact is None:
        assert res.events["contact_time"] is None
    else:
        assert res.events["contact_time"] == pytest.approx(contact, rel=1e-12, abs=0.0)
    assert res.events["burst_time"] == burst


def run(model: str, shell: dict, t_end: float = 0.5):
    src = {
        "model": model,
        "material": dict(MATERIAL, K_over_G="inf") if model == "uniform" else MATERIAL,
        "diffusion": {"tau_g_over_tau_d": "inf" if model == "uniform" else 100.0},
        "loading": {"shell": shell},
        "time": {"t_end": t_end, "output": [0.0, t_end]},
    }
    return solve(parse_scenario(src))


@pytest.mark.parametrize("model", ["uniform", "spherical"])
def test_a_body_that_fills_its_shell_touches_it_at_zero_unless_it_bursts_then(model):
    full = {"Gc_over_G": 250.0, "B_over_A": 1.12, "n": 0.9, "Jc_over_J0": 1.0}
    assert run(model, full).events["contact_time"] == 0.0
    assert run(model, dict(full, Gc_over_G=0.0)).events["contact_time"] == 0.0
    gone = run(model, dict(full, burst_time=0.0)).events
    assert gone["contact_time"] is None and gone["burst_time"] == 0.0


@pytest.mark.parametrize("model", ["uniform", "spherical"])
def test_no_contact_after_the_burst(model):
    """The shell bursts before the body reaches it: contact is never recorded."""
    shell = {"Gc_over_G": 250.0, "B_over_A": 1.12, "n": 0.9, "Jc_over_J0": 1.3}
    touched = run(model, shell, t_end=0.6).events["contact_time"]
    assert touched is not None and 0.0 < touched < 0.6
    burst = run(model, dict(shell, burst_time=0.5 * touched), t_end=0.6).events
    assert burst["contact_time"] is None and burst["burst_time"] == 0.5 * touched
