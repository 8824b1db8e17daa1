"""The sweep configuration of ``swellgrow sweep``: method, parameters, outputs.

Sweep configuration (``swellgrow sweep``)::

    scenario = "uniform_shell.toml"
    [sweep]
    method = "grid"        # grid | latin_hypercube | sobol | sobol_sensitivity
    points = 64            # sample size (sampled methods; base size N for Sobol indices)
    seed = 0
    outputs = ["J_over_J0", "Jg_mean"]   # time series to keep (default: all common ones)
    workers = 2            # default number of local processes (--workers overrides)
    [parameters.eta]
    values = [0.9, 0.95]   # grid: explicit values ...
    [parameters.chi]
    bounds = [0.5, 0.6]    # ... or bounds with steps (grid) / bounds (sampled methods)
    steps = 3
    log = false
    [sensitivity]          # method = "sobol_sensitivity" only
    outputs = ["J_over_J0@2.0", "J_over_J0@end", "arrest_time"]
    second_order = false
    resamples = 100
    confidence = 0.95
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swellgrow.analysis.config_base import (
    Table,
    check_parameter_name,
    has_shell,
    is_shell_parameter,
    load_base_scenario,
    read_bounds,
    read_toml,
)
from swellgrow.analysis.outputs import SWEEP_METHODS, SWEEP_SERIES, parse_output_spec

__all__ = [
    "SensitivityOptions",
    "SweepConfig",
    "SweepParameter",
    "load_sweep_config",
    "parse_sweep_config",
]


@dataclass(frozen=True)
class SweepParameter:
    """A swept parameter: explicit grid ``values`` or ``bounds`` (with ``steps`` on a grid)."""

    name: str
    values: tuple[float, ...] | None = None
    lower: float | None = None
    upper: float | None = None
    steps: int | None = None
    log: bool = False

    def grid(self) -> tuple[float, ...]:
        """The grid values (explicit, or ``steps`` points spaced evenly, in log if ``log``)."""
        import numpy as np

        if self.values is not None:
            return self.values
        assert self.lower is not None and self.upper is not None and self.steps is not None
        if self.log:
            pts = np.geomspace(self.lower, self.upper, self.steps)
        else:
            pts = np.linspace(self.lower, self.upper, self.steps)
        return tuple(float(v) for v in pts)


@dataclass(frozen=True)
class SensitivityOptions:
    """``[sensitivity]``: scalar outputs and the settings of the Sobol analysis."""

    outputs: tuple[str, ...]
    second_order: bool = False
    resamples: int = 100
    confidence: float = 0.95


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep configuration."""

    where: str
    base: dict[str, Any]
    parameters: tuple[SweepParameter, ...]
    method: str = "grid"
    points: int | None = None
    seed: int = 0
    outputs: tuple[str, ...] = SWEEP_SERIES
    workers: int = 2
    sensitivity: SensitivityOptions | None = None

    @property
    def model(self) -> str:
        return self.base["model"]


def _sweep_parameter(params: Table, name: str, method: str) -> SweepParameter:
    check_parameter_name(params, name)
    if not isinstance(params.table.get(name), Mapping):
        raise params.error(
            name,
            "expected a table (values = [...] or bounds = [lo, hi]), got "
            f"{params.table.get(name)!r}",
        )
    entry = params.sub(name)
    assert entry is not None
    log = entry.boolean("log", SweepParameter.log)
    if entry.has("values"):
        if method != "grid":
            raise entry.error("values", f"method {method!r} samples within bounds = [lo, hi]")
        for key in ("bounds", "steps"):
            if entry.has(key):
                raise entry.error(key, "give either values = [...] or bounds with steps")
        values = tuple(entry.number_list("values"))
        entry.finish()
        return SweepParameter(name=name, values=values, log=log)
    if not entry.has("bounds"):
        raise entry.error(None, "give values = [...] or bounds = [lower, upper]")
    lo, hi = read_bounds(entry)
    if log and not lo > 0:
        raise entry.error("bounds", f"log = true needs positive bounds, got [{lo!r}, {hi!r}]")
    steps = None
    if method == "grid":
        steps = entry.integer("steps", low=1, high=100000)
    elif entry.has("steps"):
        raise entry.error("steps", f"method {method!r} takes sweep.points, not steps")
    entry.finish()
    return SweepParameter(name=name, lower=lo, upper=hi, steps=steps, log=log)


