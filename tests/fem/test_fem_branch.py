"""Branch switching at an onset of the stability check (``after_instability = "branch"``).

* the perturbation: its largest nodal displacement is the amplitude asked for, in
  units of ``R0``; the growth tensor carries it so that ``F F^g^-1`` is unchanged (up
  to the interpolation of ``F^g``); the other fields and the held dofs are untouched;
  the sign does not depend on the eigenvector's; an amplitude that is not small
  against the surface cells is refused;
* the wrinkling film (swellgrow.fem.mesh_film, the study of docs/fem_studies.md): the
  perfect film, with no geometric imperfection, reaches the wrinkled branch after its
  onset, and equals the imperfection method (a Gaussian bump of 1 % of h, the check
  off) within the bump's own effect on the amplitude, in the same wave.
"""

from __future__ import annotations

import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401, E402  (must precede dolfinx)

# isort: split
import numpy as np  # noqa: E402
import ufl  # noqa: E402
from dolfinx import fem  # noqa: E402
from mpi4py import MPI  # noqa: E402

from swellgrow.errors import ParameterError  # noqa: E402
from swellgrow.fem import branch, forms  # noqa: E402
from swellgrow.fem.meshes import build_mesh  # noqa: E402
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver  # noqa: E402
from swellgrow.fem.stability import stability_check  # noqa: E402
from swellgrow.models.loading import ConstantPressure  # noqa: E402
from swellgrow.models.spherical import spherical_parameters  # noqa: E402
from swellgrow.scenario.load import parse_scenario  # noqa: E402

MATERIAL = {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.9}


@pytest.fixture(scope="module")
def grown():
    """A level-0 half-disc at t = 0 with a grown-looking state and its lowest mode."""
    scn = parse_scenario(
        {
            "model": "spherical",
            "material": MATERIAL,
            "diffusion": {"tau_g_over_tau_d": "inf"},
            "time": {"t_end": 1.0, "output": [0.0, 1.0]},
        }
    )
    p, _ = spherical_parameters(scn)
    sol = FemSolver(
        FemProblem(p.law, p.eps),
        build_mesh("sphere", "axisymmetric", 0),
        ConstantPressure(0.0),
        FemOptions(),
    )
    sol.initial_state()
    rep = stability_check(sol, n=1)
    return sol, rep.mode


def _elastic(sol):
    """``F F^g^-1`` of the state as a UFL tensor (what the perturbation leaves alone)."""
    u, G = ufl.split(sol.w)[0], ufl.split(sol.w)[forms.field_index("G")]
    return sol.kin.deformation_gradient(u) * ufl.inv(sol.kin.tensor(G))


def _norm2(sol, expr) -> float:
    form = fem.form(ufl.inner(expr, expr) * sol.kin.weight * sol.dx)
    return sol.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)


def test_the_perturbation_has_the_amplitude_asked_for(grown):
    sol, mode = grown
    x0 = sol.w.x.array.copy()
    amplitude = 1e-3
    assert branch.check_amplitude(sol, amplitude) > 10 * amplitude
    fe0 = fem.Function(sol.V)
    fe0.x.array[:] = x0
    applied = branch.perturb(sol, mode, amplitude)
    x1 = sol.w.x.array.copy()
    Vu, u_map = sol.V.sub(0).collapse()
    u_map = np.asarray(u_map).ravel()
    du = (x1 - x0)[u_map].reshape(-1, 2)
    # the largest nodal displacement of the perturbation is the amplitude, in R0
    assert applied == pytest.approx(amplitude, rel=1e-12)
    assert float(np.max(np.linalg.norm(du, axis=1))) == pytest.approx(amplitude, rel=1e-12)
    # along the mode: the displacement change is a multiple of it
    phi = np.asarray(mode.x.array).reshape(-1, 2)
    c = float(np.sum(du * phi) / np.sum(phi * phi))
    np.testing.assert_allclose(du, c * phi, atol=1e-14)
    # q, s, m untouched; the growth tensor changed by O(amplitude)
    for name in ("q", "s", "m"):
        _, idx = sol.V.sub(forms.field_index(name)).collapse()
        idx = np.asarray(idx).ravel()
        np.testing.assert_array_equal(x1[idx], x0[idx])
    _, g_idx = sol.V.sub(forms.field_index("G")).collapse()
    g_idx = np.asarray(g_idx).ravel()
    dg = np.max(np.abs(x1[g_idx] - x0[g_idx]))
    assert 0 < dg < 100 * amplitude
    # held dofs (the axis, the pin, mu on the surface) keep their values
    held = branch._held_dofs(sol)
    np.testing.assert_array_equal(x1[held], x0[held])
    # the elastic state F F^g^-1 is unchanged but for the P1 interpolation of F^g:
    # its change is far below that of F itself
    after = _elastic(sol)
    sol.w.x.array[:] = x0
    before = _elastic(sol)
    sol.w.x.array[:] = x1
    change = fem.Function(sol.V)
    change.x.array[:] = x1 - x0
    moved = _norm2(sol, sol.kin.grad_vector(ufl.split(change)[0]))
    sol.w.x.array[:] = x1
    diff_form = fem.form(
        ufl.inner(
            after - ufl.replace(before, {sol.w: fe0}), after - ufl.replace(before, {sol.w: fe0})
        )
        * sol.kin.weight
        * sol.dx
    )
    residual = sol.comm.allreduce(fem.assemble_scalar(diff_form), op=MPI.SUM)
    assert residual < 0.1 * moved
    # the sign is fixed, not SLEPc's: the opposite eigenvector gives the same state
    sol.w.x.array[:] = x0
    flipped = fem.Function(mode.function_space)
    flipped.x.array[:] = -mode.x.array
    branch.perturb(sol, flipped, amplitude)
    np.testing.assert_allclose(sol.w.x.array, x1, rtol=0, atol=1e-15)
    sol.w.x.array[:] = x0


