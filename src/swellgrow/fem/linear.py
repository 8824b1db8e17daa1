"""The linear solver of each Newton step: MUMPS, or a Krylov method with a block preconditioner.

``FemOptions.linear`` (the scenario's ``[solver] linear``) is one of :data:`LINEAR`:

* ``"direct"`` (the default): LU by MUMPS (:data:`swellgrow.fem.problem.PETSC_DEFAULTS`);
* ``"iterative"``: FGMRES preconditioned by a PETSc ``fieldsplit`` over the mixed space's
  fields (:data:`ITERATIVE_OPTIONS`), one split per field, with the index sets of the
  sub-spaces' dofs (``V.sub(i).collapse()``);
* ``"auto"``: ``"iterative"`` from :data:`AUTO_THRESHOLD` unknowns on, else ``"direct"``
  (measured: MUMPS is faster at every size this machine can run, so it is infinite).

The preconditioner is block lower-triangular (``pc_fieldsplit_type multiplicative``: one
block Gauss-Seidel sweep over ``u, q, s, m, G`` and a medium's ``p``).  The volumetric
stress ``q`` of a nearly incompressible body (``K/G`` up to ``1e6``) has an almost empty
diagonal block (``-M/k``); the preconditioner's matrix therefore differs from the
Jacobian in that block only, where it holds the approximate Schur complement of the
displacement-pressure block, ``-(w + 1/k) M_q`` (``M_q`` the mass matrix of ``q``, ``w``
the measured :data:`SCHUR_WEIGHT`, :func:`schur_weight`); the block-triangular
preconditioner with a mass-matrix complement is the classical one of Stokes and of
nearly incompressible elasticity.  The displacement block is solved by five GMRES
iterations of smoothed-aggregation AMG (PETSc's GAMG; the installed PETSc has no hypre)
with the rigid-body near-nullspace (:func:`rigid_body_modes`), each local field by ILU
(the discontinuous ``q``'s mass matrix is block diagonal by cells, so ILU(0) is exact
there; ``s`` and ``G`` carry mass matrices), the chemical potential ``m`` (a diffusion
operator) by AMG with SOR-preconditioned Chebyshev smoothing.  The Krylov iterations
grow under mesh refinement, from the displacement's AMG (docs/fem.md, "Linear solvers").

The stability check (:mod:`swellgrow.fem.stability`) keeps its own MUMPS LDL^T on its own
matrices, whichever solver the Newton steps use.
"""

from __future__ import annotations

import math
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from swellgrow.errors import ParameterError

__all__ = [
    "AUTO_THRESHOLD",
    "ITERATIVE_OPTIONS",
    "LINEAR",
    "IterativeSetup",
    "linear_method",
    "linear_options",
    "release_factorization",
    "rigid_body_modes",
    "schur_weight",
]

#: What ``FemOptions.linear`` may say.
LINEAR = ("direct", "iterative", "auto")

#: ``"auto"``: unknowns from which the iterative solver is taken.  Measured
#: (docs/fem.md, "Linear solvers"; ``benchmarks/fem.py --case linear``): MUMPS is faster
#: per step at every size measured, 1.7 to 2.5 times, up to 29,798 unknowns (the 3D
#: octant at level 1), where the ratio still grows; there is no crossover to put the
#: threshold at, so ``"auto"`` takes MUMPS at every size until a measured one exists.
AUTO_THRESHOLD: float = math.inf

#: The splits of the preconditioner, one a field, in the order of the mixed space (a
#: medium's ``p`` is a sixth).
SPLITS = ("u", "q", "s", "m", "G", "p")

#: The weight of ``-M_q`` in the approximate Schur complement (units of ``1/G``, with
#: ``1/k`` added): measured, the fewest Krylov iterations over 0.1 to 3 on the free
#: sphere (docs/fem.md, "Linear solvers").
SCHUR_WEIGHT = 0.3

_ILU = (("ksp_type", "preonly"), ("pc_type", "bjacobi"), ("sub_pc_type", "ilu"))

