"""What every model offers the layers above: the ``Model`` protocol and the ``Result`` base.

A model is a plug-in (see :mod:`swellgrow.models.registry`): it declares what the
scenario reader, io, the command line and the analyses need to know about it
(``has_profiles``, ``supports_checkpoint``, ...), instead of those layers comparing
model names.  Its result derives from :class:`Result`: the time series by name
(``series``), the profiles (``profiles``, empty without any), ``to_dict()`` and
``to_xarray()``, all with one signature for every model.
"""

from __future__ import annotations

import json
import math
import numbers
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from swellgrow.errors import ParameterError, SwellgrowError
from swellgrow.scenario.model_rules import OPTIONAL_SCENARIO_KEYS  # noqa: F401 (re-export)

if TYPE_CHECKING:
    from swellgrow.scenario.schema import Scenario

__all__ = [
    "MAX_CHECKPOINTS",
    "Model",
    "Result",
    "SCENARIO_COORDS",
    "checkpoint_times",
    "flag_meanings",
    "presented",
    "scenario_coordinates",
    "strict_dumps",
]

#: Most checkpoints one run may write: each rewrites the result files, so more would
#: spend the run writing files instead of integrating.
MAX_CHECKPOINTS = 1000

#: How to install what ``to_xarray`` and NetCDF output need.
INSTALL_HINT = 'pip install "swellgrow[io]"'


@runtime_checkable
class Model(Protocol):
    """A boundary value problem: a scenario in, a :class:`Result` out.

    Attributes say what the layers above would otherwise infer from the name.
    """

    #: the scenario's ``model = "..."``
    name: str
    #: its results have profiles over the radius (a ``profiles.csv`` is written)
    has_profiles: bool
    #: ``solve`` takes ``checkpoint_every``, ``on_checkpoint`` and ``resume``
    supports_checkpoint: bool
    #: ``solve`` calls ``progress(t)`` (worth a progress line: the run takes a while)
    reports_progress: bool
    #: ``diffusion.tau_g_over_tau_d`` is meaningful (finite values allowed)
    resolves_diffusion: bool
    #: the optional scenario keys it honours (others of ``OPTIONAL_SCENARIO_KEYS`` are refused)
    scenario_keys: frozenset[str]
    #: its scenario has a ``[mesh]`` section
    uses_mesh: bool
    #: the event times its results report (``events`` keys)
    event_names: tuple[str, ...]
    #: ``solver.rtol`` a fit uses unless told (``None``: the model's own default)
    default_fit_rtol: float | None
    #: a fit that sets rtol sets atol to the same value (differential unknowns are logarithms)
    fit_atol_follows_rtol: bool
    #: description of every time-series column (``t`` first), all dimensionless
    series_columns: dict[str, str]
    #: description of every profile column (``t``, ``R`` first); empty without profiles
    profile_columns: dict[str, str]
    #: series a result has only when its scenario asks for them (empty: none)
    optional_series_columns: dict[str, str]
    #: ``solve`` takes ``on_output`` to write fields (ParaView files under ``run --out``)
    field_output: bool
    #: the class of what ``solve`` returns (its ``MODEL`` is ``name``)
    result_type: type[Result]

    def solve(
        self, scenario: Any, progress: Callable[[float], None] | None = None, **options: Any
    ) -> Result:
        """Run ``scenario``; ``options`` as the model documents (refused if unknown)."""
        ...


