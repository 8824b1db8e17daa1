"""Parameter sweeps: many scenarios from one base, run serially, in processes or on Dask.

A :class:`~swellgrow.analysis.config.SweepConfig` gives the base scenario and the
swept parameters.  :func:`sample_points` makes the points (``grid``: Cartesian
product, first parameter slowest; ``latin_hypercube`` and ``sobol``: scrambled,
seeded :mod:`scipy.stats.qmc` samples; ``sobol_sensitivity``: the Saltelli design
of :mod:`swellgrow.analysis.sensitivity`), each point becomes a scenario mapping
and :func:`run_point` solves it.  A point that fails is recorded (``status`` and
``message``; a solver failure keeps its partial time series), never fatal.

Executors (:func:`run_tasks`): ``workers = 1`` runs in this process;
``workers > 1`` uses a :class:`concurrent.futures.ProcessPoolExecutor` (spawned
processes: a script calling it needs the ``if __name__ == "__main__":`` guard);
``scheduler = ADDRESS`` sends the points to an existing
``dask.distributed`` scheduler (workers need swellgrow installed) and
``scheduler = "local"`` starts a ``LocalCluster`` on the loopback interface.  The
solvers are deterministic, so every executor gives the same numbers.

:func:`gather_dataset` collects the points into one :class:`xarray.Dataset`:
dimensions ``point`` and ``time`` (in units of ``tau_g``), one coordinate per swept
parameter along ``point``, the time series (``J_over_J0``, ...), per-point scalars
(``status``, ``message``, ``seconds``, ``J0``, ``P_homeostatic``, ``eta``,
``dmu0_bar``, ``contact_time``, ``arrest_time``, ``steps``; ``NaN`` where not
defined) and attributes holding the base scenario (JSON), the configuration and
the versions.  It follows CF-1.10 as the run files do: time has units ``"1"``,
``long_name = "time over tau_g"`` and ``time_scale = "tau_g"``, every variable a
``long_name`` and every numeric one ``units`` (:func:`cf_attributes`), so pint-xarray's
``ds.pint.quantify()`` accepts it.  :func:`write_dataset` stores it as NetCDF (h5netcdf
engine).  A grid
can be reshaped with ``ds.set_index(point=names).unstack("point")``.

xarray, h5netcdf and dask.distributed belong to the ``analysis`` extra and are
imported only when needed.
"""

from __future__ import annotations

import copy
import json
import math
import platform
import time as _time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.analysis.config import SweepConfig, parameter_path, set_parameter
from swellgrow.errors import ConvergenceError, SwellgrowError

__all__ = [
    "ANALYSIS_INSTALL",
    "SCALARS",
    "cf_attributes",
    "executor_label",
    "from_unit_cube",
    "gather_dataset",
    "local_cluster_options",
    "output_times",
    "point_scenarios",
    "require",
    "run_point",
    "run_sweep",
    "run_tasks",
    "sample_points",
    "summary",
    "write_dataset",
]

#: Per-point scalars stored in the dataset (``NaN`` when a point does not define them).
SCALARS = ("J0", "P_homeostatic", "eta", "dmu0_bar", "contact_time", "arrest_time", "steps")
ANALYSIS_INSTALL = 'pip install "swellgrow[analysis]"'


