"""The finite-element solver against closed forms, the spherical model, and itself in parallel.

* fast diffusion: free growth is uniform, ``J/J0 = exp(t)`` to time-integration accuracy;
* patch test: the free-swollen state is stress-free and exactly represented;
* the axisymmetric sphere against :mod:`swellgrow.models.spherical`, free and under a
  constant pressure (within 0.5 %), with the mesh convergence of the difference;
* ``mpirun -np 2`` equals the serial run;
* a sphere meshed in 3D (octant) agrees with the axisymmetric one and stays spherical.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import ufl
from dolfinx import fem
from scipy.special import expit

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, solve_fem
from swellgrow.models.loading import ConstantPressure
from swellgrow.models.spherical import solve_spherical
from swellgrow.models.spherical import spherical_parameters as _parameters
from swellgrow.physics.law import free_swelling_logit
from swellgrow.scenario.load import parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fig8_profiles_eta0.9.toml"


def scenario(ratio="inf", t_end=1.0, outputs=(0.25, 0.5, 0.75, 1.0), **loading):
    """The paper's chi = 0.55, eta = 0.9, K/G = 1e6 sphere (Fig. 8) at tau_g/tau_d = ratio."""
    src = tomllib.loads(EXAMPLE.read_text())
    src["diffusion"] = {"tau_g_over_tau_d": ratio}
    src["time"] = {"t_end": t_end, "output": [0.0, *outputs]}
    if loading:
        src["loading"] = loading
    return parse_scenario(src)


def fem_run(scn, body, pressure=0.0, rtol=1e-5):
    p, derived = _parameters(scn)
    return solve_fem(
        FemProblem(p.law, p.eps),
        body,
        ConstantPressure(pressure),
        t_end=scn.time.t_end,
        output_times=[t for t in scn.time.output if t > 0],
        options=FemOptions(rtol=rtol, atol=rtol),
    )


@pytest.fixture(scope="module")
def half_disc0():
    return build_mesh("sphere", "axisymmetric", 0)


def test_fast_diffusion_free_growth_is_exponential(half_disc0):
    scn = scenario(t_end=0.5, outputs=(0.25, 0.5))
    run = fem_run(scn, half_disc0, rtol=1e-9)
    assert run.complete
    np.testing.assert_allclose(run.series["J_over_J0"], np.exp(run.t), rtol=1e-6)
    # uniform free growth: Gamma = 1 everywhere, so the mean growth rate is 1
    np.testing.assert_allclose(run.series["growth_rate_mean"], 1.0, rtol=1e-6)
    np.testing.assert_allclose(run.series["Jg_mean"], np.exp(run.t), rtol=1e-6)


def test_no_step_passes_dt_max_and_every_output_is_landed_on(half_disc0):
    """A step within 10 % of an output is stretched to land on it, but never past dt_max."""
    scn = scenario(t_end=0.6, outputs=(0.335, 0.6))
    p, _ = _parameters(scn)
    times = [0.0]
    run = solve_fem(
        FemProblem(p.law, p.eps),
        half_disc0,
        ConstantPressure(0.0),
        t_end=0.6,
        output_times=[0.335, 0.6],
        options=FemOptions(rtol=1e-3, atol=1e-3, dt_max=0.1, check_stability=False),
        progress=times.append,
    )
    steps = np.diff(times)
    assert run.complete and steps.max() <= 0.1 * (1 + 1e-12), steps
    assert {0.335, 0.6} <= set(times)  # landed exactly
    assert steps.max() > 0.099  # dt_max binds in this run: the bound is what was tested


