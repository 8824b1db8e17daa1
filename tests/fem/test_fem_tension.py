"""The mixed pair under hydrostatic tension: where its undrained check goes wrong.

A free-swollen sphere (homogeneous, stress free) is put under a uniform surface tension
``T``; the state stays homogeneous, the network stretched by ``lambda``.  The continuum is
stable there (isochoric increments have the energy ``2 mu int |S|^2``;
:mod:`swellgrow.physics.cavitation`), but Q2-P1disc's increments are isochoric only in
the weak sense of the discontinuous pressure, and the pointwise energy
``(2 mu - T)|S|^2 + T|W|^2`` turns at ``T = 2 mu``, ``mu = G/lambda``: there the
undrained check counts many negative eigenvalues at once (a cellwise family, the count
growing with the mesh), while the conforming drained check stays positive.  This pins
the known limit of docs/fem.md ("Element pair and stability check"); a pair whose
increments are exactly isochoric would make it fail, and the docs must then change.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver
from swellgrow.fem.stability import stability_check
from swellgrow.models.fem import fem_parameters
from swellgrow.models.loading import ConstantPressure
from swellgrow.physics.cavitation import isochoric_positivity_tension
from swellgrow.scenario.load import parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fem_sphere_axisymmetric.toml"


def _under_tension(sol: FemSolver, ratio: float) -> float:
    """Load ``sol`` to the tension ``ratio * 2 mu`` (a fixed point in the stretch, which
    the tension changes a little); returns the tension in ``G``."""
    tension = 0.0
    for _ in range(4):
        lam = sol.averages()["J_bar"] ** (1.0 / 3.0)
        tension = ratio * isochoric_positivity_tension(lam)
        sol.pressure.value = -tension
        assert sol._newton(sol.static_problem), tension
    return tension


@pytest.fixture(scope="module")
def sphere():
    law, _, _ = fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))
    sol = FemSolver(
        FemProblem(law, 0.0),
        build_mesh("sphere", "axisymmetric", 0),
        ConstantPressure(0.0),
        FemOptions(),
    )
    sol.initial_state()
    yield sol
    sol.destroy()


def test_the_undrained_check_flips_where_the_tension_passes_twice_mu(sphere):
    below = _under_tension(sphere, 0.95)
    undrained = stability_check(sphere, n=1, response="undrained")
    drained = stability_check(sphere, n=1, response="drained")
    assert undrained.stable and drained.stable, below
    above = _under_tension(sphere, 1.05)
    undrained = stability_check(sphere, n=1, response="undrained")
    drained = stability_check(sphere, n=1, response="drained")
    # a whole cellwise family at once, not one mode crossing zero
    assert not undrained.stable and undrained.n_negative > 20, above
    assert undrained.eigenvalues[0] < -100.0
    # the conforming drained check: the l = 2 mode of the free sphere, untouched
    assert drained.stable and drained.eigenvalues[0] > 5.0


def _static_determinant_sign(sol: FemSolver) -> float:
    """The sign of the determinant of the static (frozen-growth) problem's Jacobian: the
    step's own tangent as its size goes to 0 (MUMPS LU, ICNTL(33))."""
    from petsc4py import PETSc

    snes = sol.static_problem.solver
    J, P, _ = snes.getJacobian()
    snes.computeJacobian(sol.w.x.petsc_vec, J, P)
    ksp = PETSc.KSP().create(J.getComm())
    ksp.setOperators(J)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    pc.setFactorSetUpSolverType()
    factor = pc.getFactorMatrix()
    try:
        factor.setMumpsIcntl(33, 1)
        ksp.setUp()
        return float(np.sign(factor.getMumpsRinfog(12)))
    finally:
        for obj in (factor, pc, ksp):  # each reference, as fem.inertia does
            obj.destroy()


def test_the_step_tangent_passes_through_zero_past_twice_mu(sphere):
    """The drained counterpart: the mixed frozen-growth Jacobian (``m`` and ``s`` free),
    the matrix a step solves as its size goes to 0, keeps one determinant sign below
    ``T = 2 mu`` and changes it, again and again, past it (singular points between:
    impasses of the discrete problem that the continuum does not have)."""
    below = [_static_determinant_sign_at(sphere, r) for r in (0.80, 0.90, 0.98)]
    above = [_static_determinant_sign_at(sphere, r) for r in (1.03, 1.08, 1.13, 1.21)]
    assert len(set(below)) == 1, below
    assert any(s != below[0] for s in above), above


def _static_determinant_sign_at(sol: FemSolver, ratio: float) -> float:
    _under_tension(sol, ratio)
    return _static_determinant_sign(sol)


def test_the_stop_diagnosis_measures_the_tension_over_twice_mu(sphere):
    """What a failed run's message quotes: exact on the homogeneous state."""
    from swellgrow.fem.solve import tension_over_two_mu

    for ratio in (0.5, 1.1):
        _under_tension(sphere, ratio)
        assert tension_over_two_mu(sphere) == pytest.approx(ratio, rel=1e-6)
