"""CPU time of the tow test's two figures (time_history.png, traction_slip.png), this
checkout beside previous ones, and the PNG encoders' time and size.

Run:  python benchmarks/figures.py [--previous DIR ...] [--repeat 5] [--pairs 5]
          [--log FILE.npz]

The default tow test (loam, 7.5 bar) runs once in this checkout (or ``--log``: its
columns saved by an earlier call, which writes them to ``figures_log.npz`` in the
temporary folder and prints the path).  Then each checkout in turn (A B A B ...,
``--repeat`` rounds, each in a fresh Python process) draws both figures of that log
``--pairs`` times after one pair that warms its caches; printed: the median CPU time
[ms] of each figure and of the pair per round, the median over the rounds, the
ratio of each previous checkout to this one, and the PNG sizes [kB].  ``--encoders``
prints the time and size of one drawn time history encoded by Pillow (levels 6 and
1) and by scenarios.io.png.  Timings of a shared machine scatter; compare the
columns of one run.
"""
from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from in_checkout import script_json

HERE = Path(__file__).resolve().parents[1]
TITLE = "MAN 451 on loam, 7.5 bar: T = 30.0 kN, U = 40.0 kN"


def save_log(path: Path) -> None:
    """Run the default tow test; save its log columns and steady T(s) to ``path``."""
    import terrain
    from scenarios.tow_test import TowTestSettings, run_tow_test
    run = run_tow_test(TowTestSettings(soil=terrain.SOILS["loam"], inflation=7.5e5,
                                       soil_name="loam"), progress=False)
    t_b = run.summary["brake_start_time_s"]
    np.savez(path, **{f"log_{k}": np.asarray(v) for k, v in run.log.items()},
             steady_slip=run.steady_slip, steady_traction=run.steady_traction,
             brake_start=np.inf if t_b is None else t_b)


def load_log(path: Path):
    with np.load(path) as data:
        log = {k[4:]: data[k] for k in data.files if k.startswith("log_")}
        return log, data["steady_slip"], data["steady_traction"], float(data["brake_start"])


def draw(path: Path, pairs: int) -> dict:
    """CPU time [s] of each figure, ``pairs`` times after a warm-up pair; PNG sizes."""
    from scenarios.io import plots
    log, slip_s, traction_s, t_b = load_log(path)
    braking = log["time"] >= t_b
    out = Path(tempfile.mkdtemp())
    figures = {
        "time_history": lambda: plots.time_history(log, out / "th.png", TITLE),
        "traction_slip": lambda: plots.traction_slip(
            log["slip_front"][braking], log["rope_force"][braking], slip_s, traction_s,
            out / "ts.png", TITLE)}
    for f in figures.values():
        f()
    times = {k: [] for k in figures}
    for _ in range(pairs):
        for k, f in figures.items():
            t0 = time.process_time()
            f()
            times[k].append(time.process_time() - t0)
    return {"times": times, "kB": [os.path.getsize(out / n) / 1e3 for n in ("th.png", "ts.png")]}


def encoders(path: Path) -> None:
    """Time [ms] and size [kB] of one drawn time history in each encoder."""
    from PIL import Image
    from scenarios.io import plots, png
    log = load_log(path)[0]
    fig = plots.time_history(log, Path(tempfile.mkdtemp()) / "th.png", TITLE)
    rgba = np.asarray(fig.canvas.buffer_rgba())
    coders = {"Pillow, zlib level 6": lambda: _pillow(Image, rgba, 6),
              "Pillow, zlib level 1": lambda: _pillow(Image, rgba, 1),
              f"scenarios.io.png, level {png.COMPRESS_LEVEL}":
                  lambda: png.png_bytes(rgba, plots.DPI)}
    for name, coder in coders.items():
        cpu = []
        for _ in range(5):
            t0 = time.process_time()
            data = coder()
            cpu.append(time.process_time() - t0)
        print(f"{name:26s} {1e3 * statistics.median(cpu):7.1f} ms {len(data) / 1e3:7.1f} kB")


def _pillow(Image, rgba, level: int) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(rgba).save(buffer, format="png", compress_level=level)
    return buffer.getvalue()


def in_checkout(checkout: Path, log: Path, pairs: int) -> dict:
    """:func:`draw` in a fresh process importing ``checkout``'s code."""
    return script_json(Path(__file__).resolve(), checkout, "--draw", log, "--pairs", pairs)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--previous", action="append", default=[], type=Path)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--log", type=Path)
    ap.add_argument("--encoders", action="store_true")
    ap.add_argument("--draw", type=Path, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.draw:
        print(json.dumps(draw(a.draw, a.pairs)))
        return
    log = a.log
    if log is None:
        log = Path(tempfile.mkdtemp()) / "figures_log.npz"
        save_log(log)
        print(f"log: {log}")
    if a.encoders:
        encoders(log)
    checkouts = [HERE, *(p.resolve() for p in a.previous)]
    pair = {c: [] for c in checkouts}
    for r in range(a.repeat):
        for c in checkouts:
            res = in_checkout(c, log, a.pairs)
            t = res["times"]
            pairs = [x + y for x, y in zip(t["time_history"], t["traction_slip"])]
            pair[c].append(statistics.median(pairs))
            print(f"round {r + 1} {str(c):40s} time history "
                  f"{1e3 * statistics.median(t['time_history']):6.0f} ms, traction-slip "
                  f"{1e3 * statistics.median(t['traction_slip']):5.0f} ms, pair "
                  f"{1e3 * pair[c][-1]:6.0f} ms; PNG {res['kB'][0]:.0f} + {res['kB'][1]:.0f} kB",
                  flush=True)
    here = statistics.median(pair[HERE])
    for c in checkouts:
        m = statistics.median(pair[c])
        print(f"median pair {str(c):40s} {1e3 * m:6.0f} ms  ({m / here:.2f} x this checkout)")


if __name__ == "__main__":
    main()
