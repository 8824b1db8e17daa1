"""TOML configuration of ``swellgrow fit`` and ``swellgrow sweep``.

Both files name a *base scenario* (``scenario = "path.toml"``, relative to the
configuration file, or an inline ``[scenario]`` table) and a ``[parameters]`` table
whose entries are scenario parameters by short name (``eta``, ``chi``, ``n``, ...,
see :data:`SCENARIO_PARAMETERS`) or by dotted path (``"material.alpha"``).
Parameters are always the dimensionless groups of a scenario file; a physical base
scenario is converted to its dimensionless form first.

Every problem is a :class:`ConfigError` whose one-line message names the file and
the key (``fit.toml: parameters.eta.bounds: ...``).

Fit configuration (``swellgrow fit``)::

    scenario = "uniform_shell.toml"      # or an inline [scenario] table
    [[datasets]]                         # one or several
    name = "C"                           # default: the file name without extension
    file = "data/case_C.csv"             # relative to the configuration file
    loading = { shell = { ... } }        # optional: replaces the base [loading] ({}: free)
    burst_time = 10.35                   # optional: shell burst, in the data's time unit
    relative_error = 0.05                # optional, if the file has no error column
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

import copy
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swellgrow.analysis.data import TIME_UNITS
from swellgrow.errors import ParameterError

#: Short parameter names and their place in a (dimensionless) scenario mapping.
SCENARIO_PARAMETERS: dict[str, tuple[str, ...]] = {
    "chi": ("material", "chi"),
    "G_over_mustar": ("material", "G_over_mustar"),
    "K_over_G": ("material", "K_over_G"),
    "eta": ("material", "eta"),
    "dmu0_bar": ("material", "dmu0_bar"),
    "alpha": ("material", "alpha"),
    "tau_g_over_tau_d": ("diffusion", "tau_g_over_tau_d"),
    "pressure_over_G": ("loading", "pressure_over_G"),
    "pressure_over_Ph": ("loading", "pressure_over_Ph"),
    "Gc_over_G": ("loading", "shell", "Gc_over_G"),
    "B_over_A": ("loading", "shell", "B_over_A"),
    "n": ("loading", "shell", "n"),
    "Jc_over_J0": ("loading", "shell", "Jc_over_J0"),
    "burst_time": ("loading", "shell", "burst_time"),
    "n_cells": ("mesh", "n_cells"),
    "grading": ("mesh", "grading"),
}
#: Parameters that take integer values.
INTEGER_PARAMETERS = frozenset({"mesh.n_cells"})
#: Scenario sections a dotted parameter path may start with.
SECTIONS = ("material", "diffusion", "loading", "time", "mesh", "solver")
#: The growth time scale: not a scenario entry but the link between data and model times.
TIME_SCALE = "tau_g"
#: Sweep methods.
SWEEP_METHODS = ("grid", "latin_hypercube", "sobol", "sobol_sensitivity")
#: Time series a sweep can keep (common to both models).
SWEEP_SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")


class ConfigError(ParameterError):
    """A fit or sweep configuration is unreadable or has a missing or invalid entry."""


# ---------------------------------------------------------------------------
# typed access to TOML tables
# ---------------------------------------------------------------------------


class Table:
    """One table of a configuration file: typed getters with one-line errors.

    ``where`` is the file name used in messages, ``name`` the dotted key of the table
    (``""`` for the top level).  :meth:`finish` rejects keys that were never read.
    """

    def __init__(self, where: str, name: str, table: Any) -> None:
        if not isinstance(table, Mapping):
            raise ConfigError(f"{where}: {name or 'top level'}: expected a table, got {table!r}")
        self.where, self.name, self.table = where, name, dict(table)
        self.used: set[str] = set()

    def key(self, key: str) -> str:
        return f"{self.name}.{key}" if self.name else key

    def error(self, key: str | None, problem: str) -> ConfigError:
        label = self.key(key) if key is not None else (self.name or "top level")
        return ConfigError(f"{self.where}: {label}: {problem}")

    def has(self, key: str) -> bool:
        return key in self.table

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.table:
            if default is ...:
                raise self.error(key, "missing (required)")
            return default
        self.used.add(key)
        return self.table[key]

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        low: float | None = None,
        high: float | None = None,
        low_open: bool = False,
        allowed: str = "a finite number",
    ) -> float:
        value = self.raw(key, default)
        if key not in self.table:
            return value
        return self.check_number(key, value, low=low, high=high, low_open=low_open, allowed=allowed)

    def check_number(
        self,
        key: str,
        value: Any,
        *,
        low: float | None = None,
        high: float | None = None,
        low_open: bool = False,
        allowed: str = "a finite number",
    ) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"expected a number, got {value!r} ({allowed})")
        value = float(value)
        bad = not math.isfinite(value)
        bad = bad or (low is not None and (value < low or (low_open and value == low)))
        bad = bad or (high is not None and value > high)
        if bad:
            raise self.error(key, f"{value!r} is out of range ({allowed})")
        return value

    def integer(self, key: str, default: Any = ..., *, low: int = 1, high: int = 10**9) -> int:
        value = self.raw(key, default)
        if key not in self.table:
            return value
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise self.error(key, f"expected an integer from {low} to {high}, got {value!r}")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def string(self, key: str, choices: tuple[str, ...] | None = None, default: Any = ...) -> str:
        value = self.raw(key, default)
        if key not in self.table:
            return value
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"{value!r} is not one of {', '.join(repr(c) for c in choices)}")
        return value

    def number_list(self, key: str, *, min_len: int = 1) -> list[float]:
        value = self.raw(key)
        if not isinstance(value, list) or len(value) < min_len:
            raise self.error(key, f"expected a list of at least {min_len} numbers, got {value!r}")
        out = []
        for i, v in enumerate(value):
            out.append(self.check_number(f"{key}[{i}]", v))
        return out

    def string_list(self, key: str, default: Any = ...) -> list[str]:
        value = self.raw(key, default)
        if key not in self.table:
            return value
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(key, f"expected a non-empty list of strings, got {value!r}")
        return list(value)

    def sub(self, key: str, default: Any = ...) -> Table | None:
        value = self.raw(key, default)
        if key not in self.table and value is None:
            return None
        return Table(self.where, self.key(key), value)

    def finish(self) -> None:
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            known = ", ".join(sorted(self.used)) or "none"
            raise self.error(unknown[0], f"unknown key (keys used here: {known})")


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Read a TOML file; one-line :class:`ConfigError` when it cannot be read or parsed."""
    path = Path(path)
    try:
        # utf-8-sig: a byte order mark (Windows editors) is not TOML, but it is harmless
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise ConfigError(f"{path}: {what} file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not a {what} file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the {what} file ({exc.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML ({exc})") from None


