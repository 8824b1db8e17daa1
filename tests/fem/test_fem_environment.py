"""The finite-element stack of the ``fem`` extra works: DOLFINx, MUMPS, SLEPc, gmsh, MPI.

Small, real checks against closed forms, so that a broken wheel, a missing solver
package or a failing MPI launch is found here and not deep inside a model test.
"""

from __future__ import annotations

import math

# (conftest.py has imported dolfinx_solver, which must come first)
import dolfinx
import dolfinx.fem.petsc
import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

COMM = MPI.COMM_SELF


def _version(text: str) -> tuple[int, ...]:
    return tuple(int(p) for p in text.split(".")[:2])


def test_dolfinx_version_is_supported():
    # the code targets DOLFINx 0.10 and 0.11 (PyPI wheel or conda-forge)
    assert _version(dolfinx.__version__) >= (0, 10)
    assert dolfinx.has_petsc


def test_mumps_solves_poisson_exactly_for_a_quadratic():
    # -lap u = f with u = 1 + x^2 + 2 y^2 (f = -6): P2 holds u exactly, so the
    # discrete solution is exact up to the direct solver's round-off
    assert PETSc.Sys.hasExternalPackage("mumps")
    domain = mesh.create_unit_square(COMM, 4, 4)
    V = fem.functionspace(domain, ("Lagrange", 2))

    def exact(x):
        return 1.0 + x[0] ** 2 + 2.0 * x[1] ** 2

    u_d = fem.Function(V)
    u_d.interpolate(exact)
    domain.topology.create_connectivity(1, 2)
    boundary = mesh.exterior_facet_indices(domain.topology)
    bc = fem.dirichletbc(u_d, fem.locate_dofs_topological(V, 1, boundary))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    a = ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx
    L = fem.Constant(domain, PETSc.ScalarType(-6.0)) * v * ufl.dx
    problem = dolfinx.fem.petsc.LinearProblem(
        a,
        L,
        bcs=[bc],
        petsc_options_prefix="env_mumps_",
        petsc_options={
            "ksp_type": "preonly",
            "pc_type": "lu",
            "pc_factor_mat_solver_type": "mumps",
        },
    )
    uh = problem.solve()
    assert problem.solver.getConvergedReason() > 0
    assert problem.solver.getPC().getFactorSolverType() == "mumps"
    assert np.max(np.abs(uh.x.array - u_d.x.array)) < 1e-11
    # and the solution is not the boundary data everywhere (interior dofs were solved)
    interior = np.setdiff1d(np.arange(V.dofmap.index_map.size_local), bc.dof_indices()[0])
    assert interior.size > 0 and np.all(uh.x.array[interior] > 1.0)


def test_slepc_finds_the_smallest_eigenvalue_of_a_laplacian():
    from slepc4py import SLEPc

    # 1D finite-difference Laplacian tridiag(-1, 2, -1) of size n:
    # eigenvalues 2 - 2 cos(k pi / (n + 1)), k = 1..n
    n = 20
    A = PETSc.Mat().createAIJ([n, n], nnz=3, comm=COMM)
    for i in range(n):
        A.setValue(i, i, 2.0)
        if i > 0:
            A.setValue(i, i - 1, -1.0)
        if i < n - 1:
            A.setValue(i, i + 1, -1.0)
    A.assemble()
    eps = SLEPc.EPS().create(COMM)
    eps.setOperators(A)
    eps.setProblemType(SLEPc.EPS.ProblemType.HEP)
    # shift-and-invert about 0 with MUMPS: the way the FEM stability test finds the
    # smallest eigenvalues of a tangent
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    eps.setTarget(0.0)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.getKSP().setType("preonly")
    st.getKSP().getPC().setType("lu")
    st.getKSP().getPC().setFactorSolverType("mumps")
    eps.setDimensions(2)
    eps.setTolerances(1e-12, 200)
    eps.solve()
    assert eps.getConverged() >= 2
    found = sorted(eps.getEigenvalue(i).real for i in range(2))
    expected = [2.0 - 2.0 * math.cos(k * math.pi / (n + 1)) for k in (1, 2)]
    np.testing.assert_allclose(found, expected, rtol=1e-10)


