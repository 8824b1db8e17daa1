"""Standard plots of a run, drawn from its summary (``summary.json``); matplotlib is lazy.

``timeseries.png``: volume ratio, mean swelling and growth ratios, pressure and growth
rate against time.  ``profiles.png`` (spherical): each field at every output time
(coloured by time, with a colour bar) against the dry reference radius R, against the
current radius r, and against the depth below the surface on a log axis (the rim,
where the fields change over a sliver of R).

A result folder is redrawn from :func:`swellgrow.io.results.read_summary` (the one
reader of ``summary.json`` and ``profiles.csv``) and :func:`plot_summary`, as
``swellgrow plot DIR`` does; this module reads no result file itself, because
``io.results`` imports it to draw the plots of a run (the other way would be a cycle).

``run --out`` draws them in a second process (:class:`PlotWorker`, from
:mod:`swellgrow.io.plot_worker`, which runs :func:`_serve` of this module there).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from swellgrow.errors import SwellgrowError
from swellgrow.io.atomic import ResultSet, atomic_open
from swellgrow.io.plot_worker import PLOTS, PlotWorker, serve

__all__ = [
    "INSTALL_HINT",
    "PARAMETER_SYMBOLS",
    "PLOTS",
    "PROFILE_LABELS",
    "PlotWorker",
    "SERIES_LABELS",
    "fit_suptitle",
    "math_label",
    "new_figure",
    "output_label",
    "plot_summary",
    "profiles_figure",
    "run_title",
    "time_label",
    "timeseries_figure",
]

INSTALL_HINT = 'pip install "swellgrow[plot]"'


def new_figure(
    size: tuple[float, float], *, what: str = "plots", note: str = "", dpi: float | None = None
):
    """A matplotlib ``Figure`` of ``size`` inches on the Agg canvas (no GUI, no pyplot state).

    ``dpi``: its resolution (matplotlib's default if not given).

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
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def fit_suptitle(fig, text: str, *, y: float = 0.98, fontsize: float = 12.0, pad: float = 0.15):
    """Set ``text`` as the title of ``fig``, smaller (down to 7 pt) until it fits the width.

    ``pad`` is the free margin in inches on each side.  A title that does not fit even
    then is cut with an ellipsis; matplotlib would clip it at the figure edge.
    """
    width = fig.get_figwidth() * fig.dpi - 2 * pad * fig.dpi
    renderer = fig.canvas.get_renderer()
    title = fig.suptitle(text, y=y, va="top", fontsize=fontsize)
    size = fontsize
    while title.get_window_extent(renderer).width > width and size > 7.0:
        size -= 0.5
        title.set_fontsize(size)
    while title.get_window_extent(renderer).width > width and len(text) > 10:
        text = text[: int(len(text) * 0.9)].rstrip() + "..."
        title.set_text(text)
    return title


def _figure(nrows: int, ncols: int, size: tuple[float, float]):
    # at the resolution it is saved at: a change of it makes a new renderer, which
    # lays out the texts again
    fig = new_figure(size, dpi=DPI)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def _floats(values):
    """Numbers of a summary list (strict JSON spells non-finite values as strings)."""
    if isinstance(values, list):
        return [_floats(v) for v in values]
    return float(values)


def _array(values):
    """A summary's table (list of lists, non-finite values maybe strings) as floats."""
    import numpy as np

    return np.asarray(values, dtype=float)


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
    _no_minor_ticks(a.yaxis)


def _no_minor_ticks(axis) -> None:
    """Label the decades of a log ``axis`` only: its 8 minor ticks per decade are most
    of a figure's ticks, and creating and drawing ticks most of its drawing time."""
    from matplotlib.ticker import NullLocator

    axis.set_minor_locator(NullLocator())


#: Resolution of the run plots (8 pt text is 12 pixels high).
DPI = 110


def _save(fig, out_dir: Path, name: str, files: ResultSet | None) -> Path:
    """Save ``fig`` as ``out_dir/name`` atomically (and into ``files``' manifest if given)."""
    return _write_png(_png_bytes(fig), out_dir, name, files)


def _png_bytes(fig) -> bytes:
    """``fig`` drawn once at :data:`DPI`, as the bytes of an opaque RGB PNG at zlib level 3.

    ``savefig``'s RGBA at level 6 takes about twice as long to encode (a quarter of
    the time of ``profiles.png``) for a file only a few per cent smaller.
    """
    import io

    from PIL import Image  # a dependency of matplotlib

    fig.set_dpi(DPI)
    fig.canvas.draw()
    size = fig.canvas.get_width_height()
    # the canvas' RGBA buffer as it is (PIL drops the alpha in C; a numpy slice of it
    # is not contiguous and was copied once more in Python)
    rgba = Image.frombuffer("RGBA", size, fig.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
    out = io.BytesIO()
    rgba.convert("RGB").save(out, format="png", compress_level=3, dpi=(DPI, DPI))
    return out.getvalue()


def _write_png(data: bytes, out_dir: Path, name: str, files: ResultSet | None) -> Path:
    """Write the PNG ``data`` as ``out_dir/name`` atomically (into ``files`` if given)."""
    if files is not None:
        files.write(name, lambda fh: fh.write(data), binary=True)
    else:
        with atomic_open(Path(out_dir) / name, "wb") as fh:
            fh.write(data)
    return Path(out_dir) / name


#: Axis labels of the run plots, in the paper's notation (all quantities dimensionless).
SERIES_LABELS = {
    "J_over_J0": r"volume ratio $\bar{J}/\bar{J}_0$",
    "Js_mean": r"mean swelling ratio $\bar{J}^s$",
    "Jg_mean": r"mean growth volume ratio $\bar{J}^g$",
    "pressure": r"applied pressure $P_b/G$",
    "growth_rate_mean": r"growth rate $\bar{\Gamma}$",
}
PROFILE_LABELS = {
    "Jg": r"growth volume ratio $J^g$",
    "Js": r"swelling ratio $J^s$",
    "T_r": r"radial stress $T_r/G$",
    "T_theta": r"hoop stress $T_\theta/G$",
    "mu": r"chem. potential $(\mu - \mu_0^f)/\mu^*$",
    "Gamma": r"growth rate $\bar{\Gamma}$",
}


#: Symbols of the scenario parameters a fit or sweep varies, in the paper's notation.
PARAMETER_SYMBOLS = {
    "chi": r"$\chi$",
    "eta": r"$\eta$",
    "n": r"$n$",
    "tau_g": r"$\tau_g$",
    "tau_g_over_tau_d": r"$\tau_g/\tau_d$",
    "G_over_mustar": r"$G/\mu^*$",
    "K_over_G": r"$K/G$",
    "Gc_over_G": r"$G_c/G$",
    "B_over_A": r"$B/A$",
    "Jc_over_J0": r"$J_c/J_0$",
    "pressure_over_G": r"$P_b/G$",
    "pressure_over_Ph": r"$P_b/P_h$",
    "J_over_J0": r"$\bar{J}/\bar{J}_0$",
    "Js_mean": r"$\bar{J}^s$",
    "Jg_mean": r"$\bar{J}^g$",
    "pressure": r"$P_b/G$",
    "growth_rate_mean": r"$\bar{\Gamma}$",
}


def math_label(key: str) -> str:
    """A parameter or output key as math text: ``'Gc_over_G'`` -> ``'$G_c/G$'``.

    Keys not in :data:`PARAMETER_SYMBOLS` keep their name, ``_over_`` written as a slash,
    so that no raw key with underscores reaches a plot.
    """
    if key in PARAMETER_SYMBOLS:
        return PARAMETER_SYMBOLS[key]
    return key.replace("_over_", "/").replace("_", " ")


def output_label(spec: str) -> str:
    """A sensitivity output (``'J_over_J0@1.0'``, ``'J_over_J0@end'``, ``'arrest_time'``)."""
    if spec == "arrest_time":
        return r"arrest time $t_{\rm arrest}/\tau_g$"
    series, _, at = spec.partition("@")
    if not at:
        return math_label(series)
    when = "at the end" if at == "end" else rf"at $t/\tau_g = {float(at):g}$"
    return f"{math_label(series)} {when}"


def time_label(unit: str) -> str:
    """The time axis label of a run whose times are in ``unit`` (``'tau_g'``: t/tau_g)."""
    return r"time $t/\tau_g$" if unit == "tau_g" else f"time $t$ [{unit}]"


def plot_summary(
    summary: dict[str, Any],
    out_dir: Path,
    *,
    files: ResultSet | None = None,
    worker: PlotWorker | None = None,
) -> list[Path]:
    """Draw the standard plots of a run summary into ``out_dir``; returns the PNG paths.

    Each PNG is written atomically; with ``files`` it joins that result set.  With a
    ``worker`` (:class:`PlotWorker`) the figures are drawn by it (given ``summary``
    now unless :meth:`PlotWorker.submit` gave it already); if it fails they are drawn
    here, so the result is the same either way.
    """
    drawn = None
    if worker is not None:
        worker.submit(summary)
        drawn = worker.pngs()
    if drawn is None:
        drawn = _pngs(summary)
    return [_write_png(data, out_dir, name, files) for name, data in drawn]


def _pngs(summary: dict[str, Any], names: tuple[str, ...] = PLOTS, layouts=None):
    """``(name, PNG bytes)`` of the run plots ``names`` of ``summary``, one at a time
    (``layouts``: prepared ones by plot name, see :func:`_layouts`)."""
    layouts = layouts or {}
    summary = _numbers(summary)
    title = run_title(summary)
    if "timeseries.png" in names:
        fig = timeseries_figure(summary, layout=layouts.get("timeseries.png"))
        yield "timeseries.png", _png_bytes(fig)
    if "profiles.png" in names and "profiles" in summary:  # a model with profiles
        fig = profiles_figure(summary, title + " - profiles", layout=layouts.get("profiles.png"))
        yield "profiles.png", _png_bytes(fig)


def _layouts(names: tuple[str, ...]) -> dict[str, Any]:
    """Layouts of the plots ``names`` for the usual case (time in tau_g; a spherical
    run's profiles), which a :class:`PlotWorker` makes while it waits for the data."""
    layouts: dict[str, Any] = {}
    if "timeseries.png" in names:
        layouts["timeseries.png"] = _TimeseriesLayout("tau_g")
    if "profiles.png" in names:
        layouts["profiles.png"] = _ProfilesLayout(list(PROFILE_LABELS), _profile_views(True))
    return layouts


def _serve() -> None:
    """The body of a :class:`PlotWorker` process: draws the plots named in ``sys.argv``
    (all of :data:`PLOTS` if none) with this module's figures, through
    :func:`swellgrow.io.plot_worker.serve` (which reads the summary and sends the PNGs)."""
    import sys

    names = tuple(sys.argv[1:]) or PLOTS

    def prepare() -> dict[str, Any]:
        _warm_up()
        return _layouts(names)

    serve(prepare, lambda summary, layouts: list(_pngs(summary, names, layouts)))


def _warm_up() -> None:
    """Import matplotlib, build its math text parser and load the fonts, before the data.

    What the first figure of a process pays once: the parsed texts themselves are
    cached per renderer (per figure), so parsing the labels here would not help.
    """
    fig = new_figure((2.0, 1.0), dpi=DPI)
    fig.text(
        0.0, 0.5, r"time $\bar{J}_0^g/\Gamma\,\tau_\theta\,(\mu - \mu^*)\,\mathdefault{10^{-5}}$"
    )
    fig.canvas.draw()


def _numbers(summary: dict[str, Any]) -> dict[str, Any]:
    """The time series of a summary as floats (:func:`profiles_figure` converts the
    profiles itself, as arrays: in Python they were most of the conversion time)."""
    summary = dict(summary)
    for key in ("t", "J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean", "R"):
        if key in summary:
            summary[key] = _floats(summary[key])
    return summary


def run_title(summary: dict[str, Any]) -> str:
    """The title of a run's plots: the model, and why an incomplete run stopped."""
    title = f"swellgrow {summary['model']} model"
    if not summary.get("complete", True):
        title += " - INCOMPLETE: " + summary.get("message", "")[:80]
    return title


#: The panels of the time series: ``(series, scale)`` (a log one only if positive).
_SERIES_PANELS = (
    ("J_over_J0", "log"),
    ("Js_mean", "linear"),
    ("Jg_mean", "log"),
    ("pressure", "linear"),
    ("growth_rate_mean", "linear"),
)


def timeseries_figure(summary: dict[str, Any], *, layout: _TimeseriesLayout | None = None):
    """The time series of a run summary (the figure of ``timeseries.png``).

    ``layout``: a :class:`_TimeseriesLayout` made beforehand for this time unit, or
    ``None`` (a new one).
    """
    summary = _numbers(summary)
    t = summary["t"]
    unit = summary.get("t_unit", "tau_g")
    if layout is None or layout.unit != unit:
        layout = _TimeseriesLayout(unit)
    for a, (key, scale) in zip(layout.axes, _SERIES_PANELS, strict=True):
        label = SERIES_LABELS[key]
        if scale == "log" and min(summary[key]) > 0:
            _log_panel(a, t, summary[key], label, marker="o", ms=3)
        else:
            a.plot(t, summary[key], marker="o", ms=3)
            a.set_ylabel(label)
        a.grid(alpha=0.3)
    fit_suptitle(layout.fig, run_title(summary))
    return layout.fig


class _TimeseriesLayout:
    """The panels of a time series figure before its data (see :class:`_ProfilesLayout`):
    the figure, its five panels with their time axes, the fixed margins, the ticks."""

    def __init__(self, unit: str) -> None:
        self.unit = unit
        fig, ax = _figure(2, 3, (14, 7.5))
        self.axes = list(ax.flat[: len(_SERIES_PANELS)])
        for a in self.axes:
            a.set_xlabel(time_label(unit))
        fig.delaxes(ax.flat[-1])
        width, height = fig.get_size_inches()
        # fixed margins in inches, wide enough for the tick and axis labels: tight_layout
        # would draw the whole figure once more only to measure them
        fig.subplots_adjust(
            left=0.95 / width,
            right=1 - 0.25 / width,
            bottom=0.65 / height,
            top=1 - 0.6 / height,
            hspace=0.32,
            wspace=0.3,
        )
        for a in self.axes:
            _make_ticks(a)
        self.fig = fig


def profiles_figure(summary: dict[str, Any], title: str, *, layout: _ProfilesLayout | None = None):
    """The profiles of a summary: one row per field, columns against R, r and the rim depth.

    Each output time is one curve, coloured by time on one colour bar: a legend of
    every time would not fit (a tumor run has 41) and a colour cycle repeats.  The
    panels of a column have the same x range and those of a row the same y range (the
    same field); the ticks and their labels are drawn on the outer panels only (the
    left column and the bottom row) and every panel has the same grid at those ticks.

    Why not matplotlib's ``sharex``/``sharey``: shared axes share their tick locator,
    so every one of the 18 panels still makes and draws its own ticks (about 300 tick
    objects, each a few lines and texts), which was most of the drawing time of
    ``run --out`` (benchmarks/outputs.py).  The limits are set once here instead.

    ``layout`` is a :class:`_ProfilesLayout` made beforehand (a :class:`PlotWorker`
    makes one while it waits for the data); it is used if it has these fields and
    views, else a new one is made.
    """
    import numpy as np
    from matplotlib import cm, colors
    from matplotlib.collections import LineCollection
    from matplotlib.ticker import NullLocator

    t = _floats(summary["t"])
    R = _array(summary["R"])
    prof = {k: _array(v) for k, v in summary["profiles"].items()}
    r_now = prof.get("r")
    # the dry reference sphere is R/R0 <= 1; the depth of a cell centre below its surface
    depth = np.maximum(1.0 - R, 1e-300)
    views = _profile_views(r_now is not None)
    fields = [f for f in PROFILE_LABELS if f in prof]
    if layout is None or layout.key != (tuple(fields), tuple(views)):
        layout = _ProfilesLayout(fields, views)
    fig, ax = layout.fig, layout.ax
    norm = colors.Normalize(min(t), max(t) if max(t) > min(t) else min(t) + 1.0)
    cmap = cm.viridis
    tint = [cmap(norm(ti)) for ti in t]
    last = len(fields) - 1
    for i, key in enumerate(fields):
        rows = prof[key]  # (time, R)
        # the points drawn decide the scale (the others are gaps in the curves)
        drawn = rows[np.isfinite(rows)]
        log = key == "Jg" and drawn.size > 0 and bool(drawn.min() > 0)
        log = log and bool(drawn.max() <= _LOG_AXIS_MAX)
        for j, (view, _) in enumerate(views):
            a = ax[i, j]
            if log:
                a.set_yscale("log")  # (which sets the scale's own locators)
            if j > 0:
                a.yaxis.set_major_locator(NullLocator())
            xs = r_now if view == "r" else np.broadcast_to(R if view == "R" else depth, rows.shape)
            points = np.stack([xs, rows], axis=-1)  # (time, R, 2): one curve per time
            # a point that is not finite is left out: NaN breaks the curve there
            points[~np.isfinite(points).all(axis=-1)] = np.nan
            a.add_collection(LineCollection(points, edgecolors=tint, linewidths=1.1))
            a.autoscale_view()
            for axis in (a.xaxis, a.yaxis):
                if axis.get_scale() == "log" or isinstance(axis.get_major_locator(), NullLocator):
                    _no_minor_ticks(axis)
    # one range per row and per column: the union of the panels' own (autoscaled) ones
    for i in range(len(fields)):
        lo, hi = _union(a.get_ylim() for a in ax[i])
        for a in ax[i]:
            a.set_ylim(lo, hi)
    for j, (view, _) in enumerate(views):
        lo, hi = _union(a.get_xlim() for a in ax[:, j])
        for a in ax[:, j]:
            # the depth decreases to the right: the surface on the right, as elsewhere
            a.set_xlim((hi, lo) if view == "depth" else (lo, hi))
    # after the layout: how many ticks an axis gets depends on its length
    for i in range(len(fields)):
        for j in range(len(views)):
            _grid(ax[i, j], ax[last, j].xaxis, ax[i, 0].yaxis)
    mappable = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(mappable, cax=layout.bar, label=time_label(summary.get("t_unit", "tau_g")))
    fit_suptitle(fig, title)
    return fig


#: Ticks an axis of a prepared layout gets beforehand (:func:`_make_ticks`).
_TICKS = 10


def _make_ticks(a) -> None:
    """Create the tick objects of the axes ``a`` that will have ticks, before its data.

    matplotlib makes them when it first draws an axis, as many as its locator gives
    (each tick two lines, a grid line and two texts, about 1 ms): a layout made
    beforehand has them ready, and the draw only moves and labels them.
    """
    from matplotlib.ticker import NullLocator

    for axis in (a.xaxis, a.yaxis):
        if not isinstance(axis.get_major_locator(), NullLocator):
            axis.get_major_ticks(_TICKS)


def _profile_views(has_r: bool) -> list[tuple[str, str]]:
    """The columns of the profiles figure: ``(view, x label)``."""
    views = [("R", r"reference radius $R/R_0$")]
    if has_r:
        views.append(("r", r"current radius $r/R_0$"))
    views.append(("depth", r"depth below the surface $1 - R/R_0$"))
    return views


class _ProfilesLayout:
    """The panels of a profiles figure before its data: what does not depend on them.

    One row per field of ``fields``, one column per view of ``views``
    (:func:`_profile_views`), with the labels, the log depth axis, the ticks of
    the outer panels only, the fixed margins and the colour bar's place.  About a
    third of the figure's time, which a :class:`PlotWorker` spends before the data
    come.  Used once, by :func:`profiles_figure`.
    """

    def __init__(self, fields: list[str], views: list[tuple[str, str]]) -> None:
        from matplotlib.ticker import NullLocator

        self.key = (tuple(fields), tuple(views))
        fig = new_figure((4.3 * len(views) + 1.1, 1.95 * len(fields) + 1.25), dpi=DPI)
        ax = fig.subplots(len(fields), len(views), squeeze=False)
        last = len(fields) - 1
        for i, key in enumerate(fields):
            for j, (view, xlabel) in enumerate(views):
                a = ax[i, j]
                if view == "depth":
                    a.set_xscale("log")
                if i == last:
                    a.set_xlabel(xlabel)
                else:
                    a.xaxis.set_major_locator(NullLocator())
                if j > 0:
                    a.yaxis.set_major_locator(NullLocator())
                # the words once per row; the symbol names the axis in the other columns
                label = PROFILE_LABELS[key]
                a.set_ylabel(label if j == 0 else _symbol(label))
                _make_ticks(a)
        width, height = fig.get_size_inches()
        # fixed margins in inches: a layout engine would draw this large figure twice
        fig.subplots_adjust(
            left=1.0 / width,
            right=1 - 1.25 / width,
            bottom=0.6 / height,
            top=1 - 0.55 / height,
            hspace=0.12,
            wspace=0.22,
        )
        self.bar = fig.add_axes((1 - 1.0 / width, 0.25, 0.18 / width, 0.5))
        self.fig, self.ax = fig, ax


def _union(limits) -> tuple[float, float]:
    """The smallest range holding every ``(lo, hi)`` of ``limits`` (either order)."""
    pairs = [sorted(pair) for pair in limits]
    return min(p[0] for p in pairs), max(p[1] for p in pairs)


def _grid(a, xaxis, yaxis) -> None:
    """Draw on ``a`` the grid at the major ticks of ``xaxis`` and ``yaxis`` (those of the
    outer panels of its column and row): one artist instead of a grid line per tick."""
    from matplotlib.collections import LineCollection

    segments = []
    for axis, transform, along in (
        (xaxis, a.get_xaxis_transform(), lambda v: [(v, 0.0), (v, 1.0)]),
        (yaxis, a.get_yaxis_transform(), lambda v: [(0.0, v), (1.0, v)]),
    ):
        lo, hi = sorted(axis.get_view_interval())
        ticks = [v for v in axis.get_majorticklocs() if lo <= v <= hi]
        if ticks:
            segments.append((transform, [along(v) for v in ticks]))
    for transform, lines in segments:
        a.add_collection(
            LineCollection(
                lines,
                transform=transform,
                edgecolors="#b0b0b0",
                linewidths=0.8,
                alpha=0.3,
                zorder=1.0,
                gid="grid",
            ),
            autolim=False,
        )


def _symbol(label: str) -> str:
    """The math part of an axis label (``'$J^g$'`` of ``'growth volume ratio $J^g$'``)."""
    start = label.find("$")
    return label[start:] if start >= 0 else label
