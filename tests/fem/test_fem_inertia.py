"""The per-step inertia count with its objects kept between checks is the former count.

The kept path (:class:`swellgrow.fem.inertia.KeptInertia`) assembles the drained tangent
on the displacement space into one preallocated matrix and keeps the MUMPS
factorisation; the former path (every object made anew, on the mixed space) is what
:func:`swellgrow.fem.inertia.keep_between_checks` off selects.  Both must factorise the
same matrix, entry for entry and row for row, and count the same inertia: at a stable
state, a perturbed one, and a compressed disc past Biot's threshold (negative
eigenvalues), serially and on two ranks; the analysis runs once, and again only when
the free set changes.
"""

from __future__ import annotations

from pathlib import Path

import dolfinx.fem.petsc
import numpy as np
import pytest
from test_fem_stability import compressed_disc, free_swollen

from swellgrow.fem import inertia, stability
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.stability import StabilityChecker, biot_equibiaxial_stretch, stability_check

HERE = Path(__file__).resolve().parent


def both_counts(checker) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    """The former count and the kept one of the checker's solver's current state."""
    previous = inertia.keep_between_checks(False)
    try:
        former = checker.check(count_only=True).inertia
    finally:
        inertia.keep_between_checks(previous)
    kept = checker.check(count_only=True).inertia
    return former, kept


def former_matrix_values(checker) -> np.ndarray:
    """The CSR values of the former path's factorised matrix: ``(K + K^T)/2`` on the
    mixed space, its free block."""
    sol = checker.solver
    a, _ = checker.forms("drained")
    K = dolfinx.fem.petsc.assemble_matrix(a)
    K.assemble()
    Kt = K.copy()
    Kt.transpose()
    K.axpy(1.0, Kt)
    K.scale(0.5)
    free_all = checker.inactive_dofs("drained")[0]
    rows = stability._is(sol.comm, stability._owned_global(sol.V, free_all))
    K_all = K.createSubMatrix(rows, rows)
    ia, ja, values = K_all.getValuesCSR()
    for m in (K, Kt, K_all):
        m.destroy()
    return np.concatenate([ia, ja]), values.copy()


def kept_matrix_values(checker):
    K_free = checker.kept._objects[1]
    ia, ja, values = K_free.getValuesCSR()
    return np.concatenate([ia, ja]), values.copy()


@pytest.fixture(scope="module")
def law():
    from test_fem_stability import EXAMPLE, fem_parameters, parse_scenario, tomllib

    return fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))[0]


@pytest.mark.parametrize("dimension, level", [("axisymmetric", 1), ("3d", 0)])
def test_the_kept_count_factorises_the_former_matrix(law, dimension, level):
    sol = free_swollen(law, build_mesh("sphere", dimension, level))
    checker = StabilityChecker(sol)
    former, kept = both_counts(checker)
    assert former == kept and kept[0] == 0
    rng = np.random.default_rng(1)
    for _ in range(2):  # a new state each time: the kept objects are refilled, not stale
        sol.w.x.array[:] += 1e-3 * rng.standard_normal(sol.w.x.array.size)
        former, kept = both_counts(checker)
        assert former == kept
        pattern, values = kept_matrix_values(checker)
        pattern_0, values_0 = former_matrix_values(checker)
        np.testing.assert_array_equal(pattern, pattern_0)
        np.testing.assert_array_equal(values, values_0)  # bit for bit
    # one analysis for the three states (five counts)
    assert checker.kept.analyses == 1
    checker.destroy()
    assert checker.kept is None


def test_the_kept_count_sees_the_negative_eigenvalues_past_biot(law):
    sol, go = compressed_disc(law, 1, "free")
    checker = StabilityChecker(sol)
    biot = biot_equibiaxial_stretch()
    counts = []
    for g0, g1 in ((1.0, 1.0 / (1.015 * biot)), (1.0 / (1.015 * biot), 1.0 / (0.95 * biot)),
                   (1.0 / (0.95 * biot), 1.0 / (0.85 * biot))):  # fmt: skip
        go(g0, g1)
        former, kept = both_counts(checker)
        assert former == kept
        counts.append(kept[0])
    assert counts[0] == 0 < counts[1] < counts[2]
    assert checker.kept.analyses == 1
    checker.destroy()


def test_a_new_free_set_rebuilds_the_factorisation(law, monkeypatch):
    """An exact contact's active set leaves the check: the kept objects follow it."""
    sol = free_swollen(law, build_mesh("sphere", "axisymmetric", 1))
    checker = StabilityChecker(sol)
    checker.check(count_only=True)
    free = checker.kept_dofs("drained")[0]
    held = free[::7]
    monkeypatch.setattr(sol, "active_contact_dofs", lambda: held)
    former, kept = both_counts(checker)
    assert former == kept and sum(kept) == len(free) - len(held)
    assert checker.kept.analyses == 2
    checker.destroy()


def test_the_switch_returns_the_previous_setting():
    assert inertia.kept_enabled()
    assert inertia.keep_between_checks(False) is True
    try:
        assert not inertia.kept_enabled()
    finally:
        assert inertia.keep_between_checks(True) is False
    assert inertia.kept_enabled()


MPI_SCRIPT = """
import dolfinx_solver  # noqa: F401
import sys
sys.path.insert(0, {tests!r})
from mpi4py import MPI
from test_fem_inertia import both_counts
from test_fem_stability import EXAMPLE, compressed_disc, fem_parameters, parse_scenario
from test_fem_stability import tomllib
from swellgrow.fem.stability import StabilityChecker, biot_equibiaxial_stretch
law = fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))[0]
sol, go = compressed_disc(law, 1, "free")
go(1.0, 1.0 / (0.95 * biot_equibiaxial_stretch()))
checker = StabilityChecker(sol)
former, kept = both_counts(checker)
former2, kept2 = both_counts(checker)
checker.destroy()
if MPI.COMM_WORLD.rank == 0:
    print("COUNTS", *former, *kept, *kept2)
"""


def test_the_kept_count_on_two_ranks_equals_the_serial_one(law, run_mpi):
    sol, go = compressed_disc(law, 1, "free")
    go(1.0, 1.0 / (0.95 * biot_equibiaxial_stretch()))
    serial = stability_check(sol, count_only=True).inertia
    out = run_mpi(MPI_SCRIPT.format(tests=str(HERE)), nprocs=2)
    line = next(ln for ln in out.splitlines() if ln.startswith("COUNTS"))
    values = [int(v) for v in line.split()[1:]]
    assert values == [*serial] * 3 and serial[0] > 0
