"""The inertia counts of the stability check, and the per-step count kept cheap.

:func:`inertia_of` is one ``(negative, zero, positive)`` count of a symmetric matrix by
MUMPS's ``LDL^T``, every PETSc object made for it and destroyed after it.

:class:`KeptInertia` is the count a run makes after every step
(:meth:`swellgrow.fem.stability.StabilityChecker.check` with ``count_only``, drained; the
run's checker keeps it), with the same result and less work.  The matrix is the
drained tangent on the collapsed displacement space. It has the entries of the
displacement block of the mixed-space tangent, whose other blocks vanish. Its free rows
are taken in the order of the mixed space's numbering, so the factorised matrix is the
one the mixed-space path factorises, entry for entry and row for row.  Between checks
the sparsity pattern does not change, so every object is kept:

* the matrix is assembled into the same preallocated ``Mat`` (no new sparsity
  pattern), and its free block and transpose are refilled in place
  (``MAT_REUSE_MATRIX``);
* the symmetric part ``(K + K^T)/2`` is formed on the free block alone, the same
  sums as on the whole matrix;
* the factorisation (KSP, PC and MUMPS factor) is kept: after the first check only
  the numerical factorisation runs, never MUMPS's analysis again.

The objects are rebuilt when the free set changes (an exact contact's active set).
The kept factor holds its memory between checks, beside the Newton solver's (MUMPS's
``INFOG(22)``: 103 MB on the level-1 3D octant).
:func:`keep_between_checks` switches the reuse off, so that a benchmark can time the
former path (every object made anew, on the mixed space) in the same run.
"""

from __future__ import annotations

from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import dolfinx.fem.petsc
import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

__all__ = ["KeptInertia", "asymmetry", "inertia_of", "keep_between_checks", "kept_enabled"]

_STATE = {"keep": True}


def keep_between_checks(enabled: bool) -> bool:
    """Switch the kept matrices and factorisation of the per-step count on or off.

    Off, every count builds and destroys its objects (the former path, kept for
    benchmarks that time both in one run).  The counts are the same either way.
    Returns the previous setting.
    """
    previous = _STATE["keep"]
    _STATE["keep"] = bool(enabled)
    return previous


def kept_enabled() -> bool:
    """Whether :func:`keep_between_checks` is on (the default)."""
    return _STATE["keep"]


def _factor(A: PETSc.Mat) -> tuple[PETSc.KSP, PETSc.PC, PETSc.Mat]:
    """A KSP whose PC factorises ``A`` by MUMPS's ``LDL^T`` on ``setUp`` (options set)."""
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("cholesky")
    pc.setFactorSolverType("mumps")
    pc.setFactorSetUpSolverType()
    F = pc.getFactorMatrix()
    F.setMumpsIcntl(13, 1)  # no ScaLAPACK root: the inertia must be exact in parallel
    F.setMumpsIcntl(24, 1)  # detect null pivots instead of failing on them
    return ksp, pc, F


def inertia_of(A: PETSc.Mat) -> tuple[int, int, int]:
    """``(negative, zero, positive)`` eigenvalue counts of a symmetric matrix, MUMPS LDL^T."""
    ksp, pc, F = _factor(A)
    pc.setUp()
    neg, zero, pos = F.getInertia()
    # each reference destroyed explicitly: with ksp.destroy() alone the parallel MUMPS
    # factor outlived the call (about 40 MB per check and rank on the 4k-dof octant, the
    # 52k-dof octant ran out of memory at np = 2)
    F.destroy()
    pc.destroy()
    ksp.destroy()
    return int(neg), int(zero), int(pos)


def asymmetry(K: PETSc.Mat, rows: PETSc.IS) -> float:
    """``|K - K^T| / |K|`` (Frobenius) on the kept unknowns ``rows``."""
    K_sub = K.createSubMatrix(rows, rows)
    Kt = K_sub.copy()
    Kt.transpose()
    diff = K_sub.copy()
    diff.axpy(-1.0, Kt)
    norm = max(K_sub.norm(PETSc.NormType.FROBENIUS), 1e-300)
    asym = diff.norm(PETSc.NormType.FROBENIUS) / norm
    for m_ in (K_sub, Kt, diff):
        m_.destroy()
    return float(asym)


