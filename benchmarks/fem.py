"""Benchmarks of the finite-element model: one command, a table, ratios to the spherical model.

    python benchmarks/fem.py            # everything (long: the tumor case and the 3D octant)
    python benchmarks/fem.py --quick    # short horizons and the coarsest meshes (minutes)
    python benchmarks/fem.py --json     # the same numbers as one JSON object
    python benchmarks/fem.py --case free --case octant   # a subset

What is measured (wall-clock seconds on this machine; it is shared and noisy, so the
spherical model runs in the same process and the time ratio to it is reported):

1. ``free``: the axisymmetric sphere of ``examples/fem_sphere_axisymmetric.toml``
   (chi = 0.55, eta = 0.9, tau_g/tau_d = 100, G/mu* = 4e-5, K/G = 1e6, free growth)
   to t = 2 tau_g; its J/J0 against the spherical model's at every output time
   (the issue's target: within 0.5%, under 20 s serial);
2. ``tumor``: tumor case A (``examples/tumor_case_A.toml``: G/mu* = 4e-5, K/G = 1e6,
   tau_g/tau_d = 1011) on the same axisymmetric sphere, as far as it goes (a
   ``ConvergenceError`` is reported with the time it stopped and the solver's
   message), against the spherical model up to there;
3. ``octant``: free growth of the 3D octant of ``examples/fem_octant_3d.toml``
   (infinitely fast diffusion: J/J0 = exp(t) exactly) to t = 5 tau_g on an octant of
   56,174 unknowns with the default pair Q2-P1disc (52,755 with Q2-Q1; the built-in
   levels 1 and 2 have 29,798 and 218,174): the built-in octant's block model with 5
   core cells per edge and 15 graded radial layers (level 1 has 4 and 12, the same
   proportions), written by gmsh into a temporary ``.msh`` file and read back as
   ``shape = "mesh"``; at 1 and 2 MPI ranks (``mpirun -np 2`` of this script), with
   the parallel efficiency T1 / (2 T2) and the difference between the two runs' J/J0.

5. ``linear``: ``[solver] linear = "iterative"`` against ``"direct"`` (MUMPS) on the
   axisymmetric sphere at levels 0-2 and the 3D octant at levels 0-1, a few steps each
   (``benchmarks/fem_linear.py``): Krylov iterations per Newton iteration, seconds per
   step and their ratio, and the difference of J/J0 between the two.

6. ``scale``: the chi 0.55 sphere in the 3D octant to t = 2 at 1 and 2 MPI ranks, strong
   scaling at the built-in levels of ``--scale-level`` (default 1) and weak scaling to a
   gmsh octant of 56,174 unknowns at np 2 (``benchmarks/fem_scale.py``; the check off).

4. ``check``: the per-step stability check's share of the CPU time of a run (the free
   sphere to t = 2 at level 1 and the built-in 3D octant to t = 1 at level 1, each run
   in this process with the check off, by the former path (every matrix and
   factorisation made anew) and by the current one (kept between checks,
   ``swellgrow.fem.inertia``), which must agree bit for bit), the seconds per check
   before and after, and the median time of one inertia count by either path and of
   the mixed undrained one on the same mesh.

``--no-stability`` switches the per-step stability check off
(``FemOptions.check_stability = False``) to measure its cost.

Every timed run follows a short run of the same scenario on the coarsest mesh, which
fills the form compiler's cache (the timings are the solver's, not the compiler's).
Columns: DOFs, accepted steps, rejected steps (error test and Newton failures),
Newton iterations per accepted step, seconds per step, total seconds, CPU seconds
(the busiest rank's: the wall clock of a shared machine also counts other jobs), the largest
relative error of J/J0 over the output times, and the time over the spherical
model's.  Only rank 0 prints.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: one axisymmetric mesh for the sphere cases (build_mesh's docstring lists its cells)
AXISYMMETRIC = {"shape": "sphere", "dimension": "axisymmetric", "refinement": 1}
#: the 3D octant's block model (core cells per edge, graded radial layers): built-in
#: level 1 is (4, 12), 29,798 unknowns; level 2 (8, 24) 218,174, too much for a shared
#: 2-core machine; (5, 15) keeps level 1's proportions at 56,174 unknowns (1250
#: hexahedra, 1581 vertices, 11261 Q2 nodes: 3 unknowns per Q2 node, 11 per vertex and
#: 4 per hexahedron with Q2-P1disc; 52,755 with Q2-Q1, 12 per vertex)
OCTANT_CELLS = (5, 15)
#: ``--quick``: level 0's (2, 6), 4442 unknowns (4263 with Q2-Q1), through the same file route
OCTANT_CELLS_QUICK = (2, 6)


def _toml(name: str) -> dict[str, Any]:
    return tomllib.loads((EXAMPLES / name).read_text())


def _scenario(data: dict[str, Any]):
    from swellgrow.scenario import parse_scenario

    return parse_scenario(data, base_dir=EXAMPLES)


def _spherical_twin(data: dict[str, Any]) -> dict[str, Any]:
    """The same scenario for ``model = "spherical"`` (its default mesh and tolerances)."""
    twin = copy.deepcopy(data)
    twin["model"] = "spherical"
    twin.pop("geometry", None)
    twin.pop("solver", None)
    return twin


def _times(data: dict[str, Any], t_end: float, n: int | None = None) -> dict[str, Any]:
    data = copy.deepcopy(data)
    outs = [t for t in data["time"].get("output", []) if t <= t_end]
    if n is not None:
        outs = list(np.linspace(0.0, t_end, n + 1))
    if not outs or outs[-1] < t_end:
        outs.append(t_end)
    data["time"] = {"t_end": float(t_end), "output": [float(t) for t in outs]}
    return data


class _Rows:
    """The rows a run reached, kept from ``on_output`` (a failed run's too)."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.J: list[float] = []

    def __call__(self, out: Any) -> None:
        self.t.append(float(out.t))
        self.J.append(float(out.row["J_over_J0"]))


def warm_up(data: dict[str, Any]) -> None:
    """Compile the run's forms first (FFCx JIT, a few seconds each, cached on disk), so
    the timed run measures the solver: a short run of the same scenario at level 0."""
    from swellgrow.errors import ConvergenceError
    from swellgrow.models.fem import solve_fem_scenario

    data = _times(data, 1e-3)
    geometry = dict(data["geometry"], refinement=0)
    if geometry["shape"] == "mesh":
        # the built-in octant has the file's cells (degree-2 hexahedra), so the same forms
        geometry = {"shape": "sphere", "dimension": geometry["dimension"], "refinement": 0}
    data["geometry"] = geometry
    try:
        solve_fem_scenario(_scenario(data))
    except ConvergenceError:
        pass  # compiled all the same


def run_fem(data: dict[str, Any], stability: bool = True, on_start=None) -> dict[str, Any]:
    """Run a fem scenario (collective) after :func:`warm_up`; what it reached, its
    statistics and time (``stability``: the per-step stability check on or off;
    ``on_start()`` is called when the timing starts)."""
    from swellgrow.errors import ConvergenceError
    from swellgrow.models.fem import solve_fem_scenario

    warm_up(data)
    if on_start is not None:
        on_start()
    scn = _scenario(data)
    rows = _Rows()
    t0, cpu0 = time.perf_counter(), time.process_time()
    message, complete, stats = "", True, {}
    try:
        options = None if stability else {"check_stability": False}
        res = solve_fem_scenario(scn, on_output=rows, fem_options=options)
        stats = dict(res.stats)
    except ConvergenceError as exc:
        complete, message = False, str(exc)
        partial = exc.partial
        stats = dict(getattr(partial, "stats", {}) or {})
    seconds = time.perf_counter() - t0
    return dict(
        t=rows.t,
        J_over_J0=rows.J,
        complete=complete,
        message=message,
        seconds=seconds,
        # this process's CPU seconds: on a loaded machine the wall clock also counts the
        # time other jobs held the cores (mpich's waits spin, so ranks > 1 count those too)
        cpu_seconds=time.process_time() - cpu0,
        stats={k: v for k, v in stats.items() if isinstance(v, int | float | str | None)},
    )


def run_spherical(data: dict[str, Any], t_end: float) -> dict[str, Any]:
    """The spherical model on the same scenario to ``t_end``, with its time."""
    from swellgrow.solve import solve

    twin = _times(_spherical_twin(data), t_end)
    t0 = time.perf_counter()
    res = solve(_scenario(twin))
    seconds = time.perf_counter() - t0
    return dict(
        t=list(map(float, res.t)), J_over_J0=list(map(float, res.J_over_J0)), seconds=seconds
    )


def compare(fem: dict[str, Any], reference) -> float | None:
    """Largest |J_fem/J_ref - 1| over the fem's output times (``reference(t) -> J``)."""
    errs = [abs(j / reference(t) - 1.0) for t, j in zip(fem["t"], fem["J_over_J0"], strict=True)]
    return max(errs) if errs else None


def _summary(name: str, fem: dict[str, Any], err: float | None, ratio: float | None) -> dict:
    st = fem["stats"]
    steps = int(st.get("steps", 0) or 0)
    return dict(
        case=name,
        dofs=st.get("dofs"),
        ranks=st.get("ranks", 1),
        steps=steps,
        rejected=int(st.get("rejected", 0) or 0) + int(st.get("newton_failures", 0) or 0),
        newton_per_step=(st.get("newton_iterations", 0) / steps) if steps else None,
        seconds_per_step=fem["seconds"] / steps if steps else None,
        seconds=fem["seconds"],
        cpu_seconds=fem.get("cpu_seconds_ranks", [fem.get("cpu_seconds")]),
        t_reached=fem["t"][-1] if fem["t"] else 0.0,
        rel_error=err,
        time_ratio=ratio,
        complete=fem["complete"],
        message=fem["message"],
    )


def case_free(quick: bool, stability: bool = True) -> dict[str, Any]:
    data = _toml("fem_sphere_axisymmetric.toml")
    data["geometry"] = dict(AXISYMMETRIC, refinement=0 if quick else 1)
    t_end = 0.5 if quick else 2.0
    data = _times(data, t_end)
    fem = run_fem(data, stability)
    sph = run_spherical(data, t_end)
    ref = dict(zip(sph["t"], sph["J_over_J0"], strict=True))
    err = compare(fem, lambda t: ref[min(ref, key=lambda s: abs(s - t))])
    return _summary("free growth, axisymmetric", fem, err, fem["seconds"] / sph["seconds"])


def case_tumor(quick: bool, stability: bool = True) -> dict[str, Any]:
    data = _toml("tumor_case_A.toml")
    data["model"] = "fem"
    data["geometry"] = dict(AXISYMMETRIC, refinement=0 if quick else 1)
    t_end = 1.0 if quick else float(data["time"]["t_end"])
    data = _times(data, t_end, n=None if not quick else 4)
    fem = run_fem(data, stability)
    reached = fem["t"][-1] if fem["t"] else 0.0
    # the spherical model to where the fem run got, at the fem's output times
    twin = _times(data, max(reached, 1e-3))
    twin["time"]["output"] = sorted({0.0, *fem["t"]} | {max(reached, 1e-3)})
    sph = run_spherical(twin, max(reached, 1e-3))
    ref = dict(zip(sph["t"], sph["J_over_J0"], strict=True))
    err = compare(fem, lambda t: ref[min(ref, key=lambda s: abs(s - t))])
    row = _summary("tumor case A, axisymmetric", fem, err, fem["seconds"] / sph["seconds"])
    row["J_over_J0_reached"] = fem["J_over_J0"][-1] if fem["J_over_J0"] else None
    return row


def write_octant_msh(path: Path, cells: tuple[int, int]) -> None:
    """The ball octant of ``cells`` = (core cells per edge, graded radial layers) as a
    gmsh file for ``shape = "mesh"``: the built-in octant's block model
    (:func:`swellgrow.fem.gmsh_shapes.octant_model`, the default grading, degree-2
    geometry) with its named groups ``surface`` and ``symmetry_x/y/z`` and the cells."""
    import gmsh

    from swellgrow.fem import gmsh_shapes
    from swellgrow.fem.meshes import DEFAULT_GRADING

    own = not gmsh.isInitialized()
    if own:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(f"octant-{cells[0]}-{cells[1]}")
        gmsh_shapes.octant_model(*cells, DEFAULT_GRADING).build(2)
        gmsh.write(str(path))
        gmsh.model.remove()
    finally:
        if own:
            gmsh.finalize()


def _octant_data(quick: bool, path: str) -> dict[str, Any]:
    data = _toml("fem_octant_3d.toml")
    data["geometry"] = {"shape": "mesh", "dimension": "3d", "path": path}
    t_end = 1.0 if quick else 5.0
    return _times(data, t_end, n=int(round(t_end * 2)))


def octant_worker(quick: bool, path: str, stability: bool) -> None:
    """One octant run (under mpirun: every rank runs it, rank 0 prints one JSON line)."""
    from mpi4py import MPI

    fem = run_fem(_octant_data(quick, path), stability)
    fem["cpu_seconds_ranks"] = MPI.COMM_WORLD.gather(fem["cpu_seconds"], root=0)
    if MPI.COMM_WORLD.rank == 0:
        print("OCTANT " + json.dumps(fem), flush=True)


def run_mpi(nprocs: int, args: list[str], tag: str) -> dict[str, Any]:
    """Run this script with ``args`` under ``mpirun -np nprocs``; the JSON its rank 0
    printed on the last line starting with ``tag`` (one thread per rank, local ranks)."""
    mpirun = Path(sys.executable).with_name("mpirun")
    cmd = [str(mpirun), "-np", str(nprocs), sys.executable, __file__, *args]
    env = dict(os.environ)
    env.setdefault("HYDRA_LAUNCHER", "fork")  # local ranks, no ssh
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")  # one thread per rank: -np 2 on 2 cores
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith(tag + " ")]
    if res.returncode != 0 or not lines:
        raise RuntimeError(f"mpirun -np {nprocs} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return json.loads(lines[-1].removeprefix(tag + " "))


def _mpirun(nprocs: int, quick: bool, path: Path, stability: bool) -> dict[str, Any]:
    args = ["--octant-worker", str(path)]
    if quick:
        args.append("--quick")
    if not stability:
        args.append("--no-stability")
    return run_mpi(nprocs, args, "OCTANT")


def case_octant(quick: bool, stability: bool = True) -> list[dict[str, Any]]:
    out = []
    with tempfile.TemporaryDirectory(prefix="swellgrow-octant-") as tmp:
        path = Path(tmp) / "octant.msh"
        write_octant_msh(path, OCTANT_CELLS_QUICK if quick else OCTANT_CELLS)
        runs = {n: _mpirun(n, quick, path, stability) for n in (1, 2)}
    for n, fem in runs.items():
        err = compare(fem, math.exp)  # fast diffusion: J/J0 = exp(t) (section 5.2)
        row = _summary(f"3D octant free growth, np = {n}", fem, err, None)
        out.append(row)
    t1, t2 = runs[1]["seconds"], runs[2]["seconds"]
    out[1]["parallel_efficiency"] = t1 / (2 * t2)
    j1, j2 = np.array(runs[1]["J_over_J0"]), np.array(runs[2]["J_over_J0"])
    if j1.shape == j2.shape and j1.size:
        out[1]["np2_vs_np1"] = float(np.max(np.abs(j2 - j1)))
    return out


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _cpu(row: dict[str, Any]) -> float | None:
    """The largest rank's CPU seconds (``None`` if not recorded)."""
    got = [c for c in row.get("cpu_seconds") or [] if c is not None]
    return max(got) if got else None


def table(rows: list[dict[str, Any]]) -> str:
    head = (
        f"{'case':<34} {'DOFs':>7} {'steps':>6} {'rej':>4} {'Newton/step':>11} "
        f"{'s/step':>7} {'total s':>8} {'CPU s':>7} {'t reached':>9} {'J/J0 error':>10} "
        f"{'time/sph':>9}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['case']:<34} {_fmt(r['dofs'], 'd'):>7} {r['steps']:>6d} {r['rejected']:>4d} "
            f"{_fmt(r['newton_per_step'], '.2f'):>11} {_fmt(r['seconds_per_step'], '.3f'):>7} "
            f"{r['seconds']:>8.1f} {_fmt(_cpu(r), '.1f'):>7} {r['t_reached']:>9.3f} "
            f"{_fmt(r['rel_error'], '.2e'):>10} "
            f"{_fmt(r['time_ratio'], '.0f'):>9}"
        )
    notes = []
    for r in rows:
        if "parallel_efficiency" in r:
            notes.append(
                f"parallel efficiency T1/(2 T2) = {r['parallel_efficiency']:.2f}; "
                f"np 2 vs np 1, max |J/J0(np 2) - J/J0(np 1)| = {_fmt(r.get('np2_vs_np1'), '.1e')}"
            )
        if r.get("J_over_J0_reached") is not None:
            notes.append(
                f"{r['case']}: J/J0 = {r['J_over_J0_reached']:.4g} at t = {r['t_reached']:.4g}"
            )
        if "extra_table" in r:
            notes.append(r["extra_table"])
        if not r["complete"]:
            notes.append(f"{r['case']}: last output t = {r['t_reached']:.4g}; {r['message']}")
    checks = [r for r in rows if "check_share_before" in r]
    if checks:
        notes.append("the per-step check, before and after (CPU seconds, this process):")
        notes.append(check_table(checks))
    return "\n".join(lines + [""] + notes)


def check_times(data: dict[str, Any], repeat: int = 5) -> dict[str, float]:
    """Median seconds of one inertia count (``count_only``) on the scenario's mesh at its
    first state: ``drained`` the conforming displacement-only check a run makes after
    every step, with its objects kept between counts (``kept``, after a first count) and
    made anew each time (``drained``, the former path), and ``undrained`` the mixed
    ``(u, q)`` one (the shape of the mixed drained check it replaced, which had ``s``
    too)."""
    from swellgrow.fem import inertia
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver
    from swellgrow.fem.stability import StabilityChecker
    from swellgrow.models.fem import fem_parameters
    from swellgrow.models.loading import ConstantPressure

    scn = _scenario(data)
    law, eps, _ = fem_parameters(scn)
    body = build_mesh(**scn.geometry.mesh_arguments())
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    checker = StabilityChecker(sol)  # what a run keeps between its checks
    out = {}
    for name, response, keep in (
        ("drained", "drained", False),
        ("kept", "drained", True),
        ("undrained", "undrained", True),
    ):
        previous = inertia.keep_between_checks(keep)
        try:
            checker.check(count_only=True, response=response)  # compile, cache
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                checker.check(count_only=True, response=response)
                times.append(time.perf_counter() - t0)
        finally:
            inertia.keep_between_checks(previous)
        out[name] = float(np.median(times))
    checker.destroy()
    sol.destroy()
    return out


def _same_run(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """The two runs reached the same states, checks and events (bit for bit)."""
    keys = ("steps", "rejected", "newton_iterations", "stability_checks")
    return (
        a["t"] == b["t"]
        and a["J_over_J0"] == b["J_over_J0"]
        and a["message"] == b["message"]
        and all(a["stats"].get(k) == b["stats"].get(k) for k in keys)
    )


def timed_checks(data: dict[str, Any], keep: bool) -> dict[str, Any]:
    """:func:`run_fem` with the check on, its calls' CPU seconds summed (``check_cpu``):
    ``stability_check`` is wrapped where the run looks it up, at each call.  ``keep``:
    :func:`swellgrow.fem.inertia.keep_between_checks`."""
    from swellgrow.fem import inertia, stability

    real = stability.stability_check
    spent = [0.0]

    def timed(*args: Any, **kwargs: Any) -> Any:
        cpu0 = time.process_time()
        try:
            return real(*args, **kwargs)
        finally:
            spent[0] += time.process_time() - cpu0

    previous = inertia.keep_between_checks(keep)
    stability.stability_check = timed
    try:
        out = run_fem(data, True, on_start=lambda: spent.__setitem__(0, 0.0))
    finally:
        stability.stability_check = real
        inertia.keep_between_checks(previous)
    out["check_cpu"] = spent[0]
    return out


def case_check(quick: bool, stability: bool = True) -> list[dict[str, Any]]:
    """The per-step check's share of a run, before and after its objects were kept.

    Three runs of each case in this process: the check off, the check by the former path
    (every matrix and factorisation made anew, :func:`swellgrow.fem.inertia.
    keep_between_checks` off) and by the current one (the short sphere case three times
    over, the run of least CPU time of each kept).  A share is the check's own CPU
    seconds (:func:`timed_checks`) over the run's, and ``1 - CPU(off) / CPU(on)`` as
    well (noisier); the two checked runs must agree bit for bit (``same``).  Then one
    count's median time at the first state.
    """
    free = _toml("fem_sphere_axisymmetric.toml")
    free["geometry"] = dict(AXISYMMETRIC, refinement=0 if quick else 1)
    octant = _toml("fem_octant_3d.toml")
    octant["geometry"] = {"shape": "sphere", "dimension": "3d", "refinement": 0 if quick else 1}
    rows = []
    # (name, scenario, t_end, repeats): the short sphere runs three times, interleaved,
    # and each variant keeps its least CPU time (the machine is shared)
    for name, data, t_end, repeat in (
        ("check: free growth, axisymmetric", free, 0.5 if quick else 2.0, 3),
        ("check: 3D octant free growth", octant, 0.5 if quick else 1.0, 1),
    ):
        data = _times(data, t_end)
        runs: dict[str, list[dict[str, Any]]] = {"off": [], "before": [], "after": []}
        for _ in range(repeat):
            runs["off"].append(run_fem(data, False))
            runs["before"].append(timed_checks(data, keep=False))
            runs["after"].append(timed_checks(data, keep=True))
        off, before, after = (min(runs[k], key=lambda r: r["cpu_seconds"]) for k in runs)
        row = _summary(name, after, None, None)
        checks = int(after["stats"].get("stability_checks", 0) or 0)
        cpu_off = off["cpu_seconds"]
        row["checks"] = checks
        row["check_cpu"] = {"off": cpu_off, "before": before["cpu_seconds"],
                            "after": after["cpu_seconds"]}  # fmt: skip
        # the check's own CPU seconds, over the run's (both measured in the same run)
        row["check_share_before"] = before["check_cpu"] / before["cpu_seconds"]
        row["check_share"] = after["check_cpu"] / after["cpu_seconds"]
        per = max(checks, 1)
        row["check_per_before"] = before["check_cpu"] / per
        row["check_per_after"] = after["check_cpu"] / per
        # the same from the run without the check (noisier: two runs' difference)
        row["check_share_off_before"] = 1.0 - cpu_off / before["cpu_seconds"]
        row["check_share_off_after"] = 1.0 - cpu_off / after["cpu_seconds"]
        pairs = zip(runs["before"], runs["after"], strict=True)
        row["check_same"] = all(_same_run(b, a) for b, a in pairs)
        row["check_repeat"] = repeat
        row["check_seconds"] = check_times(data)
        rows.append(row)
    return rows


def check_table(rows: list[dict[str, Any]]) -> str:
    """The before/after table of :func:`case_check` (CPU seconds of this process; the
    shares and seconds per check are the check's own, :func:`timed_checks`)."""
    head = (
        f"{'case':<34} {'runs':>4} {'checks':>6} {'CPU off':>8} {'CPU before':>10} "
        f"{'CPU after':>9} {'share before':>12} {'share after':>11} {'s/check before':>14} "
        f"{'s/check after':>13} {'ratio':>6} {'same':>5}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        c = r["check_cpu"]
        ratio = r["check_per_before"] / r["check_per_after"] if r["check_per_after"] > 0 else None
        lines.append(
            f"{r['case']:<34} {r['check_repeat']:>4d} {r['checks']:>6d} {c['off']:>8.1f} "
            f"{c['before']:>10.1f} {c['after']:>9.1f} {100 * r['check_share_before']:>11.0f}% "
            f"{100 * r['check_share']:>10.0f}% {r['check_per_before']:>14.3f} "
            f"{r['check_per_after']:>13.3f} {_fmt(ratio, '.1f'):>6} {str(r['check_same']):>5}"
        )
    for r in rows:
        lines.append(
            f"{r['case']}: 1 - CPU(off)/CPU(on) {100 * r['check_share_off_before']:.0f}% "
            f"before, {100 * r['check_share_off_after']:.0f}% after"
        )
        t = r["check_seconds"]
        lines.append(
            f"{r['case']}: one count at the first state {t['drained']:.4f} s before, "
            f"{t['kept']:.4f} s after ({t['drained'] / t['kept']:.1f}x); the undrained "
            f"(mixed) count {t['undrained']:.4f} s"
        )
    return "\n".join(lines)


def case_linear(quick: bool, stability: bool = True) -> list[dict[str, Any]]:
    """Direct against iterative linear solver (benchmarks/fem_linear.py; the check off)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from fem_linear import linear_rows, linear_table

    rows = linear_rows(sys.modules[__name__], quick)
    rows[-1]["extra_table"] = "linear solvers, iterative against direct:\n" + linear_table(rows)
    return rows


#: ``--scale-level``, ``--scale-linear`` (set by :func:`main`)
SCALE_OPTIONS: dict[str, Any] = {"levels": (1,), "linear": "direct"}


def case_scale(quick: bool, stability: bool = True) -> list[dict[str, Any]]:
    """Strong and weak scaling of the 3D octant (``benchmarks/fem_scale.py``; the check off)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from fem_scale import scale_rows, scale_table

    bench = sys.modules[__name__]
    rows = scale_rows(bench, quick, **SCALE_OPTIONS)
    table_text = scale_table(bench, rows)
    rows[-1]["extra_table"] = "scaling, 3D octant of the chi 0.55 sphere:\n" + table_text
    return rows


CASES = {
    "free": case_free,
    "tumor": case_tumor,
    "octant": case_octant,
    "check": case_check,
    "linear": case_linear,
    "scale": case_scale,
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="short horizons, coarsest meshes")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--case", action="append", choices=sorted(CASES), help="run only these")
    ap.add_argument(
        "--no-stability", action="store_true", help="switch the per-step stability check off"
    )
    ap.add_argument(
        "--scale-level",
        action="append",
        type=int,
        choices=(1, 2),
        help="scale case: built-in octant levels (default 1; 2 has 218,174 unknowns: hours)",
    )
    ap.add_argument(
        "--scale-linear",
        choices=("direct", "iterative"),
        default="direct",
        help="scale case: [solver] linear",
    )
    ap.add_argument("--octant-worker", metavar="MSH", help=argparse.SUPPRESS)
    ap.add_argument("--scale-worker", metavar="JSON", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    import dolfinx_solver  # noqa: F401  (before any dolfinx import of the fem model)

    stability = not args.no_stability
    SCALE_OPTIONS.update(levels=tuple(args.scale_level or (1,)), linear=args.scale_linear)
    if args.scale_worker:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from fem_scale import scale_worker

        scale_worker(sys.modules[__name__], args.scale_worker)
        return 0
    if args.octant_worker:
        octant_worker(args.quick, args.octant_worker, stability)
        return 0
    rows: list[dict[str, Any]] = []
    for name in args.case or list(CASES):
        got = CASES[name](args.quick, stability)
        rows.extend(got if isinstance(got, list) else [got])
        if not args.json:
            print(f"[{name} done]", file=sys.stderr, flush=True)
    if args.json:
        print(json.dumps({"quick": args.quick, "stability": stability, "rows": rows}, indent=1))
    else:
        print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
