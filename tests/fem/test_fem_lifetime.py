"""A finite-element solver goes when its last reference does, with its PETSc objects.

petsc4py keeps the Python callbacks it is given inside the C objects, out of sight of
Python's cyclic collector, so a solver whose SNES held one of its bound methods was never
collected: every run left its meshes, matrices and the MPI communicators duplicated for
them alive, and a process that ran a few hundred solves (the test suite, a sweep) ran
out of communicators (MPICH's MPI_ERR_OTHER, or a crash). These tests fail if any PETSc
callback keeps its solver alive again. ``FemSolver.destroy`` frees the PETSc objects at
one point of the program rather than at the collector's, whose timing differs between MPI
ranks (a parallel MUMPS factorisation destroyed on one rank while the other closed a file
hung the two-rank CLI run); ``solve_fem`` calls it after every run.
"""

from __future__ import annotations

import gc
import tomllib
import weakref
from pathlib import Path

import pytest

from swellgrow.fem.callbacks import weak_method
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, solve_fem
from swellgrow.fem.solver import FemSolver as _Solver
from swellgrow.models.fem import fem_parameters, solve_fem_scenario
from swellgrow.models.loading import ConstantPressure
from swellgrow.scenario.load import parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fem_sphere_axisymmetric.toml"


def _source(t_end: float = 0.05) -> dict:
    src = tomllib.loads(EXAMPLE.read_text())
    src["geometry"]["refinement"] = 0
    src["time"] = {"t_end": t_end, "output": [0.0, t_end]}
    return src


def _live_solvers() -> int:
    gc.collect()
    return sum(isinstance(o, _Solver) for o in gc.get_objects())


class _Owner:
    def hello(self, x: int) -> int:
        return x + 1


def test_weak_method_calls_while_the_object_lives_and_refuses_after():
    owner = _Owner()
    call = weak_method(owner.hello)
    assert call(1) == 2
    ref = weakref.ref(owner)
    del owner
    gc.collect()
    assert ref() is None, "the callback kept its object alive"
    with pytest.raises(RuntimeError, match="hello"):
        call(1)


@pytest.mark.parametrize("func", [len, print, lambda x: x])
def test_weak_method_refuses_what_is_not_a_bound_method(func):
    with pytest.raises(TypeError, match="weak_method needs a bound method"):
        weak_method(func)


def test_a_dropped_solver_is_collected():
    law, eps, _ = fem_parameters(parse_scenario(_source()))
    body = build_mesh("sphere", "axisymmetric", 0)
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions())
    ref = weakref.ref(sol)
    del sol
    gc.collect()
    assert ref() is None, "a FemSolver outlived its last reference"


def test_a_dropped_iterative_solver_is_collected_with_its_fieldsplit():
    from petsc4py import PETSc

    law, eps, _ = fem_parameters(parse_scenario(_source()))
    body = build_mesh("sphere", "axisymmetric", 0)
    options = FemOptions(linear="iterative")
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), options)
    assert len(sol.linear_setup) == 2
    keys = [k for setup in sol.linear_setup for k in setup.db_keys]
    refs = [weakref.ref(sol), *(weakref.ref(setup) for setup in sol.linear_setup)]
    del sol
    gc.collect()
    try:
        assert all(r() is None for r in refs), "an iterative solver or its set-up outlived it"
    finally:  # not destroyed: its options are still in PETSc's database
        for key in keys:
            PETSc.Options().delValue(key)


@pytest.mark.parametrize("linear", ["direct", "iterative"])
def test_runs_leave_no_solver_alive(linear):
    """solve_fem and solve_fem_scenario, the stability check on, leave nothing behind."""
    before = _live_solvers()
    law, eps, _ = fem_parameters(parse_scenario(_source()))
    body = build_mesh("sphere", "axisymmetric", 0)
    for _ in range(2):
        result = solve_fem(
            FemProblem(law, eps),
            body,
            ConstantPressure(0.0),
            t_end=0.05,
            output_times=[0.05],
            options=FemOptions(check_stability=True, linear=linear),
        )
        assert result.stats["steps"] > 0
        src = _source()
        src["solver"] = {"linear": linear}
        result = solve_fem_scenario(parse_scenario(src))
        assert result.complete
    assert _live_solvers() == before
    from petsc4py import PETSc

    left = [k for k in PETSc.Options().getAll() if k.startswith("swellgrow_") and "fieldsplit" in k]
    assert left == [], "a destroyed solver's fieldsplit options stayed in PETSc's database"


def test_destroy_frees_the_petsc_objects_at_once_and_twice_is_harmless():
    """solve_fem destroys its solver on every rank at the same point (collective)."""
    law, eps, _ = fem_parameters(parse_scenario(_source()))
    body = build_mesh("sphere", "axisymmetric", 0)
    sol = FemSolver(FemProblem(law, eps), body, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    snes = sol.step_problem.solver
    assert snes.handle != 0
    w = sol.w.x.array.copy()
    sol.destroy()
    assert snes.handle == 0 and sol.static_problem.solver.handle == 0
    sol.destroy()
    assert (sol.w.x.array == w).all(), "the solver's functions keep their values"


def test_destroy_frees_the_exact_contact_bounds():
    from swellgrow.fem.problem import Wall

    law, eps, _ = fem_parameters(parse_scenario(_source()))
    body = build_mesh("sphere", "axisymmetric", 0)
    walls = (Wall((0.0, -1.5), (0.0, 1.0)), Wall((0.0, 1.5), (0.0, -1.0)))
    sol = FemSolver(FemProblem(law, eps, walls=walls), body, ConstantPressure(0.0), FemOptions())
    assert sol.bounds is not None, "flat axis-aligned walls take the VI bounds by default"
    vectors = list(sol.bounds.vectors)
    assert len(vectors) == 4 and all(v.handle != 0 for v in vectors)  # step and static
    sol.destroy()
    assert all(v.handle == 0 for v in vectors) and sol.bounds.vectors == []