def test_free_swollen_state_is_stress_free_and_exact(half_disc0):
    scn = scenario()
    p, derived = _parameters(scn)
    sol = FemSolver(FemProblem(p.law, 0.0), half_disc0, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    # stress: the L2 norm of T/G over the body
    T = sol.cst.T
    norm = fem.assemble_scalar(fem.form(ufl.inner(T, T) * sol.kin.weight * sol.dx))
    assert math.sqrt(sol.comm.allreduce(norm) / sol.V0) < 1e-9
    phi_f = float(expit(free_swelling_logit(p.law)))  # at this K/G (phi_free: K = inf)
    avg = sol.averages()
    assert avg["Js_mean"] == pytest.approx(1.0 / phi_f, rel=1e-10)
    # the displacement is the exact uniform stretch (Je = exp(q/k))
    je = math.exp(sol.w.sub(1).collapse().x.array.mean() / p.law.k)
    stretch = (je / phi_f) ** (1.0 / 3.0)
    assert avg["J_bar"] == pytest.approx(stretch**3, rel=1e-10)
    u = sol.w.sub(0).collapse()
    X = u.function_space.tabulate_dof_coordinates()[:, :2]
    np.testing.assert_allclose(u.x.array.reshape(-1, 2), (stretch - 1.0) * X, atol=1e-10)


@pytest.mark.parametrize(
    ("loading", "tol"),
    [({}, 5e-3), ({"pressure_over_Ph": 0.5}, 5e-3)],
    ids=["free", "half_Ph"],
)
def test_axisymmetric_sphere_matches_spherical_model(loading, tol):
    scn = scenario(ratio=100.0, **loading)
    sph = solve_spherical(scn)
    p, derived = _parameters(scn)
    pressure = 0.5 * derived["P_homeostatic"] if loading else 0.0
    run = fem_run(scn, build_mesh("sphere", "axisymmetric", 1), pressure)
    assert run.complete
    np.testing.assert_allclose(run.t, sph.t)
    rel = run.series["J_over_J0"] / sph.J_over_J0 - 1.0
    assert np.max(np.abs(rel)) < tol, rel


@pytest.mark.slow
def test_axisymmetric_difference_converges_under_refinement():
    scn = scenario(ratio=100.0, t_end=1.5, outputs=(0.75, 1.5))  # stable on all three
    sph = solve_spherical(scn)
    errs = []
    for level in (0, 1, 2):
        run = fem_run(scn, build_mesh("sphere", "axisymmetric", level), rtol=1e-6)
        errs.append(abs(run.series["J_over_J0"][-1] / sph.J_over_J0[-1] - 1.0))
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:], strict=False)]
    assert errs[1] < 5e-3 and errs[2] < errs[1]
    assert min(orders) > 1.5, (errs, orders)


MPI_SCRIPT = """
import dolfinx_solver  # noqa: F401
import sys, tomllib
sys.path.insert(0, {here!r})
from test_fem_solve import scenario, fem_run
from swellgrow.errors import ConvergenceError
from swellgrow.fem.meshes import build_mesh
run = fem_run(scenario(ratio=100.0, t_end=0.5, outputs=(0.25, 0.5)),
              build_mesh("sphere", "axisymmetric", 0))
from mpi4py import MPI
if MPI.COMM_WORLD.rank == 0:
    print("J=" + ",".join(repr(float(v)) for v in run.series["J_over_J0"]))
"""


def test_two_ranks_equal_serial(run_mpi):
    out = run_mpi(MPI_SCRIPT.format(here=str(Path(__file__).parent)), nprocs=2)
    line = next(ln for ln in out.splitlines() if ln.startswith("J="))
    parallel = np.array([float(v) for v in line[2:].split(",")])
    serial = fem_run(
        scenario(ratio=100.0, t_end=0.5, outputs=(0.25, 0.5)),
        build_mesh("sphere", "axisymmetric", 0),
    ).series["J_over_J0"]
    np.testing.assert_allclose(parallel, serial, rtol=1e-8)


