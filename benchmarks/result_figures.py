"""CPU time of the result figures of the studies (Monte Carlo ``spread.png``, pressure
study ``study_loam.png``, ``sensitivity.png``, fit-soil ``plates.png``), this checkout
beside previous ones.

Run:  python benchmarks/result_figures.py [--previous DIR ...] [--repeat 3] [--draws 4]

Each checkout in turn (A B A B ..., ``--repeat`` rounds, each in a fresh Python process
importing that checkout's code) draws each figure once to warm its caches, then
``--draws`` times; printed: the median CPU time [s] per figure of each round, the median
over the rounds and the ratio of each previous checkout to this one.  The inputs are made
here (fixed numbers in the shape of each command's results), so every checkout draws the
same figure.  Timings of a shared machine scatter; compare the columns of one run.
"""
from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from in_checkout import script_json

HERE = Path(__file__).resolve().parents[1]
FORCES = ("circumferential_force_N", "rolling_resistance_N", "traction_N")
PRESSURES = (7.5, 2.5, 1.5)


def mc_summary() -> dict:
    """percentiles.json's ``per_pressure`` in the shape of softsoil monte-carlo."""
    from scenarios.monte_carlo import STATISTICS
    per = []
    for p in PRESSURES:
        entry = {"pressure_bar": p}
        for i, q in enumerate(FORCES):
            base = 2e4 + 5e3 * i + 1e3 * p
            entry[q] = {k: base * (1 + 0.05 * j) for j, k in enumerate(STATISTICS)}
            entry[q]["deterministic"] = 1.1 * base
        per.append(entry)
    return {"per_pressure": per}


def study_rows() -> list:
    """study.csv's rows for loam in the shape of softsoil pressure-study."""
    from scenarios import pressure_study as study
    rows = []
    for method in study.METHODS:
        for p in PRESSURES:
            R, T = 8e3 - 500 * p, 1.2e4 + 800 * (7.5 - p)
            rows.append({"soil": "loam", "inflation_bar": p, "method": method,
                         "rolling_resistance_N": R, "traction_N": T,
                         "circumferential_force_N": R + T})
    return study.add_percentages(rows, PRESSURES[0])


def sensitivity_rows() -> list:
    """sensitivity.csv's rows: 4 outputs x 8 parameters."""
    rng = np.random.default_rng(1)
    return [{"output": f"loam_R_change_{p}bar_pct", "parameter": f"loam.x{j}",
             "S1": float(rng.uniform(0, 0.5)), "ST": float(rng.uniform(0, 0.8)),
             "S1_conf": 0.05, "ST_conf": 0.08}
            for p in ("2.5", "1.5", "3.5", "4.5") for j in range(8)]


def draw(draws: int) -> dict:
    """CPU time [s] of each figure, ``draws`` times after a warm-up draw."""
    from scenarios import monte_carlo, pressure_study, sensitivity
    out = Path(tempfile.mkdtemp())
    summary, rows, indices = mc_summary(), study_rows(), sensitivity_rows()
    figures = {
        "spread.png": lambda: monte_carlo.spread_figure(summary, out / "m.png", "title"),
        "study_loam.png": lambda: pressure_study.study_figure(rows, "loam", out / "s.png"),
        "sensitivity.png": lambda: sensitivity.sensitivity_figure(indices, out / "i.png")}
    times = {}
    for name, f in figures.items():
        f()
        cpu = []
        for _ in range(draws):
            t0 = time.process_time()
            f()
            cpu.append(time.process_time() - t0)
        times[name] = statistics.median(cpu)
    return times


def in_checkout(checkout: Path, draws: int) -> dict:
    """:func:`draw` in a fresh process importing ``checkout``'s code."""
    return script_json(Path(__file__).resolve(), checkout, "--draw", "--draws", draws)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--previous", action="append", default=[], type=Path)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--draws", type=int, default=4)
    ap.add_argument("--draw", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.draw:
        print(json.dumps(draw(a.draws)))
        return
    checkouts = [HERE, *a.previous]
    rounds = {c: [] for c in checkouts}
    for r in range(a.repeat):
        for c in checkouts:
            rounds[c].append(in_checkout(c, a.draws))
            print(f"round {r + 1} {c}: " + ", ".join(f"{k} {v:.3f} s"
                                                     for k, v in rounds[c][-1].items()))
    names = list(rounds[HERE][0])
    print(f"{'median CPU [s]':16s}" + "".join(f"{n:>17s}" for n in names))
    med = {c: {n: statistics.median(x[n] for x in rounds[c]) for n in names} for c in checkouts}
    for c in checkouts:
        ratio = "" if c == HERE else "   (" + ", ".join(
            f"{med[c][n] / med[HERE][n]:.2f}x" for n in names) + " of this checkout's)"
        print(f"{c.name or str(c):16s}" + "".join(f"{med[c][n]:17.3f}" for n in names) + ratio)


if __name__ == "__main__":
    main()
