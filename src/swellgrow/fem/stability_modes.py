"""What a stability check's mode is: its Legendre degree and the surface's stretches.

:func:`mode_of` turns an eigenvector of :mod:`swellgrow.fem.stability` into the
displacement of the mode and, on an axisymmetric sphere or ellipsoid, the dominant
Legendre degree ``l`` of its surface normal displacement, the wavelength and the
number of surface cells that resolve it; :func:`surface_stretches` gives the elastic
stretches on the surface that Biot's criterion reads.
"""

from __future__ import annotations

import math
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from scipy.special import eval_legendre

from swellgrow.errors import ParameterError
from swellgrow.fem import forms

__all__ = ["mode_of", "surface_stretches"]


def mode_of(solver: Any, vec, is_unp, ell_max: int | None) -> tuple:
    """``(mode, ell, wavelength, wavelength_dry, r_surface, surface_cells, power)`` of ``vec``."""
    if vec is None:
        return None, None, None, None, None, None, np.zeros(0)
    full = fem.Function(solver.V)
    x = full.x.petsc_vec
    x.set(0.0)
    x.setValues(is_unp.getIndices(), vec.getArray(readonly=True))
    x.assemble()
    full.x.scatter_forward()
    mode = full.sub(forms.field_index("u")).collapse()
    mode.name = "mode"
    ell = wl = wl_dry = r_s = cells = None
    power = np.zeros(0)
    if solver.kin.dimension == "axisymmetric" and solver.body.shape in ("sphere", "ellipsoid"):
        ell, r_s, power = _legendre(solver, mode, ell_max)
        cells = _surface_cells(solver)
        if ell is not None and ell > 0:
            wl, wl_dry = 2.0 * math.pi * r_s / ell, 2.0 * math.pi / ell
    return mode, ell, wl, wl_dry, r_s, cells, power


def _surface_cells(solver: Any) -> int:
    """The number of facets on the surface (each counted by the rank that owns it)."""
    body = solver.body
    mesh = body.mesh
    fdim = mesh.topology.dim - 1
    mesh.topology.create_entities(fdim)
    facets = body.facet_tags.find(body.boundaries["surface"])
    owned = int(np.sum(facets < mesh.topology.index_map(fdim).size_local))
    return int(solver.comm.allreduce(owned, op=MPI.SUM))


def _legendre(solver: Any, mode, ell_max: int | None) -> tuple[int | None, float, np.ndarray]:
    """Dominant ``l`` of the surface normal displacement, mean surface radius, spectrum."""
    body, comm = solver.body, solver.comm
    mesh = body.mesh
    fdim = mesh.topology.dim - 1
    Vu = mode.function_space
    facets = body.facet_tags.find(body.boundaries["surface"])
    n_owned = Vu.dofmap.index_map.size_local
    dofs = fem.locate_dofs_topological(Vu, fdim, facets)
    dofs = dofs[dofs < n_owned]
    X = Vu.tabulate_dof_coordinates()[dofs, :2]
    um = mode.x.array.reshape(-1, 2)[dofs]
    state = solver.w.sub(forms.field_index("u")).collapse()
    Vs = state.function_space
    # same element and mesh: the collapsed spaces share the dof layout
    us = state.x.array.reshape(-1, 2)[dofs] if Vs.dofmap.index_map.size_local == n_owned else um
    data = np.hstack([X, um, us])
    data = np.vstack(comm.allgather(data))
    X, um, us = data[:, :2], data[:, 2:4], data[:, 4:6]
    R = np.linalg.norm(X, axis=1)
    # polar angle from +z; |r|: a node on the axis may sit at r = -1e-17
    theta = np.arctan2(np.abs(X[:, 0]), X[:, 1])
    un = np.sum(um * X, axis=1) / R
    r_s = float(np.mean(np.linalg.norm(X + us, axis=1)))
    order = np.argsort(theta)
    theta, un = theta[order], un[order]
    keep = np.concatenate([[True], np.diff(theta) > 1e-12])
    theta, un = theta[keep], un[keep]
    L = len(theta) // 2 if ell_max is None else int(ell_max)
    x = np.cos(theta)
    total = np.trapezoid(un**2, -x)
    if total <= 0:
        return None, r_s, np.zeros(0)
    power = np.zeros(L + 1)
    for ell in range(L + 1):
        c = (2 * ell + 1) / 2.0 * np.trapezoid(un * eval_legendre(ell, x), -x)
        power[ell] = c * c * 2.0 / (2 * ell + 1) / total
    return int(np.argmax(power)), r_s, power


def surface_stretches(solver: Any) -> dict[str, float]:
    """Elastic stretches on the surface of an axisymmetric body, relative to the swollen state.

    ``Fe = Fes / Js^(1/3)`` (eq:Fdecomp with ``Fs = Js^(1/3) I``): the hoop stretch
    ``Fe_tt = (1 + u_r/r) / (Js^(1/3) F^g_tt)``, the normal one ``n . Fe n`` (``n``
    the reference radial direction) and their ratio ``xi = hoop/normal``, the
    argument of Biot's equation (:func:`biot_equibiaxial_stretch`: an incompressible
    equibiaxial state with this ``xi`` has the stretch ``xi^(1/3)``).  Means over the
    surface nodes (area-weighted by ``r``, the axisymmetric weight).
    """
    kin, body, comm = solver.kin, solver.body, solver.comm
    if kin.dimension != "axisymmetric":
        raise ParameterError("surface_stretches: an axisymmetric body is needed")
    c = solver.cst
    x = kin.x
    R = ufl.sqrt(x[0] ** 2 + x[1] ** 2)
    n = ufl.as_vector([x[0] / R, x[1] / R, 0.0])
    scale = c.Js ** (1.0 / 3.0)
    hoop = c.Fes[2, 2] / scale
    normal = ufl.dot(n, c.Fes * n) / scale
    mesh = body.mesh
    P1 = fem.functionspace(mesh, ("Lagrange", 1))
    facets = body.facet_tags.find(body.boundaries["surface"])
    dofs = fem.locate_dofs_topological(P1, mesh.topology.dim - 1, facets)
    dofs = dofs[dofs < P1.dofmap.index_map.size_local]
    r = P1.tabulate_dof_coordinates()[dofs, 0]
    # the hoop stretch 1 + u_r/r is 0/0 on the axis (r = 0, weight 0): leave the axis out
    on_axis = np.abs(r) < 1e-10
    dofs, r = dofs[~on_axis], r[~on_axis]
    values = []
    for expr in (hoop, normal):
        f = fem.Function(P1)
        f.interpolate(fem.Expression(expr, P1.element.interpolation_points))
        values.append(f.x.array[dofs])
    weight = np.abs(r)
    sums = comm.allreduce(
        np.array([weight.sum(), (weight * values[0]).sum(), (weight * values[1]).sum()]),
        op=MPI.SUM,
    )
    h, nn = sums[1] / sums[0], sums[2] / sums[0]
    return dict(hoop=float(h), normal=float(nn), ratio=float(h / nn))
