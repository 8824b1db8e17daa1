"""Incremental stability of the circular inclusion in its matrix against modes ``cos n T``.

The base state is the plane-strain circular inclusion of
:mod:`swellgrow.numerics.cylindrical_inclusion`: a uniform inclusion
(``F = diag(lambda, lambda, lambda_f)`` from the dry state, growth ``Fg = diag(g_p, g_p,
g_z)``, ``mu = mu_0^f``) bonded at its current radius ``a`` to the matrix of
eq:confinefreener, which is stress-free in the swollen configuration and deformed by the
closed-form plane-strain cavity expansion.  Growth is frozen and the inclusion drained (the
chemical potential held), as in the FEM's per-step inertia check.

Everything is written on the current configuration, lengths over ``a``:

* the matrix point at swollen radius ``R`` sits at ``r`` with ``r^2 - 1 = R^2 - A^2``
  (area conservation, ``A = 1/lambda_a``), principal stretches ``(1/l, l, 1)`` with
  ``l = r/R``; its radial stress is the cavity pressure of the annulus outside ``r``,
  ``T_rr = -G_c [ln(l/l_b) + (l_b^-2 - l^-2)/2]`` (eq:confinefreener with ``I2 = I1``),
  and the Cauchy stress is ``G_c B + q_m I`` (``q_m`` its own pressure field);
* the perturbation ``du = U(r) cos(nT) e_r + V(r) sin(nT) e_T``, ``dq = Q(r) cos(nT)``
  with ``grad du``: ``H_rr = U'``, ``H_rT = -(n U + V)/r``, ``H_Tr = V'``,
  ``H_TT = (U + n V)/r`` (cosine and sine families, which the orthotropic tangent never
  couples, so the angular integral is a common factor ``pi`` and is dropped);
* the energy density per current area ``H : a : H + beta (tr H)^2``: ``a_ijkl = F_jJ
  F_lL A_iJkL / J`` the push-forward of the first elasticity tensor ``A = dP/dF`` at fixed
  volumetric stress (complex step of the Law's own stress ``P = Jg Jes T F^-T``,
  eq:cauchy_stress_spec; the matrix's ``P = G_c F + q_m J F^-T``), geometric stiffness of
  the prestress included; ``beta = Jg/(J c)`` with the drained compliance ``c = 1/k -
  mu_q/mu_s`` of the constraint ``F^-T : dF - c dq = 0`` (eq:mu_spec; the matrix: ``c =
  1/K_c``, ``beta = K_c``).

Discretisation: continuous quadratic ``U, V`` on a radial mesh through the inclusion and
the matrix (the interface a node: ``U, V`` continuous, the bond), a discontinuous linear
pressure per cell (so it jumps at the interface), 4-point Gauss in ``r``; traction-free
at the outer radius ``b``; ``U = V = 0`` at the centre (``n >= 2``) or ``V = -U`` there
(``n = 1``: ``u(0)`` a translation).  The pressure is eliminated exactly at each trial
eigenvalue (the large ``beta`` never enters an eigenvalue computation): the coordinates
are a null-space basis of the discrete constraint plus its values.

The margin of mode ``n`` (:func:`margin`) is the smallest eigenvalue of ``K x = lambda M
x`` with ``M = int |du|^2 dA`` (current area): a Rayleigh quotient in ``G/a^2``.  A short
wave has ``lambda ~ n^2``; when the interface is stable the smallest one lives on the
traction-free outer surface (``lambda -> G_c xi_R n^2/b^2``, ``xi_R = 0.9126`` the
incompressible Rayleigh wave), so the interface has its own measure,
:func:`interface_stiffness`: the body's stiffness with the interface displacement held
(a 2x2 Schur complement, the discrete Dirichlet-to-Neumann map), ``~ n Z_min`` below.

The matrices are dense (a few hundred unknowns): on a machine shared by several processes
one BLAS thread is much faster (``swellgrow.models.spherical.one_blas_thread``).

The short-wave limit ``n -> inf`` is the bonded interface of two prestressed half-spaces
(:func:`interface_impedance`): the Stroh solutions ``u = w exp(i k (x + p y))`` of each
homogeneous half-space (``x`` along the hoop, ``y`` radial), decaying away from the
interface, give the traction-displacement maps ``f = k Z u`` of the interface; the bond is
stable against every short wave when ``Z_incl + Z_matrix`` is positive definite, and
a continuum interface instability (Biot type, no length scale) sets in where its smallest
eigenvalue crosses zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.numerics.cylindrical_inclusion import (
    cylindrical_inclusion,
    inclusion_equilibrium,
    matrix_pressure,
    swollen_stretch,
)
from swellgrow.physics.law import Law
from swellgrow.physics.ops import DIAGONAL, TENSOR

__all__ = [
    "CylBase",
    "base_states",
    "interface_impedance",
    "interface_stiffness",
    "margin",
    "default_mesh",
    "radial_mesh",
    "short_wave_margin",
]

_H = 1e-30  # complex step
_GAUSS = np.polynomial.legendre.leggauss(4)


@dataclass(frozen=True)
class CylBase:
    """A frozen state of the inclusion (``G_c > 0``: in its matrix; ``0``: free).

    Attributes
    ----------
    law
        The inclusion's Law (``k = K/G``).
    Gc, Kc
        ``G_c/G`` and ``K_c/G`` of the matrix (``Kc`` finite: nearly incompressible).
    lam_a
        Hoop stretch of the interface from the swollen state (``sqrt(J/J0)``).
    b
        Current outer radius over ``a`` (``nan`` without a matrix).
    lam, lam_f, ln_gp, ln_gz, ln_js, q
        The inclusion: in-plane and out-of-plane stretch from the dry state, growth,
        ``ln Js`` and volumetric stress ``q``.
    t
        Time over ``tau_g``.
    """

    law: Law
    Gc: float
    Kc: float
    lam_a: float
    b: float
    lam: float
    lam_f: float
    ln_gp: float
    ln_gz: float
    ln_js: float
    q: float
    t: float = math.nan

    @property
    def pressure(self) -> float:
        """``P/G``: the matrix's pressure on the inclusion, ``-T_rr`` at ``r = a``."""
        return -float(self.matrix_stress(np.array([1.0]))[0][0]) if self.Gc > 0 else 0.0

    def matrix_stress(self, r: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """``(T_rr, T_TT, l)`` of the matrix at current radii ``r >= 1`` (over ``G``)."""
        r = np.asarray(r, dtype=float)
        A2 = self.lam_a**-2
        R = np.sqrt(r * r - 1.0 + A2)
        lam = r / R
        B = math.sqrt(self.b**2 - 1.0 + A2)
        lb = self.b / B
        Trr = -self.Gc * (np.log(lam / lb) + 0.5 * (lb**-2 - lam**-2))
        return Trr, Trr + self.Gc * (lam * lam - lam**-2), lam


def base_states(
    law: Law,
    Gc_over_G: float,
    times: ArrayLike,
    *,
    B_over_A: float = 50.0,
    Kc_over_Gc: float | None = None,
) -> list[CylBase]:
    """The frozen states of the growing inclusion at ``times`` (from ``t = 0``, over ``tau_g``).

    Grows it with :func:`~swellgrow.numerics.cylindrical_inclusion.cylindrical_inclusion`
    (eq:volgrowthlaw, eq:spec_gr_direc) and re-solves the equilibrium at each time.
    ``Kc_over_Gc`` defaults to the inclusion's ``K/G`` (as the FEM); ``G_c = 0`` gives the
    free inclusion (no matrix).
    """
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or times.size < 1 or np.any(times < 0) or np.any(np.diff(times) <= 0):
        raise ParameterError("times must be a 1D increasing array of times >= 0")
    if not math.isfinite(B_over_A) or B_over_A <= 1:
        raise ParameterError(
            f"B/A must be finite and > 1 here (a free outer surface), got {B_over_A}"
        )
    Kc = (law.k if Kc_over_Gc is None else Kc_over_Gc) * Gc_over_G
    if Gc_over_G > 0 and not (math.isfinite(Kc) and Kc > 0):
        raise ParameterError(f"K_c/G_c must be finite and > 0 (the FEM's is K/G), got {Kc}")
    t_eval = np.concatenate([[0.0], times[times > 0]])
    run = cylindrical_inclusion(law, Gc_over_G, t_eval, B_over_A=B_over_A)
    lam_f = swollen_stretch(law)
    out = []
    for t in times:
        i = int(np.argmin(np.abs(run.t - t)))
        st = inclusion_equilibrium(
            law, lam_f, Gc_over_G, float(run.ln_gp[i]), float(run.ln_gz[i]), B_over_A=B_over_A
        )
        lam_a = st.lam / lam_f
        # current outer radius over a: r^2 - 1 = R^2 - A^2 with R = B, A = 1/lam_a
        b = math.sqrt(1.0 + (B_over_A**2 - 1.0) / lam_a**2) if Gc_over_G > 0 else math.nan
        out.append(
            CylBase(
                law=law,
                Gc=float(Gc_over_G),
                Kc=float(Kc),
                lam_a=lam_a,
                b=b,
                lam=st.lam,
                lam_f=lam_f,
                ln_gp=float(run.ln_gp[i]),
                ln_gz=float(run.ln_gz[i]),
                ln_js=math.log(st.Js),
                q=st.q,
                t=float(t),
            )
        )
        if Gc_over_G > 0:  # the bond carries the traction: T_11 = -P of the closed form
            P = float(matrix_pressure(lam_a, Gc_over_G, B_over_A))
            if not abs(st.pressure - P) <= 1e-8 * max(1.0, P):
                raise ConvergenceError(
                    f"inclusion and matrix pressures differ at t = {t}: {st.pressure} vs {P}",
                    partial=out,
                )
    return out


# --------------------------------------------------------------------------- tangents


def _push_forward(P_of_F, F0: NDArray) -> NDArray:
    """``a_ijkl = F_jJ F_lL (dP_iJ/dF_kL) / J`` at the 3x3 ``F0`` (batched), complex step."""
    E = np.eye(9).reshape(9, 3, 3)
    F = F0[..., None, :, :] + 1j * _H * E
    P = P_of_F(F)
    A = np.moveaxis(P.imag / _H, -3, -1).reshape(*F0.shape[:-2], 3, 3, 3, 3)
    J = np.linalg.det(F0)
    a = np.einsum("...jJ,...lL,...iJkL->...ijkl", F0, F0, A) / J[..., None, None, None, None]
    return a


def _inclusion_tangent(base: CylBase) -> tuple[NDArray, float]:
    """In-plane ``a`` (indices ``r, T``) and ``beta`` of the drained inclusion."""
    law = base.law
    gp, gz = math.exp(base.ln_gp), math.exp(base.ln_gz)
    Fg_inv = np.diag([1 / gp, 1 / gp, 1 / gz])
    jg = gp * gp * gz

    def piola(F):
        Fes = F @ Fg_inv
        Bes = Fes @ np.swapaxes(Fes, -1, -2)
        jes = np.linalg.det(Fes)
        T = law.cauchy(TENSOR, Bes, base.q, jes)
        return (jg * jes)[..., None, None] * T @ np.swapaxes(np.linalg.inv(F), -1, -2)

    F0 = np.diag([base.lam, base.lam, base.lam_f])
    a = _push_forward(piola, F0)[:2, :2, :2, :2].real
    J = base.lam**2 * base.lam_f
    c = 0.0 if law.incompressible else 1.0 / law.k

    def mu(s, qq):
        return law.chemical_potential(DIAGONAL, np.exp(-s), qq)

    mu_s = float(np.imag(mu(base.ln_js + 1j * _H, base.q)) / _H)
    mu_q = float(np.imag(mu(base.ln_js, base.q + 1j * _H)) / _H)
    if mu_s <= 0:
        raise ParameterError("drained stability: d mu / d ln Js <= 0, the swelling is unstable")
    c -= mu_q / mu_s
    return a, jg / (J * c)


def _matrix_tangent(base: CylBase, r: NDArray) -> NDArray:
    """In-plane ``a`` (indices ``r, T``) of the matrix at current radii ``r`` (``J = 1``)."""
    Trr, _, lam = base.matrix_stress(r)
    qm = Trr - base.Gc / lam**2  # T = G_c B + q_m I
    F0 = np.zeros((r.size, 3, 3))
    F0[:, 0, 0], F0[:, 1, 1], F0[:, 2, 2] = 1.0 / lam, lam, 1.0

    def piola(F):
        J = np.linalg.det(F)
        Fit = np.swapaxes(np.linalg.inv(F), -1, -2)
        return base.Gc * F + (qm[:, None] * J)[..., None, None] * Fit

    return _push_forward(piola, F0)[..., :2, :2, :2, :2].real


# --------------------------------------------------------------------------- the radial problem


def radial_mesh(
    n: int, b: float, *, h0: float | None = None, ratio: float = 1.08, stretch: float = 1.0
) -> NDArray:
    """Current-radius nodes ``0 .. b`` graded geometrically away from the interface ``r = 1``.

    The two cells at the interface have the size ``h0 / stretch^2`` (default ``h0 =
    min(0.05, 0.25/n)``); cells grow by ``ratio`` in both directions (at most 0.1 in the
    inclusion).  ``stretch``: the matrix's hoop stretch ``lambda_a`` at the interface, whose
    short waves decay radially over ``a/(n lambda_a^2)`` (the Stroh root ``p ~ i
    lambda_a^2`` of the stretched matrix), so the mesh must be that much finer there.
    Towards the outer surface the cells shrink again to ``h0 b`` (its stretch is about 1).
    ``b = nan``: the inclusion only.
    """
    if h0 is None:
        h0 = min(0.05, 0.25 / max(n, 1))
    h0 = h0 / stretch**2
    if not (h0 > 0 and ratio >= 1):
        raise ParameterError("h0 must be > 0 and ratio >= 1")
    inner = [1.0]
    h = h0
    while inner[-1] - h > 0.5 * h:
        inner.append(inner[-1] - h)
        h = min(h * ratio, 0.1)
    inner.append(0.0)
    nodes = inner[::-1]
    if math.isfinite(b):
        # graded towards the outer surface too (its waves have length b/n there): the
        # smallest eigenvalue of a short wave is that surface's, ~ G_c n^2/b^2
        hb = h0 * stretch**2 * b
        h = h0
        while True:
            step = min(h, hb + (ratio - 1.0) * (b - nodes[-1]))
            if nodes[-1] + 1.5 * step >= b:
                break
            nodes.append(nodes[-1] + step)
            h *= ratio
        nodes.append(b)
    return np.asarray(nodes)


def default_mesh(base: CylBase, n: int, *, refine: float = 1.0) -> NDArray:
    """:func:`radial_mesh` for ``base``: graded by its ``lambda_a``; ``refine`` divides ``h0``."""
    if base.Gc > 0:
        return radial_mesh(
            n,
            base.b,
            h0=min(0.05, 0.25 / n) / refine,
            stretch=base.lam_a,
            ratio=1.0 + 0.08 / refine,
        )
    return radial_mesh(n, math.nan, h0=min(0.05, 0.25 / n) / refine, ratio=1.0 + 0.08 / refine)


def _shape(xi: NDArray) -> tuple[NDArray, NDArray]:
    """P2 Lagrange on ``[-1, 1]`` (nodes -1, 0, 1): values and ``d/dxi``."""
    N = np.array([0.5 * xi * (xi - 1), 1 - xi * xi, 0.5 * xi * (xi + 1)])
    dN = np.array([xi - 0.5, -2 * xi, xi + 0.5])
    return N, dN


def _assemble(base: CylBase, n: int, nodes: NDArray):
    """``K_uu, B, C, M`` of mode ``n``: dofs ``[U_0, V_0, U_1/2, V_1/2, U_1, ...]`` (P2 nodes)."""
    ne = nodes.size - 1
    nd = 2 * (2 * ne + 1)
    xi, wq = _GAUSS
    N, dN = _shape(xi)
    h = np.diff(nodes)
    r = 0.5 * (nodes[:-1] + nodes[1:])[:, None] + 0.5 * h[:, None] * xi[None]  # (ne, 4)
    w = 0.5 * h[:, None] * wq[None] * r  # area element r dr
    inside = 0.5 * (nodes[:-1] + nodes[1:]) < 1.0
    a_in, beta_in = _inclusion_tangent(base)
    a = np.empty((ne, xi.size, 2, 2, 2, 2))
    beta = np.empty((ne, xi.size))
    a[inside] = a_in
    beta[inside] = beta_in
    out = ~inside
    if out.any():
        a[out] = _matrix_tangent(base, r[out].ravel()).reshape(int(out.sum()), xi.size, 2, 2, 2, 2)
        beta[out] = base.Kc
    D = a.reshape(ne, xi.size, 4, 4)  # components rr, rT, Tr, TT
    # G[e, g, comp, local dof]: local dofs U_a, V_a for the three P2 nodes (a = 0, 1, 2)
    G = np.zeros((ne, xi.size, 4, 6))
    dNr = dN[None] * (2.0 / h)[:, None, None]  # (ne, 3, 4)
    for k in range(3):
        iu, iv = 2 * k, 2 * k + 1
        G[:, :, 0, iu] = dNr[:, k]  # U'
        G[:, :, 1, iu] = -n * N[k] / r  # -(n U + V)/r
        G[:, :, 1, iv] = -N[k] / r
        G[:, :, 2, iv] = dNr[:, k]  # V'
        G[:, :, 3, iu] = N[k] / r  # (U + n V)/r
        G[:, :, 3, iv] = n * N[k] / r
    k_loc = np.einsum("eg,egIa,egIJ,egJb->eab", w, G, D, G)
    div = G[:, :, 0] + G[:, :, 3]  # (ne, 4, 6)
    phi = np.array([np.ones_like(xi), xi])  # discontinuous linear pressure
    b_loc = np.einsum("eg,mg,ega->ema", w, phi, div)
    c_loc = np.einsum("eg,mg,ng->emn", w / beta, phi, phi)
    m_loc = np.einsum("eg,ag,bg->eab", w, N, N)
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    B = np.zeros((2 * ne, nd))
    C = np.zeros((2 * ne, 2 * ne))
    for e in range(ne):
        dofs = 4 * e + np.arange(6)
        K[np.ix_(dofs, dofs)] += k_loc[e]
        B[2 * e : 2 * e + 2, dofs] += b_loc[e]
        C[2 * e : 2 * e + 2, 2 * e : 2 * e + 2] = c_loc[e]
        for comp in range(2):
            dd = dofs[comp::2]
            M[np.ix_(dd, dd)] += m_loc[e]
    return K, B, C, M


def _centre(n: int, nd: int) -> NDArray:
    """``Z``: free dofs to all, ``U_0 = V_0 = 0`` (``n >= 2``) or ``V_0 = -U_0`` (``n = 1``)."""
    if n >= 2:
        return np.eye(nd)[:, 2:]
    Z = np.eye(nd)[:, [0, *range(2, nd)]]
    Z[1, 0] = -1.0
    return Z


def margin(
    base: CylBase,
    n: int,
    nodes: NDArray | None = None,
    *,
    tol: float = 1e-10,
    max_iter: int = 60,
    return_mode: bool = False,
):
    """Smallest eigenvalue ``lambda`` (``G/a^2``) of mode ``n`` on the radial mesh ``nodes``.

    ``u = Z (Y z + R p)`` with ``Y`` a null-space basis of the discrete constraint ``B`` and
    ``B R = I``; the pressure part ``p^T C^-1 p`` is added exactly and ``p`` eliminated by a
    Schur complement at each trial ``lambda``, whose smallest eigenvalue is driven to zero
    by Newton's method (derivative ``-y^T M y``).  ``return_mode``: also ``(r, U, V)`` at
    the P2 nodes.

    Raises
    ------
    ParameterError
        For ``n < 1``.
    ConvergenceError
        When Newton's method does not converge.
    """
    if not isinstance(n, int | np.integer) or n < 1:
        raise ParameterError(f"mode number must be an integer >= 1, got {n!r}")
    if nodes is None:
        nodes = default_mesh(base, int(n))
    K, B, C, M = _assemble(base, int(n), np.asarray(nodes, dtype=float))
    Zc = _centre(int(n), K.shape[0])
    K, B, M = Zc.T @ K @ Zc, B @ Zc, Zc.T @ M @ Zc
    # null space of B and a right inverse from a QR of B^T (rows scaled to unit norm, which
    # rescales p and C alike): B Y = 0, B R = I, Y orthonormal
    d = 1.0 / np.linalg.norm(B, axis=1)
    Bs = d[:, None] * B
    Q, Rq = sla.qr(Bs.T, mode="full")
    rank = Bs.shape[0]
    if not np.abs(np.diag(Rq)).min() > 1e-12 * np.abs(np.diag(Rq)).max():
        raise ConvergenceError("margin: the discrete constraint is rank deficient", partial=None)
    Y = Q[:, rank:]
    R = Q[:, :rank] @ sla.solve_triangular(Rq[:rank], np.eye(rank), trans="T")
    Cinv = np.linalg.inv(d[:, None] * C * d[None, :])
    T = np.hstack([Y, R])
    Kt, Mt = T.T @ K @ T, T.T @ M @ T
    Kt, Mt = 0.5 * (Kt + Kt.T), 0.5 * (Mt + Mt.T)
    nf = Y.shape[1]
    lam = float(sla.eigh(Kt[:nf, :nf], Mt[:nf, :nf], eigvals_only=True, subset_by_index=[0, 0])[0])
    scale = max(abs(lam), 1.0)
    for _ in range(max_iter):
        A = Kt - lam * Mt
        A[nf:, nf:] += Cinv
        X = np.linalg.solve(A[nf:, nf:], A[nf:, :nf])
        S = A[:nf, :nf] - A[:nf, nf:] @ X
        mu, vec = sla.eigh(0.5 * (S + S.T), subset_by_index=[0, 0])
        y = np.concatenate([vec[:, 0], -X @ vec[:, 0]])
        step = float(mu[0]) / float(y @ Mt @ y)
        lam += step
        if abs(step) <= tol * scale:
            if not return_mode:
                return lam
            u = Zc @ T @ y
            rr = np.empty(2 * nodes.size - 1)
            rr[0::2], rr[1::2] = nodes, 0.5 * (nodes[:-1] + nodes[1:])
            U, V = u[0::2], u[1::2]
            s = 1.0 / math.sqrt(float(y @ Mt @ y))
            return lam, rr, s * U, s * V
    raise ConvergenceError(f"margin of mode {n}: Newton's method did not converge", partial=lam)


def interface_stiffness(base: CylBase, n: int, nodes: NDArray | None = None) -> float:
    """Smallest eigenvalue of the interface's stiffness of mode ``n`` (``G``, per ``a``).

    The energy of the whole body minimised with the interface displacement ``(U(1), V(1))``
    held (the discrete Dirichlet-to-Neumann map: a 2x2 Schur complement of the stiffness,
    the pressure condensed): its smallest eigenvalue over ``n`` tends to
    :func:`short_wave_margin` as ``n -> inf``.  Unlike :func:`margin` it is not dominated
    by modes far from the interface (the outer surface, whose ``lambda/n^2 ~ G_c/b^2``).
    """
    if not isinstance(n, int | np.integer) or n < 1:
        raise ParameterError(f"mode number must be an integer >= 1, got {n!r}")
    if nodes is None:
        nodes = default_mesh(base, int(n))
    nodes = np.asarray(nodes, dtype=float)
    i1 = int(np.argmin(np.abs(nodes - 1.0)))
    if abs(nodes[i1] - 1.0) > 1e-12:
        raise ParameterError("the radial mesh must have a node at the interface r = 1")
    K, B, C, _ = _assemble(base, int(n), nodes)
    K = K + B.T @ np.linalg.solve(C, B)
    nd = K.shape[0]
    g = [4 * i1, 4 * i1 + 1]
    drop = [0, 1] if n >= 2 else [1]
    if n == 1:  # V_0 = -U_0: fold the centre's V into U
        K[:, 0] -= K[:, 1]
        K[0, :] -= K[1, :]
    rest = np.setdiff1d(np.arange(nd), np.concatenate([g, drop]))
    S = K[np.ix_(g, g)] - K[np.ix_(g, rest)] @ np.linalg.solve(
        K[np.ix_(rest, rest)], K[np.ix_(rest, g)]
    )
    return float(np.linalg.eigvalsh(0.5 * (S + S.T))[0])


# --------------------------------------------------------------------------- the short-wave limit


def _half_space(a: NDArray, beta: float, side: int) -> NDArray:
    """``Z`` of one homogeneous half-space: the force on it per interface displacement, over ``k``.

    ``a`` in the interface frame (index 0 along the interface ``x``, 1 normal ``y``);
    ``side = +1``: the half-space ``y > 0``, ``-1``: ``y < 0``.  Stroh: ``u = w e^{ik(x +
    p y)}``, pressure ``Pi = i k Pt e^{...}`` (``Pi = beta tr H``), ``[Q + p(R + R^T) + p^2 T]
    w + n Pt = 0``, ``n . w - Pt/beta = 0`` with ``n = (1, p)``, ``Q_ik = a_i0k0``, ``R_ik =
    a_i0k1``, ``T_ik = a_i1k1``; traction on ``y = const``: ``i k [(R^T + p T) w + Pt e_y]``.
    """
    Q, Rm, T = a[:, 0, :, 0], a[:, 0, :, 1], a[:, 1, :, 1]
    eps = 0.0 if math.isinf(beta) else 1.0 / beta
    L0 = np.zeros((3, 3))
    L1 = np.zeros((3, 3))
    L2 = np.zeros((3, 3))
    L0[:2, :2], L0[0, 2], L0[2, 0], L0[2, 2] = Q, 1.0, 1.0, -eps
    L1[:2, :2], L1[1, 2], L1[2, 1] = Rm + Rm.T, 1.0, 1.0
    L2[:2, :2] = T
    Zero, Id = np.zeros((3, 3)), np.eye(3)
    Aa = np.block([[Zero, Id], [-L0, -L1]])
    Bb = np.block([[Id, Zero], [Zero, L2]])
    p, vecs = sla.eig(Aa, Bb)
    ok = np.isfinite(p) & (np.abs(p) < 1e8)
    p, vecs = p[ok], vecs[:, ok]
    if np.any(np.abs(p.imag) < 1e-9 * np.abs(p)):
        raise ConvergenceError("half-space: a real Stroh root (loss of ellipticity)", partial=p)
    pick = side * p.imag > 0
    if pick.sum() != 2:
        raise ConvergenceError(f"half-space: {pick.sum()} decaying roots, expected 2", partial=p)
    W = vecs[:2, pick]
    S = np.array(
        [
            (Rm.T + pj * T) @ vecs[:2, j] + vecs[2, j] * np.array([0.0, 1.0])
            for j, pj in zip(np.flatnonzero(pick), p[pick], strict=True)
        ]
    ).T
    # traction on the face with normal e_y is i k S c; the force on the half-space is that
    # with the outward normal: -e_y for y > 0, +e_y for y < 0
    return -side * 1j * S @ np.linalg.inv(W)


def interface_impedance(base: CylBase) -> NDArray:
    """``Z`` (2x2 Hermitian, over ``G``) of the interface's short waves (``n -> inf``).

    The force needed to impose the interface displacement ``u exp(i k x)`` is ``k Z u``
    (``x`` along the hoop, components ``(hoop, radial)``): the inclusion (``y < 0``, its
    uniform state) plus the matrix (``y > 0``, the prestress at ``r = a+``).  Without a
    matrix (``G_c = 0``) the free surface of the inclusion.  The Hermitian part is
    returned; its smallest eigenvalue is :func:`short_wave_margin`.
    """
    perm = [1, 0]  # (r, T) -> (x = T, y = r)

    def frame(a):
        return a[np.ix_(perm, perm, perm, perm)]

    a_in, beta_in = _inclusion_tangent(base)
    Z = _half_space(frame(a_in), beta_in, -1)
    if base.Gc > 0:
        a_m = _matrix_tangent(base, np.array([1.0]))[0]
        Z = Z + _half_space(frame(a_m), base.Kc, +1)
    skew = np.abs(Z - Z.conj().T).max()
    if not skew <= 1e-6 * np.abs(Z).max():  # a stable Stroh impedance is Hermitian
        raise ConvergenceError(f"interface impedance not Hermitian ({skew:.2e})", partial=Z)
    return 0.5 * (Z + Z.conj().T)


def short_wave_margin(base: CylBase) -> float:
    """Smallest eigenvalue of :func:`interface_impedance` (``G``): ``< 0`` is unstable."""
    return float(np.linalg.eigvalsh(interface_impedance(base))[0])