def test_the_check_reports_the_mode_after_the_k_lowest(grown):
    """``mode_index``: a later switch skips the modes that were unstable before it."""
    sol, _ = grown
    low = stability_check(sol, n=2)
    second = stability_check(sol, n=2, mode_index=1)
    np.testing.assert_allclose(second.eigenvalues, low.eigenvalues, rtol=1e-8)
    a, b = np.asarray(low.mode.x.array), np.asarray(second.mode.x.array)
    # M-orthogonal eigenvectors of distinct eigenvalues: far from parallel
    assert abs(a @ b) < 0.9 * np.linalg.norm(a) * np.linalg.norm(b)
    with pytest.raises(ParameterError, match="mode_index"):
        stability_check(sol, mode_index=-1)


@pytest.mark.parametrize("bad", [0.0, -1e-4, float("nan"), float("inf"), 0.5, True])
def test_an_amplitude_that_is_not_small_is_refused(grown, bad):
    sol, _ = grown
    with pytest.raises(ParameterError, match="branch_amplitude"):
        branch.check_amplitude(sol, bad)


def test_the_scenario_takes_branch_and_its_amplitude():
    from swellgrow.fem.solve import AFTER_INSTABILITY
    from swellgrow.models.fem import solve_fem_scenario

    assert "branch" in AFTER_INSTABILITY
    src = {
        "model": "fem",
        "material": MATERIAL,
        "diffusion": {"tau_g_over_tau_d": "inf"},
        "geometry": {"shape": "sphere", "dimension": "axisymmetric", "refinement": 0},
        "time": {"t_end": 0.1, "output": [0.0, 0.1]},
        "solver": {"after_instability": "branch", "branch_amplitude": 0.05},
    }
    # 0.05 R0 is more than a tenth of the level-0 half-disc's surface cells
    with pytest.raises(ParameterError, match="not small against the smallest surface cell"):
        solve_fem_scenario(parse_scenario(src))
    with pytest.raises(ParameterError, match="branch_amplitude"):
        parse_scenario(dict(src, solver={"branch_amplitude": 0.0}))
    with pytest.raises(ParameterError, match="after_instability"):
        parse_scenario(dict(src, solver={"after_instability": "switch"}))


# ---------------------------------------------------------------- the film -------------

#: The coarse film of tests/fem/test_study_wrinkling.py (48 wide, 24 deep, level 1).
COARSE = {
    "film": {"thickness": 1.0, "width": 48.0, "depth": 24.0},
    "t_end": 0.14,
    "dt": 0.02,
    "dt_max": 0.004,
}


