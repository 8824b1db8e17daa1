"""``swellgrow run`` of a fem scenario: result files, ParaView fields, the shape PNG, mpirun."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from swellgrow.io.atomic import check_manifest

SCENARIO = """
model = "fem"
[material]
chi = 0.55
G_over_mustar = 4e-5
K_over_G = 1e6
eta = 0.9
[diffusion]
tau_g_over_tau_d = 100.0
[geometry]
shape = "sphere"
dimension = "axisymmetric"
refinement = 0
[time]
t_end = 0.5
output = [0.0, 0.25, 0.5]
"""


def _scenario(tmp_path: Path) -> Path:
    path = tmp_path / "sphere.toml"
    path.write_text(SCENARIO)
    return path


def test_run_out_writes_results_fields_and_shape(tmp_path):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "swellgrow", "run", str(_scenario(tmp_path)), "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for name in ("summary.json", "timeseries.csv", "results.nc", "fields.json", "shape.png"):
        assert (out / name).is_file(), name
    assert list(out.glob("*.bp")), "no ParaView (VTX) field files"
    assert check_manifest(out) == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "fem"
    assert summary["t"] == [0.0, 0.25, 0.5]
    assert summary["parameters"]["J0"] > 1.0
    index = json.loads((out / "fields.json").read_text())
    assert "u" in json.dumps(index) and "Jg" in json.dumps(index)


def test_mpirun_two_ranks_write_one_result_equal_to_serial(tmp_path, run_mpi):
    scenario = _scenario(tmp_path)
    serial = subprocess.run(
        [sys.executable, "-m", "swellgrow", "run", str(scenario), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    out = tmp_path / "out2"
    code = (
        "import sys; from swellgrow.cli.main import main; "
        f"sys.exit(main(['run', {str(scenario)!r}, '--out', {str(out)!r}]))"
    )
    run_mpi(code, nprocs=2, timeout=600)
    assert check_manifest(out) == []
    parallel = json.loads((out / "summary.json").read_text())["J_over_J0"]
    np.testing.assert_allclose(parallel, json.loads(serial.stdout)["J_over_J0"], rtol=1e-8)
