"""Is the current finite-element equilibrium stable?  Inertia and smallest eigenvalues.

:func:`stability_check` tests the converged state of a :class:`~swellgrow.fem.solve.FemSolver`
at frozen growth ``F^g`` (growth is slow: ``tau_g`` against the elastic and diffusive
response, so the growth state does not move during the instability), by an exact
algebraic criterion, never by a Newton failure:

* **the tangent.**  The second variation of the frozen-state problem.  *Undrained*
  (the swelling ``s`` held, i.e. ``Js`` fixed): in the displacement ``u`` and the
  volumetric stress ``q``, the ``ufl.derivative`` of the solver's own residual
  (:func:`swellgrow.fem.forms.residual`, eq:linmombal with the follower pressure of
  eq:traction_Bc and the volume constraint of eq:Fdecomp) with the constraint row
  weighted by ``Jg`` so that it is the Hessian of a potential (``S = Jg (M + q I) F^-T``
  is the ``F``-derivative of ``Jg (W + q (ln J - ln Jg - s))``; a positive row scaling
  of an equation that holds pointwise changes no solution).  *Drained* (the chemical
  potential ``m`` held, the solvent free to move, eq:mu_spec): in ``u`` alone, with
  ``q`` and ``s`` condensed at each quadrature point (:func:`_condensed`) instead of
  in their discrete spaces.  The drained question is then asked on a conforming
  displacement space, with no discrete pressure that could make grid-scale modes
  spuriously soft (the mixed tangent does, in the large-strain states of a growing
  body: docs/fem.md, "Element pair"), and its drained bulk modulus is the osmotic one,
  finite for ``K = inf``, so nothing locks.  Either's asymmetry is measured and reported.
* **inertia.**  Sylvester's law of inertia with the Haynsworth additivity
  ``In(K) = In(K_pp) + In(K_uu - K_up K_pp^-1 K_pu)``: the number of negative
  eigenvalues of the condensed stiffness (the energy of a displacement with the
  constraint fields at their optimum) is ``n_neg(K) - n_neg(K_pp)``, ``n_neg(K)`` by
  MUMPS's ``LDL^T`` (``MatGetInertia``).  ``n_neg(K_pp)`` is not factorised but known:
  a stable saddle point has one negative eigenvalue per constraint unknown (``q``
  undrained, and a confining medium's pressure ``p`` either way), for ``K/G`` finite
  (``K_qq = -Jg/k`` times a mass matrix) and for ``K/G = inf`` (a full-rank
  constraint) alike (a factorisation of ``K_pp`` reads the tiny pivots ``-Jg/k`` of a
  discontinuous ``q`` as null and miscounts).  Drained, the pointwise 2x2 block of
  ``(q, s)`` has one negative direction where ``K/G`` is large, so the displacement-only
  matrix carries the count itself.
  The rigid axial translation the solver pins at one node leaves the inertia of the
  rest unchanged (the energy is translation invariant).  A body against walls
  (eq:traction_Bc replaced by the walls' penalty) has the penalty energy's Hessian in
  its tangent, positive semi-definite; there the pinned translation is resisted, and
  removing that one unknown can hide at most one negative eigenvalue (Cauchy
  interlacing).  Exact contact (``FemOptions.wall_contact = "vi"``) has no penalty
  in the tangent: the dofs of the active set (on their wall's bound) are removed like
  Dirichlet ones, so that the check is the inertia of the Hessian on the inactive set,
  the second-order condition of the bound-constrained minimum with every active
  bound taken as strongly active (a node at its wall with a zero reaction is held
  too: the check may then miss a mode that lifts it off, never invent one).
* **eigenvalues.**  The few smallest eigenvalues ``omega^2`` of
  ``K x = omega^2 M x`` with ``M`` the mass matrix of the displacement on the reference
  body (zero on the constraint fields, which are condensed): the squared frequencies of the
  frozen body at unit density, in units of ``G/(rho R0^2)``, which compare across
  meshes.  SLEPc, shift-and-invert with MUMPS; the rigid translation (unpinned here so
  that a point constraint does not lower the spectrum) is deflated.
* **mode.**  For an axisymmetric body: the normal displacement of the critical mode on
  the surface against the polar angle ``theta``, projected on the Legendre polynomials
  ``P_l(cos theta)``; the dominant ``l`` and the wavelength ``2 pi r_surface / l``.
  On a sphere the ``Y_lm`` of one ``l`` share their eigenvalue, so ``m = 0`` suffices.

Drained or undrained: a slowly growing body is loaded on the growth time ``tau_g``;
the solvent crosses a mode's wavelength ``lambda`` in ``tau_d (lambda/R0)^2``, far
shorter when ``tau_g/tau_d >> 1``, so the onset under growth is the **drained** one
(the default).  The drained energy is the undrained one minimised over the swelling,
so drained eigenvalues are at most the undrained ones (on one mesh, up to the
difference of the pointwise and the discrete condensation): undrained stability is
necessary, drained stability is what a slow growth needs.  Biot's surface instability
of an incompressible body (eq:Fdecomp with ``K/G -> inf``) is the undrained one.

The check is of the discrete system: a mode the mesh cannot carry is not seen.  The
drained check is conforming in ``u`` (Rayleigh-Ritz): at a given state its eigenvalues
bound the continuum's from above, so a mesh that does not resolve the critical wave
flips late, never early, and under refinement the onset converges from the late side.
The undrained check is mixed: with the Taylor-Hood pair ``Q2-Q1`` its grid-scale modes
can be spuriously soft in large-strain states and flip before the continuum; with
``Q2-P1disc`` (the default pair) the compressed disc flips at Biot's threshold
(tests/fem/test_fem_stability.py).  A flip whose mode is the mesh's shortest wave
(``l`` near the number of surface cells) is flagged ``mesh_limited``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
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
from mpi4py import MPI
from petsc4py import PETSc

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem import forms
from swellgrow.fem.inertia import KeptInertia, asymmetry, inertia_of, kept_enabled
from swellgrow.fem.stability_modes import mode_of, surface_stretches
from swellgrow.physics.surface_instability import biot_equibiaxial_stretch

__all__ = [
    "RESPONSES",
    "StabilityChecker",
    "StabilityReport",
    "biot_equibiaxial_stretch",
    "stability_check",
    "surface_stretches",
]

#: The responses :func:`stability_check` can test.
RESPONSES = ("drained", "undrained")


@dataclass(frozen=True)
class StabilityReport:
    """The stability of one equilibrium (see :func:`stability_check`).

    Attributes
    ----------
    stable
        No negative eigenvalue of the condensed stiffness (``n_negative == 0``).
    response
        ``"drained"`` (``mu`` held) or ``"undrained"`` (``Js`` held).
    eigenvalues
        The smallest eigenvalues ``omega^2`` of the condensed stiffness over the
        displacement mass matrix, ascending (units of ``G/(rho R0^2)``).
    n_negative
        Negative eigenvalues of the condensed stiffness, by inertia (exact count).
    inertia
        ``(negative, zero, positive)`` of the whole tangent ``K``.
    n_constraint_negative
        Negative eigenvalues of the constraint block ``K_pp`` (what a stable ``K`` has):
        the number of its unknowns.
    mode_l
        Dominant Legendre index of the surface normal displacement of the lowest mode
        (axisymmetric bodies; ``None`` otherwise).
    wavelength, wavelength_dry
        ``2 pi r / l`` on the current surface radius and on the dry one (``R0 = 1``).
    r_surface
        Mean current radius of the surface.
    legendre_power
        The share of ``|u_n|^2`` on the surface in each ``l = 0, 1, ...`` of the lowest
        mode.
    asymmetry
        ``|K - K^T| / |K|`` (Frobenius) of the tangent before symmetrisation.
    surface_cells
        Cells along the surface (axisymmetric bodies), the resolution of ``mode_l``.
    mesh_limited
        ``mode_l > surface_cells / 2``: fewer than two cells per half-wave, so the
        mode is not resolved and its eigenvalue not converged (see the module notes).
    mode
        The displacement of the reported mode (a DOLFINx function; the lowest, or the
        ``mode_index``-th of :func:`stability_check`), or ``None``.
    """

    stable: bool
    response: str
    eigenvalues: np.ndarray
    n_negative: int
    inertia: tuple[int, int, int]
    n_constraint_negative: int
    mode_l: int | None
    wavelength: float | None
    wavelength_dry: float | None
    r_surface: float | None
    legendre_power: np.ndarray
    asymmetry: float
    surface_cells: int | None = None
    mesh_limited: bool = False
    mode: Any = field(default=None, repr=False, compare=False)


# --------------------------------------------------------------------------- forms
def _residual(solver: Any, tests, stabilized: bool = False):
    """The residual at frozen growth and ``m`` tested with ``tests``; ``stabilized``: with
    the solve's volume stabilization (undrained; the drained condensation has ``c = 0``)."""
    _, _, _, m, G = ufl.split(solver.w)[: len(forms.FIELDS)]
    res = forms.residual(
        solver.law,
        solver.kin,
        solver.w,
        tests,
        G_dot=None,
        s_dot=None,
        eps_over_g=solver.eps_over_g,
        transient=solver.problem.transient,
        pressure=solver.pressure,
        ds_surface=solver.ds(solver.body.boundaries["surface"]),
        dx=solver.dx_body,
        static=True,
        G_fixed=G,
        m_fixed=m,
        surface_tension=solver.problem.surface_tension,
        volume_stabilization=solver.options.volume_stabilization if stabilized else 0.0,
        # the walls' penalty energy k R(-g) has the symmetric, positive semi-definite
        # Hessian k R'(-g) (n . du)(n . v): contact can only stiffen the body
        **solver.wall_arguments,
    )
    if solver.has_medium:
        res = res + solver.medium_residual(tests)
    return res


