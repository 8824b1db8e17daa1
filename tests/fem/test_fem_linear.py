"""The linear solver of the Newton steps: MUMPS by default, or FGMRES with a fieldsplit.

* the default is MUMPS with the options it always had (runs unchanged, bit for bit);
* the iterative solver gives the direct one's J/J0 to the solvers' tolerance on level 0,
  with the same steps and Newton iterations, and counts its Krylov iterations;
* the per-step stability check (MUMPS LDL^T on its own matrices) runs unchanged under it;
* the static problem's factor is freed after the initial state and made again when
  that problem is solved again;
* bad words are refused with a ParameterError naming the key, in FemOptions and in the
  scenario, and so is ``"iterative"`` with exact contact (``"vi"``, where it did not
  converge); ``"auto"`` picks by size, and MUMPS with exact contact.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.errors import ParameterError
from swellgrow.fem.linear import AUTO_THRESHOLD, LINEAR, linear_method, rigid_body_modes
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.problem import PETSC_DEFAULTS, Wall
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, solve_fem
from swellgrow.models.fem import fem_parameters
from swellgrow.models.loading import ConstantPressure
from swellgrow.scenario.load import LINEAR as SCENARIO_LINEAR
from swellgrow.scenario.load import ScenarioError, parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fem_sphere_axisymmetric.toml"


@pytest.fixture(scope="module")
def setting():
    """The example's law and eps (chi = 0.55, K/G = 1e6, tau_g/tau_d = 100), level 0."""
    law, eps, _ = fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))
    return law, eps, build_mesh("sphere", "axisymmetric", 0)


def run(setting, t_end=0.2, **options):
    law, eps, body = setting
    return solve_fem(
        FemProblem(law, eps),
        body,
        ConstantPressure(0.0),
        t_end=t_end,
        output_times=[0.1, t_end],
        options=FemOptions(**options),
    )


def test_the_default_is_mumps_with_the_options_it_had(setting):
    law, eps, body = setting
    assert FemOptions().linear == "direct"
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions())
    assert sol.linear == "direct" and sol.linear_setup == []
    assert sol._petsc == PETSC_DEFAULTS
    ksp = sol.step_problem.solver.getKSP()
    assert (ksp.getType(), ksp.getPC().getType()) == ("preonly", "lu")
    assert ksp.getPC().getFactorSolverType() == "mumps"


def test_a_run_without_the_key_is_the_direct_run_bit_for_bit(setting):
    default = run(setting, t_end=0.1, check_stability=False)
    direct = run(setting, t_end=0.1, check_stability=False, linear="direct")
    assert np.array_equal(default.series["J_over_J0"], direct.series["J_over_J0"])
    assert "krylov_iterations" not in default.stats


def test_the_scenario_key_reaches_the_options():
    from swellgrow.fem import solve as fem_solve
    from swellgrow.models.fem import _fem_options

    src = tomllib.loads(EXAMPLE.read_text())
    src["solver"] = {"linear": "iterative"}
    assert _fem_options(fem_solve, parse_scenario(src), None, None).linear == "iterative"
    src.pop("solver")
    assert _fem_options(fem_solve, parse_scenario(src), None, None).linear == "direct"


def test_iterative_equals_direct_on_level_0(setting):
    direct = run(setting, check_stability=False)
    iterative = run(setting, check_stability=False, linear="iterative")
    assert iterative.complete and direct.complete
    np.testing.assert_allclose(
        iterative.series["J_over_J0"], direct.series["J_over_J0"], rtol=1e-8, atol=0
    )
    for key in ("steps", "rejected", "newton_iterations"):
        assert iterative.stats[key] == direct.stats[key], key
    assert iterative.stats["linear"] == "iterative" and direct.stats["linear"] == "direct"
    # bounded: a few tens of Krylov iterations per Newton iteration on this mesh
    per_newton = iterative.stats["krylov_iterations"] / iterative.stats["newton_iterations"]
    assert 1 <= per_newton < 60


def test_stability_check_runs_under_the_iterative_solver(setting):
    direct = run(setting, t_end=0.1, check_stability=True)
    iterative = run(setting, t_end=0.1, check_stability=True, linear="iterative")
    assert iterative.stats["stability_checks"] == direct.stats["stability_checks"] > 0
    assert iterative.events["instability_time"] is None
    assert iterative.events == direct.events


