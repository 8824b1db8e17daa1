"""Standard plots of a run, drawn from its summary (``summary.json``); matplotlib is lazy.

``timeseries.png``: volume ratio, mean swelling and growth ratios, pressure and growth
rate against time.  ``profiles.png`` (spherical): the fields against the dry
reference radius at every output time.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from swellgrow.errors import ParameterError, SwellgrowError
from swellgrow.io.atomic import ResultSet, atomic_path, update_manifest

INSTALL_HINT = 'pip install "swellgrow[plot]"'


def new_figure(size: tuple[float, float], *, what: str = "plots", note: str = ""):
    """A matplotlib ``Figure`` of ``size`` inches on the Agg canvas (no GUI, no pyplot state).

    Raises
    ------
    SwellgrowError
        If matplotlib is missing; the message names ``what`` needed it and the extra,
        followed by ``note`` in parentheses (e.g. what was written nevertheless).
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        tail = f" ({note})" if note else ""
        raise SwellgrowError(f"{what} need matplotlib: {INSTALL_HINT}{tail}") from None
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def _figure(nrows: int, ncols: int, size: tuple[float, float]):
    fig = new_figure(size)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def _floats(values):
    """Numbers of a summary list (strict JSON spells non-finite values as strings)."""
    if isinstance(values, list):
        return [_floats(v) for v in values]
    return float(values)


#: Above this a log axis is drawn as log10 on a linear one: matplotlib's log ticks and
#: margins reach past the largest double (a run stopped by overflow gets there).
_LOG_AXIS_MAX = 1e250


def _log_panel(a, x, y, label: str, **style) -> None:
    """Plot ``y`` against ``x`` on a log axis, or as ``log10 y`` when it nears overflow."""
    finite = [v for v in y if math.isfinite(v)]
    if finite and max(finite) > _LOG_AXIS_MAX:
        a.plot(x, [math.log10(v) if v > 0 else math.nan for v in y], **style)
        a.set_ylabel(f"log10 of {label}")
        return
    a.plot(x, y, **style)
    a.set_ylabel(label)
    a.set_yscale("log")


def _save(fig, out_dir: Path, name: str, files: ResultSet | None) -> Path:
    """Save ``fig`` as ``out_dir/name`` atomically (and into ``files``' manifest if given)."""
    target = files.path(name) if files is not None else atomic_path(Path(out_dir) / name)
    with target as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return Path(out_dir) / name


def plot_summary(
    summary: dict[str, Any], out_dir: Path, *, files: ResultSet | None = None
) -> list[Path]:
    """Draw the standard plots of a run summary into ``out_dir``; returns the PNG paths.

    Each PNG is written atomically; with ``files`` it joins that result set.
    """
    summary = dict(summary)
    for key in ("t", "J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean", "R"):
        if key in summary:
            summary[key] = _floats(summary[key])
    if "profiles" in summary:
        summary["profiles"] = {k: _floats(v) for k, v in summary["profiles"].items()}
    t = summary["t"]
    tl = "t / tau_g" if summary.get("t_unit", "tau_g") == "tau_g" else f"t [{summary['t_unit']}]"
    fig, ax = _figure(2, 3, (14, 7.5))
    panels = [
        ("J_over_J0", "J / J0 (volume ratio)", "log"),
        ("Js_mean", "mean swelling ratio Js", "linear"),
        ("Jg_mean", "mean growth ratio Jg", "log"),
        ("pressure", "applied pressure P_b / G", "linear"),
        ("growth_rate_mean", "growth rate Gamma_bar", "linear"),
    ]
    for a, (key, label, scale) in zip(ax.flat, panels, strict=False):
        if scale == "log" and min(summary[key]) > 0:
            _log_panel(a, t, summary[key], label, marker="o", ms=3)
        else:
            a.plot(t, summary[key], marker="o", ms=3)
            a.set_ylabel(label)
        a.set_xlabel(tl)
        a.grid(alpha=0.3)
    ax.flat[-1].axis("off")
    title = f"swellgrow {summary['model']} model"
    if not summary.get("complete", True):
        title += " - INCOMPLETE: " + summary.get("message", "")[:80]
    fig.suptitle(title)
    fig.tight_layout()
    paths = [_save(fig, out_dir, "timeseries.png", files)]
    if "profiles" in summary:  # only a model with profiles writes them
        R = summary["R"]
        fields = [
            ("Jg", "Jg"),
            ("Js", "Js"),
            ("T_r", "T_r / G"),
            ("T_theta", "T_theta / G"),
            ("mu", "(mu - mu0)/mu*"),
            ("Gamma", "Gamma_bar"),
        ]
        fig, ax = _figure(2, 3, (14, 7.5))
        for a, (key, label) in zip(ax.flat, fields, strict=True):
            for i, ti in enumerate(t):
                a.plot(R, summary["profiles"][key][i], label=f"{ti:g}")
            a.set_xlabel("R / R0 (dry reference)")
            a.set_ylabel(label)
            a.grid(alpha=0.3)
        ax.flat[0].legend(title=tl, fontsize=7)
        if min(min(row) for row in summary["profiles"]["Jg"]) > 0:
            if max(max(row) for row in summary["profiles"]["Jg"]) <= _LOG_AXIS_MAX:
                ax.flat[0].set_yscale("log")
        fig.suptitle(title + " - profiles")
        fig.tight_layout()
        paths.append(_save(fig, out_dir, "profiles.png", files))
    return paths


def plot_directory(out_dir: Path) -> list[Path]:
    """Redraw the plots of a result folder from its ``summary.json``."""
    path = Path(out_dir) / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the run summary ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not a swellgrow summary ({exc.msg})") from None
    needed = ("model", "t", "J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")
    if not isinstance(summary, dict) or any(k not in summary for k in needed):
        raise ParameterError(f"{path}: not a swellgrow run summary (needs {', '.join(needed)})")
    paths = plot_summary(summary, Path(out_dir))
    update_manifest(Path(out_dir), paths)
    return paths