class Result:
    """Base of every model's result: series by name, profiles, ``to_dict``, ``to_xarray``.

    A subclass sets ``MODEL`` (its model's name), ``SERIES`` (the time series after
    ``t``, attributes of the result), ``COLUMNS`` (their descriptions) and
    ``PROFILE_COLUMNS``; it has the attributes ``t``, ``profiles`` (a dict of
    ``(n_times, n_cells)`` arrays, empty without profiles), ``complete`` and
    ``message``, and implements :meth:`_meta` (the rest of its dict, in order).
    """

    MODEL: ClassVar[str] = ""
    SERIES: ClassVar[tuple[str, ...]] = ()
    COLUMNS: ClassVar[dict[str, str]] = {}
    PROFILE_COLUMNS: ClassVar[dict[str, str]] = {}

    t: np.ndarray
    complete: bool
    message: str

    @property
    def series(self) -> dict[str, np.ndarray]:
        """The time series by name, ``t`` first (the columns of ``timeseries.csv``)."""
        return {"t": self.t, **{key: getattr(self, key) for key in self.SERIES}}

    def _meta(self) -> dict[str, Any]:  # pragma: no cover - every result has one
        raise NotImplementedError

    def _profile_dict(self) -> dict[str, Any]:
        """``R`` and ``profiles`` as lists (nothing for a result without profiles)."""
        return {}

    def to_dict(self, profiles: bool = True) -> dict[str, Any]:
        """Plain lists and numbers (JSON-ready with :func:`strict_dumps`).

        ``profiles=False`` leaves out the profiles (a sweep keeps only the series).
        """
        out: dict[str, Any] = {"model": self.MODEL, "t": self.t.tolist()}
        for key in self.SERIES:
            out[key] = getattr(self, key).tolist()
        if profiles:
            out.update(self._profile_dict())
        out.update(self._meta())
        return out

    def to_xarray(self, scenario: Scenario | None = None):
        """An :class:`xarray.Dataset` of the result, CF-1.10 conformant (the ``io`` extra).

        Coordinates: ``time``; with profiles also ``R`` (the dry reference radius of
        the cell centres, over ``R0``) and ``r`` (the current radius over ``R0``, over
        ``time`` and ``R``); and one scalar coordinate per scenario parameter (see
        :data:`SCENARIO_COORDS`: ``chi``, ``G_over_mustar``, ``eta``,
        ``tau_g_over_tau_d``, ``K_over_G``, ``pressure_over_G``, ...; ``NaN`` where
        the scenario leaves it undefined; ``transient`` 1 or 0, ``n_cells``, and the
        named choices ``solid`` and ``mobility`` as CF flags, their codes explained by
        ``flag_values`` and ``flag_meanings``), so that ``xr.concat(runs, dim="run")``
        keeps each run's scenario.  Every variable and coordinate has ``long_name``
        and ``units`` (and ``description``, the same text); the global attribute
        ``Conventions`` is ``"CF-1.10"``.

        Times: a physical scenario reports them in the unit of its ``time.t_end``
        (pint's name of it, e.g. ``"day"``, ``"hour"``: pint and UDUNITS parse both),
        with ``tau_g_seconds`` on ``time`` and a coordinate ``time_over_tau_g``.  A
        dimensionless one (or ``scenario=None``) reports ``t / tau_g`` with units
        ``"1"`` and the attribute ``time_scale = "tau_g"``.  All other variables are
        dimensionless (units ``"1"``; stresses and pressures over ``G``, ``mu`` over
        ``mu*``, as their ``long_name`` says), so ``ds.pint.quantify()`` (pint-xarray)
        accepts every result.

        The global attributes hold the scenario (JSON, when given), the derived
        groups, the solver statistics, the events, whether the run is complete and
        the version.  See :func:`presented` for the time conversion.
        """
        xr = _xarray()
        data_vars, coords, attrs = self.cf_content(scenario)
        return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)

    def cf_content(self, scenario: Scenario | None = None) -> tuple[dict, dict, dict[str, Any]]:
        """What :meth:`to_xarray` holds, as plain data: ``(data_vars, coords, attrs)``.

        Each variable is ``(dims, numpy array, attributes)``; no xarray is needed (the
        NetCDF writer of :mod:`swellgrow.io.netcdf` encodes it directly).
        """
        import numpy as np

        d = presented(self.to_dict(), scenario)
        physical = "t_over_tau_g" in d
        coords: dict[str, Any] = {"time": (("time",), d["t"], _time_attrs(d, physical))}
        if physical:
            coords["time_over_tau_g"] = (("time",), d["t_over_tau_g"], _attrs("time / tau_g"))
        data_vars: dict[str, Any] = {}
        for name, text in self.COLUMNS.items():
            if name != "t":
                data_vars[name] = (("time",), d[name], _attrs(text))
        if "profiles" in d:
            cols = self.PROFILE_COLUMNS
            coords["R"] = (("R",), d["R"], _attrs(cols["R"]))
            for name, values in d["profiles"].items():
                # the current radius is where a profile sits, not a field: a coordinate
                target, key = (coords, "r") if name == "r" else (data_vars, f"profile_{name}")
                target[key] = (("time", "R"), values, _attrs(cols.get(name, name)))
        flags = flag_meanings()
        for name, (value, text) in scenario_coordinates(d, scenario).items():
            attrs_ = _attrs(text, "s" if name == "tau_g_seconds" else "1")
            if name in flags:
                attrs_["flag_values"] = np.arange(len(flags[name]), dtype=float)
                attrs_["flag_meanings"] = " ".join(flags[name])
            coords[name] = ((), value, attrs_)
        version = sys.modules["swellgrow"].__version__
        attrs = {
            "Conventions": "CF-1.10",
            "title": f"swellgrow {d['model']} model run",
            "source": f"swellgrow {version} ({d['model']} model)",
            "references": "Chockalingam & Cohen, J. Mech. Phys. Solids (2024) 105627, "
            "doi:10.1016/j.jmps.2024.105627",
            # the package's version: models sit below the package's top level in the layers
            "swellgrow_version": version,
            "scenario": strict_dumps(None if scenario is None else scenario.source),
            "derived_parameters": strict_dumps(d["parameters"]),
            "solver_statistics": strict_dumps(d["stats"]),
            "events": strict_dumps(d.get("events", {})),
            "complete": int(bool(d["complete"])),
            "message": d.get("message", ""),
            "time_unit": d["t_unit"],
        }
        if "units" in d:
            attrs["unit_conversion"] = strict_dumps(d["units"])

        def arrays(variables: dict[str, Any]) -> dict[str, Any]:
            return {k: (dims, np.asarray(v), a) for k, (dims, v, a) in variables.items()}

        return arrays(data_vars), arrays(coords), attrs