def _restricted(solver: Any, argument, weights: dict[str, Any]):
    """``argument`` of the mixed space with each field's part scaled by ``weights``.

    A field missing from ``weights`` is zeroed; the displacement keeps weight 1 and a
    medium's pressure (symmetric by itself) too.
    """
    parts = ufl.split(argument)
    comps: list[Any] = []
    for name, part in zip(forms.FIELDS, parts, strict=False):
        size = ufl.shape(part)[0] if ufl.shape(part) else 0
        if name == "u":
            comps += [part[i] for i in range(size)]
        elif size:
            comps += [0.0] * size
        else:
            comps.append(weights[name] * part if name in weights else 0.0)
    if solver.has_medium:
        comps.append(parts[forms.field_index(forms.MEDIUM_FIELD)])
    return ufl.as_vector(comps)


def _tangent_form(solver: Any, response: str):
    """The symmetric (up to the follower load) tangent at frozen growth, as a UFL form.

    ``"undrained"``: the mixed tangent in ``(u, q)`` (and a medium's ``p``) with the
    constraint row weighted by ``Jg``.  ``"drained"``: the displacement-only tangent
    with ``q`` and ``s`` condensed at each quadrature point (see :func:`_condensed`).
    """
    V = solver.V
    c = solver.cst
    tests, trial = ufl.TestFunction(V), ufl.TrialFunction(V)
    if response == "undrained":
        # the weights of the module docstring: Jg on the constraint; m and F^g held
        weighted = _restricted(solver, tests, {"q": c.Jg})
        res = ufl.replace(_residual(solver, tests, True), {tests: weighted})
        return ufl.derivative(res, solver.w, _restricted(solver, trial, {"q": 1.0}))
    res = ufl.replace(_residual(solver, tests), {tests: _restricted(solver, tests, {})})
    K_uu = ufl.derivative(res, solver.w, _restricted(solver, trial, {}))
    return K_uu + _condensed(solver, ufl.split(tests)[0], ufl.split(trial)[0])


