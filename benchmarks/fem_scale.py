"""``benchmarks/fem.py --case scale``: the chi 0.55 sphere in the 3D octant at 1 and 2 MPI ranks.

The scenario of ``examples/fem_sphere_axisymmetric.toml`` (chi = 0.55, eta = 0.9,
tau_g/tau_d = 100, K/G = 1e6) with ``dimension = "3d"``, to ``t = 2`` (four outputs), the
stability check off (its cost is the ``check`` case's), with ``[solver] linear`` as given
(``--scale-linear``, default ``direct``):

* **strong scaling**: the built-in octant at each ``--scale-level`` (default 1: 29,798
  unknowns; level 2 has 218,174 and is not in the default) at ``np = 1`` and ``2``;
  efficiency ``T1 / (2 T2)`` of the wall clock (and of the busiest rank's CPU time);
* **weak scaling**: level 1 at ``np = 1`` against the gmsh octant ``octant_model(5, 15)``
  (56,174 unknowns, 28,087 per rank) at ``np = 2``; efficiency ``T(np 1) / T(np 2)``.

Per run: unknowns, accepted steps, Newton iterations and Krylov iterations per Newton
iteration (iterative only), wall and per-rank CPU seconds, per-rank peak resident memory
(``ru_maxrss``, which includes the form compiler's warm-up run), and the relative
difference of J/J0 at ``t = 2`` from the spherical model's.
"""

from __future__ import annotations

import json
import resource
import tempfile
from pathlib import Path
from typing import Any

T_END = 2.0
#: the weak-scaling mesh: ``gmsh_shapes.octant_model`` cells (core per edge, radial layers)
WEAK_CELLS = (5, 15)


def scale_data(bench: Any, spec: dict[str, Any]) -> dict[str, Any]:
    """The scenario of one run: ``spec`` has ``level`` or ``path``, and ``linear``."""
    data = bench._toml("fem_sphere_axisymmetric.toml")
    if "path" in spec:
        data["geometry"] = {"shape": "mesh", "dimension": "3d", "path": spec["path"]}
    else:
        data["geometry"] = {"shape": "sphere", "dimension": "3d", "refinement": spec["level"]}
    data["solver"] = dict(data.get("solver", {}), linear=spec["linear"])
    return bench._times(data, T_END, n=4)


def scale_worker(bench: Any, spec_json: str) -> None:
    """One run under mpirun (every rank runs it; rank 0 prints one ``SCALE`` JSON line)."""
    from mpi4py import MPI

    fem = bench.run_fem(scale_data(bench, json.loads(spec_json)), stability=False)
    comm = MPI.COMM_WORLD
    fem["cpu_seconds_ranks"] = comm.gather(fem["cpu_seconds"], root=0)
    # kilobytes on Linux
    fem["max_rss_mb_ranks"] = comm.gather(
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, root=0
    )
    if comm.rank == 0:
        print("SCALE " + json.dumps(fem), flush=True)


def _scale_run(bench: Any, nprocs: int, spec: dict[str, Any]) -> dict[str, Any]:
    """One :func:`scale_worker` run at ``nprocs`` ranks (``bench.run_mpi``)."""
    return bench.run_mpi(nprocs, ["--scale-worker", json.dumps(spec)], "SCALE")


def _row(bench: Any, name: str, fem: dict[str, Any], j_ref: float) -> dict[str, Any]:
    row = bench._summary(name, fem, None, None)
    st = fem["stats"]
    newton = st.get("newton_iterations", 0) or 0
    krylov = st.get("krylov_iterations")
    row["krylov_per_newton"] = krylov / newton if krylov and newton else None
    row["max_rss_mb"] = fem.get("max_rss_mb_ranks")
    j = fem["J_over_J0"][-1] if fem["J_over_J0"] else None
    reached = fem["t"][-1] if fem["t"] else 0.0
    row["J_error_t_end"] = abs(j / j_ref - 1.0) if j is not None and reached >= T_END else None
    return row


def scale_rows(
    bench: Any, quick: bool, levels: tuple[int, ...] = (1,), linear: str = "direct"
) -> list[dict[str, Any]]:
    """The strong- and weak-scaling runs (``quick``: level 0 only, no weak scaling)."""
    levels = (0,) if quick else levels
    base = scale_data(bench, {"level": levels[0], "linear": linear})
    j_ref = bench.run_spherical(base, T_END)["J_over_J0"][-1]
    rows, runs = [], {}
    for level in levels:
        for n in (1, 2):
            fem = _scale_run(bench, n, {"level": level, "linear": linear})
            runs[level, n] = fem
            rows.append(_row(bench, f"scale: octant L{level} {linear}, np = {n}", fem, j_ref))
        t1, t2 = runs[level, 1]["seconds"], runs[level, 2]["seconds"]
        rows[-1]["parallel_efficiency"] = t1 / (2 * t2)
        c1, c2 = max(runs[level, 1]["cpu_seconds_ranks"]), max(runs[level, 2]["cpu_seconds_ranks"])
        rows[-1]["cpu_efficiency"] = c1 / (2 * c2)
    if not quick and 1 in levels:
        with tempfile.TemporaryDirectory(prefix="swellgrow-scale-") as tmp:
            path = Path(tmp) / "octant.msh"
            bench.write_octant_msh(path, WEAK_CELLS)
            fem = _scale_run(bench, 2, {"path": str(path), "linear": linear})
        cells = f"{WEAK_CELLS[0]},{WEAK_CELLS[1]}"
        rows.append(_row(bench, f"scale: octant ({cells}) {linear}, np = 2", fem, j_ref))
        rows[-1]["weak_efficiency"] = runs[1, 1]["seconds"] / fem["seconds"]
    return rows


def scale_table(bench: Any, rows: list[dict[str, Any]]) -> str:
    """The table of :func:`scale_rows` (``bench``: benchmarks/fem.py, for its ``_fmt``)."""
    f = bench._fmt

    head = (
        f"{'run':<36} {'DOFs':>7} {'steps':>5} {'Newton/step':>11} {'Krylov/Newton':>13} "
        f"{'wall s':>7} {'CPU s (ranks)':>15} {'peak MB (ranks)':>16} {'J/J0 err t=2':>12} "
        f"{'efficiency':>10}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        cpu = "/".join(f"{c:.0f}" for c in r["cpu_seconds"] if c is not None)
        mem = "/".join(f"{m:.0f}" for m in r.get("max_rss_mb") or [])
        eff = r.get("parallel_efficiency", r.get("weak_efficiency"))
        lines.append(
            f"{r['case'].removeprefix('scale: '):<36} {f(r['dofs'], 'd'):>7} {r['steps']:>5d} "
            f"{f(r['newton_per_step'], '.2f'):>11} {f(r.get('krylov_per_newton'), '.1f'):>13} "
            f"{r['seconds']:>7.1f} {cpu:>15} {mem:>16} {f(r['J_error_t_end'], '.2e'):>12} "
            f"{f(eff, '.2f'):>10}"
        )
    return "\n".join(lines)