def test_bad_words_are_refused(setting):
    law, eps, body = setting
    for bad in ("gmres", "", None, 1):
        with pytest.raises(ParameterError, match="linear"):
            FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions(linear=bad))
    src = tomllib.loads(EXAMPLE.read_text())
    src["solver"] = {"linear": "krylov"}
    with pytest.raises(ScenarioError, match="linear"):
        parse_scenario(src)
    src["solver"] = {"linear": "iterative"}
    assert parse_scenario(src).solver.linear == "iterative"
    assert SCENARIO_LINEAR == LINEAR  # two layers, one vocabulary


def test_exact_contact_keeps_mumps(setting):
    law, eps, body = setting
    plate = Wall(point=(0.0, -3.0), normal=(0.0, 1.0))  # far below: no contact
    problem = FemProblem(law, eps, walls=(plate,))
    with pytest.raises(ParameterError, match="linear = 'iterative'.*'vi'"):
        FemSolver(problem, body, ConstantPressure(0.0), FemOptions(linear="iterative"))
    sol = FemSolver(problem, body, ConstantPressure(0.0), FemOptions(linear="auto"))
    assert sol.contact == "vi" and sol.linear == "direct"
    assert linear_method("auto", 10**9, contact="vi") == "direct"
    assert linear_method("iterative", 10, contact="penalty") == "iterative"


def test_auto_picks_by_size(monkeypatch):
    import swellgrow.fem.linear as linear

    # measured: no size at which the iterative solver is faster, so MUMPS throughout
    assert AUTO_THRESHOLD == math.inf and linear_method("auto", 10**9) == "direct"
    monkeypatch.setattr(linear, "AUTO_THRESHOLD", 1000)
    assert linear_method("auto", 999) == "direct"
    assert linear_method("auto", 1000) == "iterative"
    assert linear_method("direct", 10**9) == "direct"
    assert linear_method("iterative", 10) == "iterative"


def test_rigid_body_modes(setting):
    from dolfinx import fem

    body = setting[2]
    V = fem.functionspace(body.mesh, ("Lagrange", 2, (2,)))
    radial, axial = rigid_body_modes(V, axisymmetric=True)
    assert np.allclose(axial[1::2], 1.0) and np.allclose(axial[::2], 0.0)
    assert np.allclose(radial[::2], 1.0) and np.allclose(radial[1::2], 0.0)
    assert len(rigid_body_modes(V, axisymmetric=False)) == 3


@pytest.mark.parametrize("linear", ["direct", "iterative"])
def test_the_static_problem_gives_back_its_factor_and_still_solves(setting, linear):
    """After the initial state the static (frozen-growth) problem's MUMPS factor is freed
    (it would stay beside the step's); the iterative solver keeps its set-up, and the
    step's factor is untouched.  Solved again, as a branch switch's settling does, the
    static problem factorises anew and finds the same state."""
    from petsc4py import PETSc

    from swellgrow.fem.linear import release_factorization

    law, eps, body = setting
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions(linear=linear))
    pcs = []
    try:
        sol.initial_state()
        pcs = [nl.solver.getKSP().getPC() for nl in (sol.static_problem, sol.step_problem)]
        static, step = pcs
        direct = linear == "direct"
        if direct:
            with pytest.raises(PETSc.Error):
                static.getFactorMatrix()
        else:
            assert static.getType() == "fieldsplit" and static.getFieldSplitSubKSP()
        state = sol.w.x.array.copy()
        sol.w.x.array[:] += 1e-3 * np.sin(np.arange(state.size))
        assert sol._newton(sol.static_problem)
        assert np.allclose(sol.w.x.array, state, rtol=0.0, atol=1e-8)
        if direct:  # factorised again, then freed again; the step's factor stays
            size = sol.static_problem.A.getSize()
            assert static.getFactorMatrix().getSize() == size
            sol.step_problem.solver.solve(None, sol.step_problem.x)
            release_factorization(sol.static_problem)
            with pytest.raises(PETSc.Error):
                static.getFactorMatrix()
            assert step.getFactorMatrix().getSize() == size
        else:
            release_factorization(sol.static_problem)  # not a factor: nothing is freed
            assert static.getFieldSplitSubKSP()
    finally:
        for pc in pcs:
            pc.destroy()
        sol.destroy()