def _embedded(solver: Any, argument):
    """A displacement ``argument`` as an argument of the mixed space, zero elsewhere."""
    size = ufl.shape(ufl.TestFunction(solver.V))[0]
    comps = [argument[i] for i in range(ufl.shape(argument)[0])]
    return ufl.as_vector(comps + [0.0] * (size - len(comps)))


def _displacement_tangent_form(solver: Any, Vu):
    """The drained tangent of :func:`_tangent_form` on the collapsed displacement space
    ``Vu``: the same integrand, its displacement block only (the others vanish)."""
    tests, v, du = ufl.TestFunction(solver.V), ufl.TestFunction(Vu), ufl.TrialFunction(Vu)
    res = ufl.replace(_residual(solver, tests), {tests: _embedded(solver, v)})
    K_uu = ufl.derivative(res, solver.w, _embedded(solver, du))
    return K_uu + _condensed(solver, v, du)


def _condensed(solver: Any, v, du):
    """The drained stiffness that ``q`` and ``s`` add to ``K_uu``, condensed pointwise.

    The weighted rows of the volume constraint ``R_q = Jg (ln J - ln Jg - s - q/k)`` and
    of the chemical potential ``R_s = -Jg Js (m - mu_bar/g)`` are the ``q`` and ``s``
    derivatives of one energy density; their Hessian ``A`` in ``(q, s)`` is a 2x2
    matrix at each point, and only ``R_q`` depends on the displacement, through
    ``b(v) = Jg tr(F^-1 Grad v)``.  Minimising over ``s`` and maximising over ``q`` at
    each point (the continuum's drained question: both fields are L2, unconstrained by a
    discrete space) adds ``-b(v) b(du) (A^-1)_qq = -b(v) b(du) A_ss / det A``, which is
    ``Jg e(v) e(du) / (1/k + Jg/A_ss)`` at equilibrium, ``A_ss`` the swelling's
    stiffness (the osmotic modulus: finite for ``K = inf``, so nothing locks).  The
    condensed problem is conforming in ``u``: its lowest eigenvalue bounds the
    continuum's from above.  ``A_qq A_ss - A_qs^2 < 0`` wherever ``K/G`` is large (and
    for every ``A_ss > -k Jg``), so ``A`` has one negative direction at each point and
    the count of negative eigenvalues of the condensed matrix is that of the drained
    tangent (Haynsworth).
    """
    law, kin = solver.law, solver.kin
    u, q, s, m, G = ufl.split(solver.w)[: len(forms.FIELDS)]
    qv, sv = ufl.variable(q), ufl.variable(s)
    c = forms.constitutive(law, kin, u, qv, sv, G)
    r_q = ufl.ln(c.J) - ufl.ln(c.Jg) - sv
    if not math.isinf(law.k):
        r_q = r_q - qv / law.k
    r_q = c.Jg * r_q
    r_s = -c.Jg * c.Js * (m - c.mu_bar / law.g)
    a_qq, a_ss = ufl.diff(r_q, qv), ufl.diff(r_s, sv)
    a_qs = 0.5 * (ufl.diff(r_q, sv) + ufl.diff(r_s, qv))
    f_inv = ufl.inv(c.F)
    b_v = c.Jg * ufl.tr(f_inv * kin.grad_vector(v))
    b_du = c.Jg * ufl.tr(f_inv * kin.grad_vector(du))
    return -b_v * b_du * a_ss / (a_qq * a_ss - a_qs * a_qs) * kin.weight * solver.dx_body


