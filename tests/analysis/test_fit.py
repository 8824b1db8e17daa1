"""Fitting: data files, fit configurations, parameter recovery, identifiability, the CLI.

Synthetic data are made by the model itself (``synthesize``: seeded Gaussian noise);
the fits use the same numerics as the data (spherical model: 40 cells, rtol 1e-5), so
the true parameters must lie inside the reported confidence intervals.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from swellgrow.analysis import (
    ConfigError,
    DataError,
    format_report,
    parse_data,
    parse_fit_config,
    read_data,
    synthesize,
    write_data,
    write_fit_outputs,
)
from swellgrow.analysis.config import load_fit_config
from swellgrow.analysis.fit import fit
from swellgrow.errors import ParameterError
from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

UNIFORM = {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": "inf", "eta": 0.95}
SHELL = {"Gc_over_G": 250.0, "B_over_A": 1.25, "n": 0.9, "Jc_over_J0": 1.0}
TUMOR = {"chi": 0.6, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.972}

GOOD = """# condition: free growth
# source: test
# time_unit: day
time,volume_ratio,error
0,1.0,0.05
1,2.0,0.1
2,4.1,0.2
"""


def uniform_scenario(loading=None):
    d = {"model": "uniform", "material": dict(UNIFORM), "time": {"t_end": 1.0, "output": [0, 1]}}
    if loading:
        d["loading"] = loading
    return d


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------------------
# data files
# ---------------------------------------------------------------------------


def test_data_file_is_read_with_its_metadata(tmp_path):
    d = read_data(write(tmp_path, "a.csv", GOOD))
    assert d.time_unit == "day" and d.quantity == "J_over_J0" and not d.synthetic
    np.testing.assert_array_equal(d.time, [0, 1, 2])
    np.testing.assert_array_equal(d.value, [1.0, 2.0, 4.1])
    np.testing.assert_array_equal(d.error, [0.05, 0.1, 0.2])
    np.testing.assert_allclose(d.model_time(2 * 86400.0), [0, 0.5, 1.0])
    assert d.condition == "free growth" and d.source == "test"


def test_volume_column_is_normalised(tmp_path):
    text = (
        "# condition: c\n# source: s\n# time_unit: hour\n# initial_volume: 0.003\n"
        "# volume_unit: mm^3\ntime,volume,error\n0,0.003,0.0003\n5,0.006,0.0006\n"
    )
    d = read_data(write(tmp_path, "v.csv", text))
    np.testing.assert_allclose(d.value, [1.0, 2.0])
    np.testing.assert_allclose(d.error, [0.1, 0.2])
    no_v0 = text.replace("# initial_volume: 0.003\n", "").replace("0,0.003", "0,0.0015")
    d = read_data(write(tmp_path, "w.csv", no_v0))  # normalised by the row at t = 0
    np.testing.assert_allclose(d.value, [1.0, 4.0])


def test_synthetic_data_round_trip_and_label(tmp_path):
    times = [0.0, 1.0, 2.0]
    d = synthesize(uniform_scenario(), times, relative_noise=0.05, seed=4, condition="free")
    path = write_data(tmp_path / "s.csv", d, comments=["SYNTHETIC DATA"])
    text = path.read_text()
    assert text.startswith("# SYNTHETIC DATA\n") and "# synthetic: true" in text
    assert "# generating_parameters: " in text and "seed 4" in text
    back = read_data(path)
    assert back.synthetic
    np.testing.assert_array_equal(back.value, d.value)
    np.testing.assert_allclose(back.error, 0.05 * np.exp(times), rtol=1e-12)
    again = synthesize(uniform_scenario(), times, relative_noise=0.05, seed=4)
    np.testing.assert_array_equal(again.value, d.value)  # seeded


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (GOOD.replace("# time_unit: day\n", ""), "missing metadata '# time_unit"),
        (GOOD.replace("day", "week"), "line 3: time_unit 'week' is not one of"),
        (GOOD.replace("# source: test\n", ""), "missing metadata '# source"),
        (GOOD.replace("volume_ratio", "volume_ration"), "line 4: unknown column 'volume_ration'"),
        (GOOD.replace("2,4.1,0.2", "2,abc,0.2"), "line 7: non-numeric value 'abc' in column"),
        (GOOD.replace("2,4.1,0.2", "2,4.1,-0.2"), "line 7: error must be > 0"),
        (GOOD.replace("2,4.1,0.2", "-2,4.1,0.2"), "line 7: time must be >= 0"),
        (GOOD.replace("2,4.1,0.2", "2,4.1"), "line 7: 2 values, expected 3"),
        (GOOD.replace("1,2.0,0.1", "1,nan,0.1"), "line 6: non-finite value"),
        (GOOD + "# source: again\n", "line 8: metadata key 'source' repeated (first on line 2)"),
        (GOOD.replace("# source: test", "# source: test\n# synthetic: true"), "generating_par"),
        (GOOD.replace("# source: test", "# source: test\n# quantity: phi"), "quantity 'phi'"),
        (
            GOOD.replace("volume_ratio", "volume").replace("0,1.0,0.05\n", ""),
            "needs '# initial_volume: V0' or a row at",
        ),
        (
            GOOD.replace("time,volume_ratio", "time,volume_ratio,volume"),
            "line 4: give exactly one of the columns",
        ),
        ("# condition: c\n# source: s\n# time_unit: s\n", "no column header line"),
        (GOOD.split("0,1.0")[0], "no data rows"),
    ],
)
def test_bad_data_gives_one_line_naming_file_and_line(tmp_path, text, expected):
    path = write(tmp_path, "bad.csv", text)
    with pytest.raises(DataError) as err:
        read_data(path)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(str(path)) and expected in msg, msg


def test_missing_data_file(tmp_path):
    with pytest.raises(DataError, match="data file not found"):
        read_data(tmp_path / "nope.csv")
    with pytest.raises(DataError, match="all times are 0"):
        parse_data(GOOD.replace("\n1,", "\n0,").replace("\n2,", "\n0,"))


# ---------------------------------------------------------------------------
# configuration errors
# ---------------------------------------------------------------------------


@pytest.fixture
def day_data(tmp_path) -> Path:
    return write(tmp_path, "d.csv", GOOD)


def config(data: Path, **over):
    """A valid configuration (free tau_g) with ``over`` merged in (``parameters`` too)."""
    cfg = {
        "scenario": uniform_scenario(),
        "datasets": [{"file": str(data)}],
        "parameters": {"tau_g": {"initial": 1.5, "bounds": [0.5, 3.0], "unit": "day"}},
    }
    params = over.pop("parameters", {})
    cfg.update(over)
    cfg["parameters"].update(params)
    return cfg


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"parameters": {"etta": {"bounds": [0, 1]}}}, "parameters.etta: unknown parameter"),
        ({"parameters": {"eta": {"bounds": [0.9, 0.5]}}}, "parameters.eta.bounds: expected [lo"),
        ({"parameters": {"eta": {"bounds": [0.5, 1.2]}}}, "eta must stay below 1"),
        ({"parameters": {"eta": {"initial": 0.1, "bounds": [0.5, 0.9]}}}, "eta.initial: 0.1 is "),
        ({"parameters": {"n": {"bounds": [0.1, 0.9]}}}, "parameters.n: no dataset has a shell"),
        ({"parameters": {"tau_g": {"bounds": [1, 2], "unit": "week"}}}, "tau_g.unit: 'week'"),
        ({"parameters": {"chi": {"bounds": [0.5, 0.6], "unit": "day"}}}, "only tau_g has a unit"),
        ({"parameters": {"eta": 0.9}}, "parameters.eta: expected a table"),
        ({"parameters": {"chi": {"bounds": [-1, 1], "log": True}}}, "log = true needs positive"),
        ({"fit": {"rtol": 1e-6, "diff_step": 1e-6}}, "fit.diff_step: 1e-06 is too close to"),
        ({"fit": {"tolerance": 1}}, "fit.tolerance: unknown key"),
        ({"fit": {"residuals": "sqrt"}}, "fit.residuals: 'sqrt' is not one of"),
        ({"datasets": []}, "datasets: expected one or more"),
        ({"datasets": [{"file": "missing.csv"}]}, "missing.csv: data file not found"),
        ({"scenario": {"model": "uniform"}}, "cfg.toml: scenario.time: missing"),
        ({"scenario": 3}, "scenario: expected a file name or a table"),
        ({"scenario": "nope.toml"}, "nope.toml: scenario file not found"),
        ({"bayes": {"walkers": "many"}}, "bayes.walkers: expected an integer"),
        ({"extra": 1}, "cfg.toml: extra: unknown key"),
    ],
)
def test_bad_fit_config_gives_one_line(tmp_path, day_data, change, expected):
    cfg = config(day_data, **change)
    with pytest.raises(ParameterError) as err:  # ConfigError, or DataError for a data file
        parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path)
    msg = str(err.value)
    assert "\n" not in msg and expected in msg, msg


def test_empty_option_tables_give_the_dataclass_defaults(tmp_path, day_data):
    # the defaults are written once, in FitOptions and BayesOptions
    from swellgrow.analysis.config import BayesOptions, FitOptions

    cfg = parse_fit_config(config(day_data, fit={}, bayes={}), where="c", base_dir=tmp_path)
    assert cfg.options == FitOptions() and cfg.bayes == BayesOptions()
    assert parse_fit_config(config(day_data), where="c", base_dir=tmp_path).options == cfg.options


def test_fit_config_numbers_are_read_like_scenario_numbers(tmp_path, day_data):
    # the one reader of swellgrow's TOML files: beyond the float range or "inf", one line
    for value, expected in ((10**400, "an integer of 401 digits"), ("inf", "'inf' is not")):
        cfg = config(day_data, parameters={"eta": {"bounds": [0.5, value]}})
        with pytest.raises(ConfigError, match=r"^c: parameters\.eta\.bounds\[1\]: " + expected):
            parse_fit_config(cfg, where="c", base_dir=tmp_path)


def test_time_scale_and_free_parameters_are_required(tmp_path, day_data):
    cfg = config(day_data)
    cfg["parameters"] = {"eta": {"bounds": [0.5, 0.9]}}
    with pytest.raises(ConfigError, match="parameters.tau_g: missing: the data times are in day"):
        parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path)
    cfg["parameters"] = {"tau_g": {"value": 1.0, "unit": "day"}, "eta": {"value": 0.9}}
    with pytest.raises(ConfigError, match="parameters: no free parameter"):
        parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path)


def test_fit_config_checks_the_scenario_at_the_initial_values(tmp_path, day_data):
    cfg = config(day_data)
    cfg["parameters"]["chi"] = {"value": 50.0}
    with pytest.raises(ConfigError, match=r"dataset 'd': scenario at the initial values: mat"):
        fit(parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path))


def test_more_parameters_than_data_is_refused(tmp_path, day_data):
    cfg = config(day_data)
    cfg["scenario"]["loading"] = {"shell": dict(SHELL)}
    cfg["parameters"].update(
        eta={"bounds": [0.5, 0.99]}, n={"bounds": [0.1, 0.95]}, chi={"bounds": [0.5, 0.6]}
    )
    with pytest.raises(ConfigError, match="4 free parameters for 3 data points"):
        fit(parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path))


def test_the_estimate_does_not_depend_on_the_overall_size_of_the_errors(tmp_path):
    """Without ``absolute_sigma`` a common factor on every error changes neither the
    estimate nor its interval.  Until 2026-12-25 errors far above the data (relative
    errors from about 1e4 on) left the optimiser at the initial values, whose
    gradient was below SciPy's absolute ``gtol``, and the intervals overflowed where the
    singular values of the weighted Jacobian fell below 1e-154; errors whose
    ``1/sigma^2`` underflows are refused."""
    data = write(
        tmp_path,
        "n.csv",
        GOOD.replace(",error", "")
        .replace(",0.05\n", "\n")
        .replace(",0.1\n", "\n")
        .replace(",0.2\n", "\n"),
    )
    results = {}
    for rel in (0.05, 1e8, 1e150):
        cfg = config(data, datasets=[{"file": str(data), "relative_error": rel}])
        results[rel] = fit(parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path))
    ref = results[0.05].parameters[0]
    assert abs(ref.estimate - 1.5) > 0.01  # the fit moved from its initial value
    for rel in (1e8, 1e150):
        p = results[rel].parameters[0]
        assert p.estimate == pytest.approx(ref.estimate, rel=1e-6), rel
        assert p.std_error == pytest.approx(ref.std_error, rel=1e-4), rel
    # data that barely constrain tau_g: singular values of the weighted Jacobian near
    # 1e-155 at relative errors 5e153 (std_error was inf there)
    short = write(
        tmp_path,
        "s.csv",
        "# condition: c\n# source: s\n# time_unit: day\ntime,volume_ratio\n"
        "0,1.0\n0.05,1.04\n0.1,1.09\n",
    )
    got = []
    for rel in (0.05, 5e153):
        cfg = config(short, datasets=[{"file": str(short), "relative_error": rel}])
        got.append(fit(parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path)).parameters[0])
    assert math.isfinite(got[1].std_error)
    assert got[1].std_error == pytest.approx(got[0].std_error, rel=1e-4)
    assert got[1].estimate == pytest.approx(got[0].estimate, rel=1e-6)
    cfg = config(data, datasets=[{"file": str(data), "relative_error": 1e160}])
    with pytest.raises(ConfigError, match="underflows in double precision"):
        fit(parse_fit_config(cfg, where="cfg.toml", base_dir=tmp_path))


def test_time_scale_given_for_model_time_data_is_refused(tmp_path):
    path = write(tmp_path, "t.csv", GOOD.replace("day", "tau_g"))
    with pytest.raises(ConfigError, match="already in units of tau_g"):
        parse_fit_config(config(path), where="cfg.toml", base_dir=tmp_path)


def test_example_fit_configs_parse():
    files = sorted(EXAMPLES.glob("fit_*.toml"))
    assert len(files) >= 3
    for path in files:
        cfg = load_fit_config(path)
        assert cfg.free and all(d.data.synthetic for d in cfg.datasets), path


# ---------------------------------------------------------------------------
# parameter recovery and identifiability
# ---------------------------------------------------------------------------


def test_uniform_shell_recovers_eta_and_tau_g(tmp_path):
    """eta and the time scale from a synthetic curve against a shell (uniform model)."""
    truth = {"eta": 0.95, "tau_g": 20.0}
    scn = uniform_scenario({"shell": dict(SHELL)})
    hours = np.linspace(0.0, 100.0, 11)
    data = synthesize(
        scn, hours, relative_noise=0.03, seed=11, time_unit="hour", tau_g_seconds=20 * 3600.0
    )
    path = write_data(tmp_path / "shell.csv", data)
    cfg = {
        "scenario": scn,
        "datasets": [{"file": str(path)}],
        "parameters": {
            "eta": {"initial": 0.93, "bounds": [0.5, 0.99]},
            "tau_g": {"initial": 25.0, "bounds": [5.0, 100.0], "unit": "hour"},
        },
        "fit": {"rtol": 1e-8},
    }
    res = fit(parse_fit_config(cfg, where="cfg", base_dir=tmp_path))
    assert res.success and res.identifiable
    assert res.settings["diff_step"] == pytest.approx(1e-6)
    for name, value in truth.items():
        p = res[name]
        assert p.ci_lower < value < p.ci_upper, (name, p)
        assert p.status == "determined" and not p.at_bound
    assert res["tau_g"].unit == "hour"
    assert 0.2 < res.reduced_chi2 < 3.0
    assert res.correlation.shape == (2, 2) and abs(res.correlation[0, 1]) < 0.99
    assert len(res.datasets[0]["curve"]) == 200
    # the reported model values are those of the optimum (reused, not re-solved) ...
    ds = res.datasets[0]
    model = np.asarray(ds["model"])
    np.testing.assert_allclose((model - ds["data"]) / ds["error"], ds["residual"], rtol=1e-12)
    (scn_opt,) = res.scenarios.values()
    fresh = solve(parse_scenario(scn_opt)).J_over_J0
    np.testing.assert_allclose(model, fresh, rtol=1e-13)

    out = write_fit_outputs(res, tmp_path / "out")
    names = {p.name for p in out}
    assert {"fit.json", "parameters.csv", "residuals.csv", "curves.csv"} <= names
    assert {"fit_curves.png", "fit_residuals.png"} <= names
    saved = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert saved["parameters"][0]["name"] == "eta" and saved["identifiable"] is True
    report = format_report(res)
    assert "95% interval" in report and "all parameters determined" in report


def test_spherical_tumor_recovers_eta_and_diffusion_ratio(tmp_path):
    """eta and tau_g/tau_d from a free-growth curve of the spherical model.

    Coarse numerics for speed (40 cells, rtol 1e-5, finite-difference step 1e-3), the
    same for the synthetic data and the fit.
    """
    scn = {
        "model": "spherical",
        "material": dict(TUMOR),
        "diffusion": {"tau_g_over_tau_d": 1000.0},
        "mesh": {"n_cells": 40},
        "solver": {"rtol": 1e-5},
        "time": {"t_end": 1.0, "output": [0.0, 1.0]},
    }
    data = synthesize(scn, np.linspace(0.0, 15.0, 11), relative_noise=0.04, seed=5)
    path = write_data(tmp_path / "tumor.csv", data)
    cfg = {
        "scenario": scn,
        "datasets": [{"file": str(path)}],
        "parameters": {
            "eta": {"initial": 0.968, "bounds": [0.9, 0.99]},
            "tau_g_over_tau_d": {"initial": 700.0, "bounds": [30.0, 30000.0], "log": True},
        },
    }
    res = fit(parse_fit_config(cfg, where="cfg", base_dir=tmp_path))
    assert res.success
    assert res.settings["rtol"] == 1e-5 and res.settings["diff_step"] == pytest.approx(1e-3)
    assert res["eta"].ci_lower < 0.972 < res["eta"].ci_upper
    ratio = res["tau_g_over_tau_d"]
    assert ratio.ci_lower < 1000.0 < ratio.ci_upper
    # fitted as log10: an interval symmetric in log, asymmetric in the value
    assert ratio.ci_upper / ratio.estimate == pytest.approx(ratio.estimate / ratio.ci_lower)
    assert ratio.ci_upper - ratio.estimate > ratio.estimate - ratio.ci_lower


def test_identifiability_flag_fires_for_eta_in_free_growth(tmp_path):
    """Free uniform growth has Gamma = 1 whatever eta: eta is not determined, tau_g is."""
    data = synthesize(
        uniform_scenario(),
        np.linspace(0.0, 48.0, 9),
        relative_noise=0.05,
        seed=2,
        time_unit="hour",
        tau_g_seconds=12 * 3600.0,
    )
    path = write_data(tmp_path / "free.csv", data)
    cfg = {
        "scenario": uniform_scenario(),
        "datasets": [{"file": str(path)}],
        "parameters": {
            "eta": {"initial": 0.7, "bounds": [0.0, 0.99]},
            "tau_g": {"initial": 20.0, "bounds": [2.0, 50.0], "unit": "hour"},
        },
        "fit": {"residuals": "log"},
    }
    res = fit(parse_fit_config(cfg, where="cfg", base_dir=tmp_path))
    assert not res.identifiable
    assert res["eta"].status == "not determined" and math.isinf(res["eta"].std_error)
    assert res["tau_g"].status == "determined"
    assert res["tau_g"].ci_lower < 12.0 < res["tau_g"].ci_upper
    # J/J0 = exp(t/tau_g) whatever eta: with log residuals the fit is linear least squares
    # in 1/tau_g, weights (value/error)^2, so the estimate has a closed form
    d = read_data(path)
    w = (d.value / d.error) ** 2
    inverse = np.sum(w * d.time * np.log(d.value)) / np.sum(w * d.time**2)
    assert res["tau_g"].estimate == pytest.approx(1.0 / inverse, rel=1e-6)  # optimiser's xtol
    assert any(note.startswith("eta: not determined") for note in res.diagnosis)
    assert res.singular_values[-1] < 1e-7 * res.singular_values[0]
    assert "NOT all parameters determined" in format_report(res)


def posterior_data():
    """Seven seeded synthetic points of free uniform growth (tau_g = 12 h, 3 % noise)."""
    return synthesize(
        uniform_scenario(),
        np.linspace(0.0, 36.0, 7),
        relative_noise=0.03,
        seed=8,
        time_unit="hour",
        tau_g_seconds=12 * 3600.0,
    )


def test_bayes_posterior_agrees_with_least_squares(tmp_path):
    pytest.importorskip("emcee")
    from swellgrow.analysis import sample_posterior

    data = posterior_data()
    cfg = {
        "scenario": uniform_scenario(),
        "datasets": [{"file": str(write_data(tmp_path / "f.csv", data))}],
        "parameters": {"tau_g": {"initial": 15.0, "bounds": [5.0, 30.0], "unit": "hour"}},
        "bayes": {"walkers": 4, "steps": 12, "burn": 4, "seed": 3},
    }
    conf = parse_fit_config(cfg, where="cfg", base_dir=tmp_path)
    res = fit(conf)
    post = sample_posterior(conf, res)
    s = post["parameters"]["tau_g"]
    assert res["tau_g"].ci_lower < s["median"] < res["tau_g"].ci_upper
    assert len(post["samples"]) == 4 * 8 and 0 < post["acceptance_fraction"] <= 1
    again = sample_posterior(conf, res)
    assert again["samples"] == post["samples"]  # seeded
    files = {p.name for p in write_fit_outputs(res, tmp_path / "out")}
    assert {"posterior_samples.csv", "posterior.png"} <= files


def test_bayes_posterior_does_not_depend_on_the_overall_size_of_the_errors(tmp_path):
    """The likelihood is scaled by the reduced chi^2 in the optimiser's units: with
    errors 1e150 times the data the posterior spread is the one of errors of 3 %
    (until 2026-12-25 the clamped chi^2 flattened it to the bounds)."""
    pytest.importorskip("emcee")
    from swellgrow.analysis import sample_posterior

    data = posterior_data()
    path = write_data(tmp_path / "f.csv", dataclasses.replace(data, error=None))
    spread = {}
    for rel in (0.03, 1e150):
        cfg = {
            "scenario": uniform_scenario(),
            "datasets": [{"file": str(path), "relative_error": rel}],
            "parameters": {"tau_g": {"initial": 15.0, "bounds": [5.0, 30.0], "unit": "hour"}},
            "bayes": {"walkers": 4, "steps": 30, "burn": 10, "seed": 3},
        }
        conf = parse_fit_config(cfg, where="cfg", base_dir=tmp_path)
        res = fit(conf)
        post = sample_posterior(conf, res)["parameters"]["tau_g"]
        spread[rel] = (post["median"], post["std"], res["tau_g"].std_error)
    (m0, w0, s0), (m1, w1, s1) = spread[0.03], spread[1e150]
    assert s1 == pytest.approx(s0, rel=1e-4)
    assert m1 == pytest.approx(m0, rel=1e-3) and w1 == pytest.approx(w0, rel=0.05)
    assert w1 < 0.1 * (30.0 - 5.0)  # not the bounds


def test_bayes_without_emcee_names_the_extra(tmp_path, day_data, monkeypatch):
    import sys

    from swellgrow.analysis import sample_posterior
    from swellgrow.errors import SwellgrowError

    monkeypatch.setitem(sys.modules, "emcee", None)
    conf = parse_fit_config(config(day_data), where="cfg", base_dir=tmp_path)
    with pytest.raises(SwellgrowError, match=r"emcee: pip install \"swellgrow\[bayes\]\""):
        sample_posterior(conf, None)


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------


@pytest.fixture
def cli():
    """``swellgrow.cli.main.main``, which registers the fit and sweep commands."""
    from swellgrow.cli import main as cli_main

    return cli_main.main


def test_cli_fit_json_and_files(tmp_path, cli, capsys):
    data = synthesize(
        uniform_scenario(),
        [0.0, 1.0, 2.0, 3.0, 4.0],
        relative_noise=0.02,
        seed=1,
        time_unit="day",
        tau_g_seconds=86400.0 * 2,
    )
    write_data(tmp_path / "free.csv", data)
    (tmp_path / "base.toml").write_text(
        'model = "uniform"\n[material]\nchi = 0.55\nG_over_mustar = 4e-5\nK_over_G = "inf"\n'
        "eta = 0.95\n[time]\nt_end = 1.0\noutput = [0.0, 1.0]\n"
    )
    (tmp_path / "fit.toml").write_text(
        'scenario = "base.toml"\n[[datasets]]\nfile = "free.csv"\n'
        '[parameters.tau_g]\nbounds = [0.5, 5.0]\nunit = "day"\n'
    )
    out = tmp_path / "out"
    assert cli(["fit", str(tmp_path / "fit.toml"), "--json", "--quiet", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    tau = d["parameters"][0]
    assert tau["name"] == "tau_g" and tau["ci_lower"] < 2.0 < tau["ci_upper"]
    assert (out / "fit_curves.png").stat().st_size > 0
    assert cli(["fit", str(tmp_path / "fit.toml"), "--quiet"]) == 0
    assert "tau_g day" in capsys.readouterr().out


def test_cli_fit_bad_config_is_one_line(tmp_path, cli, capsys):
    bad = write(tmp_path, "bad.toml", 'scenario = "base.toml"\n[parameters]\n')
    assert cli(["fit", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "base.toml: scenario file not found" in err
    bad = write(tmp_path, "bad2.toml", "scenario = [")
    assert cli(["fit", str(bad)]) == 2
    assert "invalid TOML" in capsys.readouterr().err


@pytest.mark.slow
def test_example_tumor_cases_fit():
    """The two-case tumor example recovers the generating parameters (about a minute)."""
    res = fit(load_fit_config(EXAMPLES / "fit_tumor_cases.toml"), workers=2)
    assert res.identifiable
    assert res["eta"].ci_lower < 0.972 < res["eta"].ci_upper
    assert res["tau_g_over_tau_d"].ci_lower < 1000 < res["tau_g_over_tau_d"].ci_upper


def test_a_full_cache_is_cleared_without_losing_the_points_asked_for(tmp_path):
    """Past 256 cached points the cache is emptied, before, not during, a look-up."""
    from swellgrow.analysis.fit import FitProblem

    data = synthesize(uniform_scenario(), [0.0, 1.0, 2.0], relative_noise=0.05, seed=3)
    cfg = {
        "scenario": uniform_scenario(),
        "datasets": [{"file": str(write_data(tmp_path / "d.csv", data))}],
        "parameters": {"eta": {"initial": 0.9, "bounds": [0.5, 0.99]}},
        "fit": {"residuals": "log"},
    }
    problem = FitProblem(parse_fit_config(cfg, where="cfg", base_dir=tmp_path))
    z = problem.z0
    r = problem.residuals(z)
    for i in range(256):  # fill the cache with other points
        problem._cache[np.float64(i).tobytes()] = None
    # residuals, then the Jacobian's own look-up of the same point, then the report's
    np.testing.assert_array_equal(problem.residuals(z), r)
    assert problem.jacobian(z).shape == (3, 1)
    assert [p.shape for p in problem.predict(z)] == [(3,)]
    assert len(problem._cache) < 10