# ---------------------------------------------------------------------------
# base scenario and parameter paths
# ---------------------------------------------------------------------------


def _inf(value: float) -> Any:
    return "inf" if value == math.inf else value


def scenario_mapping(scenario: Any) -> dict[str, Any]:
    """A dimensionless scenario mapping equivalent to a parsed :class:`Scenario`."""
    d = scenario.as_dict()
    out: dict[str, Any] = {"model": d["model"]}
    out["material"] = {k: _inf(v) for k, v in d["material"].items() if v is not None}
    diffusion = {k: _inf(v) for k, v in d["diffusion"].items() if v is not None}
    out["diffusion"] = diffusion
    loading: dict[str, Any] = {}
    for key, value in d["loading"].items():
        if value is None:
            continue
        if key == "shell":
            loading["shell"] = {k: _inf(v) for k, v in value.items() if v is not None}
        elif key == "pressure_history":
            loading[key] = [list(p) for p in value]
        else:
            loading[key] = value
    if loading:
        out["loading"] = loading
    out["time"] = {"t_end": d["time"]["t_end"], "output": list(d["time"]["output"])}
    solver = {k: v for k, v in d["solver"].items() if v is not None}
    if solver:
        out["solver"] = solver
    if d["model"] == "spherical":
        out["mesh"] = dict(d["mesh"])
    return out


