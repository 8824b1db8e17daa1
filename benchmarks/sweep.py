"""Benchmark: a sweep of the spherical tumor model, serial against local processes.

    python benchmarks/sweep.py                  # 1000 points (about 10-15 minutes on 2 cores)
    python benchmarks/sweep.py --points 100     # a shorter run
    python benchmarks/sweep.py --modes serial,processes,dask --json

The points are a Latin hypercube (seeded) over eta in [0.95, 0.98] and tau_g/tau_d in
[300, 3000] (log-uniform) around the tumor values of the paper's section 5.5 (chi = 0.6,
G/mu* = 4e-5, K/G = 1e6), free growth to t = 20 tau_g with the model's default mesh and
tolerance unless --cells / --t-end / --rtol say otherwise.  Each mode runs the same
points through swellgrow.analysis.sweep.run_sweep; the table reports the wall-clock
time (sampling, dispatch and gathering included), the throughput and the throughput
per core (points/s divided by the number of worker processes), and checks that every
mode gives bitwise the same numbers as the first.  The machine is shared and noisy:
compare modes of one run, not runs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from swellgrow.analysis.config import parse_sweep_config
from swellgrow.analysis.sweep import run_sweep
from swellgrow.scenario.schema import MeshSpec


def config(points: int, cells: int | None, t_end: float, rtol: float | None, seed: int):
    scenario = {
        "model": "spherical",
        "material": {"chi": 0.6, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.972},
        "diffusion": {"tau_g_over_tau_d": 1000.0},
        "time": {"t_end": t_end, "output": [0.0, t_end / 4, t_end / 2, t_end]},
    }
    if cells is not None:
        scenario["mesh"] = {"n_cells": cells}
    if rtol is not None:
        scenario["solver"] = {"rtol": rtol}
    return parse_sweep_config(
        {
            "scenario": scenario,
            "sweep": {"method": "latin_hypercube", "points": points, "seed": seed},
            "parameters": {
                "eta": {"bounds": [0.95, 0.98]},
                "tau_g_over_tau_d": {"bounds": [300.0, 3000.0], "log": True},
            },
        },
        where="benchmark",
    )


def numbers(ds) -> dict[str, np.ndarray]:
    return {k: ds[k].values for k in ds.data_vars if ds[k].dtype.kind == "f" and k != "seconds"}


def same(a, b) -> bool:
    na, nb = numbers(a), numbers(b)
    return na.keys() == nb.keys() and all(np.array_equal(na[k], nb[k], equal_nan=True) for k in na)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=1000, help="number of points (default 1000)")
    ap.add_argument("--workers", type=int, default=2, help="processes of the parallel modes")
    ap.add_argument(
        "--modes", default="serial,processes", help="comma list of serial, processes, dask"
    )
    ap.add_argument("--cells", type=int, help="mesh cells (default: the model's)")
    ap.add_argument("--t-end", type=float, default=20.0, help="end time / tau_g (default 20)")
    ap.add_argument("--rtol", type=float, help="solver tolerance (default: the model's)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="print the rows as one JSON object")
    args = ap.parse_args(argv)
    cfg = config(args.points, args.cells, args.t_end, args.rtol, args.seed)

    rows, first = [], None
    for mode in [m.strip() for m in args.modes.split(",") if m.strip()]:
        if mode == "serial":
            kw, cores = {"workers": 1}, 1
        elif mode == "processes":
            kw, cores = {"workers": args.workers}, args.workers
        elif mode == "dask":
            kw, cores = {"workers": args.workers, "scheduler": "local"}, args.workers
        else:
            ap.error(f"unknown mode {mode!r}")
        print(f"running {mode} ({cores} core(s), {args.points} points) ...", file=sys.stderr)
        t0 = time.perf_counter()
        ds = run_sweep(cfg, **kw)
        wall = time.perf_counter() - t0
        ok = int(ds.attrs["n_ok"])
        solve_s = float(ds["seconds"].sum())
        first = ds if first is None else first
        rows.append(
            dict(
                mode=mode,
                cores=cores,
                points=args.points,
                ok=ok,
                wall_s=wall,
                points_per_s=args.points / wall,
                points_per_s_per_core=args.points / wall / cores,
                mean_solve_s=solve_s / args.points,
                identical_to_first=same(first, ds),
            )
        )
    base = rows[0]["points_per_s"] if rows else 1.0
    for r in rows:
        r["speedup"] = r["points_per_s"] / base
        r["efficiency"] = r["speedup"] / r["cores"] * rows[0]["cores"]
    if args.json:
        print(json.dumps({"cpu_count": os.cpu_count(), "rows": rows}))
        return 0
    cells = args.cells or MeshSpec.n_cells
    print(
        f"sweep of the spherical tumor model: {args.points} points (Latin hypercube over eta "
        f"and tau_g/tau_d), {cells} cells, t_end = {args.t_end:g} tau_g, {os.cpu_count()} CPUs"
    )
    head = (
        f"{'mode':<10} {'cores':>5} {'ok':>6} {'wall s':>9} {'points/s':>9} "
        f"{'points/s/core':>14} {'s/point':>8} {'speed-up':>9} {'efficiency':>10} {'same':>5}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['mode']:<10} {r['cores']:>5} {r['ok']:>6} {r['wall_s']:>9.1f} "
            f"{r['points_per_s']:>9.3f} {r['points_per_s_per_core']:>14.3f} "
            f"{r['mean_solve_s']:>8.3f} {r['speedup']:>9.2f} {r['efficiency']:>10.2f} "
            f"{'yes' if r['identical_to_first'] else 'NO':>5}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
