"""Augmented-Lagrangian (Uzawa) contact: the penalty with a multiplier, for any wall.

The penalty's traction ``k r_delta(-g)`` per reference area lets the body in by about
``P/k``.  The augmented Lagrangian shifts the gap by a multiplier ``lambda >= 0`` (a
nominal contact pressure, units of ``G``): the traction is ``k r_delta(lambda/k - g)``,
so that at a fixed point the gap closes where ``lambda > 0`` whatever ``k``.  Uzawa's
iteration: solve with ``lambda`` fixed, then ``lambda <- max(lambda - omega k g, 0)``
(a relaxation ``omega`` of ``k r_0(lambda/k - g)``), until the update moves
``lambda/(omega k)`` by at most the tolerance at every surface node (the nodes'
penetration is then below it, and a node that has left its wall carries at most
``omega k tol`` of leftover push).  ``lambda`` lives in the P2
scalar space, on the surface nodes (it is the displacement's nodes, interpolated
between them as the gap is), one field per obstacle (the rounded box is one; plane
walls one each); it is kept from step to step (a warm start).  It applies to the
rounded box and the spherical cavity, where bounds (:mod:`swellgrow.fem.wall_bounds`)
cannot.

**The penalty grows where Uzawa does not contract.**  Uzawa's update converges for
any ``k`` while the body's own stiffness against the normal motion of its contact
surface is positive; a growing body pressed into the spherical cavity's curved wall is
softened there by its contact pressure, and once that softening passes about half of
``omega k`` the update oscillates and grows (our explanation of the measurement below;
that stiffness was not computed).  Measured on the tumor's cavity (level 0):
with ``k = 6e3`` fixed the cavity fills (``J/J0`` at its volume to ``2e-6``), then the
update grows by about 1.8 per update (``omega = 1``; ``0.5``, ``0.25`` and P1
multipliers only delay it) and the run stops at ``t = 1.04 tau_g``; with ``k = 2e4``
or ``6e4`` it runs on to homeostasis.  So an update that moves ``lambda/(omega k)`` by
more than :data:`CONTRACTION` times the previous update of the same solve multiplies
``k`` by :data:`PENALTY_GROWTH` (at most :data:`MAX_PENALTY_GROWTH` times the given
``k``): the method of multipliers with a growing penalty.  ``k`` is a
``fem.Constant`` that the residual and the stability check's tangent share, so both
see the grown value; it is kept from step to step like ``lambda``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import numpy as np
from dolfinx import fem
from mpi4py import MPI

from swellgrow.errors import ParameterError
from swellgrow.physics.walls import rounded_gap_values

__all__ = [
    "CONTRACTION",
    "DEFAULT_TOLERANCE",
    "JUDGED_ABOVE",
    "MAX_UPDATES",
    "PENALTY_GROWTH",
    "WallMultipliers",
]

#: the fraction ``omega`` of Uzawa's step ``lambda <- max(lambda - omega k g, 0)``: the
#: nodal update of a P2 multiplier whose traction is integrated between the nodes is not
#: the exact dual step, and the full step (``omega = 1``) was measured to grow an
#: oscillation by about 1.8 per update once the spherical cavity is full (level 0,
#: ``k = 6e3`` held fixed); ``omega = 0.5`` only delays it, the growing penalty
#: (:data:`CONTRACTION`) cures it (module docstring)
RELAXATION = 0.5

#: an update that moves the multipliers by more than this fraction of the previous
#: update of the same solve has not contracted: the penalty grows
CONTRACTION = 0.9

#: the contraction is judged only for moves above this many closing tolerances (near
#: the tolerance an update's move can stall at Newton's own noise)
JUDGED_ABOVE = 10.0

#: the factor by which the penalty grows where an update has not contracted
PENALTY_GROWTH = 4.0

#: the largest penalty, over the given one
MAX_PENALTY_GROWTH = 1024.0

#: the multipliers' Lagrange degree (the displacement's nodes; P1, on the vertices only,
#: was measured to fail earlier in the full cavity)
MULTIPLIER_DEGREE = 2

#: the default closing tolerance of the nodes' penetration, units of ``R0``
DEFAULT_TOLERANCE = 1e-6

#: Uzawa's updates per solve before the solve counts as failed
MAX_UPDATES = 50


class WallMultipliers:
    """The multipliers of the walls' augmented Lagrangian and their Uzawa update.

    Parameters
    ----------
    mesh, body
        The mesh and its :class:`~swellgrow.fem.meshes.BodyMesh` (``"surface"`` facets).
    walls
        ``(point, unit normal)`` 3-vectors.
    rounding
        The walls' rounding radius (one obstacle when ``> 0``).
    penalty
        The initial ``k``, units of ``G/R0`` per ``R0``, finite and ``> 0``.
    tolerance
        The closing tolerance of ``lambda/k`` (units of ``R0``), finite and ``> 0``.

    Attributes
    ----------
    fields
        One P2 scalar ``Function`` per obstacle (``lambda``, units of ``G``).
    penalty
        The given (initial) ``k``; the cap :data:`MAX_PENALTY_GROWTH` is relative to it.
    k
        The penalty in use (a ``fem.Constant``, units of ``G/R0`` per ``R0``): the
        forms' ``wall_penalty``.
    iterations
        Uzawa updates made so far.
    penalty_increases
        How often ``k`` grew (:data:`PENALTY_GROWTH`).
    """

    def __init__(
        self,
        mesh: Any,
        body: Any,
        walls: Sequence[tuple[Any, Any]],
        rounding: float,
        penalty: float,
        tolerance: float = DEFAULT_TOLERANCE,
    ):
        if not (math.isfinite(penalty) and penalty > 0.0):
            raise ParameterError(f"augmented contact: penalty must be > 0, got {penalty!r}")
        if not (math.isfinite(tolerance) and tolerance > 0.0):
            raise ParameterError(f"augmented contact: tolerance must be > 0, got {tolerance!r}")
        self.comm = mesh.comm
        self.gdim = mesh.geometry.dim
        self.walls = [(np.asarray(p, float), np.asarray(n, float)) for p, n in walls]
        self.rounding, self.penalty, self.tolerance = float(rounding), float(penalty), tolerance
        self.k = fem.Constant(mesh, float(penalty))
        S = fem.functionspace(mesh, ("Lagrange", MULTIPLIER_DEGREE))
        self._U = fem.functionspace(mesh, ("Lagrange", MULTIPLIER_DEGREE, (self.gdim,)))
        self._u = fem.Function(self._U)
        n_obstacles = 1 if self.rounding > 0.0 else len(self.walls)
        self.fields = [fem.Function(S, name=f"wall_multiplier_{i}") for i in range(n_obstacles)]
        facets = body.facet_tags.find(body.boundaries["surface"])
        self.nodes = fem.locate_dofs_topological(S, mesh.topology.dim - 1, facets)
        self.X = S.tabulate_dof_coordinates()[self.nodes]
        self.iterations = 0
        self.penalty_increases = 0
        self._last_move: float | None = None

    def begin(self) -> None:
        """Start the updates of a new solve (the contraction is judged within one)."""
        self._last_move = None

    def snapshot(self) -> tuple[list[np.ndarray], float]:
        """Copies of the multipliers (every local entry) and the penalty in use.

        Returns
        -------
        tuple
            ``(arrays, k)`` for :meth:`restore`.
        """
        return [lam.x.array.copy() for lam in self.fields], float(self.k.value)

    def restore(self, saved: tuple[list[np.ndarray], float], penalty: bool = False) -> None:
        """Put back the multipliers of :meth:`snapshot` (and its penalty if ``penalty``).

        Parameters
        ----------
        saved
            A :meth:`snapshot`.
        penalty
            Also put back ``k``: for a state that was solved with it (the step's own,
            after the onset's bisection).  A failed or rejected attempt keeps the grown
            ``k``: its retry solves again with it.
        """
        arrays, k = saved
        for lam, arr in zip(self.fields, arrays, strict=True):
            lam.x.array[:] = arr
        if penalty:
            self.k.value = k

    def iterate(
        self, displacement: Callable[[], Any], solve: Callable[[], bool], stats: dict[str, Any]
    ) -> bool:
        """Uzawa's iteration around a converged solve: update, solve again, until closed.

        Parameters
        ----------
        displacement
            Returns the current displacement (a P2 vector ``Function``).
        solve
            One Newton solve with the updated multipliers; ``True`` if it converged.
        stats
            The run's statistics: ``uzawa_updates``, ``wall_penalty`` (the ``k`` in use)
            and ``wall_penalty_increases`` are set.

        Returns
        -------
        bool
            ``True`` when an update moves the multipliers by at most the tolerance;
            ``False`` when a solve fails or :data:`MAX_UPDATES` updates do not close the gap.
        """
        self.begin()
        ok = False
        for _ in range(MAX_UPDATES):
            if self.update(displacement()) <= self.tolerance:
                ok = True
                break
            if not solve():
                break
        stats.update(
            uzawa_updates=self.iterations,
            wall_penalty=float(self.k.value),
            wall_penalty_increases=self.penalty_increases,
        )
        return ok

    def owned_values(self) -> np.ndarray:
        """This rank's owned multiplier entries, one row per obstacle (a checkpoint's).

        Returns
        -------
        numpy.ndarray
            Shape ``(obstacles, owned entries)``.
        """
        n = self.fields[0].function_space.dofmap.index_map.size_local
        return np.array([lam.x.array[:n] for lam in self.fields], dtype=float).reshape(
            len(self.fields), n
        )

    def set_owned_values(self, values: np.ndarray) -> None:
        """Set the owned entries of :meth:`owned_values` (the ghosts by a scatter).

        Parameters
        ----------
        values
            Shape ``(obstacles, owned entries)``, as :meth:`owned_values` gives.
        """
        n = self.fields[0].function_space.dofmap.index_map.size_local
        for lam, row in zip(self.fields, np.asarray(values, dtype=float), strict=True):
            lam.x.array[:n] = row
            lam.x.scatter_forward()

    def gaps(self, u: Any) -> list[np.ndarray]:
        """Each obstacle's gap at the surface nodes for the displacement ``u`` (units ``R0``)."""
        self._u.interpolate(u)
        x = self.X.copy()
        x[:, : self.gdim] += self._u.x.array.reshape(-1, self.gdim)[self.nodes]
        if self.rounding > 0.0:
            return [rounded_gap_values(x, self.walls, self.rounding)]
        return [(x - p) @ n for p, n in self.walls]

    def update(self, u: Any) -> float:
        """One Uzawa update from the displacement ``u``; the largest move of ``lambda/k``.

        An update that moves ``lambda`` by more than :data:`CONTRACTION` times the
        previous one since :meth:`begin` (and by more than :data:`JUDGED_ABOVE` closing
        tolerances) multiplies ``k`` by :data:`PENALTY_GROWTH` (module docstring), up to
        :data:`MAX_PENALTY_GROWTH` times the given penalty; the growth is kept for the
        rest of the run (the budget of increases is the run's, not the solve's).

        Returns
        -------
        float
            ``max |lambda_new - lambda| / (omega k)`` over the surface nodes of every obstacle
            (all ranks), units of ``R0``, with the ``k`` of this update: at most the
            tolerance means converged (and then nothing is changed).
        """
        k = float(self.k.value)
        news, move = [], 0.0
        for lam, g in zip(self.fields, self.gaps(u), strict=True):
            old = lam.x.array[self.nodes]
            new = np.maximum(old - RELAXATION * k * g, 0.0)
            news.append(new)
            step = float(np.max(np.abs(new - old))) if new.size else 0.0
            move = max(move, step / (RELAXATION * k))
        move = self.comm.allreduce(move, op=MPI.MAX)
        if move > self.tolerance:
            for lam, new in zip(self.fields, news, strict=True):
                lam.x.array[self.nodes] = new
                lam.x.scatter_forward()
            self.iterations += 1
            last, self._last_move = self._last_move, move * k  # in units of lambda
            if (
                last is not None
                and move > JUDGED_ABOVE * self.tolerance  # not Newton's noise near the end
                and move * k > CONTRACTION * last
                and k * PENALTY_GROWTH <= MAX_PENALTY_GROWTH * self.penalty
            ):
                self.k.value = k * PENALTY_GROWTH
                self.penalty_increases += 1
                self._last_move = None  # the new penalty's updates: a new sequence
        return move