def octant_surface_spread(level: int, half_disc):
    """(J/J0 of the octant and of the half-disc, relative spread of the surface radius)."""
    scn = scenario(ratio=100.0, t_end=0.25, outputs=(0.25,))
    octant = build_mesh("sphere", "3d", level)
    radii = []

    def surface_radius(out):
        u = out.fields["u"]
        x = u.function_space.tabulate_dof_coordinates()
        disp = u.x.array.reshape(-1, 3)
        on_surface = np.isclose(np.linalg.norm(x, axis=1), 1.0, atol=1e-9)
        radii.append(np.linalg.norm((x + disp)[on_surface], axis=1))

    p, _ = _parameters(scn)
    run3 = solve_fem(
        FemProblem(p.law, p.eps),
        octant,
        ConstantPressure(0.0),
        t_end=0.25,
        output_times=[0.25],
        options=FemOptions(rtol=1e-5, atol=1e-5),
        on_output=surface_radius,
    )
    run2 = fem_run(scn, half_disc)
    r = radii[-1]
    return (
        run3.series["J_over_J0"][-1],
        run2.series["J_over_J0"][-1],
        (r.max() - r.min()) / r.mean(),
    )


def test_octant_matches_axisymmetric_and_stays_spherical(half_disc0):
    j3, j2, spread = octant_surface_spread(0, half_disc0)
    assert j3 == pytest.approx(j2, rel=5e-3)
    # 80 hexahedra: the surface stays spherical to the discretisation error (0.4 % here)
    assert spread < 1e-2


@pytest.mark.slow
def test_octant_surface_spread_shrinks_under_refinement(half_disc0):
    spreads = [octant_surface_spread(level, half_disc0)[2] for level in (0, 1)]
    assert spreads[1] < 0.5 * spreads[0], spreads


def test_loss_of_stability_stops_the_run_and_keeps_the_results(monkeypatch):
    """A flip of the check ends the run, named (not a Newton failure), bisected in its step.

    The run's machinery around the check, with a stand-in check that flips once the mean
    growth ``Jg_mean`` passes its value at t = 2 on this mesh, from a run to t = 2 with the
    check off (this mesh meets no
    real onset before t = 2.4: the rim's waves of l ~ 100-300 are far shorter than its 16
    surface cells, and the conforming check flips late, never early;
    tests/fem/test_fem_stability.py tests the check itself).
    """
    import swellgrow.fem.stability as stability

    scn = scenario(ratio=100.0, t_end=2.25, outputs=(1.0, 1.75, 2.25))
    p, _ = _parameters(scn)
    to_2 = solve_fem(
        FemProblem(p.law, p.eps),
        build_mesh("sphere", "axisymmetric", 1),
        ConstantPressure(0.0),
        t_end=2.0,
        output_times=[1.0, 2.0],
        options=FemOptions(rtol=1e-5, atol=1e-5, check_stability=False),
    )
    jg_at_2 = float(to_2.series["Jg_mean"][-1])
    real = stability.StabilityChecker.check

    def flips_at_t2(checker, **kwargs):
        rep = real(checker, **kwargs)
        if checker.solver.averages()["Jg_mean"] <= jg_at_2:
            return rep
        return dataclasses.replace(rep, stable=False, n_negative=1, mode_l=rep.mode_l or 7)

    monkeypatch.setattr(stability.StabilityChecker, "check", flips_at_t2)
    with pytest.raises(ConvergenceError, match="lost stability") as info:
        solve_fem(
            FemProblem(p.law, p.eps),
            build_mesh("sphere", "axisymmetric", 1),
            ConstantPressure(0.0),
            t_end=2.25,
            output_times=[1.0, 1.75, 2.25],
            options=FemOptions(rtol=1e-5, atol=1e-5),
        )
    partial = info.value.partial
    assert not partial.complete and "mode l" in partial.message
    ev = partial.events
    assert 1.95 < ev["stable_until"] < 2.0 < ev["instability_time"] < 2.05
    # bisected inside the step on which the inertia flipped; that step's state is kept
    assert ev["stable_until"] < ev["instability_time"] <= partial.t[-1]
    assert ev["instability_time"] - ev["stable_until"] < 0.05
    assert np.all(np.isfinite(partial.series["J_over_J0"]))

    # after_instability = "continue": the same onset, recorded, and the run goes on to t_end
    # along the symmetric branch, its message saying so; the states before are the same
    cont = solve_fem(
        FemProblem(p.law, p.eps),
        build_mesh("sphere", "axisymmetric", 1),
        ConstantPressure(0.0),
        t_end=2.25,
        output_times=[1.0, 1.75, 2.25],
        options=FemOptions(rtol=1e-5, atol=1e-5, after_instability="continue"),
    )
    assert cont.complete and "went on along the symmetric branch" in cont.message
    assert cont.events["instability_time"] == ev["instability_time"]
    assert cont.events["stable_until"] == ev["stable_until"]
    np.testing.assert_allclose(cont.t, [0.0, 1.0, 1.75, 2.25])
    np.testing.assert_allclose(
        cont.series["J_over_J0"][:3], partial.series["J_over_J0"][:3], rtol=1e-12
    )
    assert cont.series["J_over_J0"][3] > cont.series["J_over_J0"][2]
    with pytest.raises(ParameterError, match="after_instability"):
        solve_fem(
            FemProblem(p.law, p.eps),
            build_mesh("sphere", "axisymmetric", 0),
            ConstantPressure(0.0),
            t_end=0.1,
            output_times=[0.1],
            options=FemOptions(after_instability="go on"),
        )


