"""Global sensitivity: Sobol indices of scalar outputs of a sweep (SALib).

Design.  Sensitivity analysis is a sweep with ``method = "sobol_sensitivity"``:
the points are the Saltelli design of SALib (``SALib.sample.sobol``, scrambled and
seeded; ``N (D + 2)`` points for ``D`` parameters, ``N (2 D + 2)`` with second-order
indices; ``N = sweep.points``, a power of 2), run by the same executors as any
sweep and stored in the same Dataset.  :func:`add_sobol_indices` then computes,
for each scalar output of ``[sensitivity] outputs``, the first-order and total
indices ``S1`` and ``ST`` with bootstrap confidence half-widths
(``SALib.analyze.sobol``) and adds them to the Dataset (dimensions ``output`` and
``parameter``).  :func:`plot_indices` draws them as grouped bars.

Scalar outputs (:func:`parse_output_spec`):

``SERIES@TIME``
    a time series (``J_over_J0``, ``Js_mean``, ``Jg_mean``, ``pressure``,
    ``growth_rate_mean``) at ``TIME`` (units of ``tau_g``; added to the output
    times), e.g. ``J_over_J0@2.5`` -- the volume at a time;
``SERIES@end``
    its value at ``t_end``, e.g. ``J_over_J0@end`` -- the final (confined) volume;
``arrest_time``
    the time at which the growth rate of the uniform model falls below its arrest
    threshold; points that have not arrested by ``t_end`` count as ``t_end``
    (censored; their number is stored in the attributes).

A parameter with ``log = true`` is sampled uniformly in ``log10``, so its indices
refer to ``log10`` of the parameter.  If a point failed, the indices of the
outputs it affects cannot be computed: they are ``NaN`` and the attribute
``sobol_notes`` says why (nothing is imputed).

Sample size.  The indices are estimates from ``N`` base samples with errors
~``1/sqrt(N)``; they are refused below :data:`MIN_BASE_SAMPLES` (see there) and
flagged as noise (attribute ``sobol_warnings``, a line in :func:`format_indices`)
when a confidence half-width exceeds :data:`MAX_CONF` or a value lies outside
:data:`PLAUSIBLE` (true Sobol indices lie in ``[0, 1]``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.analysis.outputs import OutputSpec, parse_output_spec
from swellgrow.analysis.sweep_config import SweepConfig
from swellgrow.errors import ParameterError

__all__ = [
    "CONSTANT_RTOL",
    "MAX_CONF",
    "MIN_BASE_SAMPLES",
    "PLAUSIBLE",
    "SENSITIVITY_INSTALL",
    "add_sobol_indices",
    "check_base_samples",
    "format_indices",
    "noise_warnings",
    "plot_indices",
    "saltelli_points",
    "scalar_output",
    "sobol_indices",
    "sobol_problem",
    "write_indices_csv",
]

SENSITIVITY_INSTALL = 'pip install "swellgrow[analysis]"'
#: Fewest base samples ``N`` for Sobol indices.  With ``N = 2`` the bootstrap that gives
#: the confidence half-widths has 3 distinct resamples, so the half-widths (and the flag
#: below) mean nothing and an index such as ST = 1.58 passes unnoticed; from 4 on the
#: bootstrap at least measures the scatter.  Useful indices need N of order 100 or more.
MIN_BASE_SAMPLES = 4
#: An output whose spread over the sample is below this (relative) counts as constant.
CONSTANT_RTOL = 1e-12
#: An index whose confidence half-width exceeds this is flagged as noise.
MAX_CONF = 0.5
#: An index outside this range (Sobol indices lie in [0, 1]) is flagged as noise.
PLAUSIBLE = (-0.1, 1.1)


def _salib(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        from swellgrow.errors import SwellgrowError

        raise SwellgrowError(f"Sobol sensitivity needs SALib: {SENSITIVITY_INSTALL}") from exc


def sobol_problem(config: SweepConfig) -> dict[str, Any]:
    """The SALib problem: names and bounds (``log10`` bounds for ``log`` parameters)."""
    bounds = []
    for p in config.parameters:
        if p.log:
            bounds.append([math.log10(p.lower), math.log10(p.upper)])
        else:
            bounds.append([p.lower, p.upper])
    return {
        "num_vars": len(config.parameters),
        "names": [p.name for p in config.parameters],
        "bounds": bounds,
    }


def check_base_samples(config: SweepConfig) -> None:
    """Refuse a Sobol analysis with fewer than :data:`MIN_BASE_SAMPLES` base samples."""
    if config.points is not None and config.points < MIN_BASE_SAMPLES:
        raise ParameterError(
            f"sweep.points = {config.points}: Sobol indices need at least {MIN_BASE_SAMPLES} "
            "base samples (a power of 2), else their bootstrap confidence intervals cannot "
            "even flag them as noise; use 128 or more for indices worth reading"
        )


def noise_warnings(idx: dict[str, Any]) -> list[str]:
    """Indices too uncertain to read: half-width above :data:`MAX_CONF`, or a value
    outside :data:`PLAUSIBLE`.  One message per output and parameter."""
    out = []
    lo, hi = PLAUSIBLE
    for i, output in enumerate(idx["outputs"]):
        for j, name in enumerate(idx["parameters"]):
            why = []
            for key in ("S1", "ST"):
                v, c = float(idx[key][i, j]), float(idx[f"{key}_conf"][i, j])
                if not math.isfinite(v):
                    continue  # not computed: said in the notes
                if not lo <= v <= hi:
                    why.append(f"{key} = {v:.3g} not in [{lo:g}, {hi:g}]")
                if c > MAX_CONF:
                    why.append(f"{key} +- {c:.3g}")
            if why:
                out.append(f"{output}, {name}: {', '.join(why)}")
    return out


def saltelli_points(config: SweepConfig) -> np.ndarray:
    """The Saltelli design of the sweep, in natural units (``N (D + 2)`` or ``N (2D + 2)`` rows)."""
    assert config.sensitivity is not None and config.points is not None
    check_base_samples(config)
    sample = _salib("SALib.sample.sobol")
    z = sample.sample(
        sobol_problem(config),
        config.points,
        calc_second_order=config.sensitivity.second_order,
        scramble=True,
        seed=config.seed,
    )
    out = np.array(z, dtype=float)
    for j, p in enumerate(config.parameters):
        if p.log:
            out[:, j] = 10.0 ** out[:, j]
    return out


def scalar_output(ds, spec: OutputSpec) -> tuple[np.ndarray, int]:
    """Values of a scalar output at every point (``NaN`` for failed points) and the
    number of censored points (``arrest_time`` only)."""
    ok = np.array([str(s) == "ok" for s in ds["status"].values])
    if spec.kind == "arrest_time":
        t_end = float(ds["time"].values[-1])
        y = np.array(ds["arrest_time"].values, dtype=float)
        censored = ok & ~np.isfinite(y)
        y = np.where(censored, t_end, y)
        y = np.where(ok, y, np.nan)
        return y, int(censored.sum())
    y = np.array(ds[spec.series].sel(time=spec.time).values, dtype=float)
    return np.where(ok, y, np.nan), 0


def sobol_indices(ds, config: SweepConfig) -> dict[str, Any]:
    """Sobol indices of every configured output: a dict of arrays and notes."""
    analyze = _salib("SALib.analyze.sobol")
    sens = config.sensitivity
    assert sens is not None
    problem = sobol_problem(config)
    t_end = float(config.base["time"]["t_end"])
    d = problem["num_vars"]
    n_out = len(sens.outputs)
    res = {key: np.full((n_out, d), np.nan) for key in ("S1", "S1_conf", "ST", "ST_conf")}
    if sens.second_order:
        res["S2"] = np.full((n_out, d, d), np.nan)
        res["S2_conf"] = np.full((n_out, d, d), np.nan)
    notes = []
    for i, text in enumerate(sens.outputs):
        spec = parse_output_spec(text, model=config.model, t_end=t_end)
        y, censored = scalar_output(ds, spec)
        if censored:
            notes.append(f"{text}: {censored} points did not arrest by t_end (counted as t_end)")
        bad = int((~np.isfinite(y)).sum())
        if bad:
            notes.append(
                f"{text}: not computed (indices undefined), {bad} points have no value "
                "(failed points)"
            )
            continue
        # constant up to round-off (e.g. free growth, J/J0 = e^t at every point): the
        # indices would apportion round-off noise
        if np.ptp(y) <= CONSTANT_RTOL * float(np.max(np.abs(y))):
            notes.append(f"{text}: constant over the sample, indices undefined")
            continue
        si = analyze.analyze(
            problem,
            y,
            calc_second_order=sens.second_order,
            num_resamples=sens.resamples,
            conf_level=sens.confidence,
            print_to_console=False,
            seed=config.seed,
        )
        for key in ("S1", "S1_conf", "ST", "ST_conf"):
            res[key][i] = np.asarray(si[key], dtype=float)
        if not (np.all(np.isfinite(res["S1"][i])) and np.all(np.isfinite(res["ST"][i]))):
            # finite outputs whose variance overflows (e.g. J/J0 ~ e^t at t_end = 1000)
            notes.append(f"{text}: indices not finite (the output's variance overflows), undefined")
        if sens.second_order:
            res["S2"][i] = np.asarray(si["S2"], dtype=float)
            res["S2_conf"][i] = np.asarray(si["S2_conf"], dtype=float)
    out = dict(outputs=list(sens.outputs), parameters=problem["names"], notes=notes, **res)
    out["warnings"] = noise_warnings(out)
    return out


def add_sobol_indices(ds, config: SweepConfig):
    """The sweep Dataset with the Sobol indices as variables over (output, parameter)."""
    idx = sobol_indices(ds, config)
    sens = config.sensitivity
    assert sens is not None
    out = ds.assign_coords(output=idx["outputs"], parameter=idx["parameters"])
    descr = {
        "S1": "first-order Sobol index",
        "S1_conf": f"{sens.confidence:.0%} bootstrap half-width of S1",
        "ST": "total Sobol index",
        "ST_conf": f"{sens.confidence:.0%} bootstrap half-width of ST",
    }
    for key, text in descr.items():
        out[key] = (("output", "parameter"), idx[key], {"description": text})
    if sens.second_order:
        out = out.assign_coords(parameter_2=idx["parameters"])
        out["S2"] = (
            ("output", "parameter", "parameter_2"),
            idx["S2"],
            {"description": "second-order Sobol index"},
        )
        out["S2_conf"] = (
            ("output", "parameter", "parameter_2"),
            idx["S2_conf"],
            {"description": f"{sens.confidence:.0%} half-width of S2"},
        )
    out.attrs["sobol_base_samples"] = int(config.points or 0)
    out.attrs["sobol_second_order"] = int(sens.second_order)
    out.attrs["sobol_notes"] = "; ".join(idx["notes"]) or "none"
    out.attrs["sobol_warnings"] = "; ".join(idx["warnings"]) or "none"
    return out


def format_indices(ds) -> str:
    """A text table of S1 and ST (with their confidence half-widths) per output."""
    names = [str(p) for p in ds["parameter"].values]
    lines = ["Sobol indices (S1 first order, ST total; +- bootstrap half-width):"]
    for i, out in enumerate(ds["output"].values):
        lines.append(f"  {out}")
        for j, name in enumerate(names):
            s1, c1 = float(ds["S1"].values[i, j]), float(ds["S1_conf"].values[i, j])
            st, ct = float(ds["ST"].values[i, j]), float(ds["ST_conf"].values[i, j])
            lines.append(
                f"    {name:<20} S1 = {s1:7.3f} +- {c1:5.3f}   ST = {st:7.3f} +- {ct:5.3f}"
            )
    notes = ds.attrs.get("sobol_notes", "none")
    if notes != "none":
        lines.append(f"  notes: {notes}")
    warns = ds.attrs.get("sobol_warnings", "none")
    if warns != "none":
        lines.append(
            f"  warning: indices are noise at N = {ds.attrs.get('sobol_base_samples')} base "
            f"samples (half-width > {MAX_CONF:g}, or a value not in [{PLAUSIBLE[0]:g}, "
            f"{PLAUSIBLE[1]:g}]; increase sweep.points): "
            f"{warns}"
        )
    return "\n".join(lines)


def write_indices_csv(ds, path: str | Path) -> Path:
    """Write the indices as a long CSV table (output, parameter, S1, S1_conf, ST, ST_conf)."""
    import csv

    path = Path(path)
    from swellgrow.io.atomic import atomic_open

    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# Sobol indices (SALib); conf = bootstrap confidence half-width\n")
        w = csv.writer(fh)
        w.writerow(["output", "parameter", "S1", "S1_conf", "ST", "ST_conf"])
        for i, out in enumerate(ds["output"].values):
            for j, par in enumerate(ds["parameter"].values):
                w.writerow(
                    [str(out), str(par)]
                    + [repr(float(ds[k].values[i, j])) for k in ("S1", "S1_conf", "ST", "ST_conf")]
                )
    return path


def plot_indices(ds, path: str | Path) -> Path:
    """Grouped bar plot of S1 and ST with their confidence half-widths (matplotlib)."""
    fig = indices_figure(ds)
    path = Path(path)
    from swellgrow.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path


def indices_figure(ds):
    """The figure of :func:`plot_indices`: one bar panel per output (Agg canvas, no pyplot)."""
    from swellgrow.io.plots import fit_suptitle, math_label, new_figure, output_label

    outputs = [str(o) for o in ds["output"].values]
    names = [str(p) for p in ds["parameter"].values]
    n = len(outputs)
    panel = max(3.5, 0.8 * len(names) + 1.2)
    fig = new_figure((panel * min(n, 3), 3.4 * math.ceil(n / 3)), what="sensitivity plots")
    x = np.arange(len(names))
    for i, out in enumerate(outputs):
        ax = fig.add_subplot(math.ceil(n / 3), min(n, 3), i + 1)
        bars = (
            (-0.2, "S1", r"$S_1$ (first order)", "C0"),
            (0.2, "ST", r"$S_T$ (total)", "C1"),
        )
        for shift, key, label, colour in bars:
            conf = ds[f"{key}_conf"].values[i]
            ax.bar(
                x + shift, ds[key].values[i], 0.4, yerr=conf, capsize=2, label=label, color=colour
            )
        ax.set_xticks(x)
        ax.set_xticklabels([math_label(p) for p in names], fontsize=9)
        ax.set_ylim(min(0.0, float(np.nanmin(ds["S1"].values[i], initial=0.0)) - 0.05), 1.1)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_title(output_label(out), fontsize=9)
        ax.set_xlabel("parameter")
        ax.set_ylabel("Sobol index")
        if np.all(np.isnan(ds["ST"].values[i])):
            # an output without indices (e.g. failed points) says so instead of an empty plot
            ax.text(0.5, 0.5, "not computed", ha="center", va="center", transform=ax.transAxes)
        if i == 0:
            ax.legend(fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fit_suptitle(
        fig,
        f"Sobol indices, N = {ds.attrs.get('sobol_base_samples')} base samples, "
        f"{ds.sizes['point']} model runs",
        fontsize=10,
    )
    return fig
