"""Drawing a figure described as data (:mod:`swellgrow.figures.figure_data`), and its PNG.

Every curve is drawn from the rows of a table, hence every plotted curve is in a CSV.
matplotlib is imported only when a figure is drawn, and only its Agg canvas is used (no
pyplot, no change of the global backend); :mod:`swellgrow.figures.output` writes the
tables first, so the data survive a missing or broken matplotlib.
"""

from __future__ import annotations

import math
from pathlib import Path

from swellgrow.figures.figure_data import FigureData, Layer, Panel

__all__ = ["draw_figure", "write_png"]

# PNG geometry, inches
_PANEL_WIDTH, _PANEL_HEIGHT = 5.2, 4.0
_LEFT, _RIGHT, _BOTTOM, _TOP = 0.85, 0.3, 0.6, 0.75
_WSPACE, _HSPACE = 0.95, 0.9


def _format_number(value: float) -> str:
    r"""A legend number: at most 4 significant digits, ``\infty`` for infinity."""
    if math.isinf(value):
        return r"\infty" if value > 0 else r"-\infty"
    return f"{value:.4g}"


def _legend_label(layer: Layer, key: tuple[float, ...]) -> str | None:
    if not layer.group_by:
        return layer.label
    if layer.legend is not None:
        return layer.legend(key)
    parts = []
    for name, value in zip(layer.group_by, key, strict=True):
        col = layer.table.column_spec(name)
        symbol = col.symbol or col.name
        parts.append(f"{symbol} = {_format_number(value)}")
    return "$" + r",\ ".join(parts) + "$"


#: Marker shapes of grouped markers and of ``distinct`` curves, and the line styles of the
#: latter: shape tells the curves apart where colour alone would not (grey print, overlap).
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))
#: Extra top margin (inches) for a legend shared by all panels, per row of entries.
_LEGEND_ROW = 0.3


def _set_scale(set_scale, scale: str, linthresh: float) -> None:
    if scale == "symlog":
        set_scale("symlog", linthresh=linthresh)
    else:
        set_scale(scale)


def _draw_panel(ax, panel: Panel, tagged: bool) -> list:
    """Draw ``panel`` into ``ax`` (and a twin axis for right-hand layers); returns the axes."""
    right = None
    colours: dict[tuple[tuple[str, ...], tuple[float, ...]], str] = {}
    cycle = 0
    for layer in panel.layers:
        target = ax
        if layer.axis == "right":
            if right is None:
                right = ax.twinx()
            target = right
        xi = layer.table.names.index(layer.x)
        yi = layer.table.names.index(layer.y)
        groups = list(layer.table.groups(layer.group_by))
        if layer.style == "points" and layer.group_by:
            # markers with no curve of their group on the panel (a panel of errors only)
            # name their groups themselves: the next colours of the panel's cycle, in group
            # order (on a panel without curves the colours curves of the same groups get
            # elsewhere), and a legend entry each
            alone = not any((layer.group_by, key) in colours for key, _ in groups)
            for k, (key, rows) in enumerate(groups):
                if alone:
                    colour = f"C{cycle % 10}"
                    cycle += 1
                else:
                    colour = colours.get((layer.group_by, key), "k")
                marker = _MARKERS[k % len(_MARKERS)]
                target.plot(
                    rows[:, xi],
                    rows[:, yi],
                    marker,
                    ms=4.5,
                    mfc="none",
                    mew=1.2,
                    color=colour,
                    label=_legend_label(layer, key) if alone else None,
                )
            if not alone:
                # one legend entry for the layer: the colours already name the curves
                target.plot(
                    [], [], "o", ms=4.5, mfc="none", mew=1.2, color="0.3", label=layer.label
                )
            continue
        for k, (key, rows) in enumerate(groups):
            label = _legend_label(layer, key)
            if layer.style == "points":
                target.plot(rows[:, xi], rows[:, yi], "o", color="k", ms=4, label=label)
                continue
            colour = f"C{cycle % 10}"
            cycle += 1
            if layer.group_by:
                colours[(layer.group_by, key)] = colour
            style: dict = {"ls": "-", "lw": 1.5}
            if layer.distinct:
                style = {
                    "ls": _LINESTYLES[k % len(_LINESTYLES)],
                    "lw": 1.6,
                    "marker": _MARKERS[k % len(_MARKERS)],
                    "ms": 4,
                    "mfc": "none",
                    # markers of neighbouring curves fall at different places
                    "markevery": (k / (2 * max(1, len(groups))), 0.12),
                }
            target.plot(rows[:, xi], rows[:, yi], color=colour, label=label, **style)
    _set_scale(ax.set_xscale, panel.xscale, panel.linthresh)
    _set_scale(ax.set_yscale, panel.yscale, panel.linthresh)
    if panel.xlim is not None:
        ax.set_xlim(*panel.xlim)
    if panel.ylim is not None:
        ax.set_ylim(*panel.ylim)
    if panel.yscale == "linear":
        # 5e-5 as 5 and x10^-5 above the axis: long tick labels would push the y label
        # into the panel on the left
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    if right is not None:
        _set_scale(right.set_yscale, panel.yscale_right, panel.linthresh)
        right.set_ylabel(panel.ylabel_right)
        _colour_axis(ax, "C0")
        _colour_axis(right, "C1")
    tag = f"({panel.tag}) " if tagged and panel.tag else ""
    ax.set_title(f"{tag}{panel.title}".strip(), fontsize="medium", loc="left")
    ax.grid(True, alpha=0.3)
    return [ax] if right is None else [ax, right]


