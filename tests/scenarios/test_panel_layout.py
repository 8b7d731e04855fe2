"""scenarios.io.panel_layout: map panels placed by fixed margins (the mobility map's
figure; its whole figure is checked in test_mobility_map.py)."""
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from scenarios.io import panel_layout

#: a tall narrow raster on UTM coordinates: 20 x 200 cells of 10 m
NARROW = (500000.0, 500200.0, 5398000.0, 5400000.0)


def drawn_labels(axis):
    """The tick labels ``axis`` draws (ticks inside the view, with text)."""
    lo, hi = sorted(axis.get_view_interval())
    return [label for loc, label in zip(axis.get_majorticklocs(), axis.get_majorticklabels())
            if lo <= loc <= hi and label.get_text()]


def test_a_narrow_panel_keeps_its_aspect_its_colorbar_and_readable_eastings():
    """200 x 20 cells in a 20 x 9 in figure of 2 x 4 panels: the panel is ten times
    as high as wide (equal aspect, narrower than its cell), its colorbar stands
    beside it, and its x tick labels (6-digit eastings, about 0.5 in wide) do not
    run into each other (Matplotlib's default ticks on the 0.35 in wide panel do)."""
    fig = Figure(figsize=(20, 9), dpi=90)
    axes = panel_layout.panels(fig, 2, 4)
    for a in axes.flat:
        a.imshow(np.arange(4000.0).reshape(200, 20), extent=NARROW)
        a.ticklabel_format(useOffset=False, style="plain")
    panel_layout.colorbar_beside(fig, axes[0, 0], axes[0, 0].images[0], "a label")
    panel_layout.place_panels(fig, list(axes.flat))
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    for a in axes.flat:
        box = a.get_window_extent()
        assert abs(box.height / box.width - 10.0) < 0.05        # 2000 m over 200 m
        labels = [t.get_window_extent() for t in drawn_labels(a.xaxis)]
        assert labels
        for left, right in zip(labels, labels[1:]):
            assert left.x1 < right.x0
    panel, bar = axes[0, 0].get_window_extent(), fig.axes[-1].get_window_extent()
    assert panel.x1 < bar.x0 < panel.x1 + 20 and abs(bar.height - panel.height) < 1
