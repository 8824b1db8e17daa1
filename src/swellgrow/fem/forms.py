"""The weak form of the swelling-growth theory, built from the one law in UFL (section 3).

Unknowns (one mixed function ``w``), all dimensionless on the dry reference body:

* ``u``: displacement over ``R0`` (P2, or Q2 on quadrilaterals);
* ``q = K ln(Je)/G``: the volumetric stress (P1: a Taylor-Hood pair with ``u``), so
  that ``K/G`` up to ``inf`` is well conditioned (appendix B);
* ``s = ln Js``: the swelling (P1);
* ``m = (mu - mu_0^f)/G``: the chemical potential over ``G`` (P1), i.e.
  ``mu_bar / g``, of order one where ``mu_bar = (mu - mu_0^f)/mu*`` is of order ``g``;
* ``G``: the components of the growth tensor ``F^g`` (P1; see
  :class:`~swellgrow.fem.kinematics.Kinematics`).

Equations (each tested with its own field's test function):

* equilibrium ``Div S = 0`` with ``S/G = J T F^-T`` (eq:linmombal, eq:Piola_dimless),
  ``T`` from :meth:`Law.cauchy <swellgrow.physics.law.Law.cauchy>` on ``Bes``, and
  the follower pressure ``P_b/G`` on the surface (eq:traction_Bc: ``S N = -P J F^-T N``)
  and, optionally, a surface tension ``gamma`` (over ``G R0``): the variation of the
  energy ``gamma int da`` of the current surface, ``da = J |F^-T N| dA``, by
  ``ufl.derivative`` (:func:`surface_energy`);
* the volume constraint ``ln J - ln Jg - s - q/k = 0`` (eq:Fdecomp, ``Je = exp(q/k)``);
* the chemical potential ``g m = mu_bar(phi, q)`` (eq:mu_spec, eq:mu_dimless);
* the mass balance, transient ``eps (Jg dJs/dt + Js dJg/dt) = Div(M grad mu_bar)``
  (eq:summ_massbal, eq:reacdiff_dimlss; appendix A for ``alpha != 1``) or equilibrated
  ``eps (Js - 1 + alpha) Jg Gamma = Div(M grad mu_bar)`` (eq:reac_diff_eqbtd), with
  ``M = h(Js) J C^-1`` (eq:mobilityspec), ``eps = tau_d/tau_g`` and time over ``tau_g``;
* growth ``dF^g/dt = L^g F^g`` with ``L^g = Gamma/3 I + dev(L^g)`` (eq:volgrowthlaw,
  eq:gammabar_dimlss, eq:spec_gr_direc, eq:devLg_dimlss).

A confining medium (:class:`Medium`, optional) occupies other cells of the mesh,
bonded to the body: the non-growing, non-swelling confinement of eq:confinefreener,
stress-free in the body's free-swollen configuration, with its own volumetric stress
``p`` (a sixth field, P1, :func:`medium_residual`) so that the pressure may jump across
the interface as it does in the swollen stress-free state.

Every constitutive quantity is a call of :class:`~swellgrow.physics.law.Law` on the UFL
namespace :func:`swellgrow.physics.ops.ufl_ops`; nothing here restates the law.  The
Jacobian is the exact ``ufl.derivative`` of the residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import ufl

from swellgrow.errors import ParameterError
from swellgrow.fem.kinematics import Kinematics
from swellgrow.physics.confinement import confinement_energy
from swellgrow.physics.law import Law
from swellgrow.physics.ops import ufl_ops

__all__ = [
    "FIELDS",
    "MEDIUM_FIELD",
    "SURFACE_QUADRATURE_DEGREE",
    "Constitutive",
    "Medium",
    "constitutive",
    "field_index",
    "lumped_measure",
    "medium_residual",
    "residual",
    "surface_energy",
    "volume_stabilization_energy",
]

#: The sub-fields of the mixed unknown, in order.
FIELDS = ("u", "q", "s", "m", "G")
#: The confining medium's pressure: the sub-field after :data:`FIELDS` where a medium
#: is meshed.
MEDIUM_FIELD = "p"

#: Quadrature degree of the surface energy's facet integral: fixed, so that the residual
#: and its Jacobian integrate the same (non-polynomial) integrand on the same points and
#: the Jacobian is the exact derivative of the discrete residual (UFL's estimate differs
#: between a form and its derivative).
SURFACE_QUADRATURE_DEGREE = 8


def field_index(name: str) -> int:
    """The index of the sub-space ``name`` (one of :data:`FIELDS` or :data:`MEDIUM_FIELD`)."""
    if name == MEDIUM_FIELD:
        return len(FIELDS)
    if name not in FIELDS:
        raise ValueError(f"no sub-field {name!r}; the fields are {FIELDS + (MEDIUM_FIELD,)}")
    return FIELDS.index(name)


@dataclass(frozen=True)
class Medium:
    """A confining material bonded to the body (the cells named ``"medium"``).

    The paper's confinement (eq:confinefreener): shear modulus ``G_c`` and stiffening
    ``n`` (0: neo-Hookean), non-growing and impermeable.  It is nearly incompressible
    with the body's ratio, ``K_c/G_c = K/G`` (exactly incompressible for ``K = inf``),
    and stress-free in the body's free-swollen configuration ``x = lambda_f X``: under
    fast diffusion the state at ``t = 0`` is stress-free everywhere.

    Parameters
    ----------
    Gc_over_G
        ``G_c/G``, finite and > 0.
    n
        The stiffening parameter, in ``[0, 1]``.
    """

    Gc_over_G: float
    n: float = 0.0

    def __post_init__(self) -> None:
        g = self.Gc_over_G
        if (
            isinstance(g, bool)
            or not isinstance(g, int | float)
            or not (math.isfinite(g) and g > 0)
        ):
            raise ParameterError(f"medium: Gc_over_G must be a finite number > 0, got {g!r}")
        n = self.n
        if isinstance(n, bool) or not isinstance(n, int | float) or not 0.0 <= n <= 1.0:
            raise ParameterError(f"medium: the stiffening n must be in [0, 1], got {n!r}")


def medium_residual(medium: Medium, kin: Kinematics, w, tests, *, stretch: float, k: float, dx):
    """The medium's residual: the variation of its energy on the dry reference (eq:confinefreener).

    With ``F_c = F / lambda_f`` (``lambda_f = stretch``, the free-swelling stretch),
    ``J_c = det F_c`` and ``Bbar = J_c^(-2/3) F_c F_c^T``, the mixed energy per unit
    dry volume over ``G`` is ``lambda_f^3 ((G_c/G) psi_R(Bbar)/G_c + p ln J_c - p^2/(2 k_c))``
    with ``k_c = (G_c/G)(K/G)`` (``p``: the medium's ``K_c ln J_c / G``); its
    derivative is symmetric, so the stability check's tangent needs no weights here.
    """
    parts = ufl.split(w)
    u, p = parts[field_index("u")], parts[field_index(MEDIUM_FIELD)]
    Fc = kin.deformation_gradient(u) / stretch
    Jc = ufl.det(Fc)
    B = Jc ** (-2.0 / 3.0) * Fc * Fc.T
    i1 = ufl.tr(B)
    i2 = 0.5 * (i1 * i1 - ufl.tr(B * B))
    energy = medium.Gc_over_G * confinement_energy(i1, i2, medium.n) + p * ufl.ln(Jc)
    if not math.isinf(k):
        energy = energy - p * p / (2.0 * medium.Gc_over_G * k)
    return ufl.derivative(stretch**3 * energy * kin.weight * dx, w, tests)


def surface_energy(kin: Kinematics, w, gamma: float, ds_surface):
    """``gamma int da`` over the free surface, ``da = J |F^-T N| dA`` (Nanson's formula).

    ``gamma`` is the energy per unit current area over ``G R0``; the reference area
    element carries the kinematics' weight (the axisymmetric ``R``).  Its variation is the
    Laplace pressure's traction, its second variation the surface stiffness (exact, by
    ``ufl.derivative`` of this form, on :data:`SURFACE_QUADRATURE_DEGREE` points).
    """
    u = ufl.split(w)[0]
    F = kin.deformation_gradient(u)
    N = kin.vector3(ufl.FacetNormal(w.function_space.mesh))
    area = ufl.det(F) * ufl.sqrt(ufl.dot(ufl.inv(F).T * N, ufl.inv(F).T * N))
    return gamma * area * kin.weight * ds_surface(degree=SURFACE_QUADRATURE_DEGREE)


@dataclass
class Constitutive:
    """The UFL expressions of a state (see :func:`constitutive`)."""

    F: Any
    J: Any
    Fg: Any
    Jg: Any
    Js: Any
    Je: Any
    phi: Any
    T: Any  # Cauchy stress / G
    S: Any  # first Piola stress / G
    mu_bar: Any  # (mu - mu_0^f)/mu*
    fg: Any  # f_g / mu*
    gamma: Any  # Gamma tau_g
    Lg: Any  # L^g tau_g
    Ces: Any
    Fes: Any


def constitutive(law: Law, kin: Kinematics, u, q, s, G) -> Constitutive:
    """Every constitutive quantity of a state, from :class:`Law` on UFL tensors.

    ``Fes = F Fg^-1`` (``F = Fe Fs Fg``, eq:Fdecomp), ``Ces = Fes^T Fes``,
    ``Bes = Fes Fes^T``, ``Jes = J/Jg``, ``phi = 1/Js`` (eq:solidvolfrac).
    """
    ops = ufl_ops()
    F = kin.deformation_gradient(u)
    J = ufl.det(F)
    Fg = kin.tensor(G)
    Jg = ufl.det(Fg)
    Fes = F * ufl.inv(Fg)
    Ces = Fes.T * Fes
    Bes = Fes * Fes.T
    ln_jes = ufl.ln(J) - ufl.ln(Jg)
    Js = ufl.exp(s)
    phi = ufl.exp(-s)
    je = ufl.exp(ln_jes - s)
    T = law.cauchy(ops, Bes, q, J / Jg)
    S = J * T * ufl.inv(F).T
    mu_bar = law.chemical_potential(ops, phi, q)
    fg = law.driving_stress(ops, Ces, ln_jes, phi, q, mu_bar)
    gamma = law.growth_rate(ops, fg)
    Lg = gamma / 3.0 * ufl.Identity(3) + law.deviatoric_growth_rate(ops, Ces)
    return Constitutive(F, J, Fg, Jg, Js, je, phi, T, S, mu_bar, fg, gamma, Lg, Ces, Fes)


def lumped_measure(dx):
    """``dx`` with the vertex rule: a mass matrix of Q1/P1 functions becomes diagonal.

    The rule evaluates the integrand at the cell's vertices, each with an equal share
    of the cell's (reference) volume; the weight that multiplies the integrand must be
    nonzero at every node (the axisymmetric ``r`` vanishes on the axis: the caller
    passes the weight's cell mean instead).
    """
    return dx(scheme="vertex", degree=1)


def volume_stabilization_energy(c: Constitutive, constraint, beta: float, k: float):
    """``beta/2 Jg c^2`` (a density): the volume constraint ``c = 0``'s augmented Lagrangian.

    ``c`` vanishes pointwise in the continuum, so the term changes no exact solution;
    in the discrete problem it penalises the part of ``c`` that the pressure space does
    not see (the divergence modes orthogonal to it), which a hydrostatic tension can
    otherwise make spuriously soft.  Its variation in ``q`` scales the constraint's
    row by ``1 - beta/k``, so ``beta`` is capped at ``k/2``.
    """
    beta = min(float(beta), 0.5 * k)
    return 0.5 * beta * c.Jg * constraint**2


def residual(
    law: Law,
    kin: Kinematics,
    w,
    tests,
    *,
    G_dot,
    s_dot,
    eps_over_g,
    transient: bool,
    pressure,
    ds_surface,
    dx,
    static: bool = False,
    G_fixed=None,
    m_fixed=None,
    walls=(),
    ds_walls=None,
    wall_penalty=None,
    wall_smoothing=0.0,
    wall_rounding=0.0,
    surface_tension=0.0,
    wall_multipliers=None,
    lumped_weight=None,
    volume_stabilization=0.0,
):
    """The residual form of the coupled problem (see the module docstring).

    Parameters
    ----------
    w
        The mixed unknown (``u, q, s, m, G`` by ``ufl.split``; a medium's ``p`` after
        them is not used here).
    tests
        The mixed test function.
    G_dot, s_dot
        UFL expressions of the time derivatives of ``G`` and ``s`` (the BDF formula of
        the stepper); unused when ``static``.
    eps_over_g
        ``(tau_d/tau_g)/(G/mu*)``, a ``Constant`` (the consumption is ramped through it
        while the initial state is found).
    pressure
        ``P_b/G`` on the surface, a ``Constant``.
    static
        The consistent state at fixed growth: ``G = G_fixed`` replaces the growth law,
        and for transient diffusion ``m = m_fixed`` replaces the mass balance (the
        initial condition eq:initialconds).
    walls, ds_walls, wall_penalty, wall_smoothing
        Rigid frictionless walls ``(point, normal)`` acting on ``ds_walls`` by a penalty
        ``wall_penalty`` (units of ``G/R0`` per ``R0``): the nominal traction is
        ``k r_delta(d) n`` per reference area, ``d = -g`` the penetration
        (:func:`swellgrow.fem.contact.wall_push`).  ``wall_smoothing`` is the width
        ``delta`` (units of ``R0``) of its C1 quadratic blend at ``d = 0``; ``0`` is the
        plain penalty ``k max(d, 0)``.  Either way the traction is exactly zero out of
        contact.  The wall integral has its own fixed quadrature degree
        (:data:`swellgrow.fem.contact.WALL_QUADRATURE_DEGREE`), the same in the residual
        and in its Jacobian.
    wall_rounding
        ``rho > 0``: the walls are one box whose edges and corners are rounded to the
        radius ``rho`` (units of ``R0``; :func:`swellgrow.fem.contact.rounded_gap`), the
        traction ``k r_delta(-g) grad g`` of its gap ``g``; ``0``: each wall on its own.
    wall_multipliers
        ``None``, or one multiplier ``lambda`` (a UFL scalar, units of ``G``) per obstacle
        (the rounded box, else each wall): the augmented Lagrangian's traction
        ``k r_delta(lambda/k - g)`` (:mod:`swellgrow.fem.augmented`).
    dx
        The body's cells (all cells, or those of ``"body"`` next to a medium).
    surface_tension
        ``gamma/(G R0)`` on ``ds_surface`` (:func:`surface_energy`); ``0`` adds no term.
    lumped_weight
        ``None``: every term with ``dx`` and the weight ``kin.weight``.  A UFL scalar
        (the weight constant in each cell, see :func:`lumped_measure`): the chemical
        potential's relation and the mass balance's rate (the consumption, and the
        swelling's rate when transient) are lumped at the nodes, integrated by the
        vertex rule with that weight; the flux keeps ``dx``.
    volume_stabilization
        ``beta`` (units of ``G``): adds the variation of ``beta/2 int Jg c^2`` of the
        volume constraint's residual ``c`` (:func:`volume_stabilization_energy`);
        ``0`` adds no term.
    """
    u, q, s, m, G = ufl.split(w)[: len(FIELDS)]
    v, dq, ds_, dm, dG = ufl.split(tests)[: len(FIELDS)]
    c = constitutive(law, kin, u, q, s, G)
    wt = kin.weight
    k = law.k

    # equilibrium with the follower pressure (current area vector J F^-T N)
    N = kin.vector3(ufl.FacetNormal(w.function_space.mesh))
    v3 = kin.vector3(v)
    res = ufl.inner(c.S, kin.grad_vector(v)) * wt * dx
    res += pressure * ufl.dot(c.J * ufl.inv(c.F).T * N, v3) * wt * ds_surface
    if surface_tension:
        res += ufl.derivative(surface_energy(kin, w, surface_tension, ds_surface), w, tests)
    if walls:
        contact = (walls, ds_walls, wall_penalty, wall_smoothing, wall_rounding, wall_multipliers)
        res = _with_wall_traction(res, kin, w, u, v3, *contact)

    # volume constraint
    constraint = ufl.ln(c.J) - ufl.ln(c.Jg) - s
    if not math.isinf(k):
        constraint = constraint - q / k
    res += constraint * dq * wt * dx
    if volume_stabilization:
        res += ufl.derivative(
            volume_stabilization_energy(c, constraint, volume_stabilization, k) * wt * dx,
            w,
            tests,
        )

    # chemical potential, over G: lumped, the relation holds at each node
    if lumped_weight is None:
        dx_nodal, wt_nodal = dx, wt
    else:
        dx_nodal, wt_nodal = lumped_measure(dx), lumped_weight
    res += (m - c.mu_bar / law.g) * ds_ * wt_nodal * dx_nodal

    # mass balance, divided by g (mu_bar = g m)
    h = law.mobility_factor(c.Js)
    C_inv = ufl.inv(c.F.T * c.F)
    flux = h * c.J * ufl.dot(C_inv, kin.grad_scalar(m))
    if static and transient:
        res += (m - m_fixed) * dm * wt * dx
    else:
        if transient:
            ln_jg_dot = ufl.tr(kin.tensor(G_dot) * ufl.inv(c.Fg))
            rate = c.Jg * c.Js * (ln_jg_dot + s_dot) + (law.alpha - 1.0) * c.Jg * ln_jg_dot
        else:
            rate = (c.Js - 1.0 + law.alpha) * c.Jg * c.gamma
        if lumped_weight is None:
            res += (eps_over_g * rate * dm + ufl.dot(flux, kin.grad_scalar(dm))) * wt * dx
        else:
            res += eps_over_g * rate * dm * wt_nodal * dx_nodal
            res += ufl.dot(flux, kin.grad_scalar(dm)) * wt * dx

    # growth
    if static:
        res += ufl.dot(G - G_fixed, dG) * wt * dx
    else:
        res += ufl.dot(G_dot - kin.components_of(c.Lg * c.Fg), dG) * wt * dx
    return res


def _with_wall_traction(
    res,
    kin,
    w,
    u,
    v3,
    walls,
    ds_walls,
    wall_penalty,
    wall_smoothing,
    wall_rounding,
    wall_multipliers,
):
    """``res`` less the walls' contact traction's virtual work (:func:`residual`'s ``walls``)."""
    x3 = kin.vector3(ufl.SpatialCoordinate(w.function_space.mesh)) + kin.vector3(u)
    # one law, shared with the post-processing
    from swellgrow.fem.contact import WALL_QUADRATURE_DEGREE, rounded_gap, shifted_gap, wall_push

    # a fixed degree: an estimated one differs between this residual and its Jacobian
    # (30 and 42 for the surface integral on the P2 octant), so each saw its own contact
    # set inside the facets and Newton converged only linearly after contact (measured)
    ds_walls = ds_walls(degree=WALL_QUADRATURE_DEGREE)

    # (gap, its gradient) of each obstacle: the rounded box is one, else every wall
    if wall_rounding > 0.0:
        obstacles = [rounded_gap(x3, walls, wall_rounding)]
    else:
        normals = [ufl.as_vector(normal) for _, normal in walls]
        obstacles = [
            (ufl.dot(x3 - ufl.as_vector(point), n), n)
            for (point, _), n in zip(walls, normals, strict=True)
        ]
    shifts = wall_multipliers or [None] * len(obstacles)
    for (gap, n), lam in zip(obstacles, shifts, strict=True):
        if lam is not None:
            gap = shifted_gap(gap, lam, wall_penalty)
        push = wall_push(gap, wall_smoothing)
        res -= wall_penalty * push * ufl.dot(n, v3) * kin.weight * ds_walls
    return res