def _owned_global(V, local: np.ndarray) -> np.ndarray:
    """Global indices of the owned entries of local dof indices of the mixed space."""
    imap = V.dofmap.index_map
    bs = V.dofmap.index_map_bs
    n_owned = imap.size_local * bs
    local = np.asarray(local, dtype=np.int64)
    local = local[local < n_owned]
    return (local + imap.local_range[0] * bs).astype(PETSc.IntType)


def _bc_local(bcs) -> np.ndarray:
    out = [bc.dof_indices()[0] for bc in bcs]
    return np.unique(np.concatenate(out)) if out else np.zeros(0, dtype=np.int32)


def _is(comm, idx: np.ndarray) -> PETSc.IS:
    return PETSc.IS().createGeneral(np.sort(idx).astype(PETSc.IntType), comm=comm)


# --------------------------------------------------------------------------- check
class StabilityChecker:
    """The stability check of one solver's states, with what it keeps between checks.

    A run checks after every accepted step: the compiled forms of each response, the
    dofs each keeps, and the drained count's matrix and MUMPS factorisation
    (:class:`~swellgrow.fem.inertia.KeptInertia`) belong to the checker, not to the
    problem it checks (:class:`~swellgrow.fem.solver.FemSolver`: the spaces and
    conditions, which do not change).  :meth:`destroy` frees the PETSc objects; it is
    collective, so call it on every rank.

    Parameters
    ----------
    solver
        The problem whose current state ``solver.w`` each :meth:`check` tests.
    """

    def __init__(self, solver: Any) -> None:
        self.solver = solver
        self._forms: dict[str, tuple[Any, Any]] = {}
        self._dofs: dict[str, tuple[np.ndarray, ...]] = {}
        self.kept: KeptInertia | None = None

    def forms(self, response: str) -> tuple[Any, Any]:
        """The compiled tangent of ``response`` and the displacement mass form (cached)."""
        if response not in self._forms:
            solver = self.solver
            V = solver.V
            u_trial, u_test = ufl.TrialFunction(V), ufl.TestFunction(V)
            mform = ufl.inner(ufl.split(u_trial)[0], ufl.split(u_test)[0])
            self._forms[response] = (
                fem.form(_tangent_form(solver, response)),
                fem.form(mform * solver.kin.weight * solver.dx),
            )
        return self._forms[response]

    def _counter(self) -> KeptInertia:
        """The drained count's :class:`~swellgrow.fem.inertia.KeptInertia` (made at the first)."""
        if self.kept is None:
            solver = self.solver
            Vu, to_parent = solver.V.sub(forms.field_index("u")).collapse()
            a = fem.form(_displacement_tangent_form(solver, Vu))
            imap, bs = solver.V.dofmap.index_map, solver.V.dofmap.index_map_bs
            self.kept = KeptInertia(a, np.asarray(to_parent), imap, bs)
        return self.kept

    def kept_dofs(self, response: str) -> tuple[np.ndarray, ...]:
        """Local dofs the check keeps: all free ones, those free but for the pins, the
        constraint fields' (``q`` undrained, a medium's ``p``) and the pins (cached: the
        spaces and conditions of a solver do not change)."""
        if response not in self._dofs:
            self._dofs[response] = _kept_dofs(self.solver, response)
        return self._dofs[response]

    def inactive_dofs(self, response: str) -> tuple[np.ndarray, ...]:
        """:meth:`kept_dofs` less the dofs exact contact holds on a wall (the active set).

        They are fixed like Dirichlet ones: the Hessian on the inactive set, the tangent
        space of the active bounds (module docstring).
        """
        free_all, free_unpinned, p_dofs, pin_dofs = self.kept_dofs(response)
        active = self.solver.active_contact_dofs()
        if len(active):
            free_all, free_unpinned = (np.setdiff1d(f, active) for f in (free_all, free_unpinned))
        return free_all, free_unpinned, p_dofs, pin_dofs

    def destroy(self) -> None:
        """Free the kept PETSc objects (collective); the checker may be used again."""
        if self.kept is not None:
            self.kept.destroy()
            self.kept = None
        self._forms.clear()

    def check(
        self,
        *,
        n: int = 4,
        response: str = "drained",
        ell_max: int | None = None,
        count_only: bool = False,
        mode_index: int = 0,
    ) -> StabilityReport:
        """Whether the solver's current converged state is a stable equilibrium.

        The checker's solver's ``w`` must be a converged state (after ``initial_state``,
        a step, or ``static_problem.solve``).

        Parameters
        ----------
        n
            How many of the smallest eigenvalues to compute.
        response
            ``"drained"`` (``mu`` held, the solvent free: the onset under slow growth) or
            ``"undrained"`` (``Js`` held); see the module docstring.
        ell_max
            Largest Legendre index of the mode fit; ``None``: what the surface nodes resolve.
        count_only
            Only the inertia, no eigenvalues (empty) or mode: the test a run makes after
            every step (one ``LDL^T``; drained, its objects kept: :mod:`swellgrow.fem.inertia`).
        mode_index
            The eigenpair (ascending) of the report's ``mode`` and ``mode_l``: 0 the lowest,
            ``k`` the one after the ``k`` lowest (a branch switch skips those unstable before).

        Returns
        -------
        StabilityReport

        Raises
        ------
        ParameterError
            For a bad ``n`` or ``response``.
        ConvergenceError
            When SLEPc finds none of the eigenvalues.
        """
        if response not in RESPONSES:
            raise ParameterError(f"response must be one of {RESPONSES}, got {response!r}")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ParameterError(f"n must be a positive integer, got {n!r}")
        if isinstance(mode_index, bool) or not isinstance(mode_index, int) or mode_index < 0:
            raise ParameterError(f"mode_index must be a non-negative integer, got {mode_index!r}")
        n = max(n, mode_index + 1)
        solver = self.solver
        if count_only and response == "drained" and not solver.has_medium and kept_enabled():
            # the per-step count: the same matrix and factorisation, their objects kept
            free_all, _, p_dofs, _ = self.inactive_dofs(response)
            return _count_report(solver, response, self._counter().count(free_all), p_dofs)
        a, m_form = self.forms(response)
        made: list[Any] = []  # destroyed on the way out, whatever happens
        try:
            return self._full_check(a, m_form, response, n, ell_max, count_only, mode_index, made)
        finally:
            for obj in made:
                obj.destroy()

    def _full_check(
        self,
        a: Any,
        m_form: Any,
        response: str,
        n: int,
        ell_max: int | None,
        count_only: bool,
        mode_index: int,
        made: list[Any],
    ) -> StabilityReport:
        """The assembling path of :meth:`check`; every PETSc object it makes goes into
        ``made``, which the caller destroys."""
        solver = self.solver
        comm, V = solver.comm, solver.V
        K = dolfinx.fem.petsc.assemble_matrix(a)
        made.append(K)
        K.assemble()
        M = None if count_only else dolfinx.fem.petsc.assemble_matrix(m_form)
        if M is not None:
            made.append(M)
            M.assemble()

        free_all, free_unpinned, p_dofs, pin_dofs = self.inactive_dofs(response)
        is_all = _is(comm, _owned_global(V, free_all))
        is_unp = _is(comm, _owned_global(V, free_unpinned))
        made += [is_all, is_unp]

        # symmetrise on the kept unknowns (the rows of m and G are zero, so K itself is not)
        asym = math.nan
        if not count_only:
            asym = asymmetry(K, is_unp)
        Kt = K.copy()
        made.append(Kt)
        Kt.transpose()
        K.axpy(1.0, Kt)
        Kt.destroy()  # at once (a full copy of K); again in the caller's finally: a no-op
        K.scale(0.5)
        K.setOption(PETSc.Mat.Option.SYMMETRIC, True)

        # inertia of the pinned tangent; a stable saddle point has one negative eigenvalue
        # per constraint unknown (module docstring), a count known without factorising the
        # constraint block (whose pivots, -Jg/k per cell for a discontinuous q, a
        # factorisation reads as null)
        K_all = K.createSubMatrix(is_all, is_all)
        made.append(K_all)
        K_all.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        inertia = inertia_of(K_all)
        counted = _count_report(solver, response, inertia, p_dofs)
        if count_only:
            return counted
        neg_p, n_negative = counted.n_constraint_negative, counted.n_negative

        # eigenvalues: unpinned, the rigid translation deflated
        K_u = K.createSubMatrix(is_unp, is_unp)
        M_u = M.createSubMatrix(is_unp, is_unp)
        made += [K_u, M_u]
        rigid = _rigid_modes(solver, K_u, is_unp, pin_dofs)
        made += rigid
        # the target: below every eigenvalue, so that shift-and-invert finds the lowest
        # ones (past a surface instability the most negative are the shortest waves, far
        # from 0); the count below sigma is n_neg(K - sigma M) - n_neg(K_pp) (Haynsworth)
        sigma = -1e-3
        if n_negative > 0:
            sigma = -1.0
            for _ in range(60):
                shifted = K_u.copy()
                try:
                    shifted.axpy(-sigma, M_u, PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
                    below = inertia_of(shifted)[0] - neg_p
                finally:
                    shifted.destroy()
                if below <= 0:
                    break
                sigma *= 4.0
        values, vec = _smallest(K_u, M_u, n, rigid, sigma, mode_index)
        made.append(vec)  # mode_of copies its values into a Function of its own

        mode, ell, wl, wl_dry, r_s, cells, power = mode_of(solver, vec, is_unp, ell_max)
        return StabilityReport(
            stable=n_negative == 0,
            response=response,
            eigenvalues=values,
            n_negative=int(n_negative),
            inertia=inertia,
            n_constraint_negative=int(neg_p),
            mode_l=ell,
            wavelength=wl,
            wavelength_dry=wl_dry,
            r_surface=r_s,
            legendre_power=power,
            asymmetry=float(asym),
            surface_cells=cells,
            mesh_limited=bool(ell is not None and cells is not None and ell > cells / 2),
            mode=mode,
        )


def stability_check(
    solver: Any,
    *,
    n: int = 4,
    response: str = "drained",
    ell_max: int | None = None,
    count_only: bool = False,
    mode_index: int = 0,
) -> StabilityReport:
    """One :meth:`StabilityChecker.check` of ``solver``'s current state.

    A checker of its own, destroyed after: for a single check.  A run that checks
    after every step keeps a :class:`StabilityChecker` (its forms and factorisation).
    Collective; the keywords are those of :meth:`StabilityChecker.check`.
    """
    checker = StabilityChecker(solver)
    try:
        return checker.check(
            n=n,
            response=response,
            ell_max=ell_max,
            count_only=count_only,
            mode_index=mode_index,
        )
    finally:
        checker.destroy()


def _count_report(
    solver: Any, response: str, inertia: tuple[int, int, int], p_dofs: np.ndarray
) -> StabilityReport:
    """The report of a ``count_only`` check: the inertia less the constraints' count."""
    neg_p = int(solver.comm.allreduce(len(_owned_global(solver.V, p_dofs)), op=MPI.SUM))
    n_negative = inertia[0] - neg_p
    return StabilityReport(
        n_negative == 0, response, np.zeros(0), int(n_negative), inertia, neg_p,
        None, None, None, None, np.zeros(0), math.nan,
    )  # fmt: skip


def _kept_dofs(solver: Any, response: str) -> tuple[np.ndarray, ...]:
    """:meth:`StabilityChecker.kept_dofs`, computed."""
    V = solver.V
    # the kept fields: u and (undrained) q; a medium's pressure is a constraint like q
    names = ["u"] + (["q"] if response == "undrained" else [])
    if solver.has_medium:
        names.append(forms.MEDIUM_FIELD)
    fields = [forms.field_index(name) for name in names]
    sub = {i: np.asarray(V.sub(i).collapse()[1]).ravel() for i in fields}
    all_bc = _bc_local(solver.bcs)
    # the pins are the conditions given by a Function (the symmetry planes by a constant)
    pins = [bc for bc in solver.bcs if "Function" in type(bc.g).__name__]
    pin_dofs = _bc_local(pins)
    kept = np.concatenate([sub[i] for i in fields])
    free_all = np.setdiff1d(kept, all_bc)
    free_unpinned = np.setdiff1d(kept, np.setdiff1d(all_bc, pin_dofs))
    none = np.zeros(0, dtype=np.int64)
    p_dofs = np.setdiff1d(np.concatenate([sub[i] for i in fields[1:]] + [none]), all_bc)
    return free_all, free_unpinned, p_dofs, pin_dofs


def _rigid_modes(solver: Any, K: PETSc.Mat, is_unp: PETSc.IS, pin_dofs) -> list[PETSc.Vec]:
    """Unit translations along the pinned components that ``K`` leaves unloaded."""
    V, comm = solver.V, solver.comm
    out = []
    k_norm = K.norm(PETSc.NormType.FROBENIUS)
    for comp in range(solver.kin.gdim):
        comp_dofs = np.asarray(V.sub(forms.field_index("u")).sub(comp).collapse()[1]).ravel()
        if not comm.allreduce(bool(np.isin(pin_dofs, comp_dofs).any()), op=MPI.LOR):
            continue
        f = fem.Function(V)
        f.x.array[comp_dofs] = 1.0
        full = f.x.petsc_vec
        part = full.getSubVector(is_unp)
        e = part.copy()
        full.restoreSubVector(is_unp, part)
        r = e.duplicate()
        K.mult(e, r)
        # a translation the loads resist (walls) is no rigid mode
        rigid = r.norm() <= 1e-8 * k_norm * e.norm()
        r.destroy()
        if rigid:
            e.normalize()
            out.append(e)
        else:
            e.destroy()
    return out


def _smallest(K, M, n: int, rigid, sigma: float, index: int = 0) -> tuple:
    """The ``n`` eigenvalues of ``K x = w M x`` above ``sigma``, ascending, and a mode: the
    ``index``-th's (the highest converged if fewer).  ``sigma < 0`` keeps ``K - sigma M``
    regular with a rigid mode at 0 (deflated).
    """
    from slepc4py import SLEPc

    eps = SLEPc.EPS().create(K.getComm())
    eps.setOperators(K, M)
    # M vanishes on q and s (condensed): a generalized problem with a singular B
    eps.setProblemType(SLEPc.EPS.ProblemType.GNHEP)
    eps.setDimensions(n)
    eps.setTarget(sigma)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_REAL)
    st = eps.getST()
    st.setType("sinvert")
    st.setShift(sigma)
    ksp = st.getKSP()
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    if rigid:
        eps.setDeflationSpace(rigid)
    eps.setTolerances(1e-10, 500)
    vecs: list[PETSc.Vec] = []
    vr = K.createVecRight()
    try:  # the solver holds a (parallel) factorisation: destroyed whatever happens
        eps.solve()
        nconv = eps.getConverged()
        if nconv == 0:
            raise ConvergenceError("stability_check: SLEPc found no eigenvalue of the tangent")
        vals = []
        for i in range(nconv):
            val = eps.getEigenpair(i, vr)
            vals.append(val.real)
            vecs.append(vr.copy())
    finally:
        eps.destroy()
        vr.destroy()
    order = np.argsort(vals)
    values = np.asarray(vals)[order][:n]
    k = int(order[min(index, len(order) - 1)])
    for i, v in enumerate(vecs):
        if i != k:
            v.destroy()
    return values, vecs[k]
