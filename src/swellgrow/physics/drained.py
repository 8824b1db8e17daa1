r"""Drained incremental response of the free-swollen law, and film-on-substrate wrinkling.

The film study of the finite-element studies of growth under confinement
(docs/fem_studies.md): a growing film bonded to a soft, non-growing substrate (the
confining-medium material, eq:confinefreener) wrinkles when its growth compresses it
enough.  The classical film-substrate results need the plane-strain moduli of both
materials; for the film they are those of the law (:class:`swellgrow.physics.law.Law`)
linearised about its free-swollen state at fixed chemical potential (infinitely fast
diffusion: the bath holds ``mu``), the *drained* response.

Derivation (stresses over ``G``, chemical potential over ``mu*``)
-----------------------------------------------------------------
Frozen growth, ``Fg = I``: ``F = Fe Fs`` with ``Fs = Js^(1/3) I`` (eq:Fdecomp), so the
elastic-swelling tensors are ``Bes = F F^T = B``, ``Jes = J = det F`` and
``Je = J/Js``, ``phi = 1/Js`` (eq:solidvolfrac).  For the neo-Hookean solid

    (D1)  T = (B - I + q I)/J                      (eq:cauchy_stress_spec)
    (D2)  q = k ln(J/Js)          (k = K/G; for k = inf: J = Js and q = 1 - P/G)
    (D3)  mu = mu_mix(phi) - g q phi = mu_0        (eq:mu_spec, g = G/mu*)

with ``mu_mix = ln(1 - phi) + phi + chi phi^2`` (eq:dpsigmixdJs).  The free-swollen
state (:func:`swellgrow.physics.law.free_swelling_logit`, eq:free_phi) is
``F = lambda_f I``, ``J_f = lambda_f^3``, ``T = 0``, so ``q_f = 1 - lambda_f^2``, and
(D3) holds with ``mu_0 = 0`` (the bath).

Perturb it, ``F = (I + H) lambda_f`` with a small ``H``, ``e = sym H`` the strain
relative to the swollen state: ``B = lambda_f^2 (I + 2 e)``, ``J = J_f (1 + tr e)``.
Since ``T_f = 0`` the change of ``1/J`` does not contribute, and (D1) gives

    (D4)  dT = (2 lambda_f^2 e + dq I)/J_f.

At fixed ``mu``, (D3) gives ``(mu_mix'(phi_f) - g q_f) dphi = g phi_f dq``; with
``dphi = -phi_f d ln Js``,

    (D5)  d ln Js = S dq,   S = -g / A,   A = mu_mix'(phi_f) - g q_f,
          mu_mix'(phi) = -phi/(1 - phi) + 2 chi phi,

``S > 0`` the drained swelling compliance (``A < 0`` at a stable swollen state).
(D2) gives ``dq = k (tr e - d ln Js)``, hence

    (D6)  dq = tr e / (1/k + S)       (k = inf: dq = tr e / S, from J = Js).

(D4) with (D6) is isotropic linear elasticity, ``dT = 2 G_d e + (K_d - 2 G_d/3) tr e I``:

    (D7)  G_d / G = lambda_f^2 / J_f = 1 / lambda_f,
    (D8)  K_d / G = (2 lambda_f^2 / 3 + 1/(1/k + S)) / J_f,

moduli per unit swollen (current) volume, the swollen state being the reference of
the strain ``e``.  From them ``E_d = 9 K_d G_d/(3 K_d + G_d)``,
``nu_d = (3 K_d - 2 G_d)/(2 (3 K_d + G_d))``, the plane-strain modulus

    (D9)  Ebar = E/(1 - nu^2) = 4 G (3 K + G)/(3 K + 4 G)

(finite for ``K = inf``: ``4 G``) and the equibiaxial modulus
``M = E/(1 - nu) = 18 K G/(3 K + 4 G) = (1 + nu) Ebar``.

Limits (tested): ``G/mu* -> 0`` in a good solvent (``chi < 1/2``) swells the network
without bound, ``phi_f ~ (g/(1/2 - chi))^(3/5)``, ``S -> 1/lambda_f^2``, so
``K_d -> 5/3 G_d`` and ``nu_d -> 1/4``: the drained bulk modulus (the osmotic one)
falls with ``G`` (``G_d = G/lambda_f``); at the theta point ``chi = 1/2``,
``K_d -> 8/3 G_d`` and ``nu_d -> 1/3``; in a poor solvent (``chi > 1/2``) ``phi_f``
stays finite, ``S = O(g)`` and ``K_d/G = O(mu*/G) -> inf``: drained-incompressible,
``nu_d -> 1/2``.  The substrate (eq:confinefreener, incompressible, shear modulus
``G_c`` in its stress-free state) has ``Ebar_s = 4 G_c``.

Wrinkling (Allen; Chen and Hutchinson), plane strain, a film of thickness ``h`` under
the in-plane compressive strain ``eps`` on a deep substrate:

    (W1)  eps_c = 1/4 (3 Ebar_s/Ebar_f)^(2/3),
    (W2)  ell = 2 pi h (Ebar_f/(3 Ebar_s))^(1/3).

The wave is uniform along ``z``, so only the membrane force along ``x`` matters:
onset at the stress ``sigma_c = Ebar_f eps_c``.

The growing film of the FEM study is compressed equibiaxially, not uniaxially: its
in-plane stretches stay at ``lambda_f`` (``x``: bonded to the stress-free substrate,
held by the side walls; ``z``: plane strain with ``F_33 = lambda_f``), while it grows
nearly isotropically, ``Fg ~ Jg^(1/3) I`` (the deviatoric growth rate eq:devLg_dimlss
is ``g/(3 f*) dev(Mes/G)``, ``O(G/mu*)``).  Its stress-free grown state is
``lambda_f Jg^(1/3) I``, so relative to it the film is compressed in ``x`` and ``z`` by

    (W3)  e = 1 - Jg^(-1/3)        (engineering strain of the stress-free length)

with ``sigma_yy = 0``: ``sigma_xx = sigma_zz = -M_f e = -(1 + nu_f) Ebar_f e``.  Onset,
``M_f e = Ebar_f eps_c``, at

    (W4)  e_c = eps_c/(1 + nu_f),    growth strain  Jg_c^(1/3) - 1 = e_c/(1 - e_c),

the prediction the FEM onset is compared with; the wavelength is (W2) with ``h`` the
film's current thickness at onset, ``h_ref lambda_f Jg^(1/3) (1 + 2 nu_f e/(1 - nu_f))``
to first order (``h_ref`` its dry reference thickness).  (W3)-(W4) are first order in
``e``; at ``e_c = 0.04`` the choice of strain measure moves the growth strain by 4 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.physics.law import Law, free_swelling_logit

__all__ = [
    "DrainedResponse",
    "WrinklingPrediction",
    "biaxial_modulus",
    "drained_response",
    "plane_strain_modulus",
    "predict_wrinkling",
    "substrate_plane_strain_modulus",
    "wrinkle_wavelength",
    "wrinkling_strain",
]


@dataclass(frozen=True)
class DrainedResponse:
    """The drained incremental response of a law at its free-swollen state, over ``G``.

    Attributes
    ----------
    phi, lam, J
        Free-swollen solid fraction ``phi_f``, stretch ``lambda_f = J_f^(1/3)`` and
        volume ratio ``J_f`` (``Fg = I``).
    S
        Drained swelling compliance ``d ln Js / dq`` (D5).
    G, K
        Incremental shear and bulk moduli at fixed ``mu`` (D7, D8), over the dry ``G``,
        relative to the swollen state; ``K = inf`` when drained-incompressible.
    E, nu, Ebar, M
        Young's modulus, Poisson's ratio, plane-strain modulus ``E/(1 - nu^2)`` (D9) and
        equibiaxial modulus ``E/(1 - nu)``.
    """

    phi: float
    lam: float
    J: float
    S: float
    G: float
    K: float
    E: float
    nu: float
    Ebar: float
    M: float


def plane_strain_modulus(G: float, K: float) -> float:
    """``E/(1 - nu^2) = 4 G (3 K + G)/(3 K + 4 G)`` (D9); ``4 G`` for ``K = inf``."""
    return 4.0 * G if math.isinf(K) else 4.0 * G * (3.0 * K + G) / (3.0 * K + 4.0 * G)


def biaxial_modulus(G: float, K: float) -> float:
    """Equibiaxial modulus ``E/(1 - nu) = 18 K G/(3 K + 4 G)``; ``6 G`` for ``K = inf``."""
    return 6.0 * G if math.isinf(K) else 18.0 * K * G / (3.0 * K + 4.0 * G)


def drained_response(law: Law) -> DrainedResponse:
    """Drained moduli of ``law`` about its free-swollen state (D5-D9 of the module docstring).

    Only the neo-Hookean solid is covered (eq:cauchy_stress_spec); ``law.alpha`` does
    not enter (it changes growth, not the elastic-swelling response).

    Raises
    ------
    ParameterError
        For another solid, or if the swollen state has ``A >= 0`` (no drained
        stiffness: the swelling is unstable at fixed ``mu``).
    """
    if law.solid.name != "neo_hookean":
        raise ParameterError(
            f"the drained response is derived for the neo-Hookean solid, not {law.solid.name!r}"
        )
    s = free_swelling_logit(law)
    phi = 1.0 / (1.0 + math.exp(-s))
    # J_f: with ln Je = q_f/k for finite k; q_f = 1 - lam^2 and lam = J^(1/3) couple them,
    # but free_swelling_logit has solved it: mu_mix = g q phi gives q, Je = exp(q/k).
    mu_mix = math.log1p(-phi) + phi + law.chi * phi * phi
    q = mu_mix / (law.g * phi)
    je = 1.0 if law.incompressible else math.exp(q / law.k)
    J = je / phi
    lam = J ** (1.0 / 3.0)
    dmu = -phi / (1.0 - phi) + 2.0 * law.chi * phi
    A = dmu - law.g * q
    if not A < 0.0:
        raise ParameterError(
            f"the free-swollen state (phi = {phi:.6g}) has d mu/d phi - g q = {A:.3g} >= 0:"
            " no drained stiffness"
        )
    S = -law.g / A
    compliance = S if law.incompressible else 1.0 / law.k + S
    G = lam * lam / J
    K = (2.0 / 3.0 * lam * lam + 1.0 / compliance) / J
    E = 9.0 * K * G / (3.0 * K + G)
    nu = (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G))
    return DrainedResponse(
        phi=phi,
        lam=lam,
        J=J,
        S=S,
        G=G,
        K=K,
        E=E,
        nu=nu,
        Ebar=plane_strain_modulus(G, K),
        M=biaxial_modulus(G, K),
    )


def substrate_plane_strain_modulus(Gc_over_G: float) -> float:
    """``Ebar_s / G = 4 G_c/G``: the incompressible confining medium (eq:confinefreener)."""
    if not (math.isfinite(Gc_over_G) and Gc_over_G > 0):
        raise ParameterError(f"Gc_over_G must be positive and finite, got {Gc_over_G!r}")
    return 4.0 * Gc_over_G


def wrinkling_strain(Ebar_f: float, Ebar_s: float) -> float:
    """Critical compressive strain ``eps_c = 1/4 (3 Ebar_s/Ebar_f)^(2/3)`` (W1)."""
    return 0.25 * (3.0 * Ebar_s / Ebar_f) ** (2.0 / 3.0)


def wrinkle_wavelength(h: float, Ebar_f: float, Ebar_s: float) -> float:
    """Wrinkle wavelength ``ell = 2 pi h (Ebar_f/(3 Ebar_s))^(1/3)`` (W2)."""
    return 2.0 * math.pi * h * (Ebar_f / (3.0 * Ebar_s)) ** (1.0 / 3.0)


@dataclass(frozen=True)
class WrinklingPrediction:
    """The predicted onset of wrinkling of a growing film (W1-W4).

    Attributes
    ----------
    film
        The film's drained response.
    Ebar_f, Ebar_s
        Plane-strain moduli over ``G`` (film drained, substrate ``4 G_c``).
    eps_c
        The classical uniaxial critical strain (W1).
    e_c
        The critical equibiaxial compression ``1 - Jg^(-1/3)`` of the growing film (W4).
    growth_strain
        ``Jg_c^(1/3) - 1`` at onset (W4).
    Jg
        ``Jg_c``.
    wavelength_over_h
        ``ell / h`` (W2), ``h`` the film's current thickness at onset.
    thickness_stretch
        ``h / h_ref`` at onset (to first order in ``e_c``): the swelling, the growth and
        the Poisson thickening under the in-plane compression.
    """

    film: DrainedResponse
    Ebar_f: float
    Ebar_s: float
    eps_c: float
    e_c: float
    growth_strain: float
    Jg: float
    wavelength_over_h: float
    thickness_stretch: float

    def wavelength_ref(self, h_ref: float) -> float:
        """The predicted wavelength in dry reference lengths (the mesh's) of a film ``h_ref`` thick.

        The film's in-plane stretch is ``lambda_f``, so ``ell_ref = ell / lambda_f``.
        """
        return self.wavelength_over_h * self.thickness_stretch * h_ref / self.film.lam


def predict_wrinkling(law: Law, Gc_over_G: float) -> WrinklingPrediction:
    """Onset growth strain and wavelength of a film of ``law`` on a substrate ``G_c`` (W1-W4)."""
    film = drained_response(law)
    Es = substrate_plane_strain_modulus(Gc_over_G)
    eps_c = wrinkling_strain(film.Ebar, Es)
    e_c = eps_c * film.Ebar / film.M
    if not e_c < 1.0:  # pragma: no cover - eps_c < 1 for any substrate softer than 3.5 films
        raise ParameterError(f"the substrate is too stiff for wrinkling (e_c = {e_c:.3g})")
    growth = e_c / (1.0 - e_c)
    nu = film.nu
    thick = film.lam * (1.0 + growth) * (1.0 + 2.0 * nu / (1.0 - nu) * e_c)
    return WrinklingPrediction(
        film=film,
        Ebar_f=film.Ebar,
        Ebar_s=Es,
        eps_c=eps_c,
        e_c=e_c,
        growth_strain=growth,
        Jg=float(np.power(1.0 + growth, 3)),
        wavelength_over_h=wrinkle_wavelength(1.0, film.Ebar, Es),
        thickness_stretch=thick,
    )
