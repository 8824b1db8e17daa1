"""Benchmarks of the spherical model: one command, a table, ratios against a baseline.

    python benchmarks/run.py            # everything (a few minutes: the paper baseline)
    python benchmarks/run.py --quick    # shorter baseline horizon (t_end = 2 tau_g)
    python benchmarks/run.py --json     # the same numbers as one JSON object

What is measured (wall-clock seconds on this machine; it is shared and noisy, so the
baseline runs in the same process and ratios are reported):

1. tumor free growth (case A, Table 2 groups as quoted in section 5.6: chi = 0.6,
   G/mu* = 4e-5, K/G = 1e6, eta = 0.972, tau_g/tau_d = 1000) to t = 20 tau_g with
   the default settings, and its error against a reference computed here with 800
   cells and rtol = atol = 1e-9, split into its time part (the default mesh at the
   reference tolerance) and its space part; the previous default (BDF2, 120 cells,
   rtol = 3e-6, atol = 1e-9) as a baseline in the same run;
2. the four tumor cases A-D together (Table 4 confinements, burst of D at 10.35 d);
3. the paper's algorithm as baseline: uniform mesh of 200 cells, the equilibrium
   re-solved (monolithic Newton here, where the paper staggered two solvers) at
   every stage of fixed-step RK4 with dt = 1e-3 (appendix C), with its error;
4. cost against the number of cells and against t_end;
5. the transient diffusion-consumption solve at tau_g/tau_d = 1000 to t = 10 tau_g.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from swellgrow import parameters as parameter_sets
from swellgrow.models import spherical as S
from swellgrow.models.loading import ConstantPressure
from swellgrow.numerics import spherical_fv as fv
from swellgrow.numerics.bdf import BDF, BDFOptions
from swellgrow.numerics.mesh import RadialMesh
from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

TUMOR = {"chi": 0.6, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.972}  # section 5.6
#: Cases A-D (Tables 2 and 4); their confinements come from the stored parameter set.
TUMOR_SET = parameter_sets.load("tumor")


def scenario(t_end=20.0, case="A", mesh=None, solver=None, diffusion=None):
    """Tumor ``case`` with the groups as quoted in section 5.6, output at 0 and ``t_end``."""
    return parse_scenario(
        TUMOR_SET.case_scenario(
            case,
            material=TUMOR,
            diffusion={"tau_g_over_tau_d": 1000.0, **(diffusion or {})},
            time={"t_end": t_end, "output": [0.0, t_end]},
            mesh=mesh,
            solver=solver,
        )
    )


def timings(fn, repeat=1):
    """Wall-clock seconds of ``repeat`` calls, and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return np.array(times), out


def timed(fn, repeat=1, stat=min):
    times, out = timings(fn, repeat)
    return float(stat(times)), out


REFERENCE_MESH = {"n_cells": 800, "grading": 1000.0}
TIGHT = {"rtol": 1e-9, "atol": 1e-9}
#: The defaults before the variable-order BDF (for the ratio in the same run).
PREVIOUS_DEFAULT = dict(
    mesh={"n_cells": 120, "grading": 1000.0}, solver={"order": 2, "rtol": 3e-6, "atol": 1e-9}
)


