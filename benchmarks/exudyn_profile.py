"""Where the tow test's integration time goes: Exudyn's own timers.

Run:  python benchmarks/exudyn_profile.py [--soil loam] [--pressure 7.5]
          [--wheels bodies,spin] [--solvers sparse,dense] [--truck man-451-test]

Runs the default tow test (the whole procedure, 5 ms step) once per wheel
formulation (docs/model.md sec. 7.0) and linear solver, each in its own Python
process, with Exudyn's CPU-time statistics switched on (``show.computationTime``,
``show.statistics``), and prints, per case, the integration's wall time and its
split as Exudyn measures it: ``Python`` (the terrain plugin's pre-step, vehicle.binding: everything done in
Python per step, the Exudyn calls it makes included) and Exudyn's own parts
(right-hand sides of the equations of motion ``ODE2RHS`` and of the constraints
``AERHS``, the constraints' reaction forces C_q^T lambda ``reactionForces``, the
Newton updates ``newtonIncrement``, ...), with the Newton iterations per step.

It shows what bounds the tow test's speed: the integration cannot be faster than
Exudyn's own share, which is the time with the pre-step at no cost.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

_RUN = r"""
import json, sys
from dataclasses import replace
import exudyn as exu
import terrain
import vehicle.model as vm
from scenarios.tow_test import TowTestSettings, run_tow_test
a = json.loads(sys.argv[1])
settings_of = vm.TruckModel.settings
def settings(self, max_time):
    ss = settings_of(self, max_time)
    ss.linearSolver.solverType = (exu.LinearSolverType.EigenSparse if a["solver"] == "sparse"
                                  else exu.LinearSolverType.EXUdense)
    if a.get("show"):
        ss.show.computationTime = True
        ss.show.statistics = True
        ss.timeIntegration.verboseMode = 1
    return ss
vm.TruckModel.settings = settings
st = TowTestSettings(soil=terrain.SOILS[a["soil"]], inflation=a["pressure"] * 1e5,
                     soil_name=a["soil"])
st = replace(st, integration=replace(st.integration, wheels=a["wheels"]))
if a["truck"] != "man-451-test":
    from vehicle.spec import load_truck
    st = replace(st, truck=load_truck(a["truck"]))
run_tow_test(st, progress=False)            # kernels loaded, caches warm
a["show"] = True
s = run_tow_test(st, progress=False).summary
print("RESULT " + json.dumps({"wall": s["wall_time_s"], "T": s["traction_N"]}))
"""

#: Exudyn's timers printed, in the order of the table
TIMERS = ("Python", "ODE2RHS", "reactionForces", "AERHS", "newtonIncrement",
          "integrationFormula", "factorization")


def profile(wheels: str, solver: str, soil: str, pressure: float,
            truck: str = "man-451-test") -> dict:
    """One case in its own process: wall [s], T [N], the timers' shares [%] and the
    Newton iterations per step."""
    env = dict(os.environ, PYTHONPATH=str(HERE))
    out = subprocess.run([sys.executable, "-c", _RUN, json.dumps(
        {"wheels": wheels, "solver": solver, "soil": soil, "pressure": pressure,
         "truck": truck})],
        cwd=HERE, env=env, capture_output=True, text=True, check=True).stdout
    result = json.loads(out.split("RESULT ", 1)[1].splitlines()[0])
    # the statistics of the last run (the one with the timers on)
    stats = out[out.rfind("CPU-time statistics"):]
    for name in TIMERS:
        m = re.search(rf"^\s*{name}\s*=\s*([0-9.eE+-]+)%", stats, re.M)
        result[name] = float(m.group(1)) if m else float("nan")
    steps = re.search(r"total number of steps:\s*(\d+)", stats)
    its = re.search(r"total number of Newton iterations:\s*(\d+)", stats)
    result["iterations_per_step"] = int(its.group(1)) / int(steps.group(1))
    return result


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--soil", default="loam")
    parser.add_argument("--pressure", type=float, default=7.5, help="inflation [bar]")
    parser.add_argument("--wheels", default="bodies,spin")
    parser.add_argument("--solvers", default="sparse,dense")
    parser.add_argument("--truck", default="man-451-test", help="a built-in truck")
    args = parser.parse_args(argv)
    print(f"tow test {args.truck} {args.soil} {args.pressure:g} bar, 5 ms step: integration "
          f"wall and "
          f"Exudyn's CPU-time split [%]")
    print(f"{'wheels':>7} {'solver':>7} {'wall [s]':>9} {'Exudyn [s]':>10} "
          + " ".join(f"{n[:14]:>14}" for n in TIMERS) + "  Newton/step")
    for wheels in args.wheels.split(","):
        for solver in args.solvers.split(","):
            r = profile(wheels, solver, args.soil, args.pressure, args.truck)
            own = r["wall"] * (1.0 - r["Python"] / 100.0)
            print(f"{wheels:>7} {solver:>7} {r['wall']:9.3f} {own:10.3f} "
                  + " ".join(f"{r[n]:14.1f}" for n in TIMERS)
                  + f"  {r['iterations_per_step']:.2f}")


if __name__ == "__main__":
    main()
