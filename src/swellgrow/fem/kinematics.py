"""Three-dimensional kinematics of 2D and 3D meshes: axisymmetric, plane strain, 3D.

The law of :mod:`swellgrow.physics.law` is written on full 3x3 tensors, so every
geometry is turned into 3x3 deformation gradients here (eq:Fdecomp):

* ``"3d"``: ``F = I + Grad u``;
* ``"plane_strain"``: coordinates ``(x, y)``, ``F = [[1 + u_x,x, u_x,y, 0],
  [u_y,x, 1 + u_y,y, 0], [0, 0, lambda_z]]``, the out-of-plane stretch ``lambda_z``
  held at a given value: the solver takes the free-swelling stretch, so that the
  swollen body is stress-free at ``t = 0`` and its length stays that of the swollen
  state while it grows;
* ``"axisymmetric"``: coordinates ``(r, z)``, tensor components in the order
  ``(r, z, theta)``, ``F = [[1 + u_r,r, u_r,z, 0], [u_z,r, 1 + u_z,z, 0],
  [0, 0, 1 + u_r/r]]``; integrals carry the weight ``r`` (the factor ``2 pi`` cancels
  from every volume average and ratio, and is applied to absolute volumes).

The growth tensor ``F^g`` is stored by its components that can be nonzero: 9 in 3D,
5 in 2D (the in-plane block and the out-of-plane ``zz`` or ``theta theta``), since its
rate ``L^g`` (eq:spec_gr_direc) has the block structure of ``C^es``.
"""

from __future__ import annotations

import math

import ufl

from swellgrow.physics.bodies import DIMENSIONS

__all__ = ["DIMENSIONS", "Kinematics"]


class Kinematics:
    """3x3 tensors of a ``dimension`` on a mesh with spatial coordinates ``x``.

    Parameters
    ----------
    dimension
        One of :data:`DIMENSIONS`.
    x
        ``ufl.SpatialCoordinate`` of the mesh.
    out_of_plane_stretch
        ``lambda_z = F_33`` of plane strain (relative to the dry reference); ignored
        otherwise.
    on_axis
        Axisymmetric only: evaluate the hoop gradient ``v_r/r`` on the axis ``r = 0``
        as its limit ``dv_r/dr`` (for fields interpolated at nodes on the axis; the
        residual's quadrature points never lie there, and keep the plain quotient).
    """

    def __init__(
        self, dimension: str, x, out_of_plane_stretch: float = 1.0, *, on_axis: bool = False
    ) -> None:
        if dimension not in DIMENSIONS:
            raise ValueError(f"unknown dimension {dimension!r}; choose one of {DIMENSIONS}")
        self.dimension = dimension
        self.x = x
        if not (math.isfinite(out_of_plane_stretch) and out_of_plane_stretch > 0):
            raise ValueError(f"out_of_plane_stretch must be > 0, got {out_of_plane_stretch!r}")
        self.out_of_plane_stretch = float(out_of_plane_stretch)
        self.on_axis = bool(on_axis)
        self.gdim = 3 if dimension == "3d" else 2
        if self.gdim == 3:
            self.components = [(i, j) for i in range(3) for j in range(3)]
        else:
            self.components = [(0, 0), (0, 1), (1, 0), (1, 1), (2, 2)]

    # ------------------------------------------------------------ measures
    @property
    def weight(self):
        """Integration weight of the reference volume: ``r`` (axisymmetric) or 1."""
        return self.x[0] if self.dimension == "axisymmetric" else 1.0

    @property
    def volume_factor(self) -> float:
        """Factor from the weighted integral to a volume: ``2 pi`` (axisymmetric) or 1."""
        return 2.0 * math.pi if self.dimension == "axisymmetric" else 1.0

    # ------------------------------------------------------------ tensors
    def grad_vector(self, v):
        """The 3x3 referential gradient of a displacement-like vector field ``v``."""
        g = ufl.grad(v)
        if self.gdim == 3:
            return g
        hoop = 0.0
        if self.dimension == "axisymmetric":
            hoop = v[0] / self.x[0]
            if self.on_axis:  # u_r = 0 on the axis: the quotient's limit is du_r/dr
                hoop = ufl.conditional(ufl.gt(self.x[0], 0.0), hoop, g[0, 0])
        return ufl.as_matrix([[g[0, 0], g[0, 1], 0.0], [g[1, 0], g[1, 1], 0.0], [0.0, 0.0, hoop]])

    def deformation_gradient(self, u):
        """``F = I + Grad u`` as a 3x3 tensor (eq:Fdecomp); plane strain ``F_33 = lambda_z``."""
        F = ufl.Identity(3) + self.grad_vector(u)
        if self.dimension == "plane_strain" and self.out_of_plane_stretch != 1.0:
            e3 = ufl.as_vector([0.0, 0.0, 1.0])
            F = F + (self.out_of_plane_stretch - 1.0) * ufl.outer(e3, e3)
        return F

    def grad_scalar(self, f):
        """The referential gradient of a scalar field as a 3-vector."""
        g = ufl.grad(f)
        if self.gdim == 3:
            return g
        return ufl.as_vector([g[0], g[1], 0.0])

    def vector3(self, v):
        """A mesh vector (2 or 3 components) as a 3-vector (out-of-plane component 0)."""
        if self.gdim == 3:
            return v
        return ufl.as_vector([v[0], v[1], 0.0])

    def tensor(self, g):
        """The 3x3 tensor of a component vector ``g`` (see :attr:`components`)."""
        if self.gdim == 3:
            return ufl.as_matrix([[g[3 * i + j] for j in range(3)] for i in range(3)])
        return ufl.as_matrix([[g[0], g[1], 0.0], [g[2], g[3], 0.0], [0.0, 0.0, g[4]]])

    def components_of(self, T):
        """The stored components of a 3x3 tensor ``T``, as a UFL vector."""
        return ufl.as_vector([T[i, j] for i, j in self.components])

    def identity_components(self) -> list[float]:
        """The components of the identity (``F^g = I`` at t = 0, eq:initialconds)."""
        return [1.0 if i == j else 0.0 for i, j in self.components]
