"""A grid of map panels placed by fixed margins: each panel an image on its
coordinates (equal aspect, so it may be narrower or lower than its cell), with
its colorbar, if it has one, in an axes of its own beside it.

The margins come from the fonts' metrics of the texts that fill them (the widest
tick label, measured, not drawn, as :func:`scenarios.io.plots.left_margin` does
for the time histories): no layout engine runs and the figure is drawn once, by
``savefig``.  Matplotlib's constrained layout, which this replaces for the
mobility map, measures every tick label and draws the figure twice: about 4 s of
a small map's 4.2 s.
"""
from __future__ import annotations

from matplotlib import rc_context, rcParams
from matplotlib.font_manager import FontProperties
from matplotlib.ticker import FixedLocator, MaxNLocator

from scenarios.io.plots import BOTTOM_IN, PAD_IN, TOP_IN, left_margin, text_width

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
    """A colorbar of ``mappable`` in an axes of its own, placed beside ``ax`` by
    :func:`place_panels`; returns it."""
    return fig.colorbar(mappable, cax=fig.add_axes((0.0, 0.0, 0.01, 0.01)), label=label)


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
    panel (centred on it) gets the half of its excess on either side.  Above
    each row the title (``TOP_IN``), below it the x tick labels and label
    (``BOTTOM_IN``), above all the line of the figure's title, if it has one
    (:func:`suptitle`).  The ticks depend on the panels' sizes, so the margins
    are measured again on the placed panels, and the panels placed again while
    a margin grew (at most four times; in practice twice)."""
    w, h = fig.get_size_inches()
    rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    cells = [(a.get_subplotspec().rowspan.start, a.get_subplotspec().colspan.start)
             for a in axes]
    columns = [[i for i, (_, c) in enumerate(cells) if c == col] for col in range(cols)]
    bars = _colorbars(axes)
    title = 1.2 * FontProperties(size=rcParams["figure.titlesize"]).get_size_in_points() / 72
    top = (PAD_IN + title if fig.get_suptitle() else 0.0) + TOP_IN
    height = (h - top - BOTTOM_IN - (rows - 1) * (TOP_IN + BOTTOM_IN)) / rows
    size = FontProperties(size=rcParams["axes.titlesize"]).get_size_in_points()
    titles = [text_width([a.get_title()], size) for a in axes]
    left, rights, width = 0.0, [0.0] * cols, w / cols
    for _ in range(4):
        bar_room = (CBAR_GAP_IN + CBAR_WIDTH_IN + left_margin(list(bars.values()))
                    if bars else 0.0)
        excess = [max(0.5 * (titles[i] - width) for i in column) + PAD_IN for column in columns]
        need_left = max(left_margin(axes), *excess)
        need_rights = [max(e, bar_room if any(axes[i] in bars for i in column) else PAD_IN)
                       for e, column in zip(excess, columns)]
        if need_left <= left and all(n <= r for n, r in zip(need_rights, rights)):
            break
        left = max(left, need_left)
        rights = [max(r, n) for r, n in zip(rights, need_rights)]
        width = (w - cols * left - sum(rights)) / cols
        for a, (r, c) in zip(axes, cells):
            x0 = c * (left + width) + sum(rights[:c]) + left
            y0 = h - top - (r + 1) * height - r * (TOP_IN + BOTTOM_IN)
            a.set_position((x0 / w, y0 / h, width / w, height / h))
            a.apply_aspect()          # the image's equal aspect: its box inside the cell
            if a in bars:
                p = a.get_position()
                bars[a].set_position((p.x1 + CBAR_GAP_IN / w, p.y0, CBAR_WIDTH_IN / w,
                                      p.height))
            fit_xticks(a, w)


def fit_xticks(ax, fig_width: float) -> None:
    """Fewer x ticks on a narrow panel, so that their labels (6-digit eastings)
    do not run into each other: the default ticks where their labels, as wide
    as the widest of them, fit one em apart, else the most that do (the default
    locator's steps), else the one tick nearest the middle."""
    size = FontProperties(size=rcParams["xtick.labelsize"]).get_size_in_points()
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
