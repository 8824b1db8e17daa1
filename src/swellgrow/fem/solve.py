"""Solve the swelling-growth problem on a mesh: adaptive BDF steps, SNES Newton, MUMPS.

:func:`solve_fem` is the one entry point.  Each time step solves the whole coupled
residual of :mod:`swellgrow.fem.forms` (equilibrium, volume constraint, chemical
potential, mass balance, growth) by Newton's method with its exact Jacobian
(``ufl.derivative``), PETSc SNES with a full step (``linesearch basic``: a feasibility
prototype found backtracking to stall where the full step converges quadratically)
and the direct solver MUMPS.

Time stepping: variable-step BDF1 then BDF2 on the differential unknowns (the growth
tensor, and the swelling for transient diffusion), with local error control by the
difference between the corrector and a polynomial predictor (Milne's device: the
local error is ``1/3`` (BDF1) or ``2/11`` (BDF2) of it for equal steps) in the
weighted RMS norm ``atol + rtol |x|``.  A step is accepted when that norm is at most 1;
the next step size follows the usual ``0.9 err^(-1/(p+1))`` rule, limited to a factor
0.2-2.  The first step, without history to estimate its error, is ``dt_first``.

The initial state (eq:initialconds, ``F^g = I``) is the consistent state at ``t = 0``:
the equilibrated diffusion (or, transient, the given initial chemical potential)
under the load at ``t = 0``; Newton starts from the uniform free-swelling state and
the consumption and pressure are ramped (continuation) when it does not converge
directly.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import basix.ufl
import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from scipy.special import expit

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem import forms
from swellgrow.fem.forms import Medium
from swellgrow.fem.kinematics import Kinematics
from swellgrow.physics.law import Law, free_swelling_logit
from swellgrow.physics.ops import DIAGONAL
from swellgrow.physics.walls import check_wall_rounding

__all__ = [
    "AFTER_INSTABILITY",
    "ELEMENT_PAIRS",
    "SERIES",
    "FemOptions",
    "FemOutput",
    "FemProblem",
    "FemRun",
    "Medium",
    "Wall",
    "free_swelling_stretch",
    "solve_fem",
]

#: The time series of a run, one value per output time (volume averages, eq:spatialaverage).
SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")

#: PETSc options of every Newton solve (``FemOptions.petsc_options`` is merged over them).
#: What :class:`FemOptions` ``after_instability`` may say (the scenario's ``[solver]``
#: key, :data:`swellgrow.scenario.load.AFTER_INSTABILITY`, reads the same words).
AFTER_INSTABILITY = ("stop", "continue")

#: The element pairs of displacement and volumetric stress (``FemOptions.element_pair``):
#: ``"Q2-P1disc"``, the default on quadrilaterals and hexahedra, takes ``q`` (and a
#: medium's ``p``) discontinuous and linear in each cell (DPC1); ``"Q2-Q1"`` is the
#: Taylor-Hood pair (continuous ``q``), the only one on triangles and tetrahedra
#: (``P2-P1``).  Why the default: docs/fem.md, "Element pair".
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
    unstable from there (no more checks), and its ``message`` says so.

    ``wall_penalty``: the penalty of the walls in units of ``G/R0`` per unit
    penetration, ``None`` for ``1e3`` over the smallest surface element size, which
    keeps the penetration below ``1e-3`` of an element at a contact pressure ``G``.
    ``wall_smoothing``: the width (units of ``R0`` of penetration) of the C1 blend of the
    penalty law at first contact (:func:`swellgrow.fem.contact.wall_push`), ``0`` for the
    plain penalty ``k max(-g, 0)``.

    ``quadrature_degree``: of every cell integral (4 integrates the Q2 residual of a
    straight cell to about the discretisation error; curved cells and the axisymmetric
    weight make no degree exact).

    ``element_pair``: one of :data:`ELEMENT_PAIRS`; ``None`` for ``"Q2-P1disc"`` on
    quadrilateral and hexahedral meshes and ``"Q2-Q1"`` (Taylor-Hood) on simplices, where
    ``P2-P1disc`` is not stable on general meshes.
    """

    rtol: float = 1e-5
    atol: float = 1e-6
    dt_first: float = 1e-3
    dt_max: float = 0.25
    max_steps: int = 5000
    petsc_options: Mapping[str, Any] = field(default_factory=dict)
    check_stability: bool = True
    after_instability: str = "stop"
    wall_penalty: float | None = None
    wall_smoothing: float = 0.0
    quadrature_degree: int = 4
    element_pair: str | None = None


@dataclass
class FemOutput:
    """The state at one output time (given to ``on_output``; the call is collective)."""

    t: float
    row: dict[str, float]
    fields: dict[str, Any]
    body: Any


@dataclass
class FemRun:
    """What a run computed: the series at the output times, statistics and events."""

    t: np.ndarray
    series: dict[str, np.ndarray]
    stats: dict[str, Any]
    events: dict[str, float | None]
    complete: bool
    message: str
    #: the body volume ratio at t = 0 (the consistent initial state), nan before it
    J0: float = math.nan


def _bdf_weights(order: int, h: float, h_prev: float) -> tuple[float, float, float]:
    """``(c0, c1, c2)`` of ``xdot = c0 x + c1 x_n + c2 x_{n-1}`` (variable-step BDF)."""
    if order == 1:
        return 1.0 / h, -1.0 / h, 0.0
    w = h / h_prev
    return (1.0 + 2.0 * w) / ((1.0 + w) * h), -(1.0 + w) / h, w * w / ((1.0 + w) * h)


