"""The PNG writer (scenarios.io.png) and the figures' save (scenarios.io.plots.save):
the file read back by Pillow holds the very pixels and the resolution given, and a
figure saved through the kept renderer has the pixels Matplotlib's own savefig
gives it, also right after another figure of its size."""
import io
import threading

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from scenarios.io import plots, png


def read_back(data: bytes):
    with Image.open(io.BytesIO(data)) as im:
        im.load()            # decompresses and checks every chunk's CRC
        return im.mode, np.asarray(im), im.info


def test_opaque_pixels_come_back_as_rgb_with_the_resolution():
    rng = np.random.default_rng(1)
    rgba = rng.integers(0, 256, (37, 53, 4), dtype=np.uint8)
    rgba[..., 3] = 255
    mode, pixels, info = read_back(png.png_bytes(rgba, 110.0, "a test"))
    assert mode == "RGB" and np.array_equal(pixels, rgba[..., :3])
    # pHYs holds whole pixels per metre: round(110 / 0.0254) = 4331
    assert info["dpi"][0] == pytest.approx(4331 * 0.0254) == pytest.approx(110.0, abs=0.01)
    assert info["Software"] == "a test"


def test_translucent_pixels_keep_their_alpha():
    rgba = np.zeros((4, 3, 4), dtype=np.uint8)
    rgba[1, 2] = (10, 20, 30, 128)
    mode, pixels, _ = read_back(png.png_bytes(rgba, 72.0))
    assert mode == "RGBA" and np.array_equal(pixels, rgba)


def test_an_rgb_array_is_refused_in_one_line():
    with pytest.raises(ValueError, match=r"rgba: uint8 array of shape \(4, 3, 3\)"):
        png.png_bytes(np.zeros((4, 3, 3), dtype=np.uint8), 72.0)


def figure(colour: str):
    fig = Figure(figsize=(3.0, 2.0))
    ax = fig.subplots()
    ax.plot([0.0, 1.0, 2.0], [1.0, 3.0, 2.0], color=colour, label=colour)
    ax.legend()
    ax.set_title(f"a {colour} line")
    return fig


def test_save_draws_the_pixels_of_matplotlibs_savefig(tmp_path):
    plots.save(figure("red"), tmp_path / "first.png")       # the kept renderer's last
    second = figure("blue")
    plots.save(second, tmp_path / "second.png")
    buffer = io.BytesIO()
    figure("blue").savefig(buffer, format="png", dpi=plots.DPI)
    with Image.open(tmp_path / "second.png") as mine, Image.open(buffer) as theirs:
        assert mine.size == theirs.size == (330, 220)
        assert np.array_equal(np.asarray(mine.convert("RGB")),
                              np.asarray(theirs.convert("RGB")))


def test_a_figure_saved_in_another_thread_is_the_same_file(tmp_path):
    """A thread draws into renderers of its own (plots.KeptRendererCanvas): the file
    it writes of a figure is the one the main thread wrote of it."""
    plots.save(figure("red"), tmp_path / "main.png")
    worker = threading.Thread(target=plots.save, args=(figure("red"), tmp_path / "thread.png"))
    worker.start()
    worker.join()
    assert (tmp_path / "thread.png").read_bytes() == (tmp_path / "main.png").read_bytes()
