"""The discretisation options of the solve: mass lumping and the volume stabilisation.

``FemOptions.mass_lumping`` integrates the chemical potential's relation and the mass
balance's rate by the vertex rule; ``FemOptions.volume_stabilization`` adds the
augmented Lagrangian ``beta/2 int Jg c^2`` of the volume constraint ``c = 0``.  Neither
changes a state the mesh represents exactly (``c = 0`` and uniform fields there), both
converge to the spherical model under refinement, and the stabilisation removes the
grid-scale modes that make the Taylor-Hood pair's undrained check flip before Biot's
threshold (docs/fem.md, "Element pair and stability check").
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from tests.fem import test_fem_stability as disc

from swellgrow.errors import ParameterError
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, solve_fem
from swellgrow.fem.stability import stability_check
from swellgrow.models.fem import fem_parameters
from swellgrow.models.loading import ConstantPressure
from swellgrow.models.spherical import solve_spherical
from swellgrow.scenario import parse_scenario

SOURCE = tomllib.loads(disc.EXAMPLE.read_text())


@pytest.fixture(scope="module")
def law_eps():
    law, eps, _ = fem_parameters(parse_scenario(SOURCE))
    return law, eps


def test_free_swollen_state_is_unchanged_by_both_options(law_eps):
    """The uniform free-swollen state: the same to round-off with and without."""
    law, _ = law_eps
    body = build_mesh("sphere", "axisymmetric", 0)
    states = []
    for options in (
        FemOptions(),
        FemOptions(mass_lumping=True, volume_stabilization=10.0),
    ):
        sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), options)
        sol.initial_state()
        states.append(sol.w.x.array.copy())
    scale = np.abs(states[0]).max()
    assert np.abs(states[1] - states[0]).max() <= 1e-10 * scale


def _j_over_j0(law, eps, ref: int, **options) -> float:
    run = solve_fem(
        FemProblem(law, eps),
        build_mesh("sphere", "axisymmetric", ref),
        ConstantPressure(0.0),
        t_end=1.0,
        output_times=[1.0],
        options=FemOptions(check_stability=False, **options),
    )
    return float(run.series["J_over_J0"][-1])


def test_lumped_run_converges_to_the_spherical_model_at_second_order(law_eps):
    """The chi 0.55 sphere to t = 1 on levels 0 and 1 (measured 2026-12-25: J/J0 errors
    9.4e-3, 2.3e-3 consistent; 3.65e-2, 8.3e-3 lumped, against the spherical model's
    2.0238): each error falls by about 4 per level, the lumped one is larger."""
    law, eps = law_eps
    src = dict(SOURCE, model="spherical", time={"t_end": 1.0, "output": [0.0, 1.0]})
    src.pop("geometry")
    ref = float(solve_spherical(parse_scenario(src)).J_over_J0[-1])
    for lumping in (False, True):
        errors = [abs(_j_over_j0(law, eps, level, mass_lumping=lumping) - ref) for level in (0, 1)]
        assert errors[0] / errors[1] > 3.0, (lumping, errors)
        assert errors[1] < (1e-2 if lumping else 3e-3)


def test_volume_stabilisation_removes_the_taylor_hood_pairs_early_flip(law_eps):
    """The compressed disc at 3 % less compression than Biot's threshold: Q2-Q1's
    undrained check counts spurious negative eigenvalues there (it flips at 0.742),
    with ``beta = 10`` none (it flips at 0.675 on level 1, 0.677 on level 2)."""
    law, _ = law_eps
    counts = []
    for beta in (0.0, 10.0):
        sol, go = disc.compressed_disc(law, 1, "free", "Q2-Q1", volume_stabilization=beta)
        go(1.0, 1.0 / (1.03 * disc.biot_equibiaxial_stretch()))
        counts.append(stability_check(sol, count_only=True, response="undrained").n_negative)
    assert counts[0] > 0 and counts[1] == 0


@pytest.mark.parametrize("beta", [-1.0, float("nan"), float("inf"), "10", None, True])
def test_bad_volume_stabilization_is_refused(beta):
    with pytest.raises(ParameterError, match="volume_stabilization"):
        FemOptions(volume_stabilization=beta)


def test_volume_stabilization_takes_any_real_number():
    import numpy as np

    for beta in (0, 2, 2.5, np.float64(3.0), np.int64(4)):
        assert FemOptions(volume_stabilization=beta).volume_stabilization == beta


def test_named_sub_spaces_are_the_mixed_spaces_fields(law_eps):
    """``forms.field_index`` names each sub-space: its values are the free-swollen state's."""
    import math

    from swellgrow.fem import forms

    law, _ = law_eps
    body = build_mesh("sphere", "axisymmetric", 0)
    sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    assert sol.V.num_sub_spaces == len(forms.FIELDS)  # no medium: no p
    shapes = {"u": (2,), "q": (), "s": (), "m": (), "G": (len(sol.kin.identity_components()),)}
    for name, shape in shapes.items():
        assert sol.w.sub(forms.field_index(name)).collapse().ufl_shape == shape, name
    s = sol.w.sub(forms.field_index("s")).collapse().x.array
    assert np.allclose(s, -math.log(sol.free_phi), rtol=1e-12, atol=0)
    assert forms.field_index(forms.MEDIUM_FIELD) == len(forms.FIELDS)
    with pytest.raises(ValueError, match="no sub-field 'x'"):
        forms.field_index("x")
    sol.destroy()


def test_no_sub_space_is_named_by_a_number():
    """Every ``.sub(k)`` of the mixed space in the finite elements goes through its name."""
    import re
    from pathlib import Path

    import swellgrow.fem

    hits = [
        f"{path.name}:{n}"
        for path in sorted(Path(swellgrow.fem.__file__).parent.glob("*.py"))
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if re.search(r"\.sub\(\d\)", line)
    ]
    assert not hits, hits
