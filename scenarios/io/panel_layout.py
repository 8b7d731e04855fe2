"""A grid of map panels placed by fixed margins: each panel an image on its
coordinates (equal aspect, so it may be narrower or lower than its cell), with
its colorbar, if it has one, in an axes of its own beside it.

The margins come from the fonts' metrics of the texts that fill them (the widest
tick label, measured, not drawn, as :func:`scenarios.io.plots.left_margin` does
for the time histories): no layout engine runs and the figure is drawn once, by
``savefig``.  Matplotlib's constrained layout, which this replaces for the
mobility map, measures every tick label and draws the figure twice: the map's
figure took about 5.9 s with it and takes 2.7 s without (benchmarks/mobility_map.py).
"""
from __future__ import annotations

from matplotlib import rc_context
from matplotlib.ticker import FixedLocator, MaxNLocator

from scenarios.io.plots import BOTTOM_IN, PAD_IN, TOP_IN, font_points, left_margin, text_width

#: gap between a panel and its colorbar, and the colorbar's width [in]
CBAR_GAP_IN, CBAR_WIDTH_IN = 0.1, 0.15
#: the steps of Matplotlib's default tick locator (AutoLocator)
STEPS = (1, 2, 2.5, 5, 10)


def panels(fig, rows: int, cols: int):
    """``fig.subplots(rows, cols)`` whose titles stand at a fixed height, ``pad``
    above the axes (no tick labels are above them), instead of Matplotlib's
    default, which measures the axis below the title at every draw."""
    with rc_context({"axes.titley": 1.0}):
        return fig.subplots(rows, cols)


def colorbar_beside(fig, ax, mappable, label: str):
    """A colorbar of ``mappable`` in an axes of its own beside ``ax`` (placed again
    by :func:`place_panels`: its ticks, as many as its height holds, are measured
    at about their final height); returns it."""
    p = ax.get_position()
    cax = fig.add_axes((p.x1 + CBAR_GAP_IN / fig.get_figwidth(), p.y0,
                        CBAR_WIDTH_IN / fig.get_figwidth(), p.height))
    return fig.colorbar(mappable, cax=cax, label=label)


def suptitle(fig, text: str) -> None:
    """The figure's title, its top ``PAD_IN`` below the figure's top edge."""
    fig.suptitle(text, y=1.0 - PAD_IN / fig.get_figheight(), va="top")


def _colorbars(axes) -> dict:
    """Each panel's colorbar axes (the colorbar of its image, if it has one)."""
    return {a: im.colorbar.ax for a in axes for im in a.images if im.colorbar is not None}


def place_panels(fig, axes) -> None:
    """Place ``axes`` (the subplots of one grid, ``fig.subplots``) and their colorbars.

    Every panel gets the same room left of it for the widest y tick label and
    the axis label (:func:`scenarios.io.plots.left_margin`); a column with a
    colorbar gets room right of it for the colorbar, its widest tick label and
    its label (the same measure), one without a pad; a title wider than its
    panel (centred on it) gets half its excess on either side
    (:func:`column_widths`).  Above each row the title (``TOP_IN``), below it the
    x tick labels and label (``BOTTOM_IN``), above all the line of the figure's
    title, if it has one (:func:`suptitle`).  The ticks depend on the panels'
    sizes, so the margins are measured again on the placed panels, and the
    panels placed again while a margin grew (at most three times; in practice
    once)."""
    w, h = fig.get_size_inches()
    rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    cells = [(a.get_subplotspec().rowspan.start, a.get_subplotspec().colspan.start)
             for a in axes]
    columns = [[i for i, (_, c) in enumerate(cells) if c == col] for col in range(cols)]
    bars = _colorbars(axes)
    title = 1.2 * font_points("figure.titlesize") / 72
    top = (PAD_IN + title if fig.get_suptitle() else 0.0) + TOP_IN
    height = (h - top - BOTTOM_IN - (rows - 1) * (TOP_IN + BOTTOM_IN)) / rows
    size = font_points("axes.titlesize")
    titles = [max(text_width([axes[i].get_title()], size) for i in column)
              for column in columns]
    left = bar_room = edge = 0.0
    for _ in range(3):
        need_left = left_margin(axes)
        need_bar = (CBAR_GAP_IN + CBAR_WIDTH_IN + left_margin(list(bars.values()))
                    if bars else 0.0)
        need_edge = _half_last_xtick(axes) + PAD_IN
        if need_left <= left and need_bar <= bar_room and need_edge <= edge:
            break
        left, bar_room = max(left, need_left), max(bar_room, need_bar)
        edge = max(edge, need_edge)
        # right of a panel: its colorbar, or half its last x tick label (centred on
        # the panel's edge) and a pad
        base = [max(bar_room, edge) if any(axes[i] in bars for i in column) else edge
                for column in columns]
        width, lefts, rights = column_widths(w, left, base, titles)
        for a, (r, c) in zip(axes, cells):
            x0 = sum(lefts[:c + 1]) + sum(rights[:c]) + c * width
            y0 = h - top - (r + 1) * height - r * (TOP_IN + BOTTOM_IN)
            a.set_position((x0 / w, y0 / h, width / w, height / h))
            a.apply_aspect()          # the image's equal aspect: its box inside the cell
            if a in bars:
                p = a.get_position()
                bars[a].set_position((p.x1 + CBAR_GAP_IN / w, p.y0, CBAR_WIDTH_IN / w,
                                      p.height))
            fit_xticks(a, w)


