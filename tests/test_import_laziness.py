"""Which heavy modules a run imports, and when (issue 14: start-up of ``swellgrow run``).

``scipy.special`` (about 0.06 s on top of ``scipy.linalg``) and ``scipy.optimize``
(about 0.15 s) are imported where a function first needs them, not with swellgrow's
modules; the spherical model's stability analysis only when a run checks stability.
Each check runs in a fresh interpreter, since this test process has imported them long
before.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Modules that a module-level import used to pull in with ``import swellgrow``'s models.
LAZY = ("scipy.special", "scipy.optimize", "swellgrow.numerics.spherical_stability")


def _loaded_after(code: str) -> dict[str, bool]:
    """Whether each of :data:`LAZY` is in ``sys.modules`` after ``code`` ran in a fresh
    interpreter."""
    script = textwrap.dedent(code) + textwrap.dedent(
        f"""
        import json, sys
        print(json.dumps({{m: m in sys.modules for m in {LAZY!r}}}))
        """
    )
    res = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=False, cwd=ROOT
    )
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_importing_what_run_imports_loads_no_special_functions_optimiser_or_stability():
    # every module of the command's path up to the solve, the two models included
    loaded = _loaded_after(
        """
        import swellgrow, swellgrow.scenario, swellgrow.solve, swellgrow.models.registry
        import swellgrow.models.spherical, swellgrow.models.uniform, swellgrow.physics.limits
        import swellgrow.io.results, swellgrow.io.checkpoint, swellgrow.cli.main
        """
    )
    assert loaded == dict.fromkeys(LAZY, False)


def test_a_uniform_run_loads_the_optimiser_but_not_the_stability_analysis():
    # Reading any scenario checks its growth against dmu0_crit (a Brent root of
    # scipy.optimize, logits through scipy.special.expit), and the uniform solve's
    # DOP853 (scipy.integrate) imports both as well: what is lazy only moves their
    # import to where it is needed. The spherical stability analysis is never needed.
    loaded = _loaded_after(
        """
        from swellgrow.scenario import load_scenario
        from swellgrow.solve import solve
        result = solve(load_scenario("examples/uniform_free.toml"))
        assert result.complete and len(result.t) > 1, result.message
        """
    )
    assert loaded == {
        "scipy.special": True,
        "scipy.optimize": True,
        "swellgrow.numerics.spherical_stability": False,
    }


def test_the_lazy_expit_is_scipys():
    import numpy as np
    from scipy.special import expit as scipy_expit

    from swellgrow.physics.special import expit

    s = np.linspace(-800.0, 800.0, 4001)
    assert np.array_equal(expit(s), scipy_expit(s))
    assert expit(0.25) == scipy_expit(0.25)
    assert type(expit(0.25)) is type(scipy_expit(0.25))