def _extrapolate(ts: Sequence[float], xs: Sequence[np.ndarray], t: float) -> np.ndarray:
    """The Lagrange polynomial through ``(ts, xs)`` at ``t`` (the predictor)."""
    out = np.zeros_like(xs[0])
    for i, (ti, xi) in enumerate(zip(ts, xs, strict=True)):
        li = 1.0
        for j, tj in enumerate(ts):
            if j != i:
                li *= (t - tj) / (ti - tj)
        out += li * xi
    return out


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


#: Local error over (corrector - predictor) of BDF1 and BDF2 at equal steps.
_MILNE = {1: 1.0 / 3.0, 2: 2.0 / 11.0}


class FemSolver:
    """The discrete problem on one mesh: spaces, forms, Newton solvers and the stepper."""

    def __init__(self, problem: FemProblem, body: Any, loading: Any, options: FemOptions):
        law = problem.law
        if problem.transient and problem.eps <= 0.0:
            raise ParameterError("transient diffusion needs tau_g/tau_d finite (eps > 0)")
        self.problem, self.body, self.loading, self.options = problem, body, loading, options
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
        self.law = law
        mesh = body.mesh
        self.comm = mesh.comm
        regions = dict(getattr(body, "regions", None) or {})
        self.has_medium = "medium" in regions
        if self.has_medium != (problem.medium is not None):
            raise ParameterError(
                "a mesh with cells named 'medium' needs FemProblem.medium (the confining "
                "material), and a medium needs them"
                + (f"; the mesh's cell groups are {sorted(regions)}" if regions else "")
            )
        if self.has_medium and "body" not in regions:
            raise ParameterError(
                f"a mesh with a medium names the growing cells 'body'; it has {sorted(regions)}"
            )
        self.free_phi, self.free_q, self.free_stretch = free_swelling_stretch(law)
        self.kin = kin = Kinematics(
            body.dimension, ufl.SpatialCoordinate(mesh), out_of_plane_stretch=self.free_stretch
        )
        gdim = mesh.geometry.dim
        if gdim != kin.gdim:
            raise ParameterError(f"a {body.dimension} run needs a {kin.gdim}D mesh, got {gdim}D")
        cell = mesh.basix_cell()
        self.element_pair = element_pair(options.element_pair, cell)
        P2 = basix.ufl.element("Lagrange", cell, 2, shape=(gdim,))
        P1 = basix.ufl.element("Lagrange", cell, 1)
        PG = basix.ufl.element("Lagrange", cell, 1, shape=(len(kin.components),))
        if self.element_pair == "Q2-P1disc":
            Pq = basix.ufl.element(basix.ElementFamily.DPC, cell, 1, discontinuous=True)
        else:
            Pq = P1
        elements = [P2, Pq, P1, P1, PG] + ([Pq] if self.has_medium else [])
        self.V = V = fem.functionspace(mesh, basix.ufl.mixed_element(elements))
        self.w = fem.Function(V, name="state")
        self.w_n = fem.Function(V)
        self.w_nm1 = fem.Function(V)
        self.c = [fem.Constant(mesh, 0.0) for _ in range(3)]
        self.eps_over_g = fem.Constant(mesh, problem.eps / law.g)
        self.pressure = fem.Constant(mesh, 0.0)
        ft = body.facet_tags
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=ft)
        self.dx = ufl.Measure(
            "dx",
            domain=mesh,
            subdomain_data=getattr(body, "cell_tags", None) if self.has_medium else None,
            metadata={"quadrature_degree": options.quadrature_degree},
        )
        #: the growing body's cells (every cell without a medium)
        self.dx_body = self.dx(regions["body"]) if self.has_medium else self.dx
        self.dx_medium = self.dx(regions["medium"]) if self.has_medium else None
        surface = body.boundaries["surface"]
        ds_surface = self.ds(surface)

        nf = len(forms.FIELDS)
        _, _, s_n, _, G_n = ufl.split(self.w_n)[:nf]
        _, _, s_nm1, _, G_nm1 = ufl.split(self.w_nm1)[:nf]
        _, _, s, _, G = ufl.split(self.w)[:nf]
        c0, c1, c2 = self.c
        G_dot = c0 * G + c1 * G_n + c2 * G_nm1
        s_dot = c0 * s + c1 * s_n + c2 * s_nm1
        tests = ufl.TestFunction(V)
        # forms.residual works in 3-vectors: a 2D wall's point and normal get a zero third
        walls = tuple((_as3(wl.point, "point"), _unit3(wl.normal)) for wl in problem.walls)
        check_wall_rounding([n for _, n in walls], problem.wall_rounding)
        penalty = options.wall_penalty
        if walls and penalty is None:
            h = dolfinx.cpp.mesh.h(
                mesh._cpp_object,
                mesh.topology.dim,
                np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32),
            )
            hmin = self.comm.allreduce(float(h.min()) if h.size else math.inf, op=MPI.MIN)
            penalty = 1e3 / hmin
        common = dict(
            eps_over_g=self.eps_over_g,
            transient=problem.transient,
            pressure=self.pressure,
            ds_surface=ds_surface,
            dx=self.dx_body,
            walls=walls,
            ds_walls=ds_surface,
            wall_penalty=penalty,
            wall_smoothing=options.wall_smoothing,
            wall_rounding=problem.wall_rounding,
        )
        #: the walls' part of the residual's arguments (the stability check's tangent
        #: includes the contact's penalty stiffness)
        self.wall_arguments = {
            key: common[key]
            for key in ("walls", "ds_walls", "wall_penalty", "wall_smoothing", "wall_rounding")
        }
        self.G_fixed = fem.Function(V)  # only its G and m parts are used
        _, _, _, m_fixed, G_fix = ufl.split(self.G_fixed)[:nf]
        # a given flux (eq:flux_Bc) enters the mass balance's weak form as + j dm / g
        m_test = ufl.split(tests)[3]
        flux_form = sum(
            (float(j) / law.g) * m_test * kin.weight * self.ds(body.boundaries[name])
            for name, j in problem.fluxes
        )
        F_step = forms.residual(law, kin, self.w, tests, G_dot=G_dot, s_dot=s_dot, **common)
        if problem.fluxes:
            F_step = F_step + flux_form
        F_static = forms.residual(
            law,
            kin,
            self.w,
            tests,
            G_dot=None,
            s_dot=None,
            static=True,
            G_fixed=G_fix,
            m_fixed=m_fixed,
            **common,
        )
        if problem.fluxes and not problem.transient:  # transient: m is given at t = 0
            F_static = F_static + flux_form
        medium_form = self.medium_residual(tests)
        if medium_form is not None:
            F_step, F_static = F_step + medium_form, F_static + medium_form
        # Dirichlet conditions: the chemical potential on the surface, symmetry planes
        self.bcs = self._boundary_conditions()
        opts = dict(PETSC_DEFAULTS, **dict(options.petsc_options))
        self._petsc = opts
        du = ufl.TrialFunction(V)
        self.step_problem = dolfinx.fem.petsc.NonlinearProblem(
            F_step,
            self.w,
            bcs=self.bcs,
            J=ufl.derivative(F_step, self.w, du),
            petsc_options_prefix="swellgrow_step_",
            petsc_options=opts,
        )
        self.static_problem = dolfinx.fem.petsc.NonlinearProblem(
            F_static,
            self.w,
            bcs=self.bcs,
            J=ufl.derivative(F_static, self.w, du),
            petsc_options_prefix="swellgrow_static_",
            petsc_options=opts,
        )
        for nl in (self.step_problem, self.static_problem):
            nl.solver.setConvergenceTest(self._converged)
        # differential dofs (error control) and the owned range of the local array
        n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        diff = [np.asarray(V.sub(4).collapse()[1]).ravel()]
        if problem.transient:
            diff.append(np.asarray(V.sub(2).collapse()[1]).ravel())
        idx = np.sort(np.concatenate(diff))
        self.diff_dofs = idx[idx < n_owned]
        self.n_diff = self.comm.allreduce(self.diff_dofs.size, op=MPI.SUM)
        self.dofs = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
        # volume averages (eq:spatialaverage): integrals weighted by the reference volume
        u, q, s_, m, Gf = ufl.split(self.w)[:nf]
        cst = forms.constitutive(law, kin, u, q, s_, Gf)
        self.cst = cst
        wt = kin.weight
        dxb = self.dx_body
        self._forms = {
            "V": fem.form(1.0 * wt * dxb),
            "J": fem.form(cst.J * wt * dxb),
            "Js": fem.form(cst.Js * wt * dxb),
            "Jg": fem.form(cst.Jg * wt * dxb),
            "JgGamma": fem.form(cst.Jg * cst.gamma * wt * dxb),
        }
        self.V0 = self._integral("V")
        self.stats = dict(
            dofs=self.dofs,
            element_pair=self.element_pair,
            ranks=self.comm.size,
            steps=0,
            rejected=0,
            newton_failures=0,
            newton_iterations=0,
            solves=0,
            stability_checks=0,
            pressure_iterations=0,
            wall_time=0.0,
        )

    # ------------------------------------------------------------------ helpers
    def medium_residual(self, tests) -> Any:
        """The medium's residual form with test function ``tests`` (``None`` without one)."""
        if not self.has_medium:
            return None
        return forms.medium_residual(
            self.problem.medium,
            self.kin,
            self.w,
            tests,
            stretch=self.free_stretch,
            k=self.law.k,
            dx=self.dx_medium,
        )

    def _region_dofs(self) -> tuple[np.ndarray, np.ndarray]:
        """Local dofs of the mixed space touching only medium cells, and only body cells.

        Assembled (each dof's basis integrated over the body's and over the medium's
        cells), so that a dof on a process boundary is classified by every cell around
        it, whichever rank holds them.
        """
        mesh, V = self.body.mesh, self.V
        D0 = fem.functionspace(mesh, ("Discontinuous Lagrange", 0))
        chi = fem.Function(D0)
        body_cells = self.body.cell_tags.find(self.body.regions["body"])
        chi.x.array[D0.dofmap.list[body_cells, 0]] = 1.0
        chi.x.scatter_forward()
        # the diagonal of a mass matrix, not the integral of each basis function: the
        # discontinuous P1 basis of Q2-P1disc has functions of zero mean
        v, w = ufl.split(ufl.TestFunction(V)), ufl.split(ufl.TrialFunction(V))
        probe = sum(v[i] * w[i] for i in (1, 2, 3, 5)) + sum(
            v[4][j] * w[4][j] for j in range(len(self.kin.components))
        )
        dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": 2})
        touch = []
        for weight in (chi, 1.0 - chi):
            A = dolfinx.fem.petsc.assemble_matrix(fem.form(weight * probe * dx))
            A.assemble()
            diagonal = fem.Function(V)
            A.getDiagonal(diagonal.x.petsc_vec)
            diagonal.x.scatter_forward()
            A.destroy()
            touch.append(diagonal.x.array > 0.0)
        in_body, in_medium = touch
        return np.flatnonzero(in_medium & ~in_body), np.flatnonzero(in_body & ~in_medium)

    def _medium_conditions(self) -> list:
        """Fix the body's fields off the body, and the medium's ``p`` off the medium.

        The body's equations are integrated over its own cells only, so a node of the
        medium alone has none: its ``q``, ``s``, ``m`` and ``F^g`` are held at the
        free-swollen values (what the output fields then show: no swelling or growth
        there); likewise the medium's ``p`` at a node of the body alone.  Interface nodes
        keep both sets of unknowns, so the pressure may jump across the interface.
        """
        medium_only, body_only = self._region_dofs()
        V, law = self.V, self.law
        mu = self.problem.mu_surface if self.problem.mu_surface is not None else 0.0
        held = [
            (V.sub(1), 0.0, medium_only),
            (V.sub(2), -math.log(self.free_phi), medium_only),
            (V.sub(3), mu / law.g, medium_only),
            (V.sub(5), 0.0, body_only),
        ]
        for j, value in enumerate(self.kin.identity_components()):
            held.append((V.sub(4).sub(j), value, medium_only))
        bcs = []
        for sub, value, candidates in held:
            dofs = np.intersect1d(np.asarray(sub.collapse()[1]).ravel(), candidates)
            bcs.append(
                fem.dirichletbc(dolfinx.default_scalar_type(value), dofs.astype(np.int32), sub)
            )
        return bcs

    def _integral(self, key: str) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self._forms[key]), op=MPI.SUM)

    def _boundary_conditions(self) -> list:
        V, body, mesh = self.V, self.body, self.body.mesh
        fdim = mesh.topology.dim - 1
        ft = body.facet_tags
        bcs = []
        if self.problem.mu_surface is not None:
            m_surf = self.problem.mu_surface / self.law.g
            facets = ft.find(body.boundaries["surface"])
            Vm = V.sub(3)
            dofs = fem.locate_dofs_topological(Vm, fdim, facets)
            bcs.append(fem.dirichletbc(dolfinx.default_scalar_type(m_surf), dofs, Vm))
        gdim = mesh.geometry.dim
        constrained: set[int] = set()
        normal_component = {
            "axis": 0,
            "symmetry_x": 0,
            "symmetry_y": 1,
            "symmetry_z": 2,
            "bottom": gdim - 1,
            "left": 0,
            "right": 0,
            "front": 1,
            "back": 1,
        }
        for name, tag in body.boundaries.items():
            comp = normal_component.get(name)
            if comp is None or comp >= gdim or tag == body.boundaries["surface"]:
                continue
            Vc = V.sub(0).sub(comp)
            facets = ft.find(tag)
            dofs = fem.locate_dofs_topological(Vc, fdim, facets)
            # a roller holds its plane where the free-swollen body puts it, so that the
            # free-swollen state is stress-free (a plane through the origin stays put)
            plane = self._plane(name, comp, facets)
            shift = (self.free_stretch - 1.0) * plane
            bcs.append(fem.dirichletbc(dolfinx.default_scalar_type(shift), dofs, Vc))
            constrained.add(comp)
        # a rigid translation no boundary condition fixes (the axial one of an
        # axisymmetric half-disc) leaves the tangent singular: pin it at one node
        for comp in sorted(set(range(gdim)) - constrained):
            self._pin(bcs, comp)
        if self.has_medium:
            bcs.extend(self._medium_conditions())
        return bcs

    def _plane(self, name: str, comp: int, facets: np.ndarray) -> float:
        """The coordinate ``X_comp`` of the plane a roller boundary lies in (dry reference).

        Raises
        ------
        ParameterError
            When the boundary's facets do not lie in one plane ``X_comp = const``.
        """
        mesh = self.body.mesh
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, 0)
        if facets.size:
            mid = dolfinx.mesh.compute_midpoints(mesh, fdim, facets)[:, comp]
            lo, hi = float(mid.min()), float(mid.max())
        else:
            lo, hi = math.inf, -math.inf
        lo = self.comm.allreduce(lo, op=MPI.MIN)
        hi = self.comm.allreduce(hi, op=MPI.MAX)
        if not math.isfinite(lo):
            return 0.0
        x = mesh.geometry.x[:, comp]
        scale = self.comm.allreduce(float(np.abs(x).max()) if x.size else 0.0, op=MPI.MAX)
        if hi - lo > 1e-9 * max(scale, 1.0):
            axis = "xyz"[comp]
            raise ParameterError(
                f"boundary {name!r} holds u_{axis} and must lie in a plane {axis} = const; "
                f"its facets span {axis} = {lo:.6g} to {hi:.6g}"
            )
        return 0.5 * (lo + hi)

    def _pin(self, bcs: list, comp: int) -> None:
        """Fix displacement component ``comp`` at the node nearest the body's centroid."""
        mesh, V = self.body.mesh, self.V
        x = mesh.geometry.x[:, : mesh.geometry.dim]
        n_local = mesh.geometry.index_map().size_local
        centre = self.comm.allreduce(x[:n_local].sum(axis=0), op=MPI.SUM)
        centre = centre / self.comm.allreduce(n_local, op=MPI.SUM)
        d = np.linalg.norm(x[:n_local] - centre, axis=1) if n_local else np.array([np.inf])
        best = self.comm.allreduce((float(d.min()), self.comm.rank), op=MPI.MINLOC)
        point = self.comm.bcast(
            x[int(np.argmin(d))] if self.comm.rank == best[1] else None, root=best[1]
        )
        Vc = V.sub(0).sub(comp)
        Vcc, _ = Vc.collapse()
        dofs = fem.locate_dofs_geometrical(
            (Vc, Vcc), lambda X: np.linalg.norm(X[: len(point)].T - point, axis=1) < 1e-12
        )
        zero = fem.Function(Vcc)
        bcs.append(fem.dirichletbc(zero, dofs, Vc))

    def averages(self) -> dict[str, float]:
        """Volume averages of the current state (reference-volume weighted)."""
        jbar = self._integral("J") / self.V0
        jg = self._integral("Jg")
        return dict(
            J_bar=jbar,
            Js_mean=self._integral("Js") / self.V0,
            Jg_mean=jg / self.V0,
            growth_rate_mean=self._integral("JgGamma") / jg,
        )

    def _converged(self, snes, it: int, norms) -> int:
        """SNES convergence test: the residual tests, or an update far below the error weight.

        The residual of a nearly incompressible body (K/G up to 1e6) stagnates at a
        round-off floor that depends on the mesh and the state, so an absolute residual
        tolerance alone either stops too early or never.  Newton has converged also when
        its last correction is below ``1e-2`` of the step's error weight
        ``atol + rtol |x|`` (RMS over all unknowns): the error left is then of the order
        of that correction squared.
        """
        _, _, fnorm = norms
        rtol, atol, _, max_it = snes.getTolerances()
        if not math.isfinite(fnorm):
            return -4  # DIVERGED_FNORM_NAN
        if it == 0:
            self._f0 = fnorm
            return 2 if fnorm <= atol else 0
        if fnorm <= atol:
            return 2  # CONVERGED_FNORM_ABS
        if fnorm <= rtol * self._f0:
            return 3  # CONVERGED_FNORM_RELATIVE
        dx = snes.getSolutionUpdate().getArray(readonly=True)
        x = snes.getSolution().getArray(readonly=True)
        o = self.options
        local = float(np.sum((dx / (o.atol + o.rtol * np.abs(x))) ** 2))
        total = self.comm.allreduce(local, op=MPI.SUM)
        if math.sqrt(total / max(self.dofs, 1)) < 1e-2:
            return 4  # CONVERGED_SNORM_RELATIVE
        return -5 if it >= max_it else 0  # DIVERGED_MAX_IT

    def _newton(self, nl) -> bool:
        self.stats["solves"] += 1
        try:
            nl.solve()
        except RuntimeError:  # pragma: no cover - PETSc errors surface as converged < 0
            return False
        snes = nl.solver
        self.stats["newton_iterations"] += snes.getIterationNumber()
        ok = snes.getConvergedReason() > 0
        if ok:
            ok = bool(self.comm.allreduce(np.all(np.isfinite(self.w.x.array)), op=MPI.LAND))
        return ok

    def _solve_loaded(self, nl, t: float) -> bool:
        """Newton at time ``t`` with the loading's pressure, iterated when it follows ``J``."""
        loading = self.loading
        if getattr(loading, "shell", None) is None:
            self.pressure.value = float(np.real(loading.pressure(t, 1.0)))
            return self._newton(nl)
        # a shell's pressure depends on the body volume: secant iteration on P
        start = self.w.x.array.copy()
        p0 = float(self.pressure.value)
        self.pressure.value = p0
        if not self._newton(nl):
            return False
        r0 = float(np.real(loading.pressure(t, self.averages()["J_bar"]))) - p0
        p1 = p0 + r0
        for _ in range(40):
            self.stats["pressure_iterations"] += 1
            if abs(r0) <= 1e-10 * (1.0 + abs(p0)):
                return True
            self.pressure.value = p1
            if not self._newton(nl):
                self.w.x.array[:] = start
                return False
            r1 = float(np.real(loading.pressure(t, self.averages()["J_bar"]))) - p1
            if r1 == r0:
                return abs(r1) <= 1e-10 * (1.0 + abs(p1))
            p0, p1, r0 = p1, p1 - r1 * (p1 - p0) / (r1 - r0), r1
        return False

    # ------------------------------------------------------------------ initial state
    def uniform_guess(self) -> None:
        """The uniform free-swelling state with ``F^g = I`` (exact without consumption/load)."""
        law, kin = self.law, self.kin
        phi, q, stretch = self.free_phi, self.free_q, self.free_stretch
        w = self.w
        Vu, _ = self.V.sub(0).collapse()
        u = fem.Function(Vu)
        u.interpolate(lambda X: (stretch - 1.0) * X[: kin.gdim])
        w.sub(0).interpolate(u)
        mu0 = self.problem.mu_surface if self.problem.mu_surface is not None else 0.0
        values = [(1, q), (2, -math.log(phi)), (3, mu0 / law.g)]
        if self.has_medium:
            values.append((5, 0.0))  # the medium is stress-free in the free-swollen state
        for i, value in values:
            Vi, _ = self.V.sub(i).collapse()
            f = fem.Function(Vi)
            # interpolated, not set dof by dof: the dofs of the discontinuous P1 of
            # Q2-P1disc are not point values
            f.interpolate(lambda X, value=value: np.full(X.shape[1], value))
            w.sub(i).interpolate(f)
        VG, _ = self.V.sub(4).collapse()
        g = fem.Function(VG)
        eye = np.array(kin.identity_components())
        g.interpolate(lambda X: np.tile(eye[:, None], (1, X.shape[1])))
        w.sub(4).interpolate(g)
        w.x.scatter_forward()

    def initial_state(self) -> None:
        """Consistent state at ``t = 0`` by continuation in the consumption and the load."""
        self.uniform_guess()
        self.G_fixed.x.array[:] = self.w.x.array
        if self.problem.transient:
            Vm, dofs = self.V.sub(3).collapse()
            self.G_fixed.x.array[dofs] = self.problem.mu_initial / self.law.g
        loading = self.loading
        shell = getattr(loading, "shell", None) is not None
        p_target = 0.0 if shell else float(np.real(loading.pressure(0.0, 1.0)))
        eps_target = self.problem.eps / self.law.g
        done, step = 0.0, 1.0
        good = self.w.x.array.copy()
        while done < 1.0:
            theta = min(1.0, done + step)
            self.eps_over_g.value = theta * eps_target
            self.pressure.value = theta * p_target
            if self._newton(self.static_problem):
                done, good = theta, self.w.x.array.copy()
                step *= 2.0
            else:
                self.w.x.array[:] = good
                step *= 0.25
                if step < 1e-6:
                    raise ConvergenceError(
                        f"fem: no consistent initial state (continuation stopped at "
                        f"{done:.3g} of the consumption and load)",
                        time=0.0,
                    )
        self.eps_over_g.value = eps_target


