"""The benchmark script runs and its accuracy claims hold (its timings are not tested)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "run.py"


@pytest.mark.slow
def test_benchmark_runs_and_meets_the_accuracy_target():
    res = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out) == {"case_A", "cases_ABCD", "paper_baseline", "scaling", "transient"}
    a = out["case_A"]
    # within 0.1% of the reference, and without the time and space errors cancelling
    assert abs(a["rel_error"]) < 1e-3
    assert abs(a["time_error"]) < 5e-4 and abs(a["space_error"]) < 5e-4
    assert a["stats"]["n_cells"] == 200 and a["stats"]["rejected_steps"] <= 5
    assert set(out["cases_ABCD"]["J_over_J0"]) == {"A", "B", "C", "D"}
    # --quick stops the paper baseline at t = 2, before the thin rim that makes its
    # uniform mesh inaccurate: only that it ran and measured both errors is checked
    base = out["paper_baseline"]
    assert base["t_end"] == 2.0 and 0 < abs(base["rel_error"]) < 1e-3
    assert 0 < abs(base["ours_rel_error"]) < 1e-3
    assert abs(out["transient"]["rel_difference"]) < 0.05


def _run_json(script: str, *args: str) -> dict:
    path = SCRIPT.with_name(script)
    res = subprocess.run(
        [sys.executable, str(path), *args], capture_output=True, text=True, check=False
    )
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


@pytest.mark.slow
def test_output_benchmark_lists_every_phase_and_small_summary():
    out = _run_json("outputs.py", "--quick", "--json")
    assert "solve (baseline)" in out["phases"]
    assert {"summary.json", "profiles.csv", "results.nc"} <= set(out["bytes"])
    assert out["bytes"]["summary.json"] < 100_000


@pytest.mark.slow
def test_fem_benchmark_runs_and_meets_its_accuracy_claims():
    # only whether it is installed: importing dolfinx here would need the PyPI wheel's
    # dolfinx_solver first, and the script runs in its own process anyway
    if importlib.util.find_spec("dolfinx") is None:
        pytest.skip("DOLFINx is not installed")
    rows = {row["case"]: row for row in _run_json("fem.py", "--quick", "--json")["rows"]}
    free = rows["free growth, axisymmetric"]
    assert free["complete"] and abs(free["rel_error"]) < 5e-3
    octant = rows["3D octant free growth, np = 2"]
    assert octant["np2_vs_np1"] < 1e-8
    # the octant goes through the benchmark's own .msh file (shape = "mesh"): --quick's
    # block model is level 0's, so it has level 0's 3 unknowns per Q2 node (857), 11 per
    # vertex (141: s, m and the 9 growth components) and 4 per hexahedron (80: q, linear
    # and discontinuous, the default Q2-P1disc pair)
    assert octant["dofs"] == 3 * 857 + 11 * 141 + 4 * 80 and octant["ranks"] == 2
    assert octant["complete"] and abs(octant["rel_error"]) < 5e-3  # J/J0 = exp(t)
    assert len(octant["cpu_seconds"]) == 2 and min(octant["cpu_seconds"]) > 0


def test_contact_benchmark_runs_the_augmented_lagrangian_in_the_cavity():
    """``benchmarks/contact.py --case cavity``: no VI row (a curved wall), the penalty
    lets the body in by about P/k where the augmented Lagrangian closes the nodes to
    its tolerance and J/J0 to the cavity's volume (level 0, to day 1, just full); its
    ``--json`` is valid JSON (NaN as "nan", as swellgrow's ``strict_dumps`` writes it)."""
    if importlib.util.find_spec("dolfinx") is None:
        pytest.skip("DOLFINx is not installed")
    out = _run_json(
        "contact.py",
        *("--case", "cavity", "--days", "1.0", "--dt", "0.25", "--smoothing", "1e-3"),
        *("--penalty", "6000", "--augmented", "6000", "--continue", "--json"),
    )
    rows = {row["method"]: row for row in out["rows"]}
    assert set(rows) == {"penalty", "augmented"} and out["richardson"] is None
    pen, aug = rows["penalty"], rows["augmented"]
    for row in (pen, aug):
        assert row["complete"] and row["day"] == pytest.approx(1.0)
    assert aug["penetration"] <= 1.5e-6 < 1e-3 < pen["penetration"]
    assert abs(aug["J_over_bound"] - 1.0) < 1e-5 < 1e-3 < pen["J_over_bound"] - 1.0
