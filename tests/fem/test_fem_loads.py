"""Loadings of the fem model against the spherical model, and rigid walls.

The confining shell follows the body volume (a secant iteration on the pressure per
step), a pressure history is a function of time only; rigid frictionless plates act
through a penalty on the penetration.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.scenario.load import parse_scenario
from swellgrow.solve import solve

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _pair(name: str, t_end: float, level: int = 1, **changes):
    """A spherical example and the same scenario as an axisymmetric fem one."""
    src = tomllib.loads((EXAMPLES / name).read_text())
    outs = [t for t in src["time"]["output"] if 0 < t <= t_end]
    src["time"] = {
        "t_end": t_end,
        "output": [0.0, *outs] if outs[-1] == t_end else [0.0, *outs, t_end],
    }
    src.update(changes)
    fem = dict(src, model="fem", solver={"rtol": 1e-5, "atol": 1e-5})
    fem.pop("mesh", None)
    fem["geometry"] = {"shape": "sphere", "dimension": "axisymmetric", "refinement": level}
    return solve(parse_scenario(src)), solve(parse_scenario(fem))


def test_thick_capsule_matches_spherical_model():
    """Tumor case C: a Mooney-Rivlin capsule in contact from t = 0 (eq:Tb_shell)."""
    sph, fem = _pair("tumor_case_C.toml", t_end=1.0)
    assert fem.complete
    np.testing.assert_allclose(fem.J_over_J0, sph.J_over_J0, rtol=2e-3)
    np.testing.assert_allclose(fem.pressure[1:], sph.pressure[1:], rtol=5e-3)
    assert fem.pressure[-1] > 10.0  # the capsule does load the body


def test_pressure_history_matches_spherical_model():
    loading = {"pressure_history": [[0.0, 0.0], [0.5, 100.0], [1.0, 100.0]]}
    sph, fem = _pair(
        "fig8_profiles_eta0.9.toml",
        t_end=1.0,
        level=0,
        loading=loading,
        diffusion={"tau_g_over_tau_d": 100.0},
    )
    np.testing.assert_allclose(fem.pressure, sph.pressure, rtol=1e-12)
    np.testing.assert_allclose(fem.J_over_J0, sph.J_over_J0, rtol=5e-3)


def test_plates_stop_the_body_and_hold_it():
    """An ellipsoid between rigid plates: free growth exp(t) until contact, then slower."""
    src = tomllib.loads((EXAMPLES / "fem_ellipsoid_wall.toml").read_text())
    src["geometry"]["refinement"] = 0
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, Wall, solve_fem
    from swellgrow.models.fem import fem_parameters
    from swellgrow.models.loading import ConstantPressure

    scn = parse_scenario(src)
    law, eps, _ = fem_parameters(scn)
    body = build_mesh(**scn.geometry.mesh_arguments())
    walls = tuple(Wall(w.point, w.normal) for w in scn.geometry.walls)
    heights = []

    def top(out):
        u = out.fields["u"]
        x = u.function_space.tabulate_dof_coordinates()[:, :2] + u.x.array.reshape(-1, 2)
        heights.append(float(np.max(np.abs(x[:, 1]))))

    run = solve_fem(
        FemProblem(law, eps, walls=walls),
        body,
        ConstantPressure(0.0),
        t_end=1.0,
        output_times=[0.25, 0.5, 0.75, 1.0],
        options=FemOptions(rtol=1e-6, atol=1e-6),
        on_output=top,
    )
    assert run.complete
    free_height = 1.5 * (run.series["J_over_J0"][0] * 0 + 1)  # dry semi-axis
    assert heights[1] < 3.2 - 1e-3  # t = 0.25: not yet in contact
    assert run.series["J_over_J0"][1] == pytest.approx(math.exp(0.25), rel=1e-4)
    # in contact from about t = 0.35: growth slows below exp(t), the plates hold
    assert run.series["J_over_J0"][-1] < 0.999 * math.exp(1.0)
    assert run.series["growth_rate_mean"][-1] < 1.0
    penetration = max(heights) - 3.2
    assert penetration < 5e-3, penetration
    assert free_height > 0


def test_transient_diffusion_matches_spherical_model():
    """eq:summ_massbal with the swelling a differential unknown, from a bath-equilibrated start."""
    sph, fem = _pair(
        "fig8_profiles_eta0.9.toml",
        t_end=1.0,
        diffusion={"tau_g_over_tau_d": 100.0, "transient": True},
    )
    assert fem.complete
    np.testing.assert_allclose(fem.J_over_J0, sph.J_over_J0, rtol=3e-3)
    np.testing.assert_allclose(fem.Js_mean, sph.Js_mean, rtol=3e-3)


def test_tumor_parameters_match_spherical_model():
    """Tumor case A (G/mu* = 4e-5, K/G = 1e6, tau_g/tau_d = 1011) to 2 days, within 0.5 %."""
    sph, fem = _pair("tumor_case_A.toml", t_end=1.9385480275)
    assert fem.complete
    np.testing.assert_allclose(fem.J_over_J0, sph.J_over_J0, rtol=5e-3)