#: PETSc options of the iterative solver (merged over the direct ones; the user's
#: ``petsc_options`` are merged over these).
ITERATIVE_OPTIONS: dict[str, Any] = {
    "ksp_type": "fgmres",
    "ksp_gmres_restart": 200,
    "ksp_rtol": 1e-8,
    "ksp_atol": 1e-14,
    "ksp_max_it": 400,
    "ksp_norm_type": "unpreconditioned",
    "pc_type": "fieldsplit",
    "pc_fieldsplit_type": "multiplicative",
    "fieldsplit_u_ksp_type": "gmres",
    "fieldsplit_u_ksp_max_it": 5,
    "fieldsplit_u_ksp_rtol": 1e-3,
    "fieldsplit_u_pc_type": "gamg",
    "fieldsplit_u_pc_gamg_threshold": 0.02,
    "fieldsplit_u_pc_gamg_aggressive_coarsening": 0,
    "fieldsplit_u_pc_gamg_reuse_interpolation": True,
    "fieldsplit_u_mg_levels_pc_type": "jacobi",
    "fieldsplit_m_ksp_type": "preonly",
    "fieldsplit_m_pc_type": "gamg",
    # Chebyshev smoothing preconditioned by SOR: with Jacobi (GAMG's default) this block
    # took 7.5, 11.4, 16.2, 20.6 iterations to 1e-6 at plane-strain levels 0-3, with SOR
    # 5.3, 5.7, 6.3, 9.3 (measured)
    "fieldsplit_m_mg_levels_pc_type": "sor",
    **{f"fieldsplit_{name}_{key}": value for name in ("q", "s", "G") for key, value in _ILU},
}

#: The options of a medium's pressure split (added where the mixed space has one).
MEDIUM_OPTIONS = {f"fieldsplit_p_{key}": value for key, value in _ILU}


def linear_method(name: str, dofs: int, contact: str | None = None) -> str:
    """``"direct"`` or ``"iterative"``: what ``FemOptions.linear = name`` means at ``dofs``.

    ``contact``: the walls' contact method; the active-set Newton of exact contact
    (``"vi"``) did not converge with the iterative solver where the body first touches a
    wall (measured on the ellipsoid between plates), so ``"auto"`` takes MUMPS there.

    Raises
    ------
    ParameterError
        For a name not in :data:`LINEAR`, or ``"iterative"`` with exact contact.
    """
    if not isinstance(name, str) or name not in LINEAR:
        raise ParameterError(f"linear must be one of {LINEAR}, got {name!r}")
    if contact == "vi":
        if name == "iterative":
            raise ParameterError(
                "linear = 'iterative' does not converge with exact contact (wall_contact = "
                "'vi'); use linear = 'direct', or wall_contact = 'penalty' or 'augmented'"
            )
        return "direct"
    if name == "auto":
        return "iterative" if dofs >= AUTO_THRESHOLD else "direct"
    return name


def linear_options(method: str, base: dict[str, Any], user: dict[str, Any]) -> dict[str, Any]:
    """The Newton solvers' PETSc options: ``base``, the method's, then the user's."""
    extra = ITERATIVE_OPTIONS if method == "iterative" else {}
    return {**base, **extra, **user}


def release_factorization(nl: Any) -> None:
    """Free the factor (LU or Cholesky) the linear solver of the Newton problem ``nl`` holds.

    ``KSPReset``: the next solve sets the preconditioner up again and factorises anew,
    MUMPS's analysis included (the SNES hands the KSP its operators at every solve, and
    the solver types and options stay).  For the static (frozen-growth) problem, solved
    for the initial state and again only where a branch switch settles, whose factor is
    as large as the step's and would otherwise stay beside it (docs/fem.md, "Scaling,
    measured here and projected").  Any other preconditioner is left alone: a reset
    fieldsplit would lose the index sets of :class:`IterativeSetup`.

    Parameters
    ----------
    nl
        A ``dolfinx.fem.petsc.NonlinearProblem`` (its ``solver`` the SNES).
    """
    ksp = nl.solver.getKSP()
    if ksp.getPC().getType() in ("lu", "cholesky"):
        ksp.reset()


