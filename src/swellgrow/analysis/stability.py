"""Linear stability of the spherical solution against non-spherical modes ``Y_l``.

At each output time of a spherical run (section 5.3, eq:Fsph, eq:spher_eqb) the growth
state is frozen and the incremental stiffness of every mode ``l`` is assembled by
:mod:`swellgrow.numerics.spherical_stability` on the run's own graded mesh; its smallest
eigenvalue (normalised by ``int du . du dV``, units ``G/R0^2``) is the margin of the mode.

Why growth may be frozen: the base state changes on ``tau_g``, the elastic response is
instantaneous (quasi-static) and the swelling of a wave of degree ``l`` on a body of radius
``r_s`` relaxes in ``tau_d (r_s/l)^2``; :attr:`Onset.frozen_ratio` reports
``tau_g/tau_d (l_c/r_s)^2``, the number of such relaxations per growth time (``>> 1``:
frozen growth and the drained response are justified).

Drained (the chemical potential held at its base field) and undrained (``Js`` frozen)
responses bound the answer.  The drained body is the more compliant one, so it loses
stability first; it governs whenever the critical wave relaxes diffusively faster than the
body grows (``frozen_ratio >> 1``).

Onset: the first crossing of zero by any mode's margin, located by linear interpolation
of the margin between output times (``refine`` re-runs the solver with dense outputs
inside the bracketing interval when a scenario is at hand).  The band of near-critical
modes are those that lose stability within ``band t_c`` after ``t_c``: selection by
wavelength is weak when many short waves cross zero almost together (Biot's half-space has
no length scale; only the thickness of the compressed rim selects one).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.models.stability_check import cavitation_time, crease_time
from swellgrow.numerics.spherical_stability import BaseState, ModeStiffness, margin
from swellgrow.physics.cavitation import tension_over_threshold
from swellgrow.physics.solids import NEO_HOOKEAN

__all__ = [
    "Margins",
    "Onset",
    "auto_ells",
    "base_states",
    "coarse_ells",
    "critical_series",
    "one_blas_thread",
    "onset",
    "stability_margins",
]


@dataclass(frozen=True)
class Margins:
    """Stability margins of modes ``ells`` at times ``t``.

    ``values[i, j]``: smallest eigenvalue of mode ``ells[j]`` at ``t[i]`` (``G/R0^2``);
    ``r_surface`` the current radius ``r(R = 1)/R0``; ``hoop_stretch`` the surface hoop
    elastic stretch relative to the swollen state, ``lt/(lt^g Js^(1/3))`` of the last cell;
    ``cavitation_margin`` ``1 - T/T_cav`` of the innermost cell (as
    :func:`~swellgrow.models.stability_check.central_cavitation_margin`; ``None`` where
    not computed; the neo-Hookean estimate, computed for any solid, which :func:`onset`
    uses for the neo-Hookean one only); ``solid`` the name of the states' solid energy.
    """

    t: np.ndarray
    ells: np.ndarray
    values: np.ndarray
    r_surface: np.ndarray
    hoop_stretch: np.ndarray
    drained: bool
    cavitation_margin: np.ndarray | None = None
    solid: str = NEO_HOOKEAN.name

    def relative(self) -> np.ndarray:
        """``values / values[0]``: 1 at the first time, 0 where a mode is critical."""
        return self.values / self.values[0]


@dataclass(frozen=True)
class Onset:
    """The loss of stability of the spherical state (``None`` fields: stable throughout).

    ``t_c`` (``tau_g``), the critical degree ``ell_c``, its wavelength ``2 pi r_s/ell_c``
    (``R0``, current surface), the band of near-critical degrees and their wavelengths,
    the surface hoop elastic stretch at ``t_c``, ``frozen_ratio``
    ``= tau_g/tau_d (ell_c/r_s)^2`` (see the module), and per degree of ``margins.ells``
    the time it crosses zero (``inf``: never).  ``crease_time``: the first time the
    surface hoop elastic stretch falls to the creasing estimate
    (:func:`~swellgrow.physics.surface_instability.crease_equibiaxial_stretch`, 0.747;
    ``None``: it does not in the times analysed), set whether or not a mode crosses zero.
    ``cavitation_time``: the first time the centre's hydrostatic tension reaches the
    cavitation estimate ``5 mu/2``
    (:func:`~swellgrow.physics.cavitation.cavitation_tension`; ``None``: not in the times
    analysed).  Both estimates are the neo-Hookean solid's: ``None`` for another solid.
    """

    t_c: float | None
    ell_c: int | None
    wavelength: float | None
    band: tuple[int, ...]
    band_wavelengths: tuple[float, float] | None
    hoop_stretch: float | None
    frozen_ratio: float | None
    drained: bool
    margins: Margins
    crossing_times: np.ndarray
    crease_time: float | None = None
    cavitation_time: float | None = None


def auto_ells(ell_max: int = 400) -> np.ndarray:
    """Degrees 2..20, then about 20 per decade up to ``ell_max``."""
    if ell_max < 2:
        raise ParameterError(f"ell_max must be >= 2, got {ell_max}")
    low = np.arange(2, min(20, ell_max) + 1)
    high = np.unique(np.round(np.geomspace(21, ell_max, 30)).astype(int)) if ell_max > 20 else []
    return np.unique(np.concatenate([low, high])).astype(int)


def coarse_ells(ell_max: int = 400, per_decade: int = 8) -> np.ndarray:
    """Degrees 2..6, then about ``per_decade`` per decade up to ``ell_max``.

    The degrees of ``[stability] modes = "auto"`` (see
    :func:`swellgrow.models.spherical.stability_modes`): a cheap sampling for maps.
    """
    from swellgrow.models.spherical import stability_modes
    from swellgrow.scenario.schema import StabilitySpec

    if ell_max < 2 or per_decade < 1:
        raise ParameterError(f"coarse_ells: need ell_max >= 2, per_decade >= 1, got {ell_max}")
    return stability_modes(StabilitySpec(ell_max=int(ell_max), per_decade=int(per_decade)))


def one_blas_thread():
    """:func:`swellgrow.models.spherical.one_blas_thread` (one BLAS thread in a block)."""
    from swellgrow.models.spherical import one_blas_thread as one

    return one()


def _driver(scn):
    from swellgrow.models.spherical import SphericalDriver

    return SphericalDriver(scn)


def base_states(source: Any, scenario: Any = None) -> list[BaseState]:
    """The frozen base states at the output times of ``source``.

    ``source``: a spherical :class:`~swellgrow.scenario.schema.Scenario` (run here: the
    solver's exact states), a :class:`~swellgrow.models.spherical.SphericalResult` with the
    ``scenario`` it was run from (rebuilt from its profiles, exact up to round-off, see
    :meth:`BaseState.from_profiles`), or a sequence of :class:`BaseState`.
    """
    from swellgrow.models.spherical import SphericalResult
    from swellgrow.scenario.schema import Scenario

    if isinstance(source, Scenario):
        driver = _driver(source)
        driver.run()
        return [BaseState.from_solver(driver.model, x, t) for t, x in driver.saved]
    if isinstance(source, SphericalResult):
        if scenario is None:
            raise ParameterError("base_states: a SphericalResult needs the scenario it ran")
        driver = _driver(scenario)
        nodes, law = driver.mesh.nodes, driver.model.law
        if source.R.size != driver.mesh.n_cells:
            raise ParameterError("base_states: the result was not run on the scenario's mesh")
        pr = source.profiles
        # a shell's pressure depends on the volume, which only l = 0 feels: unknown here
        slope = math.nan if scenario.loading.shell is not None else 0.0
        return [
            BaseState.from_profiles(
                nodes,
                law,
                r_centre=pr["r"][i],
                Jg=pr["Jg"][i],
                Js=pr["Js"][i],
                anisotropy=pr["anisotropy"][i],
                T_r=pr["T_r"][i],
                pressure=float(source.pressure[i]),
                t=float(t),
                pressure_slope=slope,
                surface_tension=driver.p.surface_tension,
            )
            for i, t in enumerate(source.t)
        ]
    try:
        states = list(source)
    except TypeError:
        states = [None]
    if not all(isinstance(s, BaseState) for s in states):
        raise ParameterError("base_states: give a Scenario, a SphericalResult or BaseStates")
    return states


def stability_margins(
    source: Any, ells: Sequence[int], *, drained: bool = True, scenario: Any = None
) -> Margins:
    """Margins of the degrees ``ells`` (all ``>= 0``) at every output time of ``source``.

    ``source`` as :func:`base_states`.  Returns a :class:`Margins` whose ``values`` has
    shape ``(n_times, n_ells)``.  ``l = 0`` is the radial mode of the interior (the
    spherical state against a spherically symmetric perturbation at frozen growth),
    ``l = 1`` the margin of the deformations that move the centre, its rigid
    translation deflated (:func:`~swellgrow.numerics.spherical_stability.assemble`).
    """
    ells = np.asarray(ells, dtype=int)
    if ells.size == 0 or np.any(ells < 0):
        raise ParameterError("ells: give degrees >= 0")
    states = base_states(source, scenario)
    vals = np.empty((len(states), ells.size))
    cavitation = np.empty(len(states))
    with one_blas_thread():
        for i, st in enumerate(states):
            ms = ModeStiffness.of(st, drained=drained)
            vals[i] = [margin(ms, int(ell)) for ell in ells]
            # the innermost cell: tension -tr T/3, network volume ratio Je Js = J/Jg
            j_cell = (st.r[1] / st.nodes[1]) ** 3
            jes = j_cell / (st.lrg[0] * st.ltg[0] ** 2)
            cavitation[i] = 1.0 - tension_over_threshold(-ms.pi[0], jes, 1.0)
    return Margins(
        t=np.array([s.t for s in states]),
        ells=ells,
        values=vals,
        r_surface=np.array([s.r[-1] for s in states]),
        hoop_stretch=np.array([s.hoop_elastic_stretch()[-1] for s in states]),
        drained=drained,
        cavitation_margin=cavitation,
        solid=states[0].law.solid.name if states else NEO_HOOKEAN.name,
    )


def critical_series(m: Margins) -> tuple[np.ndarray, np.ndarray]:
    """Per output time, the smallest margin over ``m.ells`` and the degree that has it.

    Returns ``(margin, ell)``, each of shape ``(n_times,)``: ``margin < 0`` where the
    frozen spherical state is unstable against that degree (``G/R0^2``).
    """
    j = np.argmin(m.values, axis=1)
    rows = np.arange(m.values.shape[0])
    return m.values[rows, j].copy(), m.ells[j].astype(float)


def _crossings(m: Margins) -> np.ndarray:
    """Per degree, the first time its margin crosses zero (linear interpolation), or inf."""
    out = np.full(m.ells.size, np.inf)
    for j in range(m.ells.size):
        v = m.values[:, j]
        neg = np.nonzero(v <= 0.0)[0]
        if neg.size == 0:
            continue
        i = neg[0]
        if i == 0:
            out[j] = m.t[0]
            continue
        t0, t1, v0, v1 = m.t[i - 1], m.t[i], v[i - 1], v[i]
        out[j] = t0 + (t1 - t0) * v0 / (v0 - v1)
    return out


def _join(a: Margins, b: Margins) -> Margins:
    t = np.concatenate([a.t, b.t])
    order = np.argsort(t, kind="stable")
    keep = order[np.concatenate([[True], np.diff(t[order]) > 0])]

    def cat(x, y):
        return np.concatenate([x, y])[keep]

    return Margins(
        t=t[keep],
        ells=a.ells,
        values=np.concatenate([a.values, b.values])[keep],
        r_surface=cat(a.r_surface, b.r_surface),
        hoop_stretch=cat(a.hoop_stretch, b.hoop_stretch),
        drained=a.drained,
        cavitation_margin=(
            None
            if a.cavitation_margin is None or b.cavitation_margin is None
            else cat(a.cavitation_margin, b.cavitation_margin)
        ),
        solid=a.solid,
    )


def onset(
    source: Any,
    ells: Sequence[int] | None = None,
    *,
    drained: bool = True,
    band: float = 0.01,
    scenario: Any = None,
    refine: int = 0,
) -> Onset:
    """Onset time, critical degree, wavelength and near-critical band (see the module).

    ``ells`` default :func:`auto_ells`.  ``refine``: when ``source`` (or ``scenario``) is a
    scenario, re-run it with ``refine`` extra output times inside the output interval that
    brackets the onset, and locate it again there.
    """
    from swellgrow.scenario.schema import Scenario

    if not 0.0 <= band < 1.0:
        raise ParameterError(f"band must be a fraction in [0, 1), got {band!r}")
    ells = auto_ells() if ells is None else np.asarray(ells, dtype=int)
    m = stability_margins(source, ells, drained=drained, scenario=scenario)
    cross = _crossings(m)
    scn = source if isinstance(source, Scenario) else scenario
    if refine and np.isfinite(cross).any() and scn is not None:
        i = int(np.searchsorted(m.t, np.min(cross)))
        if 0 < i < m.t.size:
            t_in = np.linspace(m.t[i - 1], m.t[i], refine + 2)[1:-1]
            fine = dataclasses.replace(
                scn, time=dataclasses.replace(scn.time, output=tuple(float(t) for t in t_in))
            )
            fine = dataclasses.replace(fine, time=dataclasses.replace(fine.time, t_end=m.t[i]))
            m = _join(m, stability_margins(fine, ells, drained=drained))
            cross = _crossings(m)
    t_crease = t_cav = None
    if m.solid == NEO_HOOKEAN.name:  # both estimates are the neo-Hookean solid's
        t_crease = crease_time(m.t, m.hoop_stretch)
        if m.cavitation_margin is not None:
            t_cav = cavitation_time(m.t, m.cavitation_margin)
    if not np.isfinite(cross).any():
        return Onset(None, None, None, (), None, None, None, drained, m, cross, t_crease, t_cav)
    j = int(np.argmin(cross))
    t_c, ell_c = float(cross[j]), int(m.ells[j])
    rs = float(np.interp(t_c, m.t, m.r_surface))
    in_band = tuple(int(ell) for ell in m.ells[cross <= t_c * (1.0 + band)])
    waves = 2.0 * math.pi * rs / np.array(in_band, dtype=float)
    ratio = None
    if scn is not None and math.isfinite(scn.diffusion.tau_g_over_tau_d):
        ratio = float(scn.diffusion.tau_g_over_tau_d * (ell_c / rs) ** 2)
    return Onset(
        t_c=t_c,
        ell_c=ell_c,
        wavelength=2.0 * math.pi * rs / ell_c,
        band=in_band,
        band_wavelengths=(float(waves.min()), float(waves.max())),
        hoop_stretch=float(np.interp(t_c, m.t, m.hoop_stretch)),
        frozen_ratio=ratio,
        drained=drained,
        margins=m,
        crossing_times=cross,
        crease_time=t_crease,
        cavitation_time=t_cav,
    )