def require(module: str, purpose: str):
    """Import an optional dependency, or raise a one-line error naming the extra."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise SwellgrowError(
            f"{purpose} needs the Python package {module.split('.')[0]!r}: {ANALYSIS_INSTALL}"
        ) from exc


# ---------------------------------------------------------------------------
# points
# ---------------------------------------------------------------------------


def _qmc(engine, d: int, seed: int):
    """A scipy.stats.qmc engine seeded in the way this scipy accepts."""
    import inspect

    if "rng" in inspect.signature(engine).parameters:
        return engine(d, scramble=True, rng=np.random.default_rng(seed))
    return engine(d, scramble=True, seed=seed)


def sample_points(config: SweepConfig) -> np.ndarray:
    """The sweep points, shape ``(n_points, n_parameters)``, in natural units."""
    params = config.parameters
    if config.method == "grid":
        import itertools

        grids = [p.grid() for p in params]
        return np.array(list(itertools.product(*grids)), dtype=float).reshape(-1, len(params))
    if config.method == "sobol_sensitivity":
        from swellgrow.analysis.sensitivity import saltelli_points

        return saltelli_points(config)
    from scipy.stats import qmc

    engine = qmc.LatinHypercube if config.method == "latin_hypercube" else qmc.Sobol
    unit = _qmc(engine, len(params), config.seed).random(config.points)
    return from_unit_cube(config, unit)


def from_unit_cube(config: SweepConfig, unit: np.ndarray) -> np.ndarray:
    """Map points of ``[0, 1]^d`` to the parameter bounds (log-uniformly for ``log``)."""
    out = np.empty_like(unit, dtype=float)
    for j, p in enumerate(config.parameters):
        if p.log:
            lo, hi = math.log10(p.lower), math.log10(p.upper)
            out[:, j] = 10.0 ** (lo + unit[:, j] * (hi - lo))
        else:
            out[:, j] = p.lower + unit[:, j] * (p.upper - p.lower)
    return out


def output_times(config: SweepConfig) -> np.ndarray:
    """Output times of every point: the base scenario's plus those the sensitivity needs."""
    times = [float(t) for t in config.base["time"]["output"]]
    if config.sensitivity is not None:
        from swellgrow.analysis.sensitivity import parse_output_spec

        t_end = float(config.base["time"]["t_end"])
        for spec in config.sensitivity.outputs:
            out = parse_output_spec(spec, model=config.model, t_end=t_end)
            if out.time is not None:
                times.append(out.time)
    return np.unique(np.array(times, dtype=float))


def point_scenarios(config: SweepConfig, points: np.ndarray) -> list[dict[str, Any]]:
    """One scenario mapping per point (the base with the point's parameter values)."""
    times = output_times(config)
    base = copy.deepcopy(config.base)
    base["time"] = {"t_end": float(base["time"]["t_end"]), "output": times.tolist()}
    out = []
    for row in points:
        scn = copy.deepcopy(base)
        for p, v in zip(config.parameters, row, strict=True):
            set_parameter(scn, p.name, float(v))
        out.append(scn)
    return out


# ---------------------------------------------------------------------------
# one point
# ---------------------------------------------------------------------------


def run_point(task: dict[str, Any]) -> dict[str, Any]:
    """Solve one sweep point (a picklable, module-level function for any executor).

    ``task``: ``index``, ``scenario`` (mapping), ``outputs`` (series names) and
    ``times``.  Returns ``index``, ``status`` (``ok``; ``failed``: the solver did
    not converge, partial series kept; ``invalid``: the parameters are not
    admissible; ``error``: an unexpected exception), ``message``, ``series``
    (lists of floats, ``NaN`` where not computed), ``scalars`` and ``seconds``.
    """
    from swellgrow.scenario import parse_scenario
    from swellgrow.solve import solve

    t0 = _time.perf_counter()
    times = np.asarray(task["times"], dtype=float)
    status, message, result = "ok", "", None
    try:
        result = solve(parse_scenario(task["scenario"]))
    except ConvergenceError as exc:
        status, message, result = "failed", str(exc), exc.partial
    except SwellgrowError as exc:
        status, message = "invalid", str(exc)
    except Exception as exc:  # noqa: BLE001 - a sweep records a bug at one point, goes on
        status, message = "error", f"{type(exc).__name__}: {exc}"
    series = {name: np.full(times.size, np.nan) for name in task["outputs"]}
    scalars = dict.fromkeys(SCALARS, math.nan)
    if result is not None:
        t = np.asarray(result.t, dtype=float)
        idx = np.searchsorted(times, t)
        ok = (idx < times.size) & np.isclose(
            times[np.minimum(idx, times.size - 1)], t, rtol=1e-12, atol=1e-14
        )
        by_name = result.series  # the time series of any model (Result protocol)
        for name in task["outputs"]:
            values = np.asarray(by_name[name], dtype=float)
            series[name][idx[ok]] = values[ok]
        par = result.parameters
        events = result.events or {}
        for key in ("J0", "P_homeostatic", "eta", "dmu0_bar"):
            scalars[key] = _num(par.get(key))
        for key in ("contact_time", "arrest_time"):
            scalars[key] = _num(events.get(key))
        scalars["steps"] = _num(result.stats.get("steps"))
    return dict(
        index=task["index"],
        status=status,
        message=message,
        series={k: v.tolist() for k, v in series.items()},
        scalars=scalars,
        seconds=_time.perf_counter() - t0,
    )