def schur_weight(solver: Any) -> float:
    """``SCHUR_WEIGHT + 1/k``: the weight of ``-M_q`` in the approximate Schur complement.

    Stokes' complement would weigh ``M_q`` by one over the shear modulus; that of the
    swollen network on the dry reference is of order one, and the measured best weight
    (:data:`SCHUR_WEIGHT`) is within a factor of 3 of it.
    """
    k = solver.law.k
    return SCHUR_WEIGHT + (0.0 if np.isinf(k) else 1.0 / k)


def rigid_body_modes(V_u: Any, axisymmetric: bool) -> list[np.ndarray]:
    """The owned values of the rigid-body displacements in the collapsed space ``V_u``.

    Translations and rotations (3 in 2D, 6 in 3D).  Of an axisymmetric body the two
    translations: the axial one is rigid; the radial one strains the hoops, but its
    energy is low away from the axis, and GAMG with it needs about 30 % fewer Krylov
    iterations at level 2 than with the axial one alone (measured).
    """
    gdim = V_u.mesh.geometry.dim
    f = fem.Function(V_u)
    n = V_u.dofmap.index_map.size_local * V_u.dofmap.index_map_bs
    if gdim == 2:
        modes = [
            lambda X: np.vstack([1.0 + 0.0 * X[0], 0.0 * X[0]]),
            lambda X: np.vstack([0.0 * X[0], 1.0 + 0.0 * X[0]]),
        ]
        if not axisymmetric:
            modes.append(lambda X: np.vstack([-X[1], X[0]]))
    else:
        unit = [np.eye(3)[i] for i in range(3)]
        modes = [lambda X, e=e: np.outer(e, 1.0 + 0.0 * X[0]) for e in unit]
        modes += [lambda X, e=e: np.cross(e, X[:3].T).T for e in unit]
    out = []
    for mode in modes:
        f.interpolate(mode)
        out.append(f.x.array[:n].copy())
    return out