def parse_sweep_config(
    data: Mapping[str, Any], *, where: str = "sweep config", base_dir: str | Path = "."
) -> SweepConfig:
    """Validate a sweep configuration given as a mapping (the parsed TOML)."""
    top = Table("", data, where=where)
    base = load_base_scenario(top, Path(base_dir))
    sweep = top.sub("sweep", {})
    assert sweep is not None
    method = sweep.string("method", SWEEP_METHODS, default=SweepConfig.method)
    points = None
    if method != "grid":
        points = sweep.integer("points", low=2, high=10**8)
        if method in ("sobol", "sobol_sensitivity") and points & (points - 1):
            up = 1 << points.bit_length()
            raise sweep.error(
                "points",
                f"method {method!r} needs a power of 2 for its balance properties, got "
                f"{points} (e.g. {up // 2} or {up})",
            )
    elif sweep.has("points"):
        raise sweep.error("points", "a grid has the points of its parameters' values/steps")
    seed = sweep.integer("seed", SweepConfig.seed, low=0, high=2**63 - 1)
    outputs = tuple(sweep.string_list("outputs", list(SweepConfig.outputs)))
    for i, name in enumerate(outputs):
        if name not in SWEEP_SERIES:
            raise sweep.error("outputs", f"{name!r} is not one of {', '.join(SWEEP_SERIES)}", i)
    workers = sweep.integer("workers", SweepConfig.workers, low=1, high=4096)
    sweep.finish()
    params = top.sub("parameters")
    assert params is not None
    if not params.table:
        raise params.error(None, "no parameter to sweep")
    parameters = tuple(_sweep_parameter(params, name, method) for name in list(params.table))
    params.finish()
    for p in parameters:
        if is_shell_parameter(p.name) and not has_shell(base):
            raise params.error(p.name, "the base scenario has no [loading.shell]")
    names = {p.name for p in parameters}
    if {"eta", "dmu0_bar"} <= names:
        raise params.error("dmu0_bar", "sweep only one of eta and dmu0_bar")
    sens = None
    sens_tab = top.sub("sensitivity", None)
    if method == "sobol_sensitivity":
        if sens_tab is None:
            raise top.error("sensitivity", 'method "sobol_sensitivity" needs a [sensitivity] table')
        sens = _sensitivity(sens_tab, base)
        # keep every series a sensitivity output reads
        needed = [spec.partition("@")[0] for spec in sens.outputs if "@" in spec]
        outputs = outputs + tuple(dict.fromkeys(n for n in needed if n not in outputs))
    elif sens_tab is not None:
        raise top.error("sensitivity", 'applies to method = "sobol_sensitivity" only')
    top.finish()
    return SweepConfig(
        where=where,
        base=base,
        parameters=parameters,
        method=method,
        points=points,
        seed=seed,
        outputs=outputs,
        workers=workers,
        sensitivity=sens,
    )


def _sensitivity(tab: Table, base: Mapping[str, Any]) -> SensitivityOptions:
    outputs = tab.string_list("outputs")
    t_end = float(base["time"]["t_end"])
    for i, spec in enumerate(outputs):
        try:
            parse_output_spec(spec, model=base["model"], t_end=t_end)
        except ValueError as exc:
            raise tab.error("outputs", str(exc), i) from None
    opts = SensitivityOptions(
        outputs=tuple(outputs),
        second_order=tab.boolean("second_order", SensitivityOptions.second_order),
        resamples=tab.integer("resamples", SensitivityOptions.resamples, low=10, high=100000),
        confidence=tab.number(
            "confidence",
            SensitivityOptions.confidence,
            low=0.5,
            high=0.999,
            allowed="0.5 to 0.999",
        ),
    )
    tab.finish()
    return opts


def load_sweep_config(path: str | Path) -> SweepConfig:
    """Read and validate a sweep configuration file (paths in it relative to the file)."""
    path = Path(path)
    data = read_toml(path, "sweep configuration")
    return parse_sweep_config(data, where=str(path), base_dir=path.parent)