def load_base_scenario(top: Table, base_dir: Path) -> dict[str, Any]:
    """The validated base scenario of a configuration, as a dimensionless mapping."""
    from swellgrow.scenario import ScenarioError, parse_scenario

    raw = top.raw("scenario")
    if isinstance(raw, str):
        path = (base_dir / raw).resolve() if not Path(raw).is_absolute() else Path(raw)
        data = read_toml(path, "scenario")
        label = f"{top.where}: scenario {raw}"
    elif isinstance(raw, Mapping):
        data = dict(raw)
        label = f"{top.where}: scenario"
    else:
        raise top.error("scenario", f"expected a file name or a table, got {raw!r}")
    try:
        scn = parse_scenario(data)
    except ScenarioError as exc:
        sep = "." if label.endswith("scenario") else ": "
        raise ConfigError(f"{label}{sep}{exc}") from None
    if scn.units is not None:  # physical units: the dimensionless form of it
        return scenario_mapping(scn)
    return copy.deepcopy(data)


def parameter_path(name: str) -> tuple[str, ...] | None:
    """The scenario path of a parameter name (short or dotted); ``None`` if unknown."""
    if name in SCENARIO_PARAMETERS:
        return SCENARIO_PARAMETERS[name]
    parts = tuple(name.split("."))
    if len(parts) >= 2 and parts[0] in SECTIONS and all(parts):
        return parts
    return None


def check_parameter_name(table: Table, name: str, *, allow_time_scale: bool = False) -> None:
    if allow_time_scale and name == TIME_SCALE:
        return
    if parameter_path(name) is None:
        known = ", ".join(list(SCENARIO_PARAMETERS) + ([TIME_SCALE] if allow_time_scale else []))
        raise table.error(
            name,
            f"unknown parameter (known: {known}; or a dotted scenario path such as "
            "'material.alpha')",
        )


