"""The report of a fit: plain text, the JSON and CSV files, and the plots.

Every file is written atomically (:mod:`swellgrow.io.atomic`): an interrupted run
leaves the previous file or none, never a truncated one.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.analysis.fitting.result import FitResult

__all__ = ["format_report", "plot_fit", "write_fit_outputs"]


def _g(v: float, fmt: str = ".6g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return format(v, fmt)


def format_report(result: FitResult) -> str:
    """A plain-text report: estimates with intervals, fit quality, correlations, diagnosis."""
    level = result.settings["confidence"]
    lines = [
        f"fit of the {result.settings['model']} model to {len(result.datasets)} dataset(s), "
        f"{result.n_data} points: {'converged' if result.success else 'NOT converged'} "
        f"({result.message})",
        f"  chi2 = {result.chi2:.6g}, dof = {result.dof}, reduced chi2 = "
        f"{result.reduced_chi2:.4g}"
        + ("" if result.settings["absolute_sigma"] else " (uncertainties scaled by it)"),
        f"  solver rtol = {_g(result.settings['rtol'], 'g')} (model default if -), "
        f"finite-difference step = {result.settings['diff_step']:g} (relative)",
        "",
        f"  {'parameter':<18} {'estimate':>13} {'std error':>11} "
        f"{f'{level:.0%} interval':>29}  {'bounds':<22} status",
    ]
    for p in result.parameters:
        unit = f" {p.unit}" if p.unit else ""
        ci = f"[{_g(p.ci_lower, '.5g')}, {_g(p.ci_upper, '.5g')}]"
        bounds = f"[{p.lower:g}, {p.upper:g}]" + (" log" if p.log else "")
        status = p.status + (", at bound" if p.at_bound else "")
        lines.append(
            f"  {p.name + unit:<18} {p.estimate:>13.7g} {_g(p.std_error, '.3g'):>11} "
            f"{ci:>29}  {bounds:<22} {status}"
        )
    if len(result.parameters) > 1:
        lines += ["", "  correlation matrix (fitted variables):"]
        names = [p.name for p in result.parameters]
        lines.append("  " + " " * 18 + "".join(f"{n[:10]:>11}" for n in names))
        for i, n in enumerate(names):
            row = "".join(f"{_g(float(c), '+.3f'):>11}" for c in result.correlation[i])
            lines.append(f"  {n:<18}{row}")
    sv = ", ".join(f"{v:.3e}" for v in result.singular_values)
    lines += ["", f"  singular values of the scaled Jacobian: {sv}"]
    lines.append(
        "  identifiability: "
        + ("all parameters determined" if result.identifiable else "NOT all parameters determined")
    )
    for note in result.diagnosis:
        lines.append(f"    - {note}")
    lines.append("")
    for d in result.datasets:
        lines.append(
            f"  dataset {d['name']}: {len(d['time'])} points, chi2 = {d['chi2']:.4g}"
            + (" (synthetic data)" if d["synthetic"] else "")
        )
    st = result.stats
    lines.append(
        f"  {st['model_solves']} model solves, {st['failed_points']} failed, {st['seconds']:.1f} s"
    )
    if result.posterior:
        post = result.posterior
        lines += [
            "",
            f"  posterior (emcee, {post['walkers']} walkers x {post['steps']} steps, burn "
            f"{post['burn']}, acceptance {post['acceptance_fraction']:.2f}):",
        ]
        for name, s in post["parameters"].items():
            lines.append(
                f"  {name:<18} median {s['median']:.7g}, mean {s['mean']:.7g}, std "
                f"{s['std']:.3g}, {post['confidence']:.0%} [{s['lower']:.5g}, {s['upper']:.5g}]"
            )
    return "\n".join(lines)


def write_fit_outputs(result: FitResult, out_dir: str | Path, *, plots: bool = True) -> list[Path]:
    """Write ``fit.json``, ``parameters.csv``, ``residuals.csv``, ``curves.csv`` and the PNGs.

    The PNGs (``fit_curves.png``, ``fit_residuals.png`` and with a posterior
    ``posterior.png``) need matplotlib (the ``plot`` extra); the data files are
    written first.
    """
    from swellgrow import __version__
    from swellgrow.io.atomic import atomic_open, atomic_write_text
    from swellgrow.io.jsonout import dumps

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    d = result.to_dict()
    d["swellgrow_version"] = __version__
    path = out / "fit.json"
    atomic_write_text(path, dumps(d, indent=1) + "\n")
    written.append(path)

    path = out / "parameters.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write(
            f"# swellgrow {__version__} fit: estimates, std errors, "
            f"{result.settings['confidence']:.0%} intervals\n"
        )
        w = csv.writer(fh)
        cols = [
            "name",
            "estimate",
            "std_error",
            "ci_lower",
            "ci_upper",
            "lower",
            "upper",
            "log",
            "unit",
            "status",
            "at_bound",
        ]
        w.writerow(cols)
        for p in result.parameters:
            w.writerow([_csv(getattr(p, c)) for c in cols])
    written.append(path)

    path = out / "residuals.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# residual = (model - data) / error (weighted; log residuals if chosen)\n")
        w = csv.writer(fh)
        w.writerow(["dataset", "time", "time_unit", "data", "error", "model", "residual"])
        for ds in result.datasets:
            err = ds["error"] or [math.nan] * len(ds["time"])
            for i, t in enumerate(ds["time"]):
                w.writerow(
                    [
                        ds["name"],
                        _csv(t),
                        ds["time_unit"],
                        _csv(ds["data"][i]),
                        _csv(err[i]),
                        _csv(ds["model"][i]),
                        _csv(ds["residual"][i]),
                    ]
                )
    written.append(path)

    path = out / "curves.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# fitted model curves at the estimates\n")
        w = csv.writer(fh)
        w.writerow(["dataset", "time", "time_unit", "quantity", "model"])
        for ds in result.datasets:
            for t, v in zip(ds["curve_time"], ds["curve"], strict=True):
                w.writerow([ds["name"], _csv(t), ds["time_unit"], ds["quantity"], _csv(v)])
    written.append(path)

    if result.posterior:
        path = out / "posterior_samples.csv"
        with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(result.posterior["names"])
            for row in result.posterior["samples"]:
                w.writerow([_csv(v) for v in row])
        written.append(path)
    if plots:
        written += plot_fit(result, out)
    return written


def _csv(v: Any) -> str:
    if isinstance(v, float):
        return (
            repr(v)
            if math.isfinite(v)
            else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
        )
    if v is None:
        return ""
    return str(v)


def _time_label(unit: str) -> str:
    return r"time $t/\tau_g$" if unit in ("tau_g", "model") else f"time $t$ [{unit}]"


def _unit(p: Any) -> str:
    unit = getattr(p, "unit", None)
    return f" [{unit}]" if unit else ""


def _estimate(p: Any) -> str:
    from swellgrow.io.plots import math_label

    return f"{math_label(p.name)} = {p.estimate:.4g}{_unit(p)}"


def _panel_title(ax: Any, text: str, limit: int = 48, lines: int = 2) -> None:
    """A panel title that fits over the panel: wrapped into at most ``lines`` lines of
    ``limit`` characters, and only then cut (the full text is in fit.json).  Math text
    (``$...$``) is not wrapped, since a break inside it would not parse."""
    if len(text) <= limit:
        ax.set_title(text, fontsize=9)
        return
    if "$" in text:
        ax.set_title(text[: limit - 3].rstrip() + "...", fontsize=9)
        return
    import textwrap

    parts = textwrap.wrap(text, limit)
    if len(parts) > lines:
        parts = parts[:lines]
        parts[-1] = parts[-1][: limit - 3].rstrip() + "..."
    ax.set_title("\n".join(parts), fontsize=9)


def plot_fit(result: FitResult, out_dir: str | Path) -> list[Path]:
    """Draw the fitted curves over the data and the weighted residuals (PNG, matplotlib)."""
    from swellgrow.io.atomic import atomic_path

    written = []
    for name, fig in fit_figures(result).items():
        path = Path(out_dir) / name
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        written.append(path)
    return written


def fit_figures(result: FitResult) -> dict[str, Any]:
    """The figures of :func:`plot_fit` by file name (``fit_curves.png``, ...), not saved."""
    from swellgrow.io.plots import SERIES_LABELS, fit_suptitle, math_label, new_figure

    needs = dict(what="the fit plots", note="the CSV and JSON files are written")
    n = len(result.datasets)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    figures = {}

    fig = new_figure((4.2 * ncols, 3.4 * nrows), **needs)
    for i, ds in enumerate(result.datasets):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        data = np.array(ds["data"])
        ax.errorbar(
            ds["time"],
            data,
            yerr=ds["error"],
            fmt="o",
            ms=3.5,
            capsize=2,
            label="data" + (" (synthetic)" if ds["synthetic"] else ""),
            color="k",
        )
        if ds["curve"]:
            ax.plot(ds["curve_time"], ds["curve"], "-", color="C0", label="fit")
        if data.max() / max(data.min(), 1e-300) > 20:
            ax.set_yscale("log")
        ax.set_xlabel(_time_label(ds["time_unit"]))
        ax.set_ylabel(SERIES_LABELS.get(ds["quantity"], math_label(ds["quantity"])))
        _panel_title(ax, f"{ds['name']}: {ds['condition']}")
        ax.legend(fontsize=8)
    # the title's room is reserved before the layout, so that it is not clipped
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.45 / fig.get_figheight()))
    fit_suptitle(
        fig,
        "fitted: " + ", ".join(_estimate(p) for p in result.parameters),
        fontsize=10,
    )
    figures["fit_curves.png"] = fig

    fig = new_figure((4.2 * ncols, 3.0 * nrows), **needs)
    for i, ds in enumerate(result.datasets):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        ax.axhline(0.0, color="0.5", lw=0.8)
        for level in (-2.0, 2.0):
            ax.axhline(level, color="0.8", lw=0.8, ls="--")
        ax.plot(ds["time"], ds["residual"], "o", ms=3.5, color="C3")
        ax.set_xlabel(_time_label(ds["time_unit"]))
        ax.set_ylabel(r"(model $-$ data) / error")
        _panel_title(ax, f"{ds['name']}: $\\chi^2 = {ds['chi2']:.3g}$")
    fig.tight_layout()
    figures["fit_residuals.png"] = fig

    if result.posterior:
        post = result.posterior
        samples = np.array(post["samples"])
        p = samples.shape[1]
        fig = new_figure((3.4 * p, 2.8), **needs)
        for j, name in enumerate(post["names"]):
            ax = fig.add_subplot(1, p, j + 1)
            ax.hist(samples[:, j], bins=40, color="C0", alpha=0.8)
            ax.axvline(result[name].estimate, color="k", lw=1, label="least squares")
            ax.set_xlabel(math_label(name) + _unit(result[name]))
            ax.set_ylabel("samples")
        fig.tight_layout()
        figures["posterior.png"] = fig
    return figures
