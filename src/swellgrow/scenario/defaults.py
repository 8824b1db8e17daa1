"""Which physical choices a scenario left to their defaults.

A scenario that omits a physical key still runs, on the default value: a spherical
scenario without ``[diffusion]`` runs at ``tau_g/tau_d = inf`` (the fast-diffusion
limit of section 5.1, eq:reacdiff_spherical with no nutrient gradient), which is a
different physical problem from the one the paper solves for tumors.
:func:`defaults_used` lists every such key so that ``swellgrow run`` can print them as
``note:`` lines.  Numerical keys (``[mesh]``, ``[solver]``, the refinement of a
``[geometry]``) are not listed: their defaults are chosen for accuracy, not physics.

The keys are looked up in the scenario's raw mapping (``Scenario.source``), so the
result is the same for the dimensionless and the physical spelling of a scenario
(``K_over_G`` or ``K``, ``tau_g_over_tau_d`` or ``D``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from swellgrow.scenario.model_rules import MODEL_RULES
from swellgrow.scenario.schema import Scenario

__all__ = ["CONSTITUTIVE_KEYS", "default_notes", "defaults_used"]

#: Defaulted keys whose default is the paper's own constitutive choice; the notes of
#: :func:`default_notes` give them on one line, the problem-defining ones one by one.
CONSTITUTIVE_KEYS = ("material.alpha", "material.mobility", "material.solid")


def _table(source: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    value = source.get(name)
    return value if isinstance(value, Mapping) else {}


def defaults_used(scenario: Scenario) -> list[str]:
    """The physical keys ``scenario`` did not give, each with the default it runs on.

    Parameters
    ----------
    scenario
        A validated scenario (:func:`swellgrow.scenario.parse_scenario`).

    Returns
    -------
    list of str
        One line per defaulted key, ``"KEY not given: VALUE (what it means)"``, in
        the order material, diffusion, loading; empty when every physical choice is
        explicit.  Keys a model does not honour (a finite ``tau_g/tau_d`` for the
        uniform model, which is the fast-diffusion limit by definition) are not
        listed.
    """
    source = scenario.source or {}
    material = _table(source, "material")
    diffusion = _table(source, "diffusion")
    loading = _table(source, "loading")
    rules = MODEL_RULES.get(scenario.model)
    physical = scenario.units is not None
    notes: list[str] = []

    if physical and "K" not in material:
        notes.append("material.K not given: inf (perfectly incompressible, K/G = inf)")
    if "alpha" not in material:
        notes.append("material.alpha not given: 1 (isochoric conversion of fluid into solid)")
    if "mobility" not in material:
        notes.append(
            "material.mobility not given: 'one' (growth mobility independent of the "
            "swelling, h(Js) = 1 in eq:mstardef)"
        )
    if "solid" not in material:
        notes.append("material.solid not given: 'neo_hookean' (eq:freeenergyspec)")
    elif scenario.material.solid != "neo_hookean" and "solid_n" not in material:
        notes.append(f"material.solid_n not given: 0 (the {scenario.material.solid} weight of I2)")

    if rules is not None and rules.resolves_diffusion:
        if "tau_g_over_tau_d" not in diffusion and "D" not in diffusion:
            notes.append(
                "diffusion.tau_g_over_tau_d not given: inf (infinitely fast diffusion, "
                "no nutrient gradient: growth is uniform through the body)"
            )
        finite = not math.isinf(scenario.diffusion.tau_g_over_tau_d)
        if finite and "diffusion.transient" in rules.optional_keys and "transient" not in diffusion:
            notes.append(
                "diffusion.transient not given: false (diffusion equilibrated at every "
                "instant, eq:reacdiff_spherical without its time derivative)"
            )
        if scenario.diffusion.transient and "initial_mu_bar" not in diffusion:
            notes.append(
                "diffusion.initial_mu_bar not given: 0 (the body starts in equilibrium "
                "with the bath)"
            )

    if not loading:
        notes.append("loading not given: free growth (no applied pressure, no shell)")
    shell = _table(loading, "shell")
    if shell and "Jc_over_J0" not in shell:
        notes.append("loading.shell.Jc_over_J0 not given: 1 (in contact with the shell from t = 0)")
    return notes


def default_notes(scenario: Scenario) -> list[str]:
    """The lines ``swellgrow run`` prints as ``note:`` for :func:`defaults_used`.

    The keys of :data:`CONSTITUTIVE_KEYS` (the paper's constitutive choices) share one
    line; every other defaulted key, which changes the problem solved (diffusion,
    compressibility, loading), has its own.
    """
    used = defaults_used(scenario)
    paper = [line for line in used if line.split(" ", 1)[0] in CONSTITUTIVE_KEYS]
    rest = [line for line in used if line not in paper]
    notes = list(rest)
    if paper:
        short = ", ".join(line.split(" (", 1)[0].replace(" not given:", " =") for line in paper)
        notes.append(f"defaults of the paper's constitutive law: {short}")
    return notes
