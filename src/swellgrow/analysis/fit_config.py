"""The fit configuration of ``swellgrow fit``: datasets, free and fixed parameters.

Fit configuration (``swellgrow fit``)::

    scenario = "uniform_shell.toml"      # or an inline [scenario] table
    [[datasets]]                         # one or several
    name = "C"                           # default: the file name without extension
    file = "data/case_C.csv"             # relative to the configuration file
    loading = { shell = { ... } }        # optional: replaces the base [loading] ({}: free)
    burst_time = 10.35                   # optional: shell burst, in the data's time unit
    relative_error = 0.05                # optional, if the file has no error column (the
                                         #   optimiser sees the residuals scaled to order
                                         #   one; errors above 6.7e153 are refused)
    # error = 0.1                        #   (or an absolute 1-sigma error)
    [parameters.eta]                     # free: initial value and bounds
    initial = 0.95
    bounds = [0.9, 0.99]
    [parameters.tau_g_over_tau_d]
    bounds = [100.0, 10000.0]
    log = true                           # fit log10 of the parameter
    [parameters.tau_g]                   # the growth time scale, for physical data times
    initial = 1.0
    bounds = [0.5, 2.0]
    unit = "day"                         # s | hour | day (default: the data's unit)
    [parameters.chi]
    value = 0.6                          # fixed: overrides the base scenario
    [fit]                                # all optional
    rtol = 1e-6            # solver tolerance during the fit (default per model)
    diff_step = 1e-4       # relative finite-difference step (default 100 x rtol)
    residuals = "linear"   # or "log" (log of the data and model values)
    absolute_sigma = false # true: errors are absolute, no rescaling by chi2_red
    max_nfev = 100
    xtol = 1e-6            # least_squares tolerances (ftol 1e-6, gtol 1e-8)
    confidence = 0.95
    curve_points = 200
    workers = 1            # processes for the solves of a Jacobian (--workers overrides)
    [bayes]                              # optional, used by --bayes
    walkers = 16
    steps = 300
    burn = 100
    seed = 0
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swellgrow.analysis.config_base import (
    TIME_SCALE,
    Table,
    check_parameter_name,
    is_shell_parameter,
    load_base_scenario,
    parameter_path,
    read_bounds,
    read_toml,
)
from swellgrow.analysis.data import MIN_ERROR, TIME_UNITS

__all__ = [
    "RESIDUALS",
    "BayesOptions",
    "DatasetSpec",
    "FitConfig",
    "FitOptions",
    "FreeParameter",
    "load_fit_config",
    "parse_fit_config",
]

#: How residuals are formed: of the values, or of their logarithms.
RESIDUALS = ("linear", "log")


def _infinitely_fast_diffusion(model: str) -> bool:
    # asked of the model (an unknown name is reported where the model is checked)
    from swellgrow.models.registry import MODELS

    return model in MODELS and not MODELS[model].resolves_diffusion


@dataclass(frozen=True)
class FreeParameter:
    """A parameter to be estimated: initial value, bounds, log scale, unit (tau_g only)."""

    name: str
    initial: float
    lower: float
    upper: float
    log: bool = False
    unit: str | None = None


@dataclass(frozen=True)
class DatasetSpec:
    """One dataset of a fit: the data and how its scenario differs from the base."""

    name: str
    data: Any  # swellgrow.analysis.data.ExperimentalData
    loading: dict[str, Any] | None = None
    burst_time: float | None = None
    sigma: tuple[str, float] | None = None  # ("relative" | "absolute", value)


@dataclass(frozen=True)
class FitOptions:
    """``[fit]``: solver accuracy and the least-squares settings."""

    rtol: float | None = None
    diff_step: float | None = None
    residuals: str = "linear"
    absolute_sigma: bool = False
    max_nfev: int = 100
    xtol: float = 1e-6
    ftol: float = 1e-6
    gtol: float = 1e-8
    confidence: float = 0.95
    curve_points: int = 200
    workers: int = 1


@dataclass(frozen=True)
class BayesOptions:
    """``[bayes]``: the emcee ensemble (walkers ``0``: chosen from the parameter count)."""

    walkers: int = 0
    steps: int = 300
    burn: int = -1  # -1: a quarter of the steps
    thin: int = 1
    seed: int = 0


@dataclass(frozen=True)
class FitConfig:
    """A validated fit configuration."""

    where: str
    base: dict[str, Any]
    datasets: tuple[DatasetSpec, ...]
    free: tuple[FreeParameter, ...]
    fixed: dict[str, float] = field(default_factory=dict)
    tau_g: float | None = None  # fixed time scale in seconds
    tau_g_unit: str | None = None
    options: FitOptions = field(default_factory=FitOptions)
    bayes: BayesOptions = field(default_factory=BayesOptions)

    @property
    def model(self) -> str:
        return self.base["model"]


def _dataset(where: str, base_dir: Path, i: int, raw: Any) -> DatasetSpec:
    from swellgrow.analysis.data import read_data

    tab = Table(f"datasets[{i}]", raw, where=where)
    file = tab.string("file")
    path = Path(file) if Path(file).is_absolute() else base_dir / file
    data = read_data(path)
    name = tab.string("name", default=path.stem)
    loading = tab.raw("loading", None)
    if loading is not None and not isinstance(loading, Mapping):
        raise tab.error(
            "loading", f"expected a table (it replaces the base [loading]), got {loading!r}"
        )
    burst = tab.number("burst_time", None, low=0.0, allowed="a time >= 0 in the data's unit")
    sigma = None
    if tab.has("relative_error") and tab.has("error"):
        raise tab.error(None, "give at most one of relative_error and error")
    if tab.has("relative_error"):
        sigma = (
            "relative",
            tab.number("relative_error", low=MIN_ERROR, allowed=f">= {MIN_ERROR:g}"),
        )
    elif tab.has("error"):
        sigma = ("absolute", tab.number("error", low=MIN_ERROR, allowed=f">= {MIN_ERROR:g}"))
    if sigma is not None and data.error is not None:
        raise tab.error(
            "relative_error" if sigma[0] == "relative" else "error",
            f"{path.name} already has an error column",
        )
    tab.finish()
    return DatasetSpec(
        name=name,
        data=data,
        loading=copy.deepcopy(dict(loading)) if loading is not None else None,
        burst_time=burst,
        sigma=sigma,
    )


def _free_or_fixed(tab: Table, name: str, default_unit: str | None) -> FreeParameter | float:
    if not isinstance(tab.table.get(name), Mapping):
        raise tab.error(
            name,
            f"expected a table (value = ... or bounds = [lo, hi]), got {tab.table.get(name)!r}",
        )
    entry = tab.sub(name)
    assert entry is not None
    unit = None
    if name == TIME_SCALE:
        units = tuple(u for u in TIME_UNITS if u != "tau_g")
        unit = entry.string("unit", units, default=default_unit)
        if unit is None:
            raise entry.error("unit", f"missing: the unit of tau_g ({', '.join(units)})")
    elif entry.has("unit"):
        raise entry.error("unit", "only tau_g has a unit (scenario parameters are dimensionless)")
    if entry.has("value"):
        for key in ("initial", "bounds", "log"):
            if entry.has(key):
                raise entry.error(key, "a fixed parameter (value = ...) takes no " + key)
        value = entry.number("value")
        if name == TIME_SCALE and not value > 0:
            raise entry.error("value", f"tau_g must be > 0, got {value!r}")
        entry.finish()
        return value * (TIME_UNITS[unit] or 1.0) if name == TIME_SCALE else value
    if not entry.has("bounds"):
        raise entry.error(None, "give value = ... (fixed) or bounds = [lower, upper] (free)")
    lo, hi = read_bounds(entry)
    log = entry.boolean("log", FreeParameter.log)
    if log and not lo > 0:
        raise entry.error("bounds", f"log = true needs positive bounds, got [{lo!r}, {hi!r}]")
    if name == TIME_SCALE and not lo > 0:
        raise entry.error("bounds", f"tau_g must be > 0, got [{lo!r}, {hi!r}]")
    if name == "eta" and not hi < 1:
        raise entry.error("bounds", f"eta must stay below 1 (growth infeasible), got {hi!r}")
    default = math.sqrt(lo * hi) if log else 0.5 * (lo + hi)
    initial = entry.number("initial", default)
    if not lo <= initial <= hi:
        raise entry.error("initial", f"{initial!r} is outside the bounds [{lo!r}, {hi!r}]")
    entry.finish()
    return FreeParameter(name=name, initial=initial, lower=lo, upper=hi, log=log, unit=unit)


def parse_fit_config(
    data: Mapping[str, Any], *, where: str = "fit config", base_dir: str | Path = "."
) -> FitConfig:
    """Validate a fit configuration given as a mapping (the parsed TOML)."""
    base_dir = Path(base_dir)
    top = Table("", data, where=where)
    base = load_base_scenario(top, base_dir)
    model = base["model"]
    raw_sets = top.raw("datasets")
    if not isinstance(raw_sets, list) or not raw_sets:
        raise top.error("datasets", "expected one or more [[datasets]] tables")
    datasets = tuple(_dataset(where, base_dir, i, r) for i, r in enumerate(raw_sets))
    names = [d.name for d in datasets]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise top.error("datasets", f"duplicate dataset name {dup[0]!r} (set name = ...)")

    physical = sorted({d.data.time_unit for d in datasets if d.data.time_unit != "tau_g"})
    params = top.sub("parameters")
    assert params is not None
    free: list[FreeParameter] = []
    fixed: dict[str, float] = {}
    tau_g = None
    tau_g_unit = physical[0] if len(physical) == 1 else None
    for name in list(params.table):
        check_parameter_name(params, name, allow_time_scale=True)
        if parameter_path(name) in (("mesh", "n_cells"),):
            raise params.error(
                name, "an integer setting cannot be fitted; set it in [scenario.mesh]"
            )
        got = _free_or_fixed(params, name, tau_g_unit)
        if isinstance(got, FreeParameter):
            free.append(got)
            if name == TIME_SCALE:
                tau_g_unit = got.unit
        elif name == TIME_SCALE:
            tau_g = got
            tau_g_unit = params.table[name].get("unit", tau_g_unit)
        else:
            fixed[name] = got
    params.finish()
    if not free:
        raise params.error(None, "no free parameter (give bounds = [lower, upper] to one)")
    free_names = {p.name for p in free} | set(fixed)
    if {"eta", "dmu0_bar"} <= free_names:
        raise params.error("dmu0_bar", "give only one of eta and dmu0_bar")
    has_tau = tau_g is not None or any(p.name == TIME_SCALE for p in free)
    if physical and not has_tau:
        raise params.error(
            TIME_SCALE,
            f"missing: the data times are in {', '.join(physical)}; give [parameters.tau_g] "
            "with value = ... (fixed) or bounds = [...] (free), and unit",
        )
    if not physical and has_tau:
        raise params.error(TIME_SCALE, "the data times are already in units of tau_g")
    for p in free:
        if is_shell_parameter(p.name):
            scenarios = [
                d.loading if d.loading is not None else base.get("loading") for d in datasets
            ]
            if not any(
                isinstance(s, Mapping) and isinstance(s.get("shell"), Mapping) for s in scenarios
            ):
                raise params.error(p.name, "no dataset has a shell ([loading.shell])")
        if p.name == "tau_g_over_tau_d" and _infinitely_fast_diffusion(model):
            raise params.error(p.name, "the uniform model has infinitely fast diffusion")
    for d in datasets:
        loading = d.loading if d.loading is not None else base.get("loading")
        shell = loading.get("shell") if isinstance(loading, Mapping) else None
        if d.burst_time is not None and not isinstance(shell, Mapping):
            raise top.error("datasets", f"dataset {d.name!r}: burst_time needs a shell loading")

    options = _fit_options(top.sub("fit", None))
    bayes = _bayes_options(top.sub("bayes", None))
    top.finish()
    return FitConfig(
        where=where,
        base=base,
        datasets=datasets,
        free=tuple(free),
        fixed=fixed,
        tau_g=tau_g,
        tau_g_unit=tau_g_unit,
        options=options,
        bayes=bayes,
    )


def _fit_options(tab: Table | None) -> FitOptions:
    d = FitOptions()  # the defaults, written once: in the dataclass
    if tab is None:
        return d
    rtol = tab.number("rtol", d.rtol, low=1e-14, high=1e-3, allowed="1e-14 to 1e-3")
    step = tab.number("diff_step", d.diff_step, low=1e-9, high=0.1, allowed="1e-9 to 0.1")
    if step is not None and rtol is not None and step < 10 * rtol:
        raise tab.error(
            "diff_step",
            f"{step:g} is too close to the solver tolerance rtol = {rtol:g}: finite "
            "differences would be dominated by the solver error (use >= 10 x rtol)",
        )
    opts = FitOptions(
        rtol=rtol,
        diff_step=step,
        residuals=tab.string("residuals", RESIDUALS, default=d.residuals),
        absolute_sigma=tab.boolean("absolute_sigma", d.absolute_sigma),
        max_nfev=tab.integer("max_nfev", d.max_nfev, low=1, high=100000),
        xtol=tab.number("xtol", d.xtol, low=0.0, high=1.0, allowed="0 to 1"),
        ftol=tab.number("ftol", d.ftol, low=0.0, high=1.0, allowed="0 to 1"),
        gtol=tab.number("gtol", d.gtol, low=0.0, high=1.0, allowed="0 to 1"),
        confidence=tab.number(
            "confidence", d.confidence, low=0.5, high=0.999, allowed="0.5 to 0.999"
        ),
        curve_points=tab.integer("curve_points", d.curve_points, low=2, high=100000),
        workers=tab.integer("workers", d.workers, low=1, high=4096),
    )
    tab.finish()
    return opts


def _bayes_options(tab: Table | None) -> BayesOptions:
    d = BayesOptions()
    if tab is None:
        return d
    steps = tab.integer("steps", d.steps, low=2, high=10**7)
    opts = BayesOptions(
        walkers=tab.integer("walkers", d.walkers, low=0, high=100000),
        steps=steps,
        burn=tab.integer("burn", d.burn, low=-1, high=steps - 1),
        thin=tab.integer("thin", d.thin, low=1, high=steps),
        seed=tab.integer("seed", d.seed, low=0, high=2**63 - 1),
    )
    tab.finish()
    return opts


def load_fit_config(path: str | Path) -> FitConfig:
    """Read and validate a fit configuration file (paths in it relative to the file)."""
    path = Path(path)
    data = read_toml(path, "fit configuration")
    return parse_fit_config(data, where=str(path), base_dir=path.parent)
