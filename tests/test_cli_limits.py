"""The ``swellgrow limits`` command."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from swellgrow.cli.main import main
from swellgrow.physics import limits as L

BASE_KEYS = {
    "dmu0_crit",
    "dmu0",
    "eta",
    "phi_free",
    "Js_free",
    "phi_crit",
    "Js_crit",
    "Js_max",
    "P_homeostatic",
    "f_star",
}


def run_json(capsys, *args):
    assert main(["limits", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_limits_json_has_the_documented_keys(capsys):
    out = run_json(capsys, "--chi", "0.6", "--eta", "0.972", "--g", "4e-5")
    assert BASE_KEYS <= set(out)
    assert not {"phi_eq", "Js_eq", "growth_rate"} & set(out)
    dmu0, _ = L.conversion_energy(0.6, 4e-5, eta=0.972)
    assert out["P_homeostatic"] == pytest.approx(L.p_homeostatic(0.6, dmu0, 4e-5), rel=1e-14)
    assert out["Js_crit"] == pytest.approx(1 / out["phi_crit"], rel=1e-15)


def test_limits_with_pressure_and_dmu0(capsys):
    out = run_json(capsys, "--chi", "0.55", "--dmu0", "-0.3", "--g", "4e-5", "--pb", "10")
    assert {"phi_eq", "Js_eq", "growth_rate"} <= set(out)
    assert out["dmu0"] == -0.3
    assert out["phi_eq"] == pytest.approx(L.phi_eq(10, 0.55, 4e-5), rel=1e-15)
    assert out["growth_rate"] == pytest.approx(L.growth_rate(10, 0.55, -0.3, 4e-5), rel=1e-15)
    assert 0 < out["growth_rate"] < 1  # pressure slows growth without stopping it


def test_infinite_values_are_strict_json(capsys):
    out = run_json(capsys, "--chi", "0.3", "--eta", "0.5", "--g", "4e-5")
    assert out["Js_max"] == "inf"


def test_table_output_names_quantities(capsys):
    assert main(["limits", "--chi", "0.6", "--eta", "0.9", "--g", "4e-5", "--pb", "1"]) == 0
    text = capsys.readouterr().out
    assert "homeostatic pressure" in text and "growth_rate" in text


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--chi", "0.6", "--eta", "1.2", "--g", "4e-5"], "never feasible"),
        (
            ["--chi", "0.3", "--eta", "0.5", "--g", "4e-5", "--pb", "-100"],
            "no swelling equilibrium",
        ),
        (["--chi", "0.3", "--eta", "0.5", "--g", "-1"], "G/mu"),
    ],
)
def test_errors_are_one_line_with_exit_status_2(capsys, args, match):
    assert main(["limits", *args]) == 2
    err = capsys.readouterr().err
    assert match in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_argument_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["limits", "--chi", "abc", "--eta", "0.5", "--g", "1e-4"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["limits", "--chi", "0.5", "--eta", "0.5", "--dmu0", "0.1", "--g", "1e-4"])
    assert exc.value.code == 2


def test_console_script_help_runs():
    res = subprocess.run(
        [sys.executable, "-m", "swellgrow.cli.main", "limits", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0
    assert "homeostatic" in res.stdout