def _num(v: Any) -> float:
    try:
        return math.nan if v is None else float(v)
    except (TypeError, ValueError):
        return math.nan


# ---------------------------------------------------------------------------
# executors
# ---------------------------------------------------------------------------


def _serial(tasks, progress):
    out = []
    for i, task in enumerate(tasks):
        out.append(run_point(task))
        if progress:
            progress(i + 1, len(tasks))
    return out


def _processes(tasks, workers, progress):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    chunk = max(1, min(16, len(tasks) // (4 * workers)))
    out = []
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        for i, res in enumerate(pool.map(run_point, tasks, chunksize=chunk)):
            out.append(res)
            if progress:
                progress(i + 1, len(tasks))
    return out


def local_cluster_options(workers: int) -> dict[str, Any]:
    """Options of a ``distributed.LocalCluster`` on the loopback interface only.

    One thread per worker process; no dashboard, and the scheduler's HTTP endpoint on a
    free port of 127.0.0.1 (not the default 8787, which another cluster may hold).
    """
    return dict(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
    )


def _dask(tasks, scheduler, workers, progress):
    distributed = require("distributed", "--scheduler (Dask distributed)")
    cluster = None
    own_client = True
    if isinstance(scheduler, distributed.Client):
        client, own_client = scheduler, False
    elif scheduler == "local":
        cluster = distributed.LocalCluster(**local_cluster_options(workers))
        client = distributed.Client(cluster)
    else:
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SwellgrowError(
                f"--scheduler {scheduler}: cannot connect to a Dask scheduler ({exc})"
            ) from None
    try:
        futures = client.map(run_point, tasks, pure=False)
        by_index = {}
        for i, fut in enumerate(distributed.as_completed(futures)):
            try:
                res = fut.result()
            except Exception as exc:  # noqa: BLE001 - run_point itself never raises
                raise SwellgrowError(
                    f"a Dask worker could not run a sweep point ({type(exc).__name__}: {exc}); "
                    "are swellgrow and its dependencies installed on every worker?"
                ) from exc
            by_index[res["index"]] = res
            if progress:
                progress(i + 1, len(tasks))
        return [by_index[t["index"]] for t in tasks]
    finally:
        if own_client:
            client.close()
        if cluster is not None:
            cluster.close()


def run_tasks(
    tasks: Sequence[dict[str, Any]],
    *,
    workers: int = 1,
    scheduler: Any = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """Run sweep tasks with the chosen executor; results in the order of ``tasks``.

    ``scheduler``: ``None`` (local: serial for ``workers = 1``, else processes),
    ``"local"`` (a new Dask ``LocalCluster`` of ``workers`` processes on
    127.0.0.1), a scheduler address (``"tcp://host:8786"``) or a
    ``distributed.Client``.
    """
    tasks = list(tasks)
    if scheduler is not None:
        return _dask(tasks, scheduler, workers, progress)
    if workers <= 1 or len(tasks) <= 1:
        return _serial(tasks, progress)
    return _processes(tasks, workers, progress)


def executor_label(workers: int, scheduler: Any) -> str:
    if scheduler is None:
        return "serial" if workers <= 1 else f"processes ({workers} workers)"
    if scheduler == "local":
        return f"dask LocalCluster ({workers} workers)"
    return f"dask scheduler {scheduler}" if isinstance(scheduler, str) else "dask client"


# ---------------------------------------------------------------------------
# dataset
# ---------------------------------------------------------------------------


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    from swellgrow import __version__

    out = {"swellgrow": __version__, "python": platform.python_version()}
    for pkg in ("numpy", "scipy", "xarray", "h5netcdf", "dask", "distributed", "SALib"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def gather_dataset(
    config: SweepConfig,
    points: np.ndarray,
    results: Sequence[dict[str, Any]],
    *,
    attrs: dict[str, Any] | None = None,
):
    """Collect point results into one :class:`xarray.Dataset` (see the module docstring)."""
    from swellgrow.io.jsonout import dumps

    xr = require("xarray", "collecting a sweep into a Dataset")
    times = output_times(config)
    n = len(results)
    coords: dict[str, Any] = {
        "point": ("point", np.arange(n), _attrs("sweep point index")),
        # "tau_g" is no unit pint or UDUNITS know: time is a pure number, in tau_g
        "time": ("time", times, {**_attrs("time over tau_g"), "time_scale": "tau_g", "axis": "T"}),
    }
    for j, p in enumerate(config.parameters):
        coords[p.name] = (
            "point",
            points[:, j].astype(float),
            {
                **_attrs(f"swept scenario parameter {p.name}"),
                "scenario_path": ".".join(parameter_path(p.name) or ()),
                "swept": "log-uniform"
                if p.log
                else "uniform"
                if config.method != "grid"
                else "grid",
            },
        )
    data_vars: dict[str, Any] = {}
    for name in config.outputs:
        arr = np.array([r["series"][name] for r in results], dtype=float).reshape(n, times.size)
        data_vars[name] = (("point", "time"), arr, _attrs(_DESCR[name]))
    # strings carry a long_name but no units (CF: units are for numeric data)
    data_vars["status"] = (
        "point",
        np.array([r["status"] for r in results], dtype=str),
        _text_attrs("outcome of the point: ok, failed, invalid or error"),
    )
    data_vars["message"] = (
        "point",
        np.array([r["message"] for r in results], dtype=str),
        _text_attrs("why the point did not succeed (empty when ok)"),
    )
    data_vars["seconds"] = (
        "point",
        np.array([r["seconds"] for r in results], dtype=float),
        _attrs("wall-clock time of the point", "s"),
    )
    swept = {p.name for p in config.parameters}
    for key in SCALARS:
        if key not in swept:  # a swept eta is already a coordinate
            values = np.array([r["scalars"][key] for r in results], dtype=float)
            data_vars[key] = ("point", values, _attrs(_SCALAR_DESCR[key]))
    statuses = [r["status"] for r in results]
    from swellgrow import __version__

    all_attrs = {
        "Conventions": "CF-1.10",
        "title": f"swellgrow parameter sweep ({config.method})",
        "source": f"swellgrow {__version__} ({config.model} model, parameter sweep)",
        "references": _REFERENCES,
        "model": config.model,
        "method": config.method,
        "seed": config.seed,
        "time_units": "tau_g",
        "base_scenario": dumps(config.base),
        "parameters": dumps([p.__dict__ for p in config.parameters]),
        "versions": json.dumps(_versions()),
        "n_points": n,
        "n_ok": statuses.count("ok"),
        "n_failed": n - statuses.count("ok"),
    }
    if config.method == "grid":
        all_attrs["grid_shape"] = [len(p.grid()) for p in config.parameters]
    all_attrs.update(attrs or {})
    return cf_attributes(xr.Dataset(data_vars=data_vars, coords=coords, attrs=all_attrs))


_REFERENCES = (
    "Chockalingam & Cohen, J. Mech. Phys. Solids (2024) 105627, doi:10.1016/j.jmps.2024.105627"
)


def _attrs(text: str, units: str = "1") -> dict[str, str]:
    return {"long_name": text, "units": units, "description": text}


def _text_attrs(text: str) -> dict[str, str]:
    return {"long_name": text, "description": text}


def cf_attributes(ds):
    """``ds`` with the CF-1.10 attributes every sweep variable needs, filled where missing.

    Every variable and coordinate gets a ``long_name`` (from its ``description``, else
    its name) and every numeric one ``units`` (``"1"``: the sweep's quantities are
    dimensionless, times in units of ``tau_g``), so that pint-xarray's
    ``ds.pint.quantify()`` accepts the file; string variables get no ``units``.  The
    Sobol indices added by :func:`swellgrow.analysis.sensitivity.add_sobol_indices`
    pass through here as well.  Attributes already set are kept.
    """
    ds = ds.copy()
    for name in [*ds.data_vars, *ds.coords]:
        attrs = ds[name].attrs
        attrs.setdefault("long_name", attrs.get("description", str(name)))
        if ds[name].dtype.kind in "biuf" and "units" not in attrs:
            attrs["units"] = "1"
    ds.attrs["Conventions"] = "CF-1.10"
    return ds


_SCALAR_DESCR = {
    "J0": "initial volume over the dry reference volume",
    "P_homeostatic": "homeostatic pressure P_h / G (fast-diffusion limit)",
    "eta": "conversion energy ratio",
    "dmu0_bar": "conversion energy / mu*",
    "contact_time": "time of contact with the shell / tau_g (NaN: no contact)",
    "arrest_time": "time the growth rate fell below the arrest threshold / tau_g (NaN: none)",
    "steps": "time steps of the solver",
}

_DESCR = {
    "J_over_J0": "body volume / initial volume",
    "Js_mean": "mean swelling ratio",
    "Jg_mean": "mean growth volume ratio",
    "pressure": "applied pressure P_b / G",
    "growth_rate_mean": "growth rate tau_g dln(Jg)/dt",
}


def write_dataset(ds, path: str | Path) -> Path:
    """Write a sweep Dataset to NetCDF with the h5netcdf engine, atomically."""
    require("h5netcdf", "writing NetCDF")
    require("h5py", "writing NetCDF with h5netcdf")
    from swellgrow.io.atomic import atomic_path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:  # a killed sweep leaves the old file or none
        ds.to_netcdf(tmp, engine="h5netcdf")
    return path


def run_sweep(
    config: SweepConfig,
    *,
    workers: int | None = None,
    scheduler: Any = None,
    progress: Callable[[int, int], None] | None = None,
):
    """Sample, run and gather a sweep; with ``sobol_sensitivity`` add the Sobol indices.

    Returns the :class:`xarray.Dataset`; see :func:`run_tasks` for ``workers`` and
    ``scheduler`` (``workers`` defaults to the configuration's).
    """
    require("xarray", "a sweep")
    n_workers = config.workers if workers is None else workers
    points = sample_points(config)
    scenarios = point_scenarios(config, points)
    times = output_times(config).tolist()
    tasks = [
        dict(index=i, scenario=s, outputs=list(config.outputs), times=times)
        for i, s in enumerate(scenarios)
    ]
    t0 = _time.perf_counter()
    results = run_tasks(tasks, workers=n_workers, scheduler=scheduler, progress=progress)
    wall = _time.perf_counter() - t0
    ds = gather_dataset(
        config,
        points,
        results,
        attrs={"executor": executor_label(n_workers, scheduler), "wall_seconds": wall},
    )
    if config.method == "sobol_sensitivity":
        from swellgrow.analysis.sensitivity import add_sobol_indices

        ds = cf_attributes(add_sobol_indices(ds, config))
    return ds


def summary(ds) -> str:
    """A few lines on a sweep Dataset: points, failures, timing."""
    status = [str(s) for s in ds["status"].values]
    counts = {s: status.count(s) for s in sorted(set(status))}
    lines = [
        f"sweep of the {ds.attrs['model']} model, method {ds.attrs['method']}: "
        f"{ds.sizes['point']} points x {ds.sizes['time']} output times, "
        + ", ".join(f"{v} {k}" for k, v in counts.items()),
        f"  executor: {ds.attrs.get('executor', '?')}, wall time "
        f"{float(ds.attrs.get('wall_seconds', math.nan)):.2f} s, "
        f"{float(ds['seconds'].sum()):.2f} s of solves",
    ]
    bad = [i for i, s in enumerate(status) if s != "ok"]
    for i in bad[:5]:
        lines.append(f"  point {i} {status[i]}: {str(ds['message'].values[i])[:160]}")
    if len(bad) > 5:
        lines.append(f"  ... and {len(bad) - 5} more (see the status and message variables)")
    return "\n".join(lines)