def _half_last_xtick(axes) -> float:
    """Half the width [in] of the widest x tick label of the panels: how far a
    label centred on a panel's right edge reaches beyond it."""
    size = font_points("xtick.labelsize")
    labels = [t for a in axes
              for t in a.xaxis.get_major_formatter().format_ticks(a.xaxis.get_majorticklocs())]
    return 0.5 * text_width(labels, size) if labels else 0.0


def column_widths(fig_width: float, left: float, right: list, titles: list):
    """The panels' width and each column's room left and right of it [in] in a
    figure ``fig_width`` wide: at least ``left`` and ``right[c]``, and for a
    column whose title (``titles[c]`` wide) is wider than the panel, half the
    excess and a pad either side.  The panels' width w = (W - sum of the rooms)
    / columns and the excess (t - w) / 2 depend on each other: a fixed point,
    found by iteration, which contracts while the excess sets at most one room
    of each column (the y tick labels' room, left, is wider than a title's
    excess; a room the excess sets changes by half the width's change)."""
    cols = len(right)
    width = fig_width / cols - left - max(right)
    for _ in range(60):
        excess = [0.5 * (t - width) + PAD_IN for t in titles]
        lefts = [max(left, e) for e in excess]
        rights = [max(r, e) for r, e in zip(right, excess)]
        new = (fig_width - sum(lefts) - sum(rights)) / cols
        if abs(new - width) < 1e-9:
            break
        width = new
    return width, lefts, rights


def fit_xticks(ax, fig_width: float) -> None:
    """Fewer x ticks on a narrow panel, so that their labels (6-digit eastings)
    do not run into each other: the default ticks where their labels, as wide
    as the widest of them, fit one em apart, else the most that do (the default
    locator's steps), else the one tick nearest the middle."""
    size = font_points("xtick.labelsize")
    width = ax.get_position().width * fig_width
    lo, hi = sorted(ax.get_xlim())
    ax.xaxis.set_major_locator(MaxNLocator(nbins="auto", steps=STEPS))
    ticks = ax.xaxis.get_majorticklocs()
    room = text_width(ax.xaxis.get_major_formatter().format_ticks(ticks), size) + size / 72

    def fits(ticks) -> bool:
        ticks = [t for t in ticks if lo <= t <= hi]
        return len(ticks) == 1 or (len(ticks) > 1 and
                                   (ticks[1] - ticks[0]) / (hi - lo) * width >= room)

    if fits(ticks):
        return
    for n in range(len(ticks), 0, -1):
        ticks = MaxNLocator(nbins=n, steps=STEPS).tick_values(lo, hi)
        if fits(ticks):
            ax.xaxis.set_major_locator(FixedLocator(ticks))
            return
    middle = 0.5 * (lo + hi)
    ticks = [t for t in MaxNLocator(nbins=4, steps=STEPS).tick_values(lo, hi) if lo <= t <= hi]
    ax.xaxis.set_major_locator(FixedLocator([min(ticks or [middle],
                                                 key=lambda t: abs(t - middle))]))
