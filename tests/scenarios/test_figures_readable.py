"""Figures a user can read (issue 15, item 7): the replay's time history draws no
brake force the record does not have, the two measured ruts in two styles and the
legends beside the axes; the replay's errors carry units; the animation is about
1000 px wide with exaggerated ruts and a time label."""

import numpy as np
import pytest
from PIL import Image

from scenarios import replay
from scenarios.io import animation, plots


def drawn_figure(monkeypatch, draw):
    """The Matplotlib figure ``draw()`` made (the drawing functions return it)."""
    return draw()


def test_replay_time_history(short_run, tmp_path, monkeypatch):
    log = short_run.log
    measured = {"time": log["time"], "rope_force": log["rope_force"],
                "rut_depth_front": log["rut_depth_front"],
                "rut_depth_rear": log["rut_depth_rear"]}
    fig = drawn_figure(monkeypatch, lambda: plots.time_history(
        log, tmp_path / "th.png", "replay", measured, brake=False))
    forces, ruts = fig.axes[2], fig.axes[4]
    assert "brake force" not in [ln.get_label() for ln in forces.get_lines()]
    styles = {ln.get_label(): ln.get_linestyle() for ln in ruts.get_lines()}
    assert styles["measured rut_depth_front"] != styles["measured rut_depth_rear"]
    fig.canvas.draw()
    for a in fig.axes[:5]:               # every legend stands right of its axes
        legend = a.get_legend()
        assert legend.get_window_extent().x0 >= a.get_window_extent().x1
    fig = drawn_figure(monkeypatch, lambda: plots.time_history(
        log, tmp_path / "th2.png", "tow test"))
    assert "brake force" in [ln.get_label() for ln in fig.axes[2].get_lines()]


def test_replay_errors_carry_units(short_run):
    log = short_run.log
    record = {"time": log["time"], "speed": log["speed"],
              "rope_force": log["rope_force"] + 100.0, "rut_depth_front": log["rut_depth_front"]}
    errors = replay.compare(record, log)
    assert errors["rope_force"]["unit"] == "N" and errors["rut_depth_front"]["unit"] == "m"
    assert errors["rope_force"]["rms"] == pytest.approx(100.0)


def test_the_animation_is_readable(short_run, tmp_path, monkeypatch):
    path = tmp_path / "a.gif"
    fig = drawn_figure(monkeypatch, lambda: animation.write_animation(
        short_run, path, "short", max_frames=3))
    with Image.open(path) as gif:
        assert gif.size[0] >= 1000 and gif.n_frames == 3      # it was 480 x 324 px
    side = fig.axes[0]
    assert f"{animation.RUT_SCALE:g} x deeper" in side.get_xlabel()
    assert animation.RUT_SCALE > 1
    last = short_run.log["time"][-1]
    assert any(t.get_text().startswith(f"t = {last:.1f} s") for t in side.texts)
    # a rut line is drawn RUT_SCALE times the depth of the profile at its points
    x, depth = short_run.ruts[short_run.settings.truck.wheel_names[0]]
    drawn = [ln for ln in side.get_lines() if ln.get_color() == "saddlebrown"][0]
    xs = np.asarray(drawn.get_xdata())
    assert xs.size > 0
    np.testing.assert_allclose(-np.asarray(drawn.get_ydata()),
                               animation.RUT_SCALE * np.interp(xs, x, depth), atol=1e-12)