def solve_fem(
    problem: FemProblem,
    body: Any,
    loading: Any,
    *,
    t_end: float,
    output_times: Sequence[float],
    options: FemOptions | None = None,
    progress: Callable[[float], None] | None = None,
    on_output: Callable[[FemOutput], None] | None = None,
) -> FemRun:
    """Integrate a finite-element run from ``t = 0`` to ``t_end`` (units of ``tau_g``).

    Parameters
    ----------
    problem
        Material, diffusion and walls (:class:`FemProblem`).
    body
        The mesh (:class:`swellgrow.fem.meshes.BodyMesh`).
    loading
        ``pressure(t, J) -> P_b/G`` (:mod:`swellgrow.models.loading`); a confining
        shell (``loading.shell``) follows the body volume ratio ``J``.
    t_end, output_times
        End time and the times at which the series are recorded (``t = 0`` is always
        recorded first).
    options
        :class:`FemOptions`.
    progress, on_output
        Called with the time after each accepted step, and with a :class:`FemOutput`
        at each output time.

    Returns
    -------
    FemRun

    Raises
    ------
    ConvergenceError
        When a step cannot be completed; ``partial`` holds the :class:`FemRun` so far.
    """
    options = options or FemOptions()
    if not (math.isfinite(t_end) and t_end > 0):
        raise ParameterError(f"t_end must be finite and > 0, got {t_end!r}")
    outs = sorted({float(t) for t in output_times if 0.0 < float(t) <= t_end} | {float(t_end)})
    if options.after_instability not in AFTER_INSTABILITY:
        raise ParameterError(
            f"after_instability must be 'stop' or 'continue', got {options.after_instability!r}"
        )
    wall0 = _time.perf_counter()
    sol = FemSolver(problem, body, loading, options)
    stats = sol.stats
    events: dict[str, float | None] = {"instability_time": None}
    if getattr(loading, "shell", None) is not None:
        events.update(contact_time=None, burst_time=None)
    rows: list[dict[str, float]] = []
    times: list[float] = []
    state: dict[str, Any] = {}  # J0, and the note of a passed instability

    def run(complete: bool, message: str) -> FemRun:
        stats["wall_time"] = _time.perf_counter() - wall0
        note = state.get("unstable_note")
        if note and note not in message:
            # a failure after a passed instability: on the unstable branch, say so
            message = f"{message}; before that, {note.removeprefix('fem: ')}"
        series = {k: np.array([r[k] for r in rows]) for k in SERIES}
        ev = dict(events)
        if getattr(loading, "shell", None) is not None:
            ev.update({k: v for k, v in loading.events().items()})
        j0 = state.get("J0", math.nan)
        return FemRun(np.array(times), series, dict(stats), ev, complete, message, j0)

    def record(t: float) -> None:
        avg = sol.averages()
        row = dict(
            J_over_J0=avg["J_bar"] / state["J0"],
            Js_mean=avg["Js_mean"],
            Jg_mean=avg["Jg_mean"],
            pressure=float(sol.pressure.value),
            growth_rate_mean=avg["growth_rate_mean"],
        )
        rows.append(row)
        times.append(t)
        if on_output is not None:
            on_output(FemOutput(t, dict(row), output_fields(sol), body))

    def stop_diagnosis() -> str:
        """The tangent at the last accepted state, for a run whose steps collapsed.

        A Newton failure that no step size cures, with the inertia still stable, is what
        the approach to a bifurcation looks like (the tangent turning singular): say how
        close the smallest eigenvalue is to zero, so the failure is not a bare one.
        """
        if not options.check_stability:
            return ""
        from swellgrow.fem.stability import stability_check

        rep = stability_check(sol, n=1)
        if not len(rep.eigenvalues):
            return ""
        value = float(rep.eigenvalues[0])
        events["stability_margin_at_stop"] = value
        mode = f", mode l = {rep.mode_l}" if rep.mode_l is not None else ""
        return (
            f"; the frozen-growth tangent there is {'un' if not rep.stable else ''}stable, "
            f"its smallest eigenvalue {value:.4g} G/R0^2{mode} (near 0: the symmetric path "
            "is at a bifurcation; of order one: the discrete step failed where the "
            "continuum is stable, docs/fem.md, known limits)"
        )

    def locate_onset(lo: float, hi: float, x_hi: np.ndarray, n: int = 5) -> tuple[float, float]:
        """Bisect the step ``(lo, hi]`` on which the inertia flipped: the onset to ``2^-n``.

        Each trial is one implicit Euler step from the (stable) state at ``lo``; a trial
        whose Newton fails ends the bisection (the bracket found so far is kept).
        """
        from swellgrow.fem.stability import stability_check

        x_lo = hist_x[-2].copy() if len(hist_x) > 1 else None
        if x_lo is None:
            return lo, hi
        for _ in range(n):
            mid = 0.5 * (lo + hi)
            for ci, val in zip(sol.c, _bdf_weights(1, mid - lo, mid - lo), strict=True):
                ci.value = val
            sol.w_n.x.array[:] = x_lo
            sol.w.x.array[:] = 0.5 * (x_lo + x_hi)
            if not sol._solve_loaded(sol.step_problem, mid):
                break
            stats["stability_checks"] += 1
            if stability_check(sol, count_only=True).stable:
                lo, x_lo = mid, sol.w.x.array.copy()
            else:
                hi, x_hi = mid, sol.w.x.array.copy()
        return lo, hi

    def check_stability(t: float, t_prev: float) -> None:
        """Inertia of the tangent after a step; the full report, and a stop, if unstable."""
        from swellgrow.fem.stability import stability_check

        stats["stability_checks"] += 1
        if stability_check(sol, count_only=True).stable:
            return
        try:
            rep = stability_check(sol, n=1)
        except ConvergenceError:
            # SLEPc found no eigenpair: the inertia is the evidence, the mode unknown
            rep = stability_check(sol, count_only=True)
        if rep.stable:  # pragma: no cover - the same inertia twice
            return
        x_end = sol.w.x.array.copy()
        prev, t_unstable = locate_onset(t_prev, t, x_end)
        sol.w.x.array[:] = x_end  # the step's own state is the one recorded
        events["instability_time"] = t_unstable
        events["stable_until"] = prev
        events["instability_mode"] = rep.mode_l  # Legendre degree (axisymmetric bodies)
        mode = ""
        if rep.mode_l is not None:
            # l = 0 (radial) has no wavelength
            where = (
                ""
                if rep.wavelength is None
                else f" (wavelength {rep.wavelength:.3g} R0 on the surface)"
            )
            mode = f", mode l = {rep.mode_l}{where}"
        limited = (
            "; the mode is the shortest wave this mesh carries along the surface, so this is a "
            "discretisation limit until a mesh refined along the surface confirms it"
            if rep.mesh_limited
            else ""
        )
        smallest = (
            f", smallest {float(rep.eigenvalues[0]):.4g} G/R0^2"
            if len(rep.eigenvalues)
            else " (the eigensolver found none of them: mode unknown)"
        )
        lost = (
            f"fem: the symmetric solution lost stability between t = {prev:.6g} and "
            f"t = {t_unstable:.6g} tau_g (bisected in the step to t = {t:.6g}; "
            f"{rep.response} tangent at frozen growth: {rep.n_negative} "
            f"negative eigenvalue(s){smallest}{mode}){limited}"
        )
        if options.after_instability == "continue":
            state["unstable_note"] = (
                f"{lost}; the run went on along the symmetric branch (after_instability = "
                f"'continue'): its results after t = {prev:.6g} are on that branch, unstable"
            )
            return
        if not times or times[-1] != t:
            record(t)  # the first unstable state is kept, marked by the message
        msg = (
            f"{lost}; the results up to t = {t:.6g} are kept, the last one on the unstable "
            "symmetric branch"
        )
        raise ConvergenceError(msg, time=t, partial=run(False, msg))

    try:
        sol.initial_state()
    except ConvergenceError as exc:
        raise ConvergenceError(str(exc), time=0.0, partial=run(False, str(exc))) from exc
    state["J0"] = sol.averages()["J_bar"]
    if getattr(loading, "shell", None) is not None:
        loading.set_contact_volume(state["J0"])
        sol.pressure.value = float(np.real(loading.pressure(0.0, state["J0"])))
    record(0.0)

    hist_t = [0.0]
    hist_x = [sol.w.x.array.copy()]
    # the first step has no history to estimate its error: keep its BDF1 error
    # h^2/2 |x''| (|x''| ~ Gamma^2 ~ 1) near rtol/100
    t, h = 0.0, min(options.dt_first, 0.1 * math.sqrt(options.rtol), outs[0])
    i_out = 0
    d = sol.diff_dofs
    burst_time = getattr(getattr(loading, "shell", None), "burst_time", None)
    while i_out < len(outs):
        if stats["steps"] >= options.max_steps:
            msg = f"fem: {options.max_steps} steps reached at t = {t:.6g} before t_end"
            partial = run(False, msg)
            raise ConvergenceError(partial.message, time=t, partial=partial)
        target = outs[i_out]
        if burst_time is not None and not loading.burst and t < burst_time < target:
            target = burst_time
        h = min(h, options.dt_max, target - t)
        if target - t - h < 1e-3 * h:
            h = target - t
        order = 1 if len(hist_t) < 3 else 2
        t_new = t + h
        h_prev = hist_t[-1] - hist_t[-2] if len(hist_t) > 1 else h
        for ci, val in zip(sol.c, _bdf_weights(order, h, h_prev), strict=True):
            ci.value = val
        sol.w_n.x.array[:] = hist_x[-1]
        if len(hist_x) > 1:
            sol.w_nm1.x.array[:] = hist_x[-2]
        n_pred = min(len(hist_t), order + 1)
        if n_pred >= 2:
            pred = _extrapolate(hist_t[-n_pred:], hist_x[-n_pred:], t_new)
        else:
            pred = hist_x[-1].copy()
        sol.w.x.array[:] = pred
        ok = sol._solve_loaded(sol.step_problem, t_new)
        err = 0.0
        if ok and n_pred >= 2:
            x_new = sol.w.x.array
            scale = options.atol + options.rtol * np.abs(x_new[d])
            local = float(np.sum(((x_new[d] - pred[d]) * _MILNE[order] / scale) ** 2))
            err = math.sqrt(sol.comm.allreduce(local, op=MPI.SUM) / max(sol.n_diff, 1))
        if not ok or err > 1.0:
            if not ok:
                stats["newton_failures"] += 1
            else:
                stats["rejected"] += 1
            sol.w.x.array[:] = hist_x[-1]
            factor = 0.25 if not ok else max(0.2, 0.9 * err ** (-1.0 / (order + 1)))
            h *= factor
            if h < 1e-10 * max(1.0, t):
                msg = (
                    f"fem: the step size fell below {h:.3g} at t = {t:.6g} tau_g "
                    f"({'Newton did not converge' if not ok else 'local error too large'})"
                    + stop_diagnosis()
                )
                partial = run(False, msg)  # its message adds a passed instability's note
                raise ConvergenceError(partial.message, time=t, partial=partial)
            continue
        stats["steps"] += 1
        t = t_new
        hist_t.append(t)
        hist_x.append(sol.w.x.array.copy())
        if len(hist_t) > 3:
            hist_t.pop(0)
            hist_x.pop(0)
        shell = getattr(loading, "shell", None)
        if shell is not None and loading.contact_time is None and not loading.burst:
            if sol.averages()["J_bar"] >= loading.Jc:
                loading.contact_time = t
        if burst_time is not None and not loading.burst and t >= burst_time:
            loading.burst = True
            hist_t, hist_x = [t], [sol.w.x.array.copy()]  # the load jumps: restart at BDF1
        if options.check_stability and "unstable_note" not in state:
            check_stability(t, hist_t[-2] if len(hist_t) > 1 else 0.0)
        if progress is not None:
            progress(t)
        growth = 2.0 if err == 0.0 else min(2.0, 0.9 * err ** (-1.0 / (order + 1)))
        h_next = h * max(growth, 0.2)
        if abs(t - outs[i_out]) <= 1e-12 * max(1.0, t):
            record(t)
            i_out += 1
        h = h_next
    return run(True, state.get("unstable_note", ""))