def _same_pattern(A: PETSc.Mat, B: PETSc.Mat) -> bool:
    """Whether ``A`` and ``B`` store the same nonzero pattern (on every rank)."""
    ia, ja, _ = A.getValuesCSR()
    ib, jb, _ = B.getValuesCSR()
    same = bool(np.array_equal(ia, ib) and np.array_equal(ja, jb))
    return bool(A.getComm().tompi4py().allreduce(same, op=MPI.LAND))


class KeptInertia:
    """The per-step inertia count of one solver's drained check, its objects kept.

    Parameters
    ----------
    form
        The drained tangent as a bilinear form on the collapsed displacement space.
    to_parent
        For each local dof of that space, its local dof in the mixed space.
    parent_index_map, parent_bs
        The mixed space's index map and block size (its global numbering).

    Notes
    -----
    :meth:`count` takes the free dofs in the mixed space's local numbering, those of
    the mixed-space path, and orders the factorised rows as that path does.
    """

    def __init__(self, form: Any, to_parent: np.ndarray, parent_index_map, parent_bs: int):
        self.form = fem.form(form) if not isinstance(form, fem.Form) else form
        self.to_parent = np.asarray(to_parent, dtype=np.int64).ravel()
        self.parent_index_map = parent_index_map
        self.parent_bs = int(parent_bs)
        self.K = dolfinx.fem.petsc.create_matrix(self.form)
        self._key: bytes | None = None
        self._objects: list[Any] = []
        self.analyses = 0  # how many times the factorisation was set up from nothing

    def _rows(self, free_parent: np.ndarray) -> PETSc.IS:
        """The owned free rows of ``K`` (global), in the mixed space's global order."""
        V = self.form.function_spaces[0]
        imap, bs = V.dofmap.index_map, V.dofmap.index_map_bs
        n_owned = imap.size_local * bs
        n_parent = self.parent_index_map.size_local * self.parent_bs
        local = np.arange(n_owned, dtype=np.int64)
        parent = self.to_parent[:n_owned]
        keep = np.isin(parent, free_parent) & (parent < n_parent)
        local, parent = local[keep], parent[keep]
        order = np.argsort(parent, kind="stable")
        rows = (local[order] + imap.local_range[0] * bs).astype(PETSc.IntType)
        return PETSc.IS().createGeneral(rows, comm=self.K.getComm())

    def _build(self, free_parent: np.ndarray) -> None:
        """The free block, its transpose and the factorisation for a new free set."""
        self.destroy_factor()
        rows = self._rows(free_parent)
        K_free = self.K.createSubMatrix(rows, rows)
        Kt = K_free.transpose(PETSc.Mat())
        # a bilinear form on one space has a symmetric pattern, so the transpose shares
        # it and the sum is formed in place; otherwise PETSc merges the two patterns
        structure = (
            PETSc.Mat.Structure.SAME_NONZERO_PATTERN
            if _same_pattern(K_free, Kt)
            else PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN
        )
        ksp, pc, F = _factor(K_free)
        self._objects = [rows, K_free, Kt, structure, ksp, pc, F]
        self.analyses += 1

    def count(self, free_parent: np.ndarray) -> tuple[int, int, int]:
        """``(negative, zero, positive)`` of the symmetric part of the tangent on the
        free dofs ``free_parent`` (local dofs of the mixed space), at the current state.
        """
        self.K.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.K, self.form)
        self.K.assemble()
        key = np.asarray(free_parent, dtype=np.int64).tobytes()
        if key != self._key:
            self._build(free_parent)
            self._key = key
        rows, K_free, Kt, structure, ksp, pc, F = self._objects
        self.K.createSubMatrix(rows, rows, submat=K_free)
        K_free.transpose(Kt)
        # the same sums and halving as on the whole matrix: 0.5 (K_ij + K_ji)
        K_free.axpy(1.0, Kt, structure)
        K_free.scale(0.5)
        K_free.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        pc.setUp()  # a numerical factorisation only: the analysis is kept
        neg, zero, pos = F.getInertia()
        if structure != PETSc.Mat.Structure.SAME_NONZERO_PATTERN:
            self.destroy_factor()  # the sum replaced K_free's pattern: nothing to reuse
        return int(neg), int(zero), int(pos)

    def destroy_factor(self) -> None:
        """Destroy the kept submatrices and factorisation (rebuilt by the next count)."""
        for obj in reversed(self._objects):
            if hasattr(obj, "destroy"):
                obj.destroy()
        self._objects = []
        self._key = None

    def destroy(self) -> None:
        """Destroy every PETSc object this count holds."""
        self.destroy_factor()
        self.K.destroy()