#: The scalar coordinates of every run's dataset (``to_xarray``): the scenario
#: parameters that tell runs apart, with what they mean.  All dimensionless but
#: ``tau_g_seconds``; ``NaN`` where a run does not define one (every run has all of
#: them, so ``xr.concat`` over runs of either model keeps them all).
SCENARIO_COORDS: dict[str, str] = {
    "chi": "Flory-Huggins mixing parameter chi",
    "G_over_mustar": "shear modulus over the osmotic modulus, G / mu*",
    "K_over_G": "bulk over shear modulus, K / G (inf: incompressible)",
    "eta": "conversion energy ratio eta = Delta mu_0 / Delta mu_0^c",
    "dmu0_bar": "conversion energy Delta mu_0 / mu*",
    "alpha": "growth-law exponent alpha",
    "solid_n": "weight of I2 in the solid's energy (0: neo-Hookean)",
    "tau_g_over_tau_d": "growth over diffusion time scale, tau_g / tau_d (inf: fast diffusion)",
    "pressure_over_G": "constant applied pressure P_b / G (NaN: shell or pressure history)",
    "pressure_over_Ph": "constant applied pressure over the homeostatic pressure, P_b / P_h",
    "Gc_over_G": "shell shear modulus over G, G_c / G (NaN: no shell)",
    "B_over_A": "shell outer over inner radius, B / A (NaN: no shell)",
    "shell_n": "shell Mooney-Rivlin weight n (NaN: no shell)",
    "Jc_over_J0": "volume ratio at contact with the shell, J_c / J_0 (NaN: no shell)",
    "tau_g_seconds": "growth time scale tau_g in seconds (NaN: dimensionless scenario)",
    "transient": "transient diffusion (1: eq:reacdiff_dimlss; 0: equilibrated; NaN: none)",
    "n_cells": "cells of the spherical model's radial mesh (NaN: no radial mesh)",
    "solid": "solid free energy, as a flag (flag_values, flag_meanings)",
    "mobility": "mobility law h(Js) of eq:mstardef, as a flag (flag_values, flag_meanings)",
}