def output_fields(sol: FemSolver) -> dict[str, Any]:
    """Fields of the current state for output: P1 scalars, the P2 displacement, DG stress."""
    mesh = sol.body.mesh
    cst = sol.cst
    if sol.kin.dimension == "axisymmetric":
        # the nodes on the axis: the hoop stretch there is the limit, not 0/0
        kin = Kinematics(sol.kin.dimension, sol.kin.x, sol.kin.out_of_plane_stretch, on_axis=True)
        u_, q_, s_, _, G_ = ufl.split(sol.w)[: len(forms.FIELDS)]
        cst = forms.constitutive(sol.law, kin, u_, q_, s_, G_)
    u = sol.w.sub(0).collapse()
    u.name = "u"
    P1 = fem.functionspace(mesh, ("Lagrange", 1))
    T1 = fem.functionspace(mesh, ("Discontinuous Lagrange", 1, (3, 3)))
    out: dict[str, Any] = {"u": u}
    Fg = cst.Fg
    dev = Fg - ufl.tr(Fg) / 3.0 * ufl.Identity(3)
    exprs = {
        "Js": (cst.Js, P1),
        "Jg": (cst.Jg, P1),
        "Je": (cst.Je, P1),
        "mu": (cst.mu_bar, P1),
        "q": (sol.w.sub(1), P1),
        "anisotropy": (ufl.sqrt(ufl.inner(dev, dev)) / (ufl.tr(Fg) / 3.0), P1),
        "stress": (cst.T, T1),
    }
    for name, (expr, space) in exprs.items():
        f = fem.Function(space, name=name)
        f.interpolate(fem.Expression(expr, space.element.interpolation_points))
        out[name] = f
    return out