def _colour_axis(ax, colour: str) -> None:
    """Colour the y-axis of a twin-axis panel like its curves, so each curve names its axis."""
    ax.yaxis.label.set_color(colour)
    ax.tick_params(axis="y", colors=colour)


def _handles(axes) -> list[tuple[object, str]]:
    """The legend entries of ``axes`` (one panel and its twin), without repeats."""
    seen: dict[str, object] = {}
    for a in axes:
        for h, label in zip(*a.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, h)
    return [(h, label) for label, h in seen.items()]


def _look(handle: object) -> tuple:
    """What a reader tells a legend entry by: colour, line style, marker."""
    from matplotlib.colors import to_rgba

    def get(name: str) -> object:
        method = getattr(handle, f"get_{name}", None)
        return method() if method is not None else None

    colour = get("color")
    return (None if colour is None else to_rgba(colour), get("linestyle"), get("marker"))


def _share(entries: list[list[tuple[object, str]]]) -> bool:
    """Whether every panel's legend has at least one entry that all the others have, and
    every label looks the same wherever it is (a shared legend shows one look per label:
    a label drawn in another colour on another panel would be named wrongly there)."""
    labels = [{label for _, label in e} for e in entries]
    if not (all(labels) and bool(set.intersection(*labels))):
        return False
    looks: dict[str, tuple] = {}
    for e in entries:
        for h, label in e:
            if looks.setdefault(label, _look(h)) != _look(h):
                return False
    return True


def _union(entries: list[list[tuple[object, str]]]) -> list[tuple[object, str]]:
    """The legend entries of several panels, each label once, in order of first use."""
    seen: dict[str, object] = {}
    for e in entries:
        for h, label in e:
            seen.setdefault(label, h)
    return [(h, label) for label, h in seen.items()]


