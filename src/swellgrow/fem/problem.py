"""The data of a finite-element run: the problem, its options, walls and element pairs.

:class:`FemProblem` (material and diffusion), :class:`FemOptions` (tolerances, steps,
the stability check, walls' penalty, element pair), :class:`Wall`, and the vocabularies
the scenario layer mirrors (:data:`AFTER_INSTABILITY`, :data:`ELEMENT_PAIRS`).  No
solver here: :class:`swellgrow.fem.solver.FemSolver` takes them.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import basix.ufl
import numpy as np
from scipy.special import expit

from swellgrow.errors import ParameterError
from swellgrow.fem.branch import BRANCH_AMPLITUDE
from swellgrow.fem.forms import Medium
from swellgrow.physics.law import Law, free_swelling_logit
from swellgrow.physics.ops import DIAGONAL

__all__ = [
    "AFTER_INSTABILITY",
    "ELEMENT_PAIRS",
    "PETSC_DEFAULTS",
    "FemOptions",
    "FemProblem",
    "Wall",
    "check_problem",
    "element_pair",
    "free_swelling_stretch",
    "wall_planes",
]


#: PETSc options of every Newton solve (``FemOptions.petsc_options`` is merged over them).
#: What :class:`FemOptions` ``after_instability`` may say (the scenario's ``[solver]``
#: key, :data:`swellgrow.scenario.load.AFTER_INSTABILITY`, reads the same words).
AFTER_INSTABILITY = ("stop", "continue", "branch")

#: The element pairs of displacement and volumetric stress (``FemOptions.element_pair``):
#: ``"Q2-P1disc"``, the default on quadrilaterals and hexahedra, takes ``q`` (and a
#: medium's ``p``) discontinuous and linear in each cell (DPC1); ``"Q2-Q1"`` is the
#: Taylor-Hood pair (continuous ``q``), the only one on triangles and tetrahedra
#: (``P2-P1``).  Why the default: docs/fem.md, "Element pair and stability check".
ELEMENT_PAIRS = ("Q2-P1disc", "Q2-Q1")

PETSC_DEFAULTS: dict[str, Any] = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "basic",
    "snes_rtol": 1e-9,
    "snes_atol": 1e-11,
    "snes_stol": 0.0,
    "snes_max_it": 25,
    "ksp_type": "preonly",
    "pc_type": "lu",
    "pc_factor_mat_solver_type": "mumps",
}


@dataclass(frozen=True)
class Wall:
    """A rigid frictionless wall: the body stays where ``(x - point) . normal >= 0``.

    A plane; of an axisymmetric body, with the normal ``(+-1, 0)`` in ``(r, z)``, the
    cylinder ``r = point[0]`` about the axis.
    """

    point: tuple[float, ...]
    normal: tuple[float, ...]


@dataclass(frozen=True)
class FemProblem:
    """The material and the diffusion of a finite-element run (all dimensionless).

    Parameters
    ----------
    law
        The constitutive law (:class:`~swellgrow.physics.law.Law`).
    eps
        ``tau_d/tau_g``; 0 is infinitely fast diffusion (``mu = mu_surface`` throughout).
    transient
        The transient mass balance (eq:summ_massbal) instead of the equilibrated one
        (eq:reac_diff_eqbtd).
    mu_surface
        ``(mu - mu_0^f)/mu*`` held on the surface (eq:mu_Bc; the bath is 0); ``None``:
        the surface is sealed, or takes the flux given in ``fluxes``.
    mu_initial
        ``(mu - mu_0^f)/mu*`` of the initial state of a transient run (eq:initialconds).
    walls
        Rigid frictionless walls acting on the surface.
    wall_rounding
        The radius (units of ``R0``) to which the edges and corners of the walls' box are
        rounded (:func:`swellgrow.fem.contact.rounded_gap`; the walls' normals must be
        orthogonal or opposite); ``0``: sharp, each wall on its own.
    fluxes
        ``(boundary name, j)``: the outward diffusive volume flux ``j`` per unit dry
        reference area (eq:flux_Bc) in units of ``D/R0``, on boundaries where ``mu`` is
        not held (every other boundary is sealed).
    medium
        The confining material of the mesh's cells named ``"medium"``
        (:class:`~swellgrow.fem.forms.Medium`); required exactly when the mesh has them.
        The interface is bonded and impermeable (the body's mass balance is sealed there
        unless the interface is the ``"surface"`` where ``mu`` is held).
    surface_tension
        ``gamma/(G R0)``: the energy per current area of the ``"surface"``
        (:func:`swellgrow.fem.forms.surface_energy`); ``0``: none.
    """

    law: Law
    eps: float
    transient: bool = False
    mu_surface: float | None = 0.0
    mu_initial: float = 0.0
    walls: tuple[Wall, ...] = ()
    wall_rounding: float = 0.0
    fluxes: tuple[tuple[str, float], ...] = ()
    medium: Medium | None = None
    surface_tension: float = 0.0


@dataclass(frozen=True)
class FemOptions:
    """Numerical options of :func:`solve_fem` (times in units of ``tau_g``).

    ``rtol``, ``atol``: the local error of each step in the growth tensor (and the
    swelling of transient runs); the global error of ``J/J0`` grows with the number of
    steps, about 2e-3 at ``t = 5`` of free growth under fast diffusion with the
    defaults (``J`` is cubic in ``F^g``).  ``check_stability``: the inertia of the
    frozen-growth tangent after every accepted step (:mod:`swellgrow.fem.stability`),
    about as costly as one Newton iteration.  ``after_instability``: where the check
    flips, ``"stop"`` (a ``ConvergenceError``, the results so far kept) or
    ``"continue"``: the onset is bisected and recorded in the events as for a stop
    (``instability_time``, ``stable_until``), the run goes on along the symmetric branch,
    unstable from there (no more checks), and its ``message`` says so; ``"branch"``:
    the onset is bisected and the state put on the bifurcated branch, perturbed along
    the critical mode by ``branch_amplitude`` (the largest nodal displacement, units of
    ``R0``; at most a tenth of the smallest surface cell), and the run goes on from
    there with the check on, later flips switched the same way
    (:mod:`swellgrow.fem.branch`).

    ``wall_penalty``: the penalty of the walls in units of ``G/R0`` per unit
    penetration, ``None`` for ``1e3`` over the smallest surface element size, which
    keeps the penetration below ``1e-3`` of an element at a contact pressure ``G``.
    ``wall_smoothing``: the width (units of ``R0`` of penetration) of the C1 blend of the
    penalty law at first contact (:func:`swellgrow.fem.contact.wall_push`), ``0`` for the
    plain penalty ``k max(-g, 0)``.  ``wall_contact``: ``"vi"``, the exact contact of flat
    axis-aligned walls (bounds on the surface displacement, PETSc's active-set Newton
    ``vinewtonrsls``; :mod:`swellgrow.fem.wall_bounds`), or ``"penalty"``; ``None``:
    ``"vi"`` where it applies (flat axis-aligned walls, neither ``wall_penalty`` nor
    ``wall_smoothing`` given), else the penalty
    (:func:`swellgrow.fem.wall_bounds.contact_method`); ``"augmented"``: the penalty with
    Uzawa's multipliers (:mod:`swellgrow.fem.augmented`, any walls, the rounded ones
    too), whose nodes' penetration closes to ``wall_tolerance`` (units of ``R0``).

    ``quadrature_degree``: of every cell integral (4 integrates the Q2 residual of a
    straight cell to about the discretisation error; curved cells and the axisymmetric
    weight make no degree exact).

    ``element_pair``: one of :data:`ELEMENT_PAIRS`; ``None`` for ``"Q2-P1disc"`` on
    quadrilateral and hexahedral meshes and ``"Q2-Q1"`` (Taylor-Hood) on simplices, where
    ``P2-P1disc`` is not stable on general meshes.

    ``mass_lumping``: the chemical potential's relation and the mass balance's rate
    (consumption, and the swelling's rate when transient) lumped at the nodes, by the
    vertex rule (:func:`swellgrow.fem.forms.lumped_measure`); ``False``: consistent
    (Gauss) integration, as the flux.  ``volume_stabilization``: ``beta`` (units of
    ``G``) of the augmented Lagrangian ``beta/2 int Jg c^2`` of the volume constraint
    (:func:`swellgrow.fem.forms.volume_stabilization_energy`), ``0`` for none; both
    are discussed in docs/fem.md, "Element pair and stability check".

    ``linear``: the linear solver of each Newton step, ``"direct"`` (MUMPS),
    ``"iterative"`` (FGMRES with a fieldsplit preconditioner) or ``"auto"`` (iterative
    from :data:`swellgrow.fem.linear.AUTO_THRESHOLD` unknowns on);
    :mod:`swellgrow.fem.linear`.
    """

    rtol: float = 1e-5
    atol: float = 1e-6
    dt_first: float = 1e-3
    dt_max: float = 0.25
    max_steps: int = 5000
    petsc_options: Mapping[str, Any] = field(default_factory=dict)
    check_stability: bool = True
    after_instability: str = "stop"
    branch_amplitude: float = BRANCH_AMPLITUDE
    wall_penalty: float | None = None
    wall_smoothing: float = 0.0
    wall_contact: str | None = None
    wall_tolerance: float = 1e-6
    quadrature_degree: int = 4
    element_pair: str | None = None
    linear: str = "direct"
    mass_lumping: bool = False
    volume_stabilization: float = 0.0

    def __post_init__(self) -> None:
        beta = self.volume_stabilization
        if isinstance(beta, bool) or not isinstance(beta, numbers.Real):
            raise ParameterError(f"volume_stabilization: a number (units of G), got {beta!r}")
        if not (math.isfinite(beta) and beta >= 0.0):
            raise ParameterError(
                f"volume_stabilization: a finite beta >= 0 (units of G), got {beta!r}"
            )


def free_swelling_stretch(law: Law) -> tuple[float, float, float]:
    """``(phi_f, q_f, lambda_f)`` of the stress-free swollen state in the bath (``F^g = I``).

    ``lambda_f = J_f^(1/3)`` with ``J_f = J^e/phi_f`` (eq:solidvolfrac); ``q_f`` is the
    volumetric stress that balances the stretched network there (``mu = mu_0^f``).
    """
    phi = float(expit(free_swelling_logit(law)))
    q = float(law.mixing.mu(DIAGONAL, np.array(phi), law.chi)) / (law.g * phi)
    je = 1.0 if law.incompressible else math.exp(q / law.k)
    return phi, q, (je / phi) ** (1.0 / 3.0)


def element_pair(name: str | None, cell: Any) -> str:
    """The element pair of :class:`FemOptions` ``element_pair`` on cells of type ``cell``.

    Raises
    ------
    ParameterError
        For a name not in :data:`ELEMENT_PAIRS`, or ``"Q2-P1disc"`` on simplices.
    """
    simplex = cell in (basix.CellType.triangle, basix.CellType.tetrahedron)
    if name is None:
        return "Q2-Q1" if simplex else "Q2-P1disc"
    if name not in ELEMENT_PAIRS:
        raise ParameterError(f"element_pair must be one of {ELEMENT_PAIRS}, got {name!r}")
    if simplex and name == "Q2-P1disc":
        raise ParameterError(
            "element_pair 'Q2-P1disc' needs quadrilateral or hexahedral cells: P2-P1disc is "
            "not inf-sup stable on general triangle and tetrahedron meshes; use 'Q2-Q1'"
        )
    return name


def _as3(v: Sequence[float], name: str) -> tuple[float, float, float]:
    """A wall's 2 or 3 coordinates as a 3-vector."""
    v = tuple(float(c) for c in v)
    if len(v) not in (2, 3) or not all(math.isfinite(c) for c in v):
        raise ParameterError(f"wall {name}: 2 or 3 finite numbers, got {v!r}")
    return v + (0.0,) * (3 - len(v))


def _unit3(n: Sequence[float]) -> tuple[float, float, float]:
    """A wall's normal as a unit 3-vector."""
    v = np.array(_as3(n, "normal"))
    norm = float(np.linalg.norm(v))
    if norm == 0.0:
        raise ParameterError("wall normal: must not be zero")
    return tuple(float(c) for c in v / norm)


def wall_planes(walls: Sequence[Wall]) -> tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]:
    """Each wall's point and unit normal as 3-vectors (a 2D wall's padded with 0).

    Raises
    ------
    ParameterError
        For a point or normal not of 2 or 3 finite numbers, or a zero normal.
    """
    return tuple((_as3(wl.point, "point"), _unit3(wl.normal)) for wl in walls)


def check_problem(problem: FemProblem, body: Any) -> None:
    """Refuse a problem the body cannot run: diffusion, the held surface, the fluxes."""
    if problem.transient and problem.eps <= 0.0:
        raise ParameterError("transient diffusion needs tau_g/tau_d finite (eps > 0)")
    held = problem.mu_surface is not None
    if not held and problem.eps == 0.0:
        raise ParameterError(
            "mu_surface = None (no boundary at a given chemical potential) needs finite "
            "diffusion: with tau_g/tau_d = inf mu would be undetermined"
        )
    for name, j in problem.fluxes:
        if name not in body.boundaries:
            raise ParameterError(
                f"fluxes: no boundary {name!r} (the mesh has {sorted(body.boundaries)})"
            )
        if name == "surface" and held:
            raise ParameterError("fluxes: the surface holds mu; set mu_surface = None")
        if not math.isfinite(j):
            raise ParameterError(f"fluxes: the flux on {name!r} must be finite, got {j!r}")