def flag_meanings() -> dict[str, tuple[str, ...]]:
    """The choices of the flag coordinates of :data:`SCENARIO_COORDS`, in code order.

    A name-valued scenario key (``material.solid``, ``material.mobility``) is kept as a
    number so that the result stays numeric (pint-xarray quantifies it, the NetCDF
    writer needs no string encoding); its code ``i`` means ``choices[i]`` (CF's
    ``flag_values`` and ``flag_meanings``).
    """
    from swellgrow.physics.growth_laws import MOBILITY
    from swellgrow.physics.law import SOLIDS

    return {"solid": tuple(SOLIDS), "mobility": tuple(MOBILITY)}


def _attrs(text: str, units: str = "1") -> dict[str, str]:
    return {"long_name": text, "units": units, "description": text}


def _time_attrs(d: dict[str, Any], physical: bool) -> dict[str, Any]:
    if physical:
        out = _attrs("time since the start of the run", d["t_unit"])
        out["tau_g_seconds"] = float(d["units"]["tau_g_seconds"])
    else:
        # "tau_g" is no unit pint or UDUNITS know: time is a pure number, in tau_g
        out = _attrs("time over tau_g")
        out["time_scale"] = "tau_g"
    out["axis"] = "T"
    return out


def _number(value: Any) -> float:
    """``value`` as a float coordinate: ``"inf"`` spellings and ``None`` (``NaN``) too."""
    if value is None:
        return math.nan
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return math.nan
    if isinstance(value, numbers.Real):
        return float(value)
    return math.nan


def scenario_coordinates(
    d: dict[str, Any], scenario: Scenario | None
) -> dict[str, tuple[float, str]]:
    """The scalar coordinates of :data:`SCENARIO_COORDS`: ``name -> (value, long_name)``.

    ``d`` is the result's dict (its ``parameters``, the groups the model derived,
    take precedence); ``scenario`` fills in the loading, which the parameters do not
    all repeat.  ``scenario=None`` leaves what only it knows at ``NaN``.
    """
    par = d.get("parameters", {})
    model = d.get("model")
    mat = load = shell = diff = units = None
    if scenario is not None:
        mat, load, diff, units = (
            scenario.material,
            scenario.loading,
            scenario.diffusion,
            scenario.units,
        )
        shell = load.shell

    def pick(key: str, spec: Any) -> float:
        # the derived group first, then the scenario's field of that name
        if key in par:
            return _number(par[key])
        return math.nan if spec is None else _number(getattr(spec, key))

    out = {key: pick(key, mat) for key in ("chi", "G_over_mustar", "K_over_G", "eta")}
    out["dmu0_bar"] = pick("dmu0_bar", mat)
    out["alpha"] = pick("alpha", mat)
    out["solid_n"] = pick("solid_n", mat)
    out["tau_g_over_tau_d"] = pick("tau_g_over_tau_d", diff)
    pb = pick("pressure_over_G", load)
    p_ratio = pick("pressure_over_Ph", load)
    p_h = _number(par.get("P_homeostatic"))
    if load is not None and load.is_free:
        pb = 0.0
    if shell is not None or (load is not None and load.pressure_history is not None):
        # the pressure varies in time (the series ``pressure`` has it): no constant one
        pb = p_ratio = math.nan
    if math.isnan(pb) and math.isfinite(p_ratio) and math.isfinite(p_h):
        pb = p_ratio * p_h
    if math.isnan(p_ratio) and math.isfinite(pb) and math.isfinite(p_h) and p_h != 0:
        p_ratio = pb / p_h
    out["pressure_over_G"], out["pressure_over_Ph"] = pb, p_ratio
    for key, name in (("Gc_over_G",) * 2, ("B_over_A",) * 2, ("shell_n", "n"), ("Jc_over_J0",) * 2):
        out[key] = math.nan if shell is None else _number(getattr(shell, name))
    out["tau_g_seconds"] = math.nan if units is None else _number(units.tau_g_seconds)
    # every scenario carries [diffusion] and [mesh] defaults; only the models that
    # read them say so (the uniform model has no diffusion, only the spherical one a
    # radial mesh)
    reads_diffusion = diff is not None and model != "uniform"
    out["transient"] = float(bool(diff.transient)) if reads_diffusion else math.nan
    radial_mesh = scenario is not None and model == "spherical"
    out["n_cells"] = _number(scenario.mesh.n_cells) if radial_mesh else math.nan
    for key, choices in flag_meanings().items():
        name = None if mat is None else getattr(mat, key)
        out[key] = float(choices.index(name)) if name in choices else math.nan
    return {key: (out[key], SCENARIO_COORDS[key]) for key in SCENARIO_COORDS}


