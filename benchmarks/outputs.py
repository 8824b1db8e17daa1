"""Benchmark of ``swellgrow run FILE --out DIR``: where the time goes, and the file sizes.

    python benchmarks/outputs.py                 # tumor case A (41 output times)
    python benchmarks/outputs.py --quick         # one repetition of each phase
    python benchmarks/outputs.py --json          # the same numbers as one JSON object
    python benchmarks/outputs.py --scenario examples/uniform_free.toml

What is measured (wall-clock seconds on this machine; it is shared and noisy, so the
solve of the same scenario is the baseline, measured in the same run, and every
phase is also given as a ratio to it):

1. the whole command in a fresh process, as a user runs it: ``run --out`` with and
   without ``--no-plots``, ``run --json``, and the start-up alone (``--version``,
   ``run --help``, against ``python -c pass``);
2. the phases of ``run --out`` in this process, in the order the command runs them:
   reading the scenario, the solve, the result table, each file written, the
   manifest, the first import of xarray and of matplotlib (paid once per command),
   the NetCDF file and the plots;
3. the size of every file of the result folder.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "examples" / "tumor_case_A.toml"
#: The command's entry point in this interpreter (what the ``swellgrow`` script runs).
COMMAND = [sys.executable, "-m", "swellgrow"]


def timings(fn, repeat=1):
    """Wall-clock seconds of ``repeat`` calls, and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return np.array(times), out


def timed(fn, repeat=1):
    """The median of ``repeat`` timings (the machine is shared: the median resists a spike)."""
    times, out = timings(fn, repeat)
    return float(np.median(times)), out


def command(args, repeat=1) -> float:
    """Median wall time of the command ``args`` in a fresh process (its output discarded)."""

    def once():
        res = subprocess.run(args, capture_output=True, text=True, check=False)
        if res.returncode != 0:
            raise SystemExit(f"{' '.join(map(str, args))} failed:\n{res.stderr}")

    return timed(once, repeat)[0]


def end_to_end(scenario: Path, repeat: int) -> dict[str, float]:
    out: dict[str, float] = {}
    out["python -c pass"] = command([sys.executable, "-c", "pass"], repeat)
    out["swellgrow --version"] = command([*COMMAND, "--version"], repeat)
    out["swellgrow run --help"] = command([*COMMAND, "run", "--help"], repeat)
    out["swellgrow run FILE --json"] = command([*COMMAND, "run", str(scenario), "--json"], repeat)
    with tempfile.TemporaryDirectory() as tmp:
        for name, extra in (("run --out", []), ("run --out --no-plots", ["--no-plots"])):

            def run(extra=extra):
                folder = Path(tmp) / "out"
                shutil.rmtree(folder, ignore_errors=True)
                return [*COMMAND, "run", str(scenario), "--out", str(folder), *extra]

            out[f"swellgrow {name}"] = float(np.median([command(run()) for _ in range(repeat)]))
    return out


def phases(scenario_path: Path, repeat: int, folder: Path) -> tuple[dict[str, float], dict]:
    """The phases of ``run --out`` in this process (first-use imports as their own rows)."""
    t: dict[str, float] = {}
    t0 = time.perf_counter()
    from swellgrow.io import results as R
    from swellgrow.io.atomic import ResultSet
    from swellgrow.io.jsonout import dumps_lines
    from swellgrow.io.present import result_dict
    from swellgrow.scenario import load_scenario
    from swellgrow.solve import solve

    t["import swellgrow (scenario, solve, io)"] = time.perf_counter() - t0
    t["read the scenario"], scn = timed(lambda: load_scenario(scenario_path), repeat)
    solve(scn)  # warm-up: the first solve pays for lazy imports inside the models
    t["solve (baseline)"], result = timed(lambda: solve(scn), max(repeat, 3))
    t["result table (result_dict)"], d = timed(lambda: result_dict(result, scn), repeat)
    files = ResultSet(folder, meta={"model": d["model"]})
    summary = R.summary_dict(d, scn.source)
    writers = {
        "timeseries.csv": lambda fh: R._timeseries(fh, d, scn.source),
        "summary.json": lambda fh: fh.write(dumps_lines(summary) + "\n"),
    }
    if "profiles" in d:
        writers["profiles.csv"] = lambda fh: R._profiles(fh, d, scn.source)
    for name, writer in writers.items():
        t[name], _ = timed(lambda name=name, writer=writer: files.write(name, writer), repeat)
    t["manifest.json"], _ = timed(files.commit, repeat)
    t0 = time.perf_counter()
    try:
        import h5netcdf  # noqa: F401
        import xarray  # noqa: F401

        t["first import of xarray, h5netcdf"] = time.perf_counter() - t0
        from swellgrow.io.netcdf import write_netcdf

        nc = lambda: write_netcdf(folder / "results.nc", result, scn, files=files)  # noqa: E731
        t["results.nc"], _ = timed(nc, repeat)
    except ImportError:
        pass
    t0 = time.perf_counter()
    try:
        import matplotlib.figure  # noqa: F401

        t["first import of matplotlib"] = time.perf_counter() - t0
        from swellgrow.io.plots import plot_summary

        full = dict(d, scenario=scn.source)
        series = {k: v for k, v in full.items() if k not in R.PROFILE_KEYS}
        t["timeseries.png"], _ = timed(lambda: plot_summary(series, folder), repeat)
        if "profiles" in d:
            both, _ = timed(lambda: plot_summary(full, folder), repeat)
            t["profiles.png"] = max(both - t["timeseries.png"], 0.0)
    except ImportError:
        pass
    return t, result.stats


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", type=Path, default=DEFAULT, help="scenario file (TOML)")
    ap.add_argument("--quick", action="store_true", help="each phase once (default: median of 3)")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else 3
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "phases"
        t, stats = phases(args.scenario, repeat, folder)
        sizes = {p.name: p.stat().st_size for p in sorted(folder.iterdir())}
    whole = end_to_end(args.scenario, repeat)
    base = t["solve (baseline)"]
    out = {
        "scenario": str(args.scenario),
        "solve_seconds": base,
        "solver_stats": stats,
        "phases": t,
        "commands": whole,
        "bytes": sizes,
    }
    if args.json:
        print(json.dumps(out, indent=1, default=float))
        return 0
    print(f"{args.scenario.name}: the phases of run --out (median of {repeat}; ratio to solve)")
    for name, seconds in t.items():
        print(f"  {name:<40} {seconds:>8.3f} s  {seconds / base:>7.2f} x solve")
    print(f"  {'sum of the phases':<40} {sum(t.values()):>8.3f} s")
    print("whole commands in a fresh process")
    for name, seconds in whole.items():
        print(f"  {name:<40} {seconds:>8.3f} s  {seconds / base:>7.2f} x solve")
    print("result files")
    for name, size in sizes.items():
        print(f"  {name:<40} {size / 1e3:>8.1f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