def test_gmsh_meshes_a_disc_that_dolfinx_reads_with_its_boundary():
    import gmsh
    from dolfinx.io import gmsh as gmshio

    radius, h = 0.5, 0.1
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("disc")
        disc = gmsh.model.occ.addDisk(0.0, 0.0, 0.0, radius, radius)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [disc], tag=1, name="body")
        rim = [c for _, c in gmsh.model.getBoundary([(2, disc)], oriented=False)]
        gmsh.model.addPhysicalGroup(1, rim, tag=2, name="surface")
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", h)
        gmsh.model.mesh.generate(2)
        data = gmshio.model_to_mesh(gmsh.model, COMM, 0, gdim=2)
    finally:
        gmsh.finalize()
    domain, facets = data.mesh, data.facet_tags
    n_rim = facets.find(2).size
    assert n_rim >= 2 * math.pi * radius / h
    # the mesh is the inscribed polygon of its n_rim surface nodes, exactly
    area = domain.comm.allreduce(
        fem.assemble_scalar(fem.form(fem.Constant(domain, 1.0) * ufl.dx)), op=MPI.SUM
    )
    polygon = 0.5 * n_rim * radius**2 * math.sin(2.0 * math.pi / n_rim)
    assert area == pytest.approx(polygon, rel=1e-12)
    assert area == pytest.approx(math.pi * radius**2, rel=2e-2)
    # the named boundary carries through: its length is the polygon's perimeter
    ds = ufl.Measure("ds", domain=domain, subdomain_data=facets)
    perimeter = fem.assemble_scalar(fem.form(fem.Constant(domain, 1.0) * ds(2)))
    assert perimeter == pytest.approx(2 * n_rim * radius * math.sin(math.pi / n_rim), rel=1e-12)
    assert set(data.physical_groups) >= {"body", "surface"}


# a global integral assembled rank by rank and summed; printed with the partition sizes
_GLOBAL_INTEGRAL = """
try:
    import dolfinx_solver  # the PyPI wheel: before dolfinx
except ImportError:
    pass  # a conda-forge DOLFINx
import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

comm = MPI.COMM_WORLD
domain = mesh.create_unit_square(comm, 12, 12)
V = fem.functionspace(domain, ("Lagrange", 1))
f = fem.Function(V)
f.interpolate(lambda x: np.sin(3.0 * x[0]) * np.exp(x[1]))
local = fem.assemble_scalar(fem.form(f * f * ufl.dx + ufl.inner(ufl.grad(f), ufl.grad(f)) * ufl.dx))
total = comm.allreduce(local, op=MPI.SUM)
cells = comm.gather(domain.topology.index_map(2).size_local, root=0)
if comm.rank == 0:
    print(f"{comm.size} {total!r} {' '.join(map(str, cells))}")
"""


def _integral(out: str) -> tuple[int, float, list[int]]:
    size, total, *cells = out.split()
    return int(size), float(total), [int(c) for c in cells]


def test_mpirun_two_ranks_sum_the_serial_integral(run_mpi):
    size1, serial, cells1 = _integral(run_mpi(_GLOBAL_INTEGRAL, nprocs=1))
    size2, parallel, cells2 = _integral(run_mpi(_GLOBAL_INTEGRAL, nprocs=2))
    assert (size1, size2) == (1, 2)
    # the mesh is really split: both ranks own cells, none lost or counted twice
    assert len(cells2) == 2 and min(cells2) > 0 and sum(cells2) == cells1[0] == 2 * 12 * 12
    # the same cell contributions summed in another order
    assert parallel == pytest.approx(serial, rel=1e-12)
    # and the integral is the right one: int (sin^2 3x e^2y + |grad|^2) over the square
    s2 = 0.5 - math.sin(6.0) / 12.0
    c2 = 0.5 + math.sin(6.0) / 12.0
    e2 = (math.exp(2.0) - 1.0) / 2.0
    exact = s2 * e2 + 9.0 * c2 * e2 + s2 * e2
    assert parallel == pytest.approx(exact, rel=1e-2)  # P1 interpolation error: 4e-3


def test_run_mpi_shows_the_failing_ranks_stderr(run_mpi):
    with pytest.raises(pytest.fail.Exception, match="exited with status") as failure:
        run_mpi("import sys\nfrom mpi4py import MPI\nsys.exit(f'boom on {MPI.COMM_WORLD.rank}')")
    assert "boom on 0" in str(failure.value) or "boom on 1" in str(failure.value)


def test_run_mpi_kills_every_rank_on_a_timeout(run_mpi):
    import time

    start = time.monotonic()
    with pytest.raises(pytest.fail.Exception, match="timed out"):
        run_mpi("import time\ntime.sleep(60)", nprocs=2, timeout=2.0)
    # the ranks were killed, not waited for
    assert time.monotonic() - start < 30.0