def paper_baseline(t_end: float, n_cells: int = 200, dt: float = 1e-3) -> float:
    """J_bar/J_bar0 at t_end by the paper's scheme: uniform mesh, RK4 on the growth
    stretches, equilibrium solved to convergence at every stage."""
    scn = scenario(t_end=t_end)
    p, _ = S.spherical_parameters(scn)
    model = fv.SphericalFV(p, RadialMesh.uniform(n_cells), ConstantPressure(0.0).pressure)
    solver = BDF(
        model.residual,
        model.n,
        model.differential,
        fv.LOWER,
        fv.UPPER,
        BDFOptions(rtol=1e-8, atol=1e-10),
        batched=True,
    )
    x = S.consistent_state(model, solver, S.uniform_guess(model, p), 0.0, np.zeros(model.n))
    j0 = float(model.fields(0.0, x)["J_bar"])
    growth = model.differential  # the a and b components (equilibrated diffusion)

    def _equilibrate(state, t):
        guess = x.copy()
        guess[growth] = state[growth]
        return S.consistent_state(model, solver, guess, t, state, reuse_jacobian=True)

    def rates(t, state):
        """Growth rates at a growth state, after re-equilibrating the other fields."""
        nonlocal x
        x = _equilibrate(state, t)
        res = model.residual(t, x, np.zeros_like(x))  # growth rows hold -(rate)
        return -res[growth]

    t = 0.0
    steps = int(round(t_end / dt))
    for _ in range(steps):
        y = x.copy()
        k1 = rates(t, y)
        y2 = y.copy()
        y2[growth] += 0.5 * dt * k1
        k2 = rates(t + 0.5 * dt, y2)
        y3 = y.copy()
        y3[growth] += 0.5 * dt * k2
        k3 = rates(t + 0.5 * dt, y3)
        y4 = y.copy()
        y4[growth] += dt * k3
        k4 = rates(t + dt, y4)
        y_new = y.copy()
        y_new[growth] += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x = _equilibrate(y_new, t + dt)
        t += dt
    return float(model.fields(t, x)["J_bar"]) / j0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="baseline to t = 2 tau_g only")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)
    rows: list[tuple[str, str, str]] = []
    out: dict[str, object] = {}

    def row(name, value, note=""):
        rows.append((name, value, note))
        if not args.json:
            print(f"{name:<46} {value:>22}  {note}", flush=True)

    # 1. reference and default run for case A
    t_ref, ref = timed(lambda: solve(scenario(mesh=REFERENCE_MESH, solver=TIGHT)))
    j_ref = float(ref.J_over_J0[-1])
    times, res = timings(lambda: solve(scenario()), repeat=5)
    t_def, best = float(np.median(times)), float(times.min())
    j_def = float(res.J_over_J0[-1])
    err = j_def / j_ref - 1
    j_time = float(solve(scenario(solver=TIGHT)).J_over_J0[-1])  # default mesh, tight
    t_prev, prev = timed(lambda: solve(scenario(**PREVIOUS_DEFAULT)), repeat=5, stat=np.median)
    err_prev = float(prev.J_over_J0[-1]) / j_ref - 1
    out["case_A"] = dict(
        seconds=t_def,
        best_seconds=best,
        J_over_J0=j_def,
        reference=j_ref,
        rel_error=abs(err),
        time_error=j_def / j_time - 1,
        space_error=j_time / j_ref - 1,
        reference_seconds=t_ref,
        stats=res.stats,
        previous_default=dict(seconds=t_prev, rel_error=abs(err_prev), stats=prev.stats),
    )
    row("case A to t=20: J/J0 (default)", f"{j_def:.6g}", f"reference {j_ref:.6g} ({t_ref:.1f} s)")
    row(
        "case A: relative error",
        f"{err:.2e}",
        f"target |.| < 1e-3; time part {j_def / j_time - 1:.2e}, space {j_time / j_ref - 1:.2e}",
    )
    row(
        "case A: time [s] (median of 5)",
        f"{t_def:.3f}",
        f"target < 0.3 s; best of 5 {best:.3f}; {res.stats['steps']} steps, "
        f"{res.stats['jacobians']} Jacobians",
    )
    row(
        "  previous default (BDF2, 120 cells)",
        f"{t_prev:.3f}",
        f"error {err_prev:.2e}; ratio previous/default {t_prev / t_def:.2f}",
    )

    # 2. all four tumor cases
    def four():
        return {k: solve(scenario(case=k)).J_over_J0[-1] for k in TUMOR_SET.cases}

    t4, finals = timed(four, repeat=2)
    out["cases_ABCD"] = dict(seconds=t4, J_over_J0={k: float(v) for k, v in finals.items()})
    row("cases A-D together: time [s]", f"{t4:.3f}", "target < 2 s")

    # 3. the paper's algorithm
    t_base_end = 2.0 if args.quick else 20.0
    t_base, j_base = timed(lambda: paper_baseline(t_base_end))
    if t_base_end != 20.0:
        sub_ref = solve(scenario(t_end=t_base_end, mesh=REFERENCE_MESH, solver=TIGHT)).J_over_J0[-1]
        t_ours, ours = timed(lambda: solve(scenario(t_end=t_base_end)), repeat=3)
        ours_j = float(ours.J_over_J0[-1])
    else:
        sub_ref, t_ours, ours_j = j_ref, t_def, j_def
    base_err, our_err = abs(j_base / sub_ref - 1), abs(ours_j / sub_ref - 1)
    out["paper_baseline"] = dict(
        t_end=t_base_end,
        seconds=t_base,
        J_over_J0=j_base,
        rel_error=base_err,
        ours_seconds=t_ours,
        ours_rel_error=our_err,
        speedup=t_base / t_ours,
    )
    row(
        f"paper baseline (N=200, RK4 dt=1e-3) to t={t_base_end:g}",
        f"{t_base:.2f} s",
        f"error {base_err:.2e}",
    )
    row("  swellgrow default, same horizon", f"{t_ours:.3f} s", f"error {our_err:.2e}")
    row("  speed ratio baseline/swellgrow", f"{t_base / t_ours:.0f}x", "")

    # 4. scaling
    scaling = {}
    for n in (50, 100, 200, 400):
        tn, rn = timed(lambda n=n: solve(scenario(mesh={"n_cells": n, "grading": 1000.0})))
        e = abs(rn.J_over_J0[-1] / j_ref - 1)
        scaling[f"N={n}"] = dict(seconds=tn, rel_error=e, steps=rn.stats["steps"])
        row(
            f"  N = {n} cells, t_end = 20",
            f"{tn:.3f} s",
            f"error {e:.2e}, {rn.stats['steps']} steps",
        )
    for te in (5.0, 10.0, 20.0, 40.0):
        tt, rt = timed(lambda te=te: solve(scenario(t_end=te)))
        scaling[f"t_end={te:g}"] = dict(seconds=tt, steps=rt.stats["steps"])
        row(f"  t_end = {te:g}, default mesh", f"{tt:.3f} s", f"{rt.stats['steps']} steps")
    out["scaling"] = scaling

    # 5. transient diffusion-consumption
    ttr, rtr = timed(lambda: solve(scenario(t_end=10.0, diffusion={"transient": True})))
    _, req = timed(lambda: solve(scenario(t_end=10.0)))
    diff = float(rtr.J_over_J0[-1] / req.J_over_J0[-1] - 1)
    out["transient"] = dict(
        seconds=ttr,
        J_over_J0=float(rtr.J_over_J0[-1]),
        equilibrated=float(req.J_over_J0[-1]),
        rel_difference=diff,
        stats=rtr.stats,
    )
    row(
        "transient diffusion, tau=1000, to t=10",
        f"{ttr:.3f} s",
        f"target < 10 s; J/J0 {rtr.J_over_J0[-1]:.5g} vs equilibrated {req.J_over_J0[-1]:.5g}",
    )
    if args.json:
        print(json.dumps(out, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
