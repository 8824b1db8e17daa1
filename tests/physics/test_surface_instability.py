"""Biot's threshold and the creasing estimate: closed forms, and where a spherical run passes them.

The thresholds (:mod:`swellgrow.physics.surface_instability`) are closed forms in the
stretch ratio ``xi = lambda_hoop/lambda_normal`` of an incompressible neo-Hookean
half-space; a ``[stability]`` run reports the first time its surface hoop elastic stretch
falls to the creasing estimate as the event ``crease_time`` with a note, and
:func:`swellgrow.analysis.stability.onset` reports the same time from its own base states;
the run also reports when its centre passes the cavitation estimate (``cavitation_time``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from swellgrow import parameters
from swellgrow.analysis import stability as S
from swellgrow.models.stability_check import crease_time, surface_hoop_stretch
from swellgrow.physics import surface_instability as si
from swellgrow.scenario.load import load_scenario
from swellgrow.solve import solve

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "stability_tumor_case_A.toml"


def test_biot_root_solves_its_surface_wave_equation_to_round_off():
    xi = si.biot_stretch_ratio()
    assert abs(xi**3 + xi**2 + 3 * xi - 1) < 1e-15
    # the equibiaxial and plane-strain stretches carry the same ratio xi
    assert si.biot_equibiaxial_stretch() ** 3 == pytest.approx(xi, rel=1e-15)
    assert si.biot_plane_strain_stretch() ** 2 == pytest.approx(xi, rel=1e-15)
    # Biot's plane-strain compressive strain 0.456 and equibiaxial stretch 0.666
    assert 1 - si.biot_plane_strain_stretch() == pytest.approx(0.4563, abs=1e-4)
    assert si.biot_equibiaxial_stretch() == pytest.approx(0.6661, abs=1e-4)


def test_creasing_estimate_in_plane_strain_and_equibiaxially():
    xi = si.crease_stretch_ratio()
    assert xi == 1 / si.CREASE_STRETCH_RATIO
    # the plane-strain strain 0.35 of Hong, Zhao & Suo; equibiaxially 2.4^(-1/3)
    assert 1 - si.crease_plane_strain_stretch() == pytest.approx(0.3545, abs=1e-4)
    assert si.crease_equibiaxial_stretch() == pytest.approx(2.4 ** (-1 / 3), rel=1e-15)
    # creases come first: a smaller compression than Biot's wrinkles in both states
    assert si.crease_equibiaxial_stretch() > si.biot_equibiaxial_stretch()
    assert si.crease_plane_strain_stretch() > si.biot_plane_strain_stretch()


def test_the_fem_keeps_its_name_for_biot():
    pytest.importorskip("dolfinx_solver")
    from swellgrow.fem import stability

    assert stability.biot_equibiaxial_stretch is si.biot_equibiaxial_stretch


def test_crease_time_interpolates_the_first_passage():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    level = si.crease_equibiaxial_stretch()
    hoop = np.array([1.0, 0.8, level - 0.02, 0.6])
    expected = 1.0 + (0.8 - level) / (0.8 - (level - 0.02))
    assert crease_time(t, hoop) == pytest.approx(expected, rel=1e-14)
    assert crease_time(t, np.array([1.0, 0.9, 0.8, 0.76])) is None
    assert crease_time(t, np.array([0.7, 0.9, 0.8, 0.76])) == 0.0
    # a NaN before the passage: the first finite value below the level is reported
    assert crease_time(t, np.array([1.0, np.nan, 0.7, 0.6])) == 2.0


@pytest.fixture(scope="module")
def tumor_a():
    scn = load_scenario(EXAMPLE)
    return scn, solve(scn)


def test_tumor_case_a_passes_the_creasing_estimate_before_its_linear_onset(tumor_a):
    scn, res = tumor_a
    t_cr, t_c = res.events["crease_time"], res.events["instability_time"]
    assert t_cr is not None and t_c is not None
    # tau_g in days: the example's numbers are those of the stored parameter set "tumor"
    day = parameters.load("tumor")["tau_g"] / 86400.0
    # about 4.0 days, half a day before the linear onset near 4.5 days
    assert 3.7 < t_cr * day < 4.3 and t_cr < t_c
    hoop = surface_hoop_stretch(res.profiles, res.R)
    assert np.interp(t_cr, res.t, hoop) == pytest.approx(si.crease_equibiaxial_stretch(), rel=1e-12)
    i = int(np.searchsorted(res.t, t_cr))
    assert hoop[i - 1] > si.crease_equibiaxial_stretch() >= hoop[i]
    assert f"{t_cr:.4g}" in res.message and "creasing estimate" in res.message


def test_the_analysis_reports_the_same_crease_time_from_its_own_base_states(tumor_a):
    scn, res = tumor_a
    ells = [2, 8, 9]
    on = S.onset(res, ells, scenario=scn)
    # the base states are rebuilt from the profiles, their hoop stretch from the nodes
    assert on.crease_time == pytest.approx(res.events["crease_time"], rel=1e-6)
    np.testing.assert_allclose(
        on.margins.hoop_stretch, surface_hoop_stretch(res.profiles, res.R), rtol=1e-6
    )


def test_onset_reports_the_runs_cavitation_time(tumor_a):
    """``analysis.stability.onset`` finds the centre's passage of ``5 mu/2`` where the run
    does, from its own base states (the tension of the mode stiffness, ``Je Js = J/Jg``)."""
    scn, res = tumor_a
    on = S.onset(res, [2, 8], scenario=scn)
    assert on.cavitation_time is not None
    assert on.cavitation_time == pytest.approx(res.events["cavitation_time"], rel=1e-12)


def test_a_run_without_stability_has_no_crease_event(tumor_a):
    scn, _ = tumor_a
    import dataclasses

    plain = solve(dataclasses.replace(scn, stability=None))
    assert "crease_time" not in plain.events and "creasing" not in plain.message
    assert math.isfinite(plain.J_bar[-1])


def test_tumor_case_a_centre_passes_the_cavitation_estimate_before_its_linear_onset(tumor_a):
    """The centre's tension reaches 5 mu/2 at about 4.34 tau_g (4.48 days), after the
    creasing estimate and before the drained Y_l onset."""
    from swellgrow.models.stability_check import central_cavitation_margin

    scn, res = tumor_a
    t_cav = res.events["cavitation_time"]
    t_cr, t_c = res.events["crease_time"], res.events["instability_time"]
    assert t_cav is not None and t_cr < t_cav < t_c
    assert 4.2 < t_cav < 4.4
    margin = central_cavitation_margin(res.profiles)
    i = int(np.searchsorted(res.t, t_cav))
    assert margin[i - 1] > 0.0 >= margin[i]
    assert np.interp(t_cav, res.t, margin) == pytest.approx(0.0, abs=1e-12)
    assert f"{t_cav:.4g}" in res.message and "cavitation estimate" in res.message


def test_another_solid_gets_no_neo_hookean_estimates(tumor_a):
    """Both estimates are the neo-Hookean solid's: a Mooney-Rivlin run reports neither
    time and says why, while its Y_l analysis still runs."""
    import dataclasses

    scn, _ = tumor_a
    material = dataclasses.replace(scn.material, solid="mooney_rivlin", solid_n=0.2)
    time = dataclasses.replace(scn.time, t_end=2.0, output=(0.0, 1.0, 2.0))
    res = solve(dataclasses.replace(scn, material=material, time=time))
    assert res.events["crease_time"] is None and res.events["cavitation_time"] is None
    assert "not evaluated for solid 'mooney_rivlin'" in res.message
    assert "instability_time" in res.events and np.all(np.isfinite(res.J_bar))
    # onset, over the whole run, where the neo-Hookean estimates would be passed
    mr = dataclasses.replace(scn, material=material)
    on = S.onset(solve(mr), [2, 8], scenario=mr)
    assert on.crease_time is None and on.cavitation_time is None
    assert np.min(on.margins.cavitation_margin) < 0.0  # computed, and past the estimate
    assert np.min(on.margins.hoop_stretch) < si.crease_equibiaxial_stretch()