def set_parameter(scn: dict[str, Any], name: str, value: float) -> bool:
    """Set parameter ``name`` in the scenario mapping ``scn`` (in place).

    Setting ``eta`` removes ``dmu0_bar`` and the other way round; ``n_cells`` is
    rounded to an integer.  Returns ``False`` (and changes nothing) for a shell
    parameter when the scenario has no ``[loading.shell]``.
    """
    path = parameter_path(name)
    if path is None:
        raise ConfigError(f"{name}: unknown parameter")
    if path[:2] == ("loading", "shell") and not isinstance(
        scn.get("loading", {}).get("shell"), Mapping
    ):
        return False
    node = scn
    for part in path[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = dict(child) if isinstance(child, Mapping) else {}
            node[part] = child
        node = child
    if ".".join(path) in INTEGER_PARAMETERS:
        value = int(round(value))
    else:
        value = float(value)
    node[path[-1]] = value
    if path == ("material", "eta"):
        node.pop("dmu0_bar", None)
    elif path == ("material", "dmu0_bar"):
        node.pop("eta", None)
    return True


def has_shell(scn: Mapping[str, Any]) -> bool:
    loading = scn.get("loading")
    return isinstance(loading, Mapping) and isinstance(loading.get("shell"), Mapping)


def is_shell_parameter(name: str) -> bool:
    path = parameter_path(name)
    return path is not None and path[:2] == ("loading", "shell")


# ---------------------------------------------------------------------------
# fit configuration
# ---------------------------------------------------------------------------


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

    tab = Table(where, f"datasets[{i}]", raw)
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
        sigma = ("relative", tab.number("relative_error", low=0.0, low_open=True, allowed="> 0"))
    elif tab.has("error"):
        sigma = ("absolute", tab.number("error", low=0.0, low_open=True, allowed="> 0"))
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
    lo, hi = _bounds(entry)
    log = entry.boolean("log", False)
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


def _bounds(entry: Table) -> tuple[float, float]:
    b = entry.number_list("bounds", min_len=2)
    if len(b) != 2 or not b[0] < b[1]:
        raise entry.error("bounds", f"expected [lower, upper] with lower < upper, got {b!r}")
    return b[0], b[1]


def parse_fit_config(
    data: Mapping[str, Any], *, where: str = "fit config", base_dir: str | Path = "."
) -> FitConfig:
    """Validate a fit configuration given as a mapping (the parsed TOML)."""
    base_dir = Path(base_dir)
    top = Table(where, "", data)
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
        if p.name == "tau_g_over_tau_d" and model == "uniform":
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
    if tab is None:
        return FitOptions()
    rtol = tab.number("rtol", None, low=1e-14, high=1e-3, allowed="1e-14 to 1e-3")
    step = tab.number("diff_step", None, low=1e-9, high=0.1, allowed="1e-9 to 0.1")
    if step is not None and rtol is not None and step < 10 * rtol:
        raise tab.error(
            "diff_step",
            f"{step:g} is too close to the solver tolerance rtol = {rtol:g}: finite "
            "differences would be dominated by the solver error (use >= 10 x rtol)",
        )
    opts = FitOptions(
        rtol=rtol,
        diff_step=step,
        residuals=tab.string("residuals", ("linear", "log"), default="linear"),
        absolute_sigma=tab.boolean("absolute_sigma", False),
        max_nfev=tab.integer("max_nfev", 100, low=1, high=100000),
        xtol=tab.number("xtol", 1e-6, low=0.0, high=1.0, allowed="0 to 1"),
        ftol=tab.number("ftol", 1e-6, low=0.0, high=1.0, allowed="0 to 1"),
        gtol=tab.number("gtol", 1e-8, low=0.0, high=1.0, allowed="0 to 1"),
        confidence=tab.number("confidence", 0.95, low=0.5, high=0.999, allowed="0.5 to 0.999"),
        curve_points=tab.integer("curve_points", 200, low=2, high=100000),
        workers=tab.integer("workers", 1, low=1, high=4096),
    )
    tab.finish()
    return opts


def _bayes_options(tab: Table | None) -> BayesOptions:
    if tab is None:
        return BayesOptions()
    steps = tab.integer("steps", 300, low=2, high=10**7)
    opts = BayesOptions(
        walkers=tab.integer("walkers", 0, low=0, high=100000),
        steps=steps,
        burn=tab.integer("burn", -1, low=-1, high=steps - 1),
        thin=tab.integer("thin", 1, low=1, high=steps),
        seed=tab.integer("seed", 0, low=0, high=2**63 - 1),
    )
    tab.finish()
    return opts


def load_fit_config(path: str | Path) -> FitConfig:
    """Read and validate a fit configuration file (paths in it relative to the file)."""
    path = Path(path)
    data = read_toml(path, "fit configuration")
    return parse_fit_config(data, where=str(path), base_dir=path.parent)


# ---------------------------------------------------------------------------
# sweep configuration
# ---------------------------------------------------------------------------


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
    log = entry.boolean("log", False)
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
    lo, hi = _bounds(entry)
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
    top = Table(where, "", data)
    base = load_base_scenario(top, Path(base_dir))
    sweep = top.sub("sweep", {})
    assert sweep is not None
    method = sweep.string("method", SWEEP_METHODS, default="grid")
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
    seed = sweep.integer("seed", 0, low=0, high=2**63 - 1)
    outputs = tuple(sweep.string_list("outputs", list(SWEEP_SERIES)))
    for i, name in enumerate(outputs):
        if name not in SWEEP_SERIES:
            raise sweep.error(f"outputs[{i}]", f"{name!r} is not one of {', '.join(SWEEP_SERIES)}")
    workers = sweep.integer("workers", 2, low=1, high=4096)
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
    from swellgrow.analysis.sensitivity import parse_output_spec

    outputs = tab.string_list("outputs")
    t_end = float(base["time"]["t_end"])
    for i, spec in enumerate(outputs):
        try:
            parse_output_spec(spec, model=base["model"], t_end=t_end)
        except ValueError as exc:
            raise tab.error(f"outputs[{i}]", str(exc)) from None
    opts = SensitivityOptions(
        outputs=tuple(outputs),
        second_order=tab.boolean("second_order", False),
        resamples=tab.integer("resamples", 100, low=10, high=100000),
        confidence=tab.number("confidence", 0.95, low=0.5, high=0.999, allowed="0.5 to 0.999"),
    )
    tab.finish()
    return opts


def load_sweep_config(path: str | Path) -> SweepConfig:
    """Read and validate a sweep configuration file (paths in it relative to the file)."""
    path = Path(path)
    data = read_toml(path, "sweep configuration")
    return parse_sweep_config(data, where=str(path), base_dir=path.parent)
