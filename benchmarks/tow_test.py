"""Wall time and real-time factor of the default tow test (loam, 7.5 bar).

Run:  python benchmarks/tow_test.py [--repeat 3] [--steps 5,2] [--soil loam]
                                    [--pressure 7.5]

Runs the whole test procedure of ``softsoil tow-test`` (drive-off, drive in
the ruts, braking to standstill, hold) for every time step h given (default
5 ms, the recommended step, and 2 ms for comparison), ``--repeat`` times each,
and prints the median of: model time [s] (the run ends at the standstill +
hold, so it is the same for every repeat), wall time of the time integration
[s], wall time of the whole call including the steady-state reference and
the model build [s], and the real-time factor RTF = model time / integration
wall time.  The end-of-test traction T and its ratio to the steady state at
full slip are printed too, to show what the step costs in accuracy.
"""
from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import terrain
from scenarios.tow_test import TowTestSettings, run_tow_test
from vehicle.model import Integration


def one_run(soil: str, pressure_bar: float, step: float):
    """(summary, total wall time [s]) of one tow test."""
    settings = TowTestSettings(soil=terrain.SOILS[soil], inflation=pressure_bar * 1e5,
                               soil_name=soil,
                               integration=replace(Integration(), step=step,
                                                   log_every=max(1, int(round(0.02 / step)))))
    t0 = time.perf_counter()
    summary = run_tow_test(settings, progress=False).summary
    return summary, time.perf_counter() - t0


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per step (median)")
    parser.add_argument("--steps", default="5,2", help="time steps [ms], comma separated")
    parser.add_argument("--soil", default="loam")
    parser.add_argument("--pressure", type=float, default=7.5, help="inflation [bar]")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        raise SystemExit(f"--repeat = {args.repeat} must be >= 1")
    print(f"tow test {args.soil} {args.pressure:g} bar, median of {args.repeat} runs")
    print(f"{'h [ms]':>7} {'model [s]':>10} {'solver wall [s]':>16} {'total wall [s]':>15} "
          f"{'RTF':>6} {'T [N]':>8} {'T/T_ss':>7} {'stopped':>8}")
    for h in (float(s) * 1e-3 for s in args.steps.split(",")):
        runs = [one_run(args.soil, args.pressure, h) for _ in range(args.repeat)]
        model = statistics.median(r[0]["model_time_s"] for r in runs)
        wall = statistics.median(r[0]["wall_time_s"] for r in runs)
        total = statistics.median(r[1] for r in runs)
        rtf = statistics.median(r[0]["model_time_s"] / r[0]["wall_time_s"] for r in runs)
        s = runs[-1][0]
        print(f"{h * 1e3:7.2f} {model:10.2f} {wall:16.3f} {total:15.3f} {rtf:6.1f} "
              f"{s['traction_N']:8.0f} {s['traction_vs_steady_state']:7.3f} "
              f"{str(s['stopped']):>8}")


if __name__ == "__main__":
    main()
