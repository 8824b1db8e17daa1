"""Wall contact of a finite-element state: contact area, normal force, mean contact pressure.

Post-processing only.  The rigid frictionless walls of :class:`swellgrow.fem.solve.Wall`
act on the surface through the penalty law of :func:`swellgrow.fem.forms.residual`: on
the part of the surface behind a wall (gap ``g = (x - point) . n < 0``, ``x = X + u``
the current position) the nominal traction is ``k r_delta(-g) n`` per unit reference
area, ``k`` the penalty in ``G/R0`` per unit penetration and ``r_delta``
(:func:`wall_push`) the penetration, blended C1 over a width ``delta`` at ``g = 0``
(``delta = 0``: the plain ``max(-g, 0)``).  :func:`wall_push` is that law, used by the
residual and here alike; this module integrates it over the surface of a state (the
displacement ``u`` an output carries in ``FemOutput.fields["u"]``); it adds no physics
of its own.  The exact contact of flat walls (:mod:`swellgrow.fem.wall_bounds`) has no
penalty: :func:`bound_contact` takes its force from the body's traction instead.

* contact area ``A_c``: the current area of the surface behind a wall,
  ``int J |F^-T N| [g < 0] dA`` (Nanson's formula, ``F`` the full 3x3 deformation
  gradient of :class:`~swellgrow.fem.kinematics.Kinematics`, so that the axisymmetric hoop
  stretch is in it), in units of ``R0^2``;
* normal force ``F_c = int k r_delta(-g) dA`` (reference area), units ``G R0^2``;
* mean contact pressure ``F_c / A_c`` in units of ``G``.

Both integrals are of the whole body: the axisymmetric half-disc's revolution
(``2 pi r``) and the mirror images of a meshed octant or quarter
(``1/BodyMesh.symmetry_fraction``) are applied, and the walls are mirrored with it (a
wall acts on the meshed part of a symmetric body).  The indicator ``[g < 0]`` jumps
inside a surface facet at the edge of the contact zone; the integrals use a high
quadrature degree so that the area converges with the mesh (at first order in the
surface element size), not with the quadrature.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import dolfinx
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from swellgrow.errors import ParameterError
from swellgrow.fem.kinematics import Kinematics
from swellgrow.physics.walls import check_wall_rounding, rounded_gap_values

__all__ = [
    "QUADRATURE_DEGREE",
    "WALL_QUADRATURE_DEGREE",
    "ContactState",
    "bound_contact",
    "default_wall_penalty",
    "output_multipliers",
    "rounded_gap",
    "shifted_gap",
    "surface_outline",
    "surface_points",
    "wall_contact",
    "wall_push",
]

#: quadrature degree of the contact integrals (the indicator jumps inside a facet)
QUADRATURE_DEGREE = 12

#: quadrature degree of the walls' term in the residual (and so in its Jacobian): fixed,
#: because UFL's estimate differs between a form and its derivative, and with the kink of
#: the contact law inside a facet the two then disagree about the contact set
WALL_QUADRATURE_DEGREE = 8


@dataclass(frozen=True)
class ContactState:
    """Wall contact of one state, whole body (see the module docstring).

    Attributes
    ----------
    area
        Current contact area over all walls, units of ``R0^2``.
    force
        Total normal force the walls exert, units of ``G R0^2``.
    mean_pressure
        ``force / area`` in units of ``G`` (``nan`` without contact).
    max_penetration
        Largest ``-g`` over the surface nodes, units of ``R0`` (``<= 0``: no node behind a wall).
    per_wall
        ``(area, force)`` of each wall, in the order given.
    """

    area: float
    force: float
    mean_pressure: float
    max_penetration: float
    per_wall: tuple[tuple[float, float], ...]


def wall_push(gap: Any, delta: float = 0.0) -> Any:
    """The penalty's effective penetration ``r_delta(d)`` of a gap ``g`` (``d = -g``), in UFL.

    ``delta = 0``: ``max(d, 0)``, the plain penalty (kinked at ``d = 0``).  ``delta > 0``:
    ``0`` for ``d <= 0``, ``d^2/(2 delta)`` for ``0 < d < delta``, ``d - delta/2`` beyond:
    continuous with its slope (C1), exactly zero out of contact (so a body that has not
    touched a wall solves the free problem exactly), and within ``delta/2`` of the plain
    law everywhere (it tends to it as ``delta -> 0``).  The wall's traction is
    ``penalty * r_delta`` per unit reference area.

    Parameters
    ----------
    gap
        The gap ``(x - point) . n`` (UFL), units of ``R0``.
    delta
        The blend width, units of ``R0``, ``>= 0``.

    Raises
    ------
    ParameterError
        For a ``delta`` that is not a finite number ``>= 0``.
    """
    if not (isinstance(delta, (int, float)) and math.isfinite(delta) and delta >= 0.0):
        raise ParameterError(f"wall smoothing: delta must be finite and >= 0, got {delta!r}")
    if delta == 0.0:
        return ufl.conditional(ufl.lt(gap, 0.0), -gap, 0.0)
    delta = float(delta)
    inner = ufl.conditional(ufl.gt(gap, -delta), gap * gap / (2.0 * delta), -gap - 0.5 * delta)
    return ufl.conditional(ufl.lt(gap, 0.0), inner, 0.0)


def rounded_gap(x: Any, walls: Sequence[tuple[Any, Any]], rounding: float) -> tuple[Any, Any]:
    """The gap to a box of walls whose edges and corners are rounded, and its gradient (UFL).

    The admissible region is the intersection of the half-spaces ``(x - p_i) . n_i >= 0``
    with its edges and corners rounded to the radius ``rho``: the points within ``rho`` of
    the region's inward offset by ``rho``.  With ``q_i = max(rho - g_i, 0)`` (``g_i`` the
    gap of wall ``i``), the gap is ``g = rho - |q|`` and ``grad g = sum_i q_i n_i / |q|``
    (exact for walls whose normals are orthogonal or opposite, as in a box), for points
    within ``rho`` of a wall; farther from every wall it reads ``rho`` (the law needs only
    its sign and its value behind the surface).  On a face
    (one ``q_i > 0``) ``g = g_i``: the plane wall; at an edge or corner ``g`` is the
    distance to the rounded surface, negative behind it.  With ``rho = 0`` the force
    ``k r(-g) grad g`` is the sum of the plane walls' forces for the plain law (the
    penetration vector's length is what ``|q|`` measures).

    Parameters
    ----------
    x
        The current position, a UFL 3-vector, units of ``R0``.
    walls
        ``(point, unit normal)`` 3-vectors of the walls.
    rounding
        ``rho``, units of ``R0``, ``>= 0``.

    Returns
    -------
    gap, gradient
        UFL expressions; the gap has the sign convention of the plane walls (``< 0``
        behind).  A tiny floor (``1e-9 rho``, or ``1e-12``) in ``|q|`` keeps the gradient
        finite where no wall is within ``rho``; there the law's push is zero.
    """
    rho = check_wall_rounding([n for _, n in walls], rounding)
    qs, terms = [], []
    for point, normal in walls:
        n = ufl.as_vector(list(normal))
        g = ufl.dot(x - ufl.as_vector(list(point)), n)
        q = ufl.max_value(rho - g, 0.0)
        qs.append(q)
        terms.append(q * n)
    floor = (1e-9 * rho if rho > 0.0 else 1e-12) ** 2
    length = ufl.sqrt(sum(q * q for q in qs) + floor)
    return rho - length, sum(terms) / length


def _pad3(v: np.ndarray) -> list[float]:
    return [float(c) for c in v] + [0.0] * (3 - len(v))


def _wall_vectors(walls: Sequence[Any], gdim: int) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for wl in walls:
        point = np.asarray(wl.point, dtype=float)
        normal = np.asarray(wl.normal, dtype=float)
        if point.shape != (gdim,) or normal.shape != (gdim,):
            raise ParameterError(
                f"wall_contact: a wall needs {gdim} coordinates on this mesh, got "
                f"point {tuple(point)}, normal {tuple(normal)}"
            )
        norm = float(np.linalg.norm(normal))
        if not (np.all(np.isfinite(point)) and math.isfinite(norm) and norm > 0.0):
            raise ParameterError("wall_contact: wall points and normals must be finite, n != 0")
        out.append((point, normal / norm))
    return out


def _surface_geometry(u: Any, body: Any) -> tuple[Any, Kinematics, Any, Any, Any]:
    """``(X, kinematics, F, J |F^-T N|, ds)`` of the body's surface under ``u`` (UFL).

    ``J |F^-T N|`` is Nanson's ratio of current to reference area; ``ds`` integrates over
    the ``surface`` facets at :data:`QUADRATURE_DEGREE`.
    """
    mesh = body.mesh
    X = ufl.SpatialCoordinate(mesh)
    kin = Kinematics(body.dimension, X)
    F = kin.deformation_gradient(u)
    N = kin.vector3(ufl.FacetNormal(mesh))
    nanson = ufl.det(F) * ufl.sqrt(ufl.dot(ufl.inv(F).T * N, ufl.inv(F).T * N))
    ds = ufl.Measure(
        "ds",
        domain=mesh,
        subdomain_data=body.facet_tags,
        metadata={"quadrature_degree": QUADRATURE_DEGREE},
    )(body.boundaries["surface"])
    return X, kin, F, nanson, ds


def default_wall_penalty(body: Any) -> float:
    """The penalty :func:`swellgrow.fem.solve.solve_fem` uses when none is given.

    ``FemOptions.wall_penalty = None`` means ``1e3`` over the smallest cell size of the
    mesh (``G/R0`` per unit penetration); this repeats that rule so that a run made with
    the default can be post-processed with the penalty it had.
    """
    mesh = body.mesh
    tdim = mesh.topology.dim
    cells = np.arange(mesh.topology.index_map(tdim).size_local, dtype=np.int32)
    h = dolfinx.cpp.mesh.h(mesh._cpp_object, tdim, cells)
    hmin = mesh.comm.allreduce(float(h.min()) if h.size else math.inf, op=MPI.MIN)
    return 1e3 / hmin


def wall_contact(
    u: Any,
    body: Any,
    walls: Sequence[Any],
    penalty: float,
    smoothing: float = 0.0,
    rounding: float = 0.0,
    multipliers: Sequence[Any] | None = None,
) -> ContactState:
    """Contact area, force and mean pressure of the displacement ``u`` against ``walls``.

    Parameters
    ----------
    u
        The displacement (a P2 vector ``dolfinx.fem.Function`` on ``body.mesh``, e.g.
        ``FemOutput.fields["u"]``), units of ``R0``.
    body
        The :class:`~swellgrow.fem.meshes.BodyMesh` of the run.
    walls
        The run's walls (objects with ``point`` and ``normal`` in mesh coordinates, e.g.
        :class:`swellgrow.fem.solve.Wall`).
    penalty
        The run's wall penalty (``G/R0`` per unit penetration; see
        :func:`default_wall_penalty`).
    smoothing
        The run's blend width ``delta`` of the penalty law (``FemOptions.wall_smoothing``,
        units of ``R0``; :func:`wall_push`).
    rounding
        The radius of the walls' rounded edges and corners (``FemProblem.wall_rounding``,
        units of ``R0``; :func:`rounded_gap`).  With a rounding the walls are one obstacle:
        ``per_wall`` has one entry.
    multipliers
        An augmented-Lagrangian run's multipliers, one per obstacle (the output fields
        ``wall_multiplier_<i>``, :mod:`swellgrow.fem.augmented`, with ``penalty`` the
        ``k`` in use, ``FemOutput.wall_penalty``; :func:`output_multipliers`): the
        traction is then the residual's ``k r_delta(lambda/k - g)``, its gap shifted by
        ``lambda/k``.  Between the nodes, where the P2 facets bulge past the closed
        nodal gaps, it differs from ``lambda``.

    Returns
    -------
    ContactState

    Raises
    ------
    ParameterError
        For a penalty that is not a positive finite number, a smoothing that is not finite
        and ``>= 0``, a rounding that is not finite and ``>= 0`` or whose walls are not a
        box, or a wall of the wrong size.
    """
    if not (isinstance(penalty, (int, float)) and math.isfinite(penalty) and penalty > 0):
        raise ParameterError(f"wall_contact: penalty must be finite and > 0, got {penalty!r}")
    mesh = body.mesh
    gdim = mesh.geometry.dim
    vecs = _wall_vectors(walls, gdim)
    X, kin, _, nanson, ds = _surface_geometry(u, body)
    # whole body: the revolution of the half-disc, the mirror images of a symmetric part
    factor = kin.volume_factor / body.symmetry_fraction
    x = X + u
    per_wall = []
    if rounding > 0.0:
        x3 = kin.vector3(X) + kin.vector3(u)
        v3 = [(_pad3(p), _pad3(n)) for p, n in vecs]
        gaps = [rounded_gap(x3, v3, rounding)[0]]
    else:
        check_wall_rounding([], rounding)
        gaps = [ufl.dot(x - ufl.as_vector(p.tolist()), ufl.as_vector(n.tolist())) for p, n in vecs]
    if multipliers is not None and len(multipliers) != len(gaps):
        raise ParameterError(
            f"wall_contact: {len(multipliers)} multipliers for {len(gaps)} obstacles"
        )
    for i, gap in enumerate(gaps):
        if multipliers is not None:  # the residual's shifted gap (forms.residual)
            gap = shifted_gap(gap, multipliers[i], penalty)
        behind = ufl.conditional(ufl.lt(gap, 0.0), 1.0, 0.0)
        area = fem.form(behind * nanson * kin.weight * ds)
        force = fem.form(penalty * wall_push(gap, smoothing) * kin.weight * ds)
        a, f = (
            factor * mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)
            for form in (area, force)
        )
        per_wall.append((float(a), float(f)))
    area_total = sum(a for a, _ in per_wall)
    force_total = sum(f for _, f in per_wall)
    pts = surface_points(u, body)
    if rounding > 0.0:
        pen = [float(np.max(-rounded_gap_values(pts, vecs, rounding)))] if len(pts) else []
    else:
        pen = [float(np.max(-((pts - p) @ n))) if len(pts) else -math.inf for p, n in vecs]
    penetration = mesh.comm.allreduce(max(pen, default=-math.inf), op=MPI.MAX)
    mean = force_total / area_total if area_total > 0.0 else math.nan
    return ContactState(area_total, force_total, mean, penetration, tuple(per_wall))


def output_multipliers(
    output: Any, default: float | None = None
) -> tuple[list[Any] | None, float | None]:
    """An output's augmented-Lagrangian multipliers and the penalty in use.

    Parameters
    ----------
    output
        A :class:`~swellgrow.fem.records.FemOutput`: the multipliers are its fields
        ``wall_multiplier_<i>``, the penalty its ``wall_penalty``.
    default
        The penalty to return for a run without multipliers.

    Returns
    -------
    tuple
        ``(multipliers in obstacle order, k)`` for :func:`wall_contact`;
        ``(None, default)`` for another contact method.

    Raises
    ------
    ParameterError
        For an output with multipliers but no ``wall_penalty``.
    """
    fields = output.fields
    names = sorted(
        (k for k in fields if k.startswith("wall_multiplier_")),
        key=lambda k: int(k.rsplit("_", 1)[1]),
    )
    if not names:
        return None, default
    if output.wall_penalty is None:
        raise ParameterError("an output with contact multipliers but no wall_penalty")
    return [fields[k] for k in names], float(output.wall_penalty)


def shifted_gap(gap: Any, multiplier: Any, penalty: Any) -> Any:
    """The augmented Lagrangian's gap ``g - lambda/k`` (UFL), of its traction
    ``k r_delta(lambda/k - g)``: one law for the residual and the post-processing."""
    return gap - multiplier / penalty


def bound_contact(
    u: Any, stress: Any, body: Any, walls: Sequence[Any], tolerance: float = 1e-9
) -> ContactState:
    """Contact area, force and mean pressure of a state of exact contact (``"vi"``).

    Without a penalty the walls' force is the reaction of the body's equilibrium at
    the surface nodes held on them: the nodal residual
    ``R_i = int S : Grad(phi_i) dV`` of the nominal stress ``S = J T F^-T`` (``T`` the
    Cauchy stress of the output field ``"stress"``) is the external force on node
    ``i``, and a wall's normal force is ``sum_i R_i . n`` over the surface nodes within
    ``tol`` of it (``n`` the wall's normal, into the body; a node held on its wall has
    ``g = 0`` to round-off, a free node's residual is zero).  The contact area is the
    current area ``int [g < tol] J |F^-T N| dA``.  Whole body, as :func:`wall_contact`.
    The stress field is interpolated (discontinuous P1), so the force carries that
    interpolation's error; the body's surface is taken traction-free elsewhere (no
    follower pressure).

    Parameters
    ----------
    u, stress
        The displacement and the Cauchy stress over ``G`` (``FemOutput.fields["u"]`` and
        ``["stress"]``).
    body
        The :class:`~swellgrow.fem.meshes.BodyMesh` of the run.
    walls
        The run's walls (``point``, ``normal`` in mesh coordinates).
    tolerance
        ``tol``, units of ``R0``, finite and ``>= 0``.

    Raises
    ------
    ParameterError
        For a bad tolerance or a wall of the wrong size.
    """
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance >= 0):
        raise ParameterError(f"bound_contact: tolerance must be finite and >= 0, got {tolerance!r}")
    mesh = body.mesh
    gdim = mesh.geometry.dim
    vecs = _wall_vectors(walls, gdim)
    X, kin, F, nanson, ds = _surface_geometry(u, body)
    dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": 6})
    V = u.function_space
    v = ufl.TestFunction(V)
    grad_v = kin.grad_vector(v)
    nominal = ufl.det(F) * stress * ufl.inv(F).T
    residual = fem.assemble_vector(fem.form(ufl.inner(nominal, grad_v) * kin.weight * dx))
    residual.scatter_reverse(dolfinx.la.InsertMode.add)
    R = residual.array.reshape(-1, gdim)
    n_owned = V.dofmap.index_map.size_local
    facets = body.facet_tags.find(body.boundaries["surface"])
    nodes = fem.locate_dofs_topological(V, mesh.topology.dim - 1, facets)
    nodes = nodes[nodes < n_owned]
    x_nodes = V.tabulate_dof_coordinates()[nodes, :gdim] + u.x.array.reshape(-1, gdim)[nodes]
    factor = kin.volume_factor / body.symmetry_fraction
    x = X + u
    per_wall = []
    for p, n in vecs:
        gap = ufl.dot(x - ufl.as_vector(p.tolist()), ufl.as_vector(n.tolist()))
        near = ufl.conditional(ufl.lt(gap, tolerance), 1.0, 0.0)
        area = mesh.comm.allreduce(
            fem.assemble_scalar(fem.form(near * nanson * kin.weight * ds)), op=MPI.SUM
        )
        held = nodes[(x_nodes - p) @ n < tolerance]
        force = mesh.comm.allreduce(float(np.sum(R[held] @ n)), op=MPI.SUM)
        per_wall.append((float(factor * area), float(factor * force)))
    area_total = sum(a for a, _ in per_wall)
    force_total = sum(f for _, f in per_wall)
    pen = [float(np.max(-((x_nodes - p) @ n))) if len(nodes) else -math.inf for p, n in vecs]
    penetration = mesh.comm.allreduce(max(pen, default=-math.inf), op=MPI.MAX)
    mean = force_total / area_total if area_total > 0.0 else math.nan
    return ContactState(area_total, force_total, mean, penetration, tuple(per_wall))


def _surface_nodes(u: Any, body: Any) -> tuple[np.ndarray, np.ndarray]:
    """Reference ``X`` and current ``X + u`` positions of this rank's surface nodes of ``u``."""
    mesh = body.mesh
    gdim = mesh.geometry.dim
    V = u.function_space
    fdim = mesh.topology.dim - 1
    facets = body.facet_tags.find(body.boundaries["surface"])
    dofs = fem.locate_dofs_topological(V, fdim, facets)
    X = V.tabulate_dof_coordinates()[dofs, :gdim]
    return X, X + u.x.array.reshape(-1, gdim)[dofs]


def surface_points(u: Any, body: Any) -> np.ndarray:
    """Current positions ``X + u`` of this rank's displacement nodes on the surface."""
    return _surface_nodes(u, body)[1]


def surface_outline(u: Any, body: Any, *, plane: int | None = None) -> np.ndarray:
    """The current surface outline as ordered points (serial runs), units of ``R0``.

    Axisymmetric: the ``(r, z)`` points of the half-disc's arc from pole to pole.  3D:
    the outline in the symmetry plane ``x[plane] = 0`` (default ``plane = 1``: the
    ``(x, z)`` section), as its two remaining coordinates.  Plane strain: ``(x, y)``.
    Ordered by the polar angle of the reference position.

    Raises
    ------
    ParameterError
        For a ``plane`` that is not 0, 1 or 2 on a 3D mesh.
    """
    gdim = body.mesh.geometry.dim
    X, x = _surface_nodes(u, body)
    if gdim == 3:
        plane = 1 if plane is None else plane
        if plane not in (0, 1, 2):
            raise ParameterError(f"surface_outline: plane must be 0, 1 or 2, got {plane!r}")
        keep = np.abs(X[:, plane]) < 1e-10
        rest = [i for i in range(3) if i != plane]
        X, x = X[keep][:, rest], x[keep][:, rest]
    angle = np.arctan2(X[:, 1], X[:, 0])
    order = np.argsort(angle, kind="stable")
    return x[order]
