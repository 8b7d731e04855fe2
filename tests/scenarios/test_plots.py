"""The traction-slip figure says what it shows: the jump of the steady T(s) at s = 1
(the rear wheels stop rolling) and why braking points lie above the steady curve.
What is drawn is read back from the figure's artists (line data in kN)."""
import numpy as np
import pytest

import terrain
from scenarios.io import plots
from scenarios import tow_test
from vehicle.spec import MAN_451
from vehicle.steady_state import solve_vehicle


@pytest.fixture(scope="module")
def steady():
    return tow_test.steady_reference(tow_test.TowTestSettings(soil=terrain.SOILS["loam"],
                                                              inflation=7.5e5))


def line_with(ax, marker):
    lines = [line for line in ax.lines if line.get_marker() == marker]
    assert len(lines) == 1, marker
    return np.asarray(lines[0].get_xdata()), np.asarray(lines[0].get_ydata())


def test_the_steady_jump_at_full_slip_is_marked_with_its_numbers(tmp_path, steady):
    slip, rope = np.array([0.5, 0.9]), np.array([9e3, 11e3])
    drawn = plots.traction_slip(slip, rope, steady.slip, steady.traction, tmp_path / "ts.png",
                                "loam")
    # the steady curve's last rolling point (s = 0.99 on its grid) and its point at s = 1
    assert steady.slip[-2] == pytest.approx(0.99) and steady.slip[-1] == 1.0
    below = float(solve_vehicle(MAN_451, terrain.SOILS["loam"], 7.5e5, 0.99).traction) / 1e3
    full = float(solve_vehicle(MAN_451, terrain.SOILS["loam"], 7.5e5, 1.0).traction) / 1e3
    assert full > below                      # at s = 1 the rear wheels' R drops out
    jump, braking = drawn["notes"]
    assert "rear wheels stop rolling" in jump and f"({below:.1f} → {full:.1f} kN)" in jump
    assert "decelerates" in braking and drawn["points"] == 2
    ax = drawn["figure"].axes[0]
    # the jump: a dotted vertical at s = 1 from the rolling curve's end to the s = 1 point
    (segment,), = [c.get_segments() for c in ax.collections]
    assert segment[:, 0] == pytest.approx([1.0, 1.0])
    assert segment[:, 1] == pytest.approx([below, full], rel=1e-9)
    x, y = line_with(ax, "s")                # the standing truck's point
    assert x == pytest.approx([1.0]) and y == pytest.approx([full], rel=1e-9)
    curve = next(line for line in ax.lines if line.get_marker() in ("None", None, ""))
    assert np.max(curve.get_xdata()) < 1.0 and curve.get_ydata()[-1] == pytest.approx(below)
    x, y = line_with(ax, ".")                # the run's braking points, in kN
    assert x == pytest.approx(slip) and y == pytest.approx(rope / 1e3)
    assert (tmp_path / "ts.png").stat().st_size > 10_000


def test_a_replay_figure_shows_the_whole_record_without_the_braking_note(tmp_path, steady):
    slip = np.linspace(0.1, 1.0, 50)
    measured = 0.9e4 * slip
    drawn = plots.traction_slip(slip, 1e4 * slip, steady.slip, steady.traction,
                                tmp_path / "ts.png", "replay", measured=(slip, measured),
                                braking=False)
    assert drawn["points"] == 50 and not any("decelerates" in n for n in drawn["notes"])
    ax = drawn["figure"].axes[0]
    x, y = line_with(ax, ".")                # the model's points
    assert x == pytest.approx(slip) and y == pytest.approx(10.0 * slip)
    x, y = line_with(ax, "x")                # the record's points, all 50 of them
    assert x == pytest.approx(slip) and y == pytest.approx(measured / 1e3)
    assert not [t for t in ax.texts if "decelerates" in t.get_text()]