def _xarray():
    try:
        import xarray as xr
    except ImportError:
        raise SwellgrowError(f"NetCDF output needs xarray and h5netcdf: {INSTALL_HINT}") from None
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401
    except ImportError:
        raise SwellgrowError(f"NetCDF output needs h5netcdf and h5py: {INSTALL_HINT}") from None
    return xr


def presented(d: dict[str, Any], scenario: Scenario | None) -> dict[str, Any]:
    """A result's dict with ``t`` in the scenario's time unit (``t_unit``).

    Dimensionless scenarios (or none) report ``t`` in units of ``tau_g``.  Physical ones
    report it in the unit of their ``time.t_end`` and add ``t_over_tau_g`` and the
    derived groups ``G_over_mustar``, ``K_over_G``, ``eta``, ``tau_g_over_tau_d`` and ``J0``.
    """
    par = d.get("parameters", {})
    units = None if scenario is None else scenario.units
    if units is None:
        d["t_unit"] = "tau_g"
    else:
        t_bar = np.asarray(d["t"], dtype=float)
        d["t_over_tau_g"] = t_bar.tolist()
        d["t"] = units.to_user_time(t_bar).tolist()
        d["t_unit"] = units.time_unit
        d["units"] = {"tau_g_seconds": units.tau_g_seconds, **units.groups}
    for key in ("G_over_mustar", "K_over_G", "eta", "tau_g_over_tau_d", "J0"):
        if key in par:
            d[key] = par[key]
    return d


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float):
        if math.isnan(obj):
            return "nan"
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
    return obj


def strict_dumps(obj: Any, **kwargs: Any) -> str:
    """Strict JSON: non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"``.

    Python's default ``Infinity`` is not JSON; scenario files use the same ``"inf"``
    spelling, so what swellgrow prints it can also read.
    """
    return json.dumps(_clean(obj), allow_nan=False, **kwargs)


def checkpoint_times(checkpoint_every: float | None, t_end: float) -> tuple[float, ...]:
    """The checkpoint times of a run to ``t_end`` (units of ``tau_g``): ``every, 2 every, ...``.

    Empty for ``None`` and for an interval not shorter than the run (no checkpoint is
    written: the result's ``stats["checkpoints"]`` is then 0).

    Raises
    ------
    ParameterError
        For a non-finite or non-positive interval, or one so short that the run would
        write more than ``MAX_CHECKPOINTS`` checkpoints.
    """
    if checkpoint_every is None:
        return ()
    real = isinstance(checkpoint_every, numbers.Real) and not isinstance(checkpoint_every, bool)
    every = float(checkpoint_every) if real else math.nan
    if not (math.isfinite(every) and every > 0):
        raise ParameterError(
            "checkpoint_every: must be a finite positive time (units of tau_g), "
            f"got {checkpoint_every!r}"
        )
    smallest = t_end / MAX_CHECKPOINTS
    if every < smallest:
        raise ParameterError(
            f"checkpoint_every: {every:g} would write about {t_end / every:.3g} checkpoints "
            f"before t_end = {t_end:g} tau_g; at most {MAX_CHECKPOINTS} are allowed (each "
            f"rewrites the result files, so more would spend the run writing): the smallest "
            f"interval for this t_end is {smallest:.6g} tau_g"
        )
    return tuple(float(t) for t in np.arange(every, t_end, every) if 0.0 < t < t_end)
