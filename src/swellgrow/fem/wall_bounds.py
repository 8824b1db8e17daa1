"""Exact contact of flat, axis-aligned rigid walls: bounds on the displacement (SNES VI).

A wall ``(point p, unit normal n)`` with ``n = +-e_i`` admits the current positions
``x = X + u`` with ``(x - p) . n >= 0``: for ``n = +e_i`` the bound ``u_i >= p_i - X_i``,
for ``n = -e_i`` the bound ``u_i <= p_i - X_i``, per displacement dof of the body's
surface from its reference coordinate ``X``.  The Newton solves are then PETSc's
reduced-space active-set method ``vinewtonrsls`` with these bounds
(``SNESVISetVariableBounds``): the walls' term leaves the residual, every other unknown
of the mixed space is unbounded (``+-PETSc.INFINITY``), and the surface nodes stop
exactly on the walls (no penalty, no penetration at the nodes; between the nodes a P2
surface facet can still bulge by its interpolation).  Where several walls bound one
component of one dof the tightest bound holds; a dof held by a Dirichlet condition
(a symmetry plane, the pin) keeps its condition and no bound.

:func:`contact_method` picks the method of a run (:data:`CONTACT_METHODS`); the rounded
box and oblique walls keep the penalty of :mod:`swellgrow.fem.forms`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from swellgrow.errors import ParameterError
from swellgrow.fem import forms

__all__ = ["CONTACT_METHODS", "VI_PETSC_OPTIONS", "WallBounds", "axis_of", "contact_method"]

#: What ``FemOptions.wall_contact`` may say (``None``: :func:`contact_method` decides).
CONTACT_METHODS = ("vi", "penalty", "augmented")

#: PETSc options of the exact contact, merged over the solver's defaults and under the
#: user's: the reduced-space active-set Newton, with a backtracking line search (the full
#: step of ``linesearch basic`` was measured to leave the body's domain, a NaN residual,
#: at the first step where a node reaches a wall)
VI_PETSC_OPTIONS = {"snes_type": "vinewtonrsls", "snes_linesearch_type": "bt"}

#: how far (units of ``R0``) a dof may sit from its bound and still count as active
ACTIVE_TOLERANCE = 1e-10


def axis_of(normal: Sequence[float]) -> tuple[int, float] | None:
    """``(i, sign)`` of a unit normal ``sign e_i``, or ``None`` for an oblique one."""
    n = np.asarray(normal, dtype=float)
    i = int(np.argmax(np.abs(n)))
    rest = np.delete(n, i)
    if abs(abs(n[i]) - 1.0) > 1e-12 or np.any(np.abs(rest) > 1e-12):
        return None
    return i, float(np.sign(n[i]))


def contact_method(
    choice: str | None,
    walls: Sequence[tuple[Sequence[float], Sequence[float]]],
    rounding: float,
    gdim: int,
    *,
    penalty: float | None = None,
    smoothing: float = 0.0,
) -> str:
    """The contact method of a run: ``"vi"`` (exact bounds), ``"penalty"`` or ``"augmented"``.

    Parameters
    ----------
    choice
        ``FemOptions.wall_contact``: ``"vi"``, ``"penalty"``, ``"augmented"`` (the
        penalty with Uzawa's multipliers, :mod:`swellgrow.fem.augmented`) or ``None``.
        ``None``
        is ``"vi"`` for walls that are all flat (no rounding) and axis-aligned (normals
        ``+-e_i`` along a mesh axis) when neither a penalty nor a smoothing is given
        (giving one asks for the penalty), else ``"penalty"``.
    walls
        ``(point, unit normal)`` of the walls (3-vectors).
    rounding
        The walls' rounding radius (``FemProblem.wall_rounding``).
    gdim
        The mesh's geometric dimension (a wall along the third axis of a 2D mesh has no
        displacement component to bound).
    penalty, smoothing
        ``FemOptions.wall_penalty`` and ``wall_smoothing``.

    Raises
    ------
    ParameterError
        For a choice not in :data:`CONTACT_METHODS`, or ``"vi"`` with walls it cannot
        bound (rounded, oblique, out of the mesh's plane) or with a penalty or smoothing.
    """
    if choice is not None and choice not in CONTACT_METHODS:
        raise ParameterError(f"wall_contact must be one of {CONTACT_METHODS}, got {choice!r}")
    if not walls:
        return "penalty" if choice is None else choice
    axes = [axis_of(n) for _, n in walls]
    flat = rounding == 0.0 and all(a is not None and a[0] < gdim for a in axes)
    if choice is None:
        plain = penalty is None and smoothing == 0.0
        return "vi" if flat and plain else "penalty"
    if choice == "vi":
        if not flat:
            raise ParameterError(
                "wall_contact 'vi' bounds flat walls normal to a mesh axis only; rounded or "
                "oblique walls need wall_contact = 'penalty'"
            )
        if penalty is not None or smoothing != 0.0:
            raise ParameterError(
                "wall_contact 'vi' has no penalty: leave wall_penalty and wall_smoothing unset"
            )
    return choice


class WallBounds:
    """Lower and upper bounds of the mixed space's local dofs for flat axis-aligned walls.

    Parameters
    ----------
    V
        The mixed space (the displacement is its sub-space 0).
    body
        The :class:`~swellgrow.fem.meshes.BodyMesh` (its ``"surface"`` facets are bounded).
    walls
        ``(point, unit normal)`` 3-vectors, each normal ``+-e_i`` with ``i < gdim``.
    bcs
        The Dirichlet conditions: their dofs are left unbounded.

    Attributes
    ----------
    lower, upper
        Bounds of every local dof (owned and ghost), ``+-PETSc.INFINITY`` where unbounded.
    wall_dofs
        Per wall, ``(local dofs it bounds, normal sign)``.
    """

    def __init__(self, V: Any, body: Any, walls: Sequence[tuple[Any, Any]], bcs: Sequence[Any]):
        mesh = body.mesh
        gdim = mesh.geometry.dim
        fdim = mesh.topology.dim - 1
        size = V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts
        size *= V.dofmap.index_map_bs
        self.n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        self.lower = np.full(size, -PETSc.INFINITY)
        self.upper = np.full(size, PETSc.INFINITY)
        #: the bound vectors made by attach (PETSc Vecs, destroyed by destroy)
        self.vectors: list[Any] = []
        held = np.unique(np.concatenate([bc.dof_indices()[0] for bc in bcs] + [np.zeros(0, int)]))
        facets = body.facet_tags.find(body.boundaries["surface"])
        self.wall_dofs: list[tuple[np.ndarray, float]] = []
        cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for point, normal in walls:
            axis = axis_of(normal)
            if axis is None or axis[0] >= gdim:
                raise ParameterError(f"wall bounds: normal {tuple(normal)} is no mesh axis")
            comp, sign = axis
            if comp not in cache:
                sub = V.sub(forms.field_index("u")).sub(comp)
                Vc, _ = sub.collapse()
                parent, child = fem.locate_dofs_topological((sub, Vc), fdim, facets)
                X = Vc.tabulate_dof_coordinates()[child, comp]
                keep = ~np.isin(parent, held)
                cache[comp] = (parent[keep], X[keep])
            dofs, X = cache[comp]
            bound = float(point[comp]) - X
            if sign > 0:
                self.lower[dofs] = np.maximum(self.lower[dofs], bound)
            else:
                self.upper[dofs] = np.minimum(self.upper[dofs], bound)
            self.wall_dofs.append((dofs, sign))
        if np.any(self.lower > self.upper):
            raise ParameterError("wall bounds: opposite walls overlap the body's surface nodes")

    def attach(self, snes: Any, x: Any) -> None:
        """Give ``snes`` (of solution vector ``x``) the bounds; it must be a VI type."""
        xl, xu = x.duplicate(), x.duplicate()
        xl.array[:] = self.lower[: self.n_owned]
        xu.array[:] = self.upper[: self.n_owned]
        snes.setVariableBounds(xl, xu)
        self.vectors.extend((xl, xu))  # kept alive with the solver

    def destroy(self) -> None:
        """Destroy the bound vectors given to the solvers (:meth:`attach`)."""
        for vec in self.vectors:
            vec.destroy()
        self.vectors = []

    def project(self, values: np.ndarray) -> int:
        """Clip the local array ``values`` of a state onto the bounds in place.

        Returns
        -------
        int
            The number of local dofs moved (the guess violated their bound).
        """
        clipped = np.clip(values, self.lower, self.upper)
        moved = int(np.count_nonzero(clipped != values))
        values[:] = clipped
        return moved

    def active(self, values: np.ndarray, tol: float = ACTIVE_TOLERANCE) -> np.ndarray:
        """Local dofs of the state ``values`` at (within ``tol`` of) a bound."""
        at = (values - self.lower <= tol) | (self.upper - values <= tol)
        return np.flatnonzero(at)

    def violation(self, values: np.ndarray) -> float:
        """The largest local violation of a bound (``<= 0``: none), units of ``R0``."""
        v = np.maximum(self.lower - values, values - self.upper)
        return float(v.max()) if v.size else -math.inf