class IterativeSetup:
    """The fieldsplit of one Newton solver: its index sets, near-nullspace and matrices.

    Replaces the solver's Jacobian callback with one that assembles the Jacobian and
    copies it into the preconditioner's matrix with the Schur complement's block added
    (:func:`schur_weight`); counts the Krylov iterations in ``stats``.
    """

    def __init__(self, solver: Any, nl: Any) -> None:
        V = solver.V
        n_fields = V.num_sub_spaces
        imap = V.dofmap.index_map
        n_owned = imap.size_local * V.dofmap.index_map_bs
        fields = []
        for i in range(n_fields):
            Vi, parent = V.sub(i).collapse()
            parent = np.asarray(parent, dtype=np.int64).ravel()
            fields.append((Vi, parent[parent < n_owned]))
        self.splits = []
        for i, (_, owned) in enumerate(fields):
            is_ = PETSc.IS().createGeneral(
                imap.local_to_global(owned.astype(np.int32)).astype(PETSc.IntType),
                comm=solver.comm,
            )
            if i == 0:
                is_.setBlockSize(V.mesh.geometry.dim)
                self._near_nullspace(is_, fields[0][0], solver)
            self.splits.append((SPLITS[i], is_))
        snes = nl.solver
        # the splits' options are read when the preconditioner is first set up, after
        # NonlinearProblem has taken its options out of PETSc's database: kept there
        db, prefix = PETSc.Options(), snes.getOptionsPrefix()
        present = tuple(f"fieldsplit_{name}_" for name, _ in self.splits)
        extra = MEDIUM_OPTIONS if solver.has_medium else {}
        options = {**extra, **solver._petsc}
        #: this solver's entries in PETSc's (global) database, removed by destroy: the
        #: splits' below and ``pc_fieldsplit_type``, which outlives NonlinearProblem's tidying
        self.db_keys = [prefix + key for key in options]
        for key, value in options.items():
            if key.startswith(present):
                db[prefix + key] = value
        pc = snes.getKSP().getPC()
        pc.setType("fieldsplit")
        pc.setFieldSplitIS(*self.splits)
        self.A = nl.A
        _, _, (_, _, kargs) = snes.getJacobian()
        self._ctx = dict(kargs, preconditioner=None)
        # the Jacobian's pattern, filled once (MatCopy needs the same nonzeros)
        self.P = dolfinx.fem.petsc.create_matrix(nl.J)
        dolfinx.fem.petsc.assemble_matrix(self.P, nl.J, solver.bcs)
        self.P.assemble()
        self.schur = self._schur_block(solver)
        snes.setJacobian(self._jacobian, self.A, self.P)
        self.stats = solver.stats
        self.stats.setdefault("krylov_iterations", 0)
        snes.getKSP().setPostSolve(self._count)

    def _near_nullspace(self, is_: PETSc.IS, V_u: Any, solver: Any) -> None:
        """Attach the rigid-body modes to the displacement's index set (for GAMG)."""
        vecs = []
        for values in rigid_body_modes(V_u, solver.kin.dimension == "axisymmetric"):
            v = PETSc.Vec().createMPI((values.size, PETSc.DECIDE), comm=solver.comm)
            v.setArray(values)
            vecs.append(v)
        # orthonormal, as PETSc's near-nullspace asks
        basis = []
        for v in vecs:
            for b in basis:
                v.axpy(-v.dot(b), b)
            norm = v.norm()
            if norm > 1e-12:
                v.scale(1.0 / norm)
                basis.append(v)
            else:
                v.destroy()
        #: the basis vectors, destroyed with the set-up (the null space references them)
        self.near_nullspace_vectors = basis
        self.near_nullspace = PETSc.NullSpace().create(vectors=basis, comm=solver.comm)
        is_.compose("nearnullspace", self.near_nullspace)

    def _schur_block(self, solver: Any) -> PETSc.Mat:
        """``-(1/mu + 1/k) M_q`` (and a medium's ``-(1/G_c) M_p``) in the mixed layout."""
        tests, trials = ufl.TestFunction(solver.V), ufl.TrialFunction(solver.V)
        q, dq = ufl.split(trials)[1], ufl.split(tests)[1]
        wt = solver.kin.weight
        form = -schur_weight(solver) * q * dq * wt * solver.dx_body
        if solver.has_medium:
            p, dp = ufl.split(trials)[5], ufl.split(tests)[5]
            gc = solver.problem.medium.Gc_over_G
            form += -(1.0 / gc) * p * dp * wt * solver.dx_medium
        S = dolfinx.fem.petsc.assemble_matrix(fem.form(form), bcs=solver.bcs, diag=0.0)
        S.assemble()
        return S

    def _jacobian(self, snes: PETSc.SNES, x: PETSc.Vec, A: PETSc.Mat, P: PETSc.Mat) -> None:
        dolfinx.fem.petsc.assemble_jacobian(snes, x, A, None, **self._ctx)
        A.copy(P, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        P.axpy(1.0, self.schur, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)

    def destroy(self) -> None:
        """Destroy the PETSc objects this set-up made (the solver's own are its), and take
        its splits' options out of PETSc's database, where a later solver with the same
        prefix would otherwise find them."""
        objects = (self.P, self.schur, self.near_nullspace, *self.near_nullspace_vectors)
        for obj in (*objects, *(is_ for _, is_ in self.splits)):
            obj.destroy()
        self.near_nullspace_vectors = []
        db = PETSc.Options()
        for name in self.db_keys:
            db.delValue(name)
        self.db_keys = []

    def _count(self, ksp: PETSc.KSP, b: PETSc.Vec, x: PETSc.Vec) -> None:
        self.stats["krylov_iterations"] += ksp.getIterationNumber()
