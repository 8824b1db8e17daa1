"""The finite-element onset of the rim instability against the linear analysis (issue 15).

The spherical state of chi = 0.55, eta = 0.9, tau_g/tau_d = 100, K/G = 1e6 loses
stability when its compressed growing rim buckles; swellgrow.analysis.stability
locates the onset on the spherical model's own states.  A half-disc with near-square
surface cells (``surface_cells``) carries the near-critical waves (the default graded
meshes meet a discrete instability of their shortest wave earlier), and the run must stop
at the onset within 5 % of that prediction: by the inertia of the frozen-growth tangent
(then in a mode of the analysis's near-critical band), or by a Newton failure next to the
bifurcation, reported with the tangent's smallest eigenvalue.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.analysis.stability import onset
from swellgrow.errors import ConvergenceError
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, solve_fem
from swellgrow.models.loading import ConstantPressure
from swellgrow.models.spherical import spherical_parameters as _parameters
from swellgrow.scenario.load import parse_scenario

SURFACE_CELLS = 100  # near-square surface cells along the half-disc's arc

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fig8_profiles_eta0.9.toml"


def _scenario(t_end: float, outputs):
    src = tomllib.loads(EXAMPLE.read_text())
    src["diffusion"] = {"tau_g_over_tau_d": 100.0}
    src["time"] = {"t_end": t_end, "output": [0.0, *outputs]}
    return parse_scenario(src)


@pytest.mark.slow
def test_fem_onset_within_5_percent_of_the_linear_analysis():
    predicted = onset(
        _scenario(2.8, np.round(np.arange(0.2, 2.81, 0.2), 10)),
        np.unique(np.geomspace(2, 400, 40).astype(int)),
        band=0.05,
    )
    assert predicted.t_c is not None
    p, _ = _parameters(_scenario(2.8, (2.8,)))
    body = build_mesh("sphere", "axisymmetric", 1, surface_cells=SURFACE_CELLS)
    with pytest.raises(ConvergenceError) as info:
        solve_fem(
            FemProblem(p.law, p.eps),
            body,
            ConstantPressure(0.0),
            t_end=2.8,
            output_times=[1.0, 2.0, 2.4],
            options=FemOptions(rtol=1e-5, atol=1e-5, dt_max=0.1),
        )
    events = info.value.partial.events
    # the run stops at the onset: the inertia of the tangent flips, or (met at a step
    # that lands next to the bifurcation) Newton cannot continue while the smallest
    # eigenvalue of the tangent approaches zero; both within 5 % of the prediction
    t_stop = events["instability_time"] or info.value.time
    assert abs(t_stop / predicted.t_c - 1.0) < 0.05, (t_stop, predicted.t_c, str(info.value))
    crossing = dict(zip(predicted.margins.ells.tolist(), predicted.crossing_times, strict=True))
    # the mesh carries the waves up to about one per two surface cells: among those the
    # analysis's onset is the FEM's to a few %
    carried = min(t for ell, t in crossing.items() if ell <= SURFACE_CELLS // 2)
    assert abs(t_stop / carried - 1.0) < 0.03, (t_stop, carried)
    if events["instability_time"] is not None:
        # its most negative mode is one the analysis has crossing zero by then (+5 %)
        ell = events["instability_mode"]
        nearest = min(crossing, key=lambda e: abs(e - ell))
        assert crossing[nearest] < 1.05 * t_stop, (ell, nearest, crossing[nearest], t_stop)
    else:
        assert "stability_margin_at_stop" in events, str(info.value)