def film_run(level: int, bump: float | None, *, t_end: float = 0.14) -> dict:
    """One film run at G_f/G_s = 50: ``bump`` None: perfect, ``after_instability =
    "branch"``; else a Gaussian bump of that amplitude (over h) with the check off."""
    from swellgrow.figures.fem_wrinkling import (
        WRINKLING_PARAMETERS,
        dominant_wave,
        surface_profile,
        wrinkling_scenario,
    )
    from swellgrow.models.fem import solve_fem_scenario

    params = {**WRINKLING_PARAMETERS, **COARSE}
    imp = None if bump is None else dict(params["imperfections"]["bump"], bump_amplitude=bump)
    src = wrinkling_scenario(params, 50.0, level, imp, t_end)
    options: dict = {"dt_max": params["dt_max"]}
    if bump is None:
        src["solver"] = {"after_instability": "branch"}
    else:
        options["check_stability"] = False
    profiles = {}

    def on_output(out) -> None:
        profiles[float(out.t)] = surface_profile(out.fields, 1.0)

    events: dict = {}
    import swellgrow.fem.solve as fem_solve

    real = fem_solve.solve_fem

    def keep_events(*args, **kwargs):
        run = real(*args, **kwargs)
        events.update(run.events)
        return run

    fem_solve.solve_fem = keep_events
    try:
        res = solve_fem_scenario(parse_scenario(src), fem_options=options, on_output=on_output)
    finally:
        fem_solve.solve_fem = real
    rows = []
    for t, jg in zip(res.t, res.Jg_mean, strict=True):
        prof = profiles[float(t)]
        wave = dominant_wave(prof["X"], prof["y"], COARSE["film"]["width"])
        amp = 0.5 * float(prof["y"].max() - prof["y"].min()) / prof["h"]
        rows.append((float(t), float(jg ** (1 / 3) - 1), amp, wave["n"], wave["share"]))
    return {"result": res, "events": events, "rows": rows}


def test_the_perfect_film_reaches_the_wrinkled_branch_of_the_imperfect_one():
    """No imperfection: the switch puts the flat film on the wrinkled branch; at the end
    it is in the bump's wave, with the bump's amplitude less the bump's own effect."""
    perfect = film_run(1, None)
    res, events = perfect["result"], perfect["events"]
    assert res.complete, res.message
    assert "switched to the bifurcated branch" in res.message
    switches = events["branch_switches"]
    assert len(switches) == 1 and switches[0]["switched"]  # one switch, and it held
    first = switches[0]
    assert first["amplitude"] == pytest.approx(1e-4, rel=1e-12)
    # the settled state is on the branch: the imperfection amplified by the soft mode
    assert first["response"] > 100 * first["amplitude"]
    assert first["t"] == first["stable_until"] == events["stable_until"]
    assert first["stable_until"] < first["instability_time"] == events["instability_time"]
    assert res.events["branch_time"] == pytest.approx(first["t"])
    assert first["n_negative"] >= 1 and first["eigenvalue"] < 0
    assert first["wavelength_dry"] == pytest.approx(96.0 / 7, rel=0.2)
    # the perfect film is flat before the onset (no trigger at all) ...
    assert all(a < 1e-8 for t, _, a, _, _ in perfect["rows"] if t < first["t"])
    after = [a for t, _, a, _, _ in perfect["rows"] if t > first["t"]]
    assert len(after) >= 2 and all(np.diff(after) > 0)
    bumped = film_run(1, 0.01)
    t_p, _, a_p, n_p, share_p = perfect["rows"][-1]
    t_b, _, a_b, n_b, share_b = bumped["rows"][-1]
    assert t_p == t_b == COARSE["t_end"]
    # ... and wrinkled after it, in the bump's wave, as large within 5 %
    assert n_p == n_b and share_p > 0.95 and share_b > 0.95
    assert a_p > 0.3
    assert a_p == pytest.approx(a_b, rel=0.05)
    # the bump (1 % of h) adds to the amplitude; the switch's 1e-4 R0 far less
    assert a_p < a_b


@pytest.mark.slow
def test_branch_switch_equals_the_imperfection_method_converged():
    """Level 1 and 2: the switched perfect film against bumps of 1 % and 2 % of h. The
    bump's effect on the final amplitude is linear in its size; its extrapolation to no
    bump is the switched film's amplitude within a fifth of the 1 % bump's effect."""
    for level in (1, 2):
        perfect = film_run(level, None)["rows"][-1]
        one = film_run(level, 0.01)["rows"][-1]
        two = film_run(level, 0.02)["rows"][-1]
        assert perfect[3] == one[3] == two[3], (perfect, one, two)
        effect = two[2] - one[2]
        assert effect > 0
        assert perfect[2] == pytest.approx(one[2] - effect, abs=0.2 * effect + 2e-3)
