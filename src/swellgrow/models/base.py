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
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from swellgrow.errors import ParameterError, SwellgrowError
from swellgrow.scenario.model_rules import OPTIONAL_SCENARIO_KEYS  # noqa: F401 (re-export)

__all__ = [
    "MAX_CHECKPOINTS",
    "Model",
    "Result",
    "checkpoint_times",
    "presented",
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

    def to_xarray(self, scenario: Any = None):
        """An :class:`xarray.Dataset` of the result, self-describing (the ``io`` extra).

        A ``time`` coordinate (and ``R``, the dry reference radius of the cell centres,
        with profiles); every variable carries ``units`` and ``description``; the
        global attributes hold the scenario (JSON, when given), the derived groups, the
        solver statistics, the events, whether the run is complete and the version.
        Times are in the scenario's unit (see :func:`presented`).
        """
        xr = _xarray()
        d = presented(self.to_dict(), scenario)
        t_unit = d["t_unit"]
        coords = {"time": ("time", d["t"], {"units": t_unit, "description": "output time"})}
        data_vars = {}
        for name, text in self.COLUMNS.items():
            if name == "t":
                continue
            data_vars[name] = ("time", d[name], {"units": "1", "description": text})
        if "profiles" in d:
            cols = self.PROFILE_COLUMNS
            coords["R"] = ("R", d["R"], {"units": "1", "description": cols["R"]})
            for name, values in d["profiles"].items():
                data_vars[f"profile_{name}"] = (
                    ("time", "R"),
                    values,
                    {"units": "1", "description": cols.get(name, name)},
                )
        attrs = {
            "title": f"swellgrow {d['model']} model run",
            # the package's version: models sit below the package's top level in the layers
            "swellgrow_version": sys.modules["swellgrow"].__version__,
            "scenario": strict_dumps(getattr(scenario, "source", None)),
            "derived_parameters": strict_dumps(d["parameters"]),
            "solver_statistics": strict_dumps(d["stats"]),
            "events": strict_dumps(d.get("events", {})),
            "complete": int(bool(d["complete"])),
            "message": d.get("message", ""),
            "time_unit": t_unit,
        }
        if "units" in d:
            attrs["unit_conversion"] = strict_dumps(d["units"])
        return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)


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


def presented(d: dict[str, Any], scenario: Any) -> dict[str, Any]:
    """A result's dict with ``t`` in the scenario's time unit (``t_unit``).

    Dimensionless scenarios (or none) report ``t`` in units of ``tau_g``.  Physical ones
    report it in the unit of their ``time.t_end`` and add ``t_over_tau_g`` and the
    derived groups ``G_over_mustar``, ``K_over_G``, ``eta``, ``tau_g_over_tau_d`` and ``J0``.
    """
    par = d.get("parameters", {})
    units = getattr(scenario, "units", None)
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