def draw_figure(figure: FigureData):
    """Draw ``figure`` on a new matplotlib ``Figure`` (Agg canvas, no pyplot) and return it.

    Legend entries that every panel has are drawn once, above the panels; the others
    stay in their panel's legend.  A figure of one panel does not print its tag.

    Raises
    ------
    SwellgrowError
        If matplotlib is not installed.
    """
    from swellgrow.io.plots import fit_suptitle, new_figure

    n = len(figure.panels)
    ncols = max(1, min(figure.ncols, n))
    nrows = math.ceil(n / ncols)
    width = _PANEL_WIDTH * ncols
    fig = new_figure(
        (width, _PANEL_HEIGHT * nrows + _TOP), what=f"{figure.name}.png and other figures"
    )
    axes = [
        _draw_panel(fig.add_subplot(nrows, ncols, i + 1), panel, tagged=n > 1)
        for i, panel in enumerate(figure.panels)
    ]
    entries = [_handles(pair) for pair in axes]
    # a legend the panels share is drawn once: above the figure when every panel has
    # one of its entries, else right of a row whose panels do; inside a panel it would
    # cover the curves, which fill these axes
    shared: list[tuple[object, str]] = []
    rows: dict[int, list[tuple[object, str]]] = {}
    if n > 1 and _share(entries):
        shared = _union(entries)
    elif ncols > 1:
        for row in range(nrows):
            group = entries[row * ncols : (row + 1) * ncols]
            if len(group) > 1 and _share(group):
                rows[row] = _union(group)
    top = _TOP
    if shared:
        per_row = max(1, min(len(shared), int(width // 1.8)))
        top += _LEGEND_ROW * math.ceil(len(shared) / per_row)
    renderer = fig.canvas.get_renderer()
    legend_width = 0.0
    for row, items in rows.items():
        pair = axes[min(len(axes), (row + 1) * ncols) - 1]
        last = pair[-1]
        leg = last.legend(
            [h for h, _ in items],
            [label for _, label in items],
            loc="upper left",
            # past the right axis's ticks and label when the row's last panel has one (it
            # looked at the figure's last panel, so a row of twin axes above a last panel
            # without one put the legend on its ticks)
            bbox_to_anchor=(1.02 + (0.12 if len(pair) > 1 else 0.0), 1.0),
            fontsize="small",
        )
        legend_width = max(legend_width, leg.get_window_extent(renderer).width / fig.dpi)
    twin = any(layer.axis == "right" for p in figure.panels for layer in p.layers)
    right = _RIGHT + (0.55 if twin else 0.0) + (legend_width + 0.15 if rows else 0.0)
    # two twin-axis panels side by side: the right label of one and the left of the next
    wspace = _WSPACE + (1.0 if twin else 0.0)
    # fixed margins in inches instead of a layout engine: a layout engine draws the
    # figure twice, which doubles the cost of the PNG
    width += right - _RIGHT
    height = _PANEL_HEIGHT * nrows + top
    fig.set_size_inches(width, height)
    ax_width = (width - _LEFT - right - (ncols - 1) * wspace) / ncols
    ax_height = (height - top - _BOTTOM - (nrows - 1) * _HSPACE) / nrows
    fig.subplots_adjust(
        left=_LEFT / width,
        right=1.0 - right / width,
        bottom=_BOTTOM / height,
        top=1.0 - top / height,
        wspace=wspace / ax_width,
        hspace=_HSPACE / ax_height,
    )
    if figure.title:
        fit_suptitle(fig, figure.title, y=1.0 - 0.12 / height)
    if shared:
        fig.legend(
            [h for h, _ in shared],
            [label for _, label in shared],
            loc="upper center",
            bbox_to_anchor=(0.5, 1.0 - 0.5 / height),
            ncols=per_row,
            fontsize="small",
            frameon=False,
        )
    for i, (pair, entry) in enumerate(zip(axes, entries, strict=True)):
        if shared or (i // ncols) in rows or not entry:
            continue
        if len(pair) > 1 and len(entry) <= 2:
            # one curve per axis: the axis labels, coloured like their curves, name them,
            # and a legend would cover one of the two
            continue
        # on the twin axis if there is one: it is drawn above the left-hand curves
        pair[-1].legend([h for h, _ in entry], [lb for _, lb in entry], fontsize="small")
    return fig


def write_png(figure: FigureData, out_dir: Path, *, dpi: int = 120) -> Path:
    """Draw all panels of ``figure`` (see :func:`draw_figure`) into ``out_dir / (name + '.png')``.

    matplotlib is imported here, and only its Agg canvas is used (no pyplot, no
    change of the global backend).

    Parameters
    ----------
    figure
        The figure description.
    out_dir
        Existing output directory.
    dpi
        Resolution of the PNG.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    SwellgrowError
        If matplotlib is not installed.
    """
    fig = draw_figure(figure)
    path = Path(out_dir) / f"{figure.name}.png"
    fig.savefig(path, dpi=dpi)
    return path
