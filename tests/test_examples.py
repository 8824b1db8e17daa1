"""The scenario files in ``examples/`` parse and run through ``swellgrow run --json``."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.cli.main import main
from swellgrow.figures.uniform_figures import biofilm_groups
from swellgrow.physics.confinement import cavitation_pressure
from swellgrow.physics.limits import growth_rate, phi_eq, phi_free
from swellgrow.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FILES = sorted(EXAMPLES.glob("*.toml"))


def _model(path: Path) -> str | None:
    """The ``model`` of a scenario file; ``"uniform"`` for an unreadable file, so it fails below."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8")).get("model")
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return "uniform"


UNIFORM = [p for p in FILES if _model(p) == "uniform"]


def run_json(capsys: pytest.CaptureFixture[str], path: Path) -> dict:
    assert main(["run", str(path), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_examples_exist() -> None:
    names = {p.name for p in FILES}
    assert {
        "uniform_free.toml",
        "fig6a_medium_Gc250.toml",
        "fig6b_shell_BA1.25.toml",
        "uniform_pressure_half_Ph.toml",
        "uniform_shell_burst.toml",
        "biofilm_medium_Gc100.toml",
    } <= names


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_example_names_its_source(path: Path) -> None:
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# ")
    top = "\n".join(line for line in lines if line.startswith("#"))
    assert "Source: Chockalingam & Cohen" in top
    assert "section" in top


@pytest.mark.parametrize("path", UNIFORM, ids=lambda p: p.name)
def test_uniform_example_runs(path: Path, capsys) -> None:
    scenario = load_scenario(path)
    out = run_json(capsys, path)
    assert out["model"] == "uniform" and out["complete"] is True
    assert out["t"] == pytest.approx(list(scenario.time.output), abs=0)
    for key in ("J_over_J0", "Js_mean", "Jg_mean", "phi", "pressure", "growth_rate_mean"):
        values = np.array(out[key], dtype=float)
        assert values.size == len(out["t"]) and np.all(np.isfinite(values)), key
    assert out["J_over_J0"][0] == pytest.approx(1.0, rel=1e-12)
    assert np.all(np.diff(out["Jg_mean"]) >= 0)


def test_free_growth_is_exponential(capsys) -> None:
    out = run_json(capsys, EXAMPLES / "uniform_free.toml")
    t = np.array(out["t"])
    np.testing.assert_allclose(out["J_over_J0"], np.exp(t), rtol=1e-8)
    np.testing.assert_allclose(out["growth_rate_mean"], 1.0, rtol=1e-10)
    np.testing.assert_allclose(out["phi"], phi_free(0.55, 4e-5), rtol=1e-10)


def test_medium_reaches_the_homeostatic_volume(capsys) -> None:
    out = run_json(capsys, EXAMPLES / "fig6a_medium_Gc250.toml")
    jh = out["homeostatic"]["J_over_J0"]
    assert jh == pytest.approx(1.4404, rel=1e-4)
    assert out["J_over_J0"][-1] < jh
    assert out["J_over_J0"][-1] == pytest.approx(jh, rel=1e-3)


def test_shell_stays_below_its_homeostatic_volume(capsys) -> None:
    out = run_json(capsys, EXAMPLES / "fig6b_shell_BA1.25.toml")
    jh = out["homeostatic"]["J_over_J0"]
    assert out["J_over_J0"][-1] < jh and jh == pytest.approx(2.93, rel=1e-3)
    assert np.all(np.diff(out["growth_rate_mean"]) < 0)


def test_constant_pressure_half_the_homeostatic(capsys) -> None:
    out = run_json(capsys, EXAMPLES / "uniform_pressure_half_Ph.toml")
    par = out["parameters"]
    pb = 0.5 * par["P_homeostatic"]
    np.testing.assert_allclose(out["pressure"], pb, rtol=1e-12)
    rate = growth_rate(pb, par["chi"], par["dmu0_bar"], par["G_over_mustar"])
    assert 0 < rate < 1
    np.testing.assert_allclose(out["growth_rate_mean"], rate, rtol=1e-9)
    np.testing.assert_allclose(out["J_over_J0"], np.exp(rate * np.array(out["t"])), rtol=1e-8)


def test_shell_burst_resumes_free_growth(capsys) -> None:
    out = run_json(capsys, EXAMPLES / "uniform_shell_burst.toml")
    assert out["events"]["contact_time"] == pytest.approx(math.log(2.0), rel=1e-8)
    assert out["events"]["burst_time"] == 3.0
    t = np.array(out["t"])
    rate = np.array(out["growth_rate_mean"])
    assert np.all(rate[t < math.log(2.0)] == pytest.approx(1.0, rel=1e-10))
    assert rate[(t > 1) & (t < 3)].max() < 0.9
    np.testing.assert_allclose(rate[t >= 3.0], 1.0, rtol=1e-10)
    np.testing.assert_allclose(np.array(out["pressure"])[t >= 3.0], 0.0, atol=0)
    assert out["homeostatic"]["J_over_J0"] is None  # a shell that bursts has no limit


def test_biofilm_example_is_table_3(capsys) -> None:
    path = EXAMPLES / "biofilm_medium_Gc100.toml"
    _, groups = biofilm_groups()
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    assert raw["material"]["chi"] == groups.chi
    assert raw["material"]["G_over_mustar"] == pytest.approx(groups.G_over_mustar, rel=1e-15)
    assert raw["material"]["dmu0_bar"] == pytest.approx(groups.dmu0_bar, rel=1e-15)
    out = run_json(capsys, path)
    assert out["parameters"]["eta"] == pytest.approx(-10.0, abs=0.01)
    gc = raw["loading"]["shell"]["Gc_over_G"]
    pressure = np.array(out["pressure"])
    assert np.all(pressure <= cavitation_pressure() * gc) and pressure[-1] > 0.9 * 2.5 * gc
    assert min(out["growth_rate_mean"]) > 0.99
    steady = phi_eq(2.5 * gc, groups.chi, groups.G_over_mustar)
    assert out["phi"][-1] <= steady and out["phi"][-1] == pytest.approx(steady, rel=0.02)