def test_envelope_keeps_every_peak_and_at_most_four_samples_per_column():
    """The time history reduced to its pixel columns: a one-sample spike, the global
    minimum and both ends survive exactly; a short series comes back unchanged."""
    t = np.linspace(0.0, 10.0, 100_001)
    y = np.sin(t)
    y[31_415] = 7.0                   # a one-sample spike
    y[77_777] = -3.0
    tr, yr = plots.envelope(t, y, 500)
    assert tr.size <= 4 * 500
    assert np.all(np.diff(tr) > 0)
    assert yr.max() == 7.0 and tr[np.argmax(yr)] == t[31_415]
    assert yr.min() == -3.0 and tr[np.argmin(yr)] == t[77_777]
    assert (tr[0], tr[-1]) == (t[0], t[-1])
    short_t, short_y = plots.envelope(t[:1000], y[:1000], 500)
    assert np.array_equal(short_t, t[:1000]) and np.array_equal(short_y, y[:1000])


def _drawn_ticklabels(axis):
    """The tick labels ``axis`` draws: those of its ticks inside the view, with text."""
    lo, hi = sorted(axis.get_view_interval())
    return [tl for loc, tl in zip(axis.get_majorticklocs(), axis.get_majorticklabels())
            if lo <= loc <= hi and tl.get_text()]


def _inside(fig, artist):
    """The artist's drawn extent lies within the figure (pixels, after a draw)."""
    box = artist.get_window_extent()
    w, h = fig.canvas.get_width_height()
    return box.x0 >= 0.0 and box.y0 >= 0.0 and box.x1 <= w and box.y1 <= h


@pytest.mark.parametrize("replay", [False, True])
def test_the_fixed_layout_keeps_every_label_legend_and_strip_inside_the_figure(tmp_path,
                                                                                replay):
    """plots.fixed_layout places the axes by fixed margins and the legends' measured
    width instead of Matplotlib's tight layout: every tick label, axis label, title and
    legend (the tow test's, and the replay's with its longest label and the measured
    columns) is drawn inside the figure, the legends right of their axes; the soil
    strip of a varying terrain and its x label too."""
    t = np.linspace(0.0, 20.0, 200)
    log = {k: 1e4 * np.sin(t) for k in ("speed", "slip_front", "slip_RL", "rope_force",
                                        "circumferential_force_front", "rolling_resistance",
                                        "brake_force", "drive_torque", "rut_depth_front",
                                        "rut_depth_rear", "omega_FL", "omega_RL",
                                        "effective_radius_FL", "effective_radius_RL")}
    log.update(time=t, k_FL=1e6 * (1.5 + np.sin(t)), k_FR=1e6 * (1.5 + np.cos(t)))
    measured = {"time": t, "rope_force": 1e4 * np.cos(t), "rut_depth_rear": np.cos(t)}
    fig = plots.time_history(log, tmp_path / "th.png", "a title",
                             measured if replay else None, brake=not replay)
    fig.canvas.draw()
    labels = [tx.get_text() for a in fig.axes[:5] for tx in a.get_legend().get_texts()]
    assert ("model: hitch force imposing the record's speed" in labels) == replay
    (strip,) = fig.axes[4].child_axes
    assert _inside(fig, strip) and _inside(fig, strip.xaxis.label)
    for a in fig.axes[:5]:
        legend = a.get_legend()
        assert _inside(fig, legend)
        assert legend.get_window_extent().x0 >= a.get_window_extent().x1
        assert _inside(fig, a.yaxis.label)
        assert all(_inside(fig, tl) for tl in _drawn_ticklabels(a.yaxis))
    assert _inside(fig, fig.axes[0].title)
    drawn = plots.traction_slip(t / 20.0, 1e4 * t, t / 20.0, 1e4 * t, tmp_path / "ts.png",
                                "a title")["figure"]
    drawn.canvas.draw()
    ax = drawn.axes[0]
    assert _inside(drawn, ax.title) and _inside(drawn, ax.xaxis.label)
    assert _inside(drawn, ax.yaxis.label) and _inside(drawn, ax.get_legend())
    assert all(_inside(drawn, tl) for tl in _drawn_ticklabels(ax.yaxis)
               + _drawn_ticklabels(ax.xaxis))