def test_the_scenario_reads_the_words_the_solver_takes_after_an_instability():
    from swellgrow.fem.solve import AFTER_INSTABILITY
    from swellgrow.scenario.load import AFTER_INSTABILITY as SCENARIO_WORDS

    assert SCENARIO_WORDS == AFTER_INSTABILITY  # two layers, one vocabulary


def test_the_element_pair_is_a_solver_choice_with_a_default_per_cell_type():
    import basix

    from swellgrow.fem.solve import ELEMENT_PAIRS, element_pair
    from swellgrow.scenario.load import ELEMENT_PAIRS as SCENARIO_PAIRS

    assert SCENARIO_PAIRS == ELEMENT_PAIRS
    assert element_pair(None, basix.CellType.quadrilateral) == "Q2-P1disc"
    assert element_pair(None, basix.CellType.hexahedron) == "Q2-P1disc"
    assert element_pair(None, basix.CellType.triangle) == "Q2-Q1"
    assert element_pair("Q2-Q1", basix.CellType.quadrilateral) == "Q2-Q1"
    with pytest.raises(ParameterError, match="not inf-sup stable"):
        element_pair("Q2-P1disc", basix.CellType.tetrahedron)
    with pytest.raises(ParameterError, match="must be one of"):
        element_pair("Q1-P0", basix.CellType.quadrilateral)


def _transient_run(half_disc, fluxes, t_end=0.2):
    scn = scenario(ratio=100.0)
    p, _ = _parameters(scn)
    problem = FemProblem(p.law, p.eps, transient=True, mu_surface=None, fluxes=fluxes)
    return solve_fem(
        problem,
        half_disc,
        ConstantPressure(0.0),
        t_end=t_end,
        output_times=[0.1, t_end],
        options=FemOptions(rtol=1e-7, atol=1e-7, check_stability=False),
    )


def test_sealed_body_converts_fluid_to_solid_at_constant_volume(half_disc0):
    """No flux anywhere (eq:summ_massbal): d/dt int Jg Js dV = 0, so J/J0 = Je/Je0 ~ 1."""
    run = _transient_run(half_disc0, ())
    assert run.series["Jg_mean"][-1] > 1.05  # it grows, from its own fluid
    assert np.max(np.abs(run.series["J_over_J0"] - 1.0)) < 1e-4
    assert run.series["Js_mean"][-1] < run.series["Js_mean"][0]


def test_given_influx_adds_volume_at_its_rate(half_disc0):
    """A uniform influx j < 0 over the surface: d J_bar/dt = -j A / (eps V0) = -3 j / eps."""
    j = -2e-3
    run = _transient_run(half_disc0, (("surface", j),))
    scn = scenario(ratio=100.0)
    p, derived = _parameters(scn)
    J0 = run.J0
    rate = -3.0 * j / p.eps  # A/V0 = 3 on the unit sphere; Je ~ 1 (K/G = 1e6)
    np.testing.assert_allclose((run.series["J_over_J0"] - 1.0) * J0, rate * run.t, rtol=2e-3)
