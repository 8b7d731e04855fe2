"""Replay of a measured tow test: impose the record's kinematics, compare the rest.

Record format (CSV, SI units, one header row; lines starting with ``#`` are
comments).  Every column header names its unit in brackets, so that a record
in other units is refused rather than misread:

=========================  =========  ========
column                     unit       required
=========================  =========  ========
``time``                   ``[s]``    yes, strictly increasing
``speed``                  ``[m/s]``  yes, truck forward speed
``omega_front``            ``[rad/s]`` yes, front wheel spin rate
``drive_torque``           ``[N m]``  no, front axle (drive shaft at the wheels)
``rope_force``             ``[N]``    no
``rut_depth_front``        ``[m]``    no, rut after the front wheels
``rut_depth_rear``         ``[m]``    no, rut after the rear wheels
=========================  =========  ========

The model follows ``speed`` and ``omega_front`` (vehicle.binding.Replay); the
drive torque it needs, the pull it delivers and the ruts it leaves are compared
with the record's columns of the same names where present: overlays in the
plots, RMS and peak errors in ``summary.json``.
"""
from __future__ import annotations

import csv
import re
import sys
import time
from pathlib import Path

import numpy as np

from scenarios import output
from vehicle.binding import Replay, SimulationDiverged

#: column -> (unit, required)
COLUMNS = {
    "time": ("s", True),
    "speed": ("m/s", True),
    "omega_front": ("rad/s", True),
    "drive_torque": ("N m", False),
    "rope_force": ("N", False),
    "rut_depth_front": ("m", False),
    "rut_depth_rear": ("m", False),
}
#: plausible ranges (SI) that catch a record in the wrong units
RANGES = {"speed": (-10.0, 30.0), "omega_front": (-60.0, 60.0), "drive_torque": (-1e6, 1e6),
          "rope_force": (-1e6, 1e6), "rut_depth_front": (0.0, 1.0), "rut_depth_rear": (0.0, 1.0)}
_HEADER = re.compile(r"^\s*([A-Za-z_]+)\s*\[([^\]]*)\]\s*$")
#: log.csv column the simulation offers for each comparable record column
SIMULATED = {"drive_torque": "drive_torque", "rope_force": "rope_force",
             "rut_depth_front": "rut_depth_front", "rut_depth_rear": "rut_depth_rear"}


def read_record(path) -> dict:
    """Read and check a record; returns column name -> float array (SI).

    Raises ValueError naming the file and the problem (missing file or column,
    missing or wrong unit, non-numeric or NaN cell, time not increasing)."""
    path = Path(path)
    try:
        lines = [ln for ln in path.read_text(encoding="utf-8").splitlines()
                 if ln.strip() and not ln.lstrip().startswith("#")]
    except FileNotFoundError:
        raise ValueError(f"replay record {str(path)!r} does not exist") from None
    except UnicodeDecodeError:
        raise ValueError(f"replay record {str(path)!r} is not a text (CSV) file") from None
    if len(lines) < 3:
        raise ValueError(f"replay record {path}: needs a header and at least 2 rows")
    rows = list(csv.reader(lines))
    names = []
    for head in rows[0]:
        m = _HEADER.match(head)
        if not m:
            raise ValueError(f"replay record {path}: column {head.strip()!r} has no unit; "
                             f"write it as 'name [unit]' in SI, e.g. 'speed [m/s]'")
        name, unit = m.group(1), " ".join(m.group(2).split())
        if name in names:
            raise ValueError(f"replay record {path}: column {name!r} appears twice")
        if name in COLUMNS and unit != COLUMNS[name][0]:
            raise ValueError(f"replay record {path}: column {name!r} is in [{unit}], "
                             f"must be SI [{COLUMNS[name][0]}]")
        names.append(name)
    missing = [n for n, (_, req) in COLUMNS.items() if req and n not in names]
    if missing:
        raise ValueError(f"replay record {path}: missing column(s) "
                         f"{', '.join(f'{n} [{COLUMNS[n][0]}]' for n in missing)}")
    data = {n: [] for n in names}
    for line_no, row in enumerate(rows[1:], start=2):
        if len(row) != len(names):
            raise ValueError(f"replay record {path}: data row {line_no} has {len(row)} cells, "
                             f"the header has {len(names)}")
        for n, cell in zip(names, row):
            data[n].append(output.csv_number(cell, f"replay record {path}: data row "
                                                   f"{line_no}, column {n!r}"))
    record = {n: np.asarray(v) for n, v in data.items() if n in COLUMNS}
    t = record["time"]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise ValueError(f"replay record {path}: time is not strictly increasing at data row "
                         f"{int(bad[0]) + 3} ({float(t[bad[0]])!r} s then "
                         f"{float(t[bad[0] + 1])!r} s)")
    for n, (lo, hi) in RANGES.items():
        if n in record and (np.min(record[n]) < lo or np.max(record[n]) > hi):
            v = float(record[n][np.argmax((record[n] < lo) | (record[n] > hi))])
            raise ValueError(f"replay record {path}: column {n!r} has {v!r} "
                             f"{COLUMNS[n][0]}, outside the plausible range [{lo:g}, {hi:g}]")
    return record


def compare(record: dict, log: dict) -> dict:
    """RMS and peak errors [SI] of simulated against recorded columns, on the record's
    times inside the simulated span."""
    t_sim = log["time"]
    t = record["time"] - record["time"][0]
    inside = (t >= t_sim[0]) & (t <= t_sim[-1])
    errors = {}
    for name, sim_name in SIMULATED.items():
        if name not in record:
            continue
        sim = np.interp(t[inside], t_sim, log[sim_name])
        diff = sim - record[name][inside]
        scale = float(np.max(np.abs(record[name][inside]))) or 1.0
        errors[name] = {"rms": float(np.sqrt(np.mean(diff ** 2))),
                        "peak": float(np.max(np.abs(diff))),
                        "rms_relative_to_peak": float(np.sqrt(np.mean(diff ** 2)) / scale),
                        "samples": int(inside.sum())}
    return errors


def run_replay(settings, record: dict, progress=None):
    """Run the model with the record's kinematics imposed; returns the TowTestRun
    (summary extended by the replay errors)."""
    from scenarios import tow_test
    from scenarios.progress import ProgressBar

    from dataclasses import replace
    t = record["time"] - record["time"][0]
    replay = Replay(time=t, speed=record["speed"], front_spin=record["omega_front"])
    # the record sets the run's length (and the track the ruts are recorded on)
    travel = float(np.sum(0.5 * np.abs(record["speed"][1:] + record["speed"][:-1]) * np.diff(t)))
    settings = replace(settings, max_time=float(t[-1]))
    steady = tow_test.steady_reference(settings)
    model, contact = tow_test.build_model(settings, replay=replay, travel=travel)
    bar = ProgressBar(float(t[-1]), label="replay", enabled=progress)
    if hasattr(model, "set_progress"):
        model.set_progress(bar.update)
    t0 = time.perf_counter()
    try:
        sim = model.run(float(t[-1]))
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    log = tow_test.log_columns(sim, contact)
    output.check_finite_columns(log)
    events = {k: getattr(sim, k) for k in sim.EVENTS}
    summary = tow_test.summarise(settings, log, contact, steady, float(log["time"][-1]), wall,
                                 events)
    summary["replay"] = {"errors": compare(record, log),
                         "record_columns": sorted(record)}
    return tow_test.TowTestRun(settings, log, summary, steady.slip, steady.traction,
                               {w: contact.rut_profile(i) for i, w in
                                enumerate(tow_test.WHEEL_NAMES)})


def run_command(args, settings, progress) -> int:
    """``softsoil tow-test --replay record.csv``."""
    from scenarios import tow_test
    record = read_record(args.replay)
    try:
        run = run_replay(settings, record, progress)
    except SimulationDiverged as err:
        print(f"softsoil tow-test: simulation stopped: {err}; nothing written", file=sys.stderr)
        return 3
    measured = dict(record)
    measured["time"] = record["time"] - record["time"][0]
    tow_test.write_tow_test(run, args.out, measured=measured)
    errs = run.summary["replay"]["errors"]
    text = ", ".join(f"{k} rms {v['rms']:.4g} peak {v['peak']:.4g}" for k, v in errs.items())
    print(f"replay of {args.replay}: {text or 'no comparable columns'} -> {args.out}")
    return 0


#: the shipped example record (made by softsoil itself, see make_example_record)
EXAMPLE_RECORD = Path(__file__).with_name("data") / "example_record.csv"


def make_example_record(path=EXAMPLE_RECORD, rate_hz: float = 20.0) -> None:
    """Write an example record from softsoil's own default tow test (loam, 7.5 bar),
    sampled at ``rate_hz`` [Hz]; its header says that it is not measured data."""
    import terrain
    from scenarios import tow_test
    run = tow_test.run_tow_test(tow_test.TowTestSettings(soil=terrain.SOILS["loam"],
                                                         inflation=7.5e5, soil_name="loam"),
                                progress=False)
    log = run.log
    t = np.arange(0.0, float(log["time"][-1]), 1.0 / rate_hz)
    cols = {"time": t, "speed": np.interp(t, log["time"], log["speed"]),
            "omega_front": np.interp(t, log["time"], 0.5 * (log["omega_FL"] + log["omega_FR"]))}
    for name in SIMULATED:
        cols[name] = np.interp(t, log["time"], log[SIMULATED[name]])
    with open(path, "w", newline="") as f:
        f.write("# made by softsoil from its own simulated tow test (loam, 7.5 bar, MAN 451, "
                "paper model); NOT measured data\n")
        w = csv.writer(f)
        w.writerow([f"{n} [{COLUMNS[n][0]}]" for n in cols])
        for row in zip(*cols.values()):
            w.writerow([f"{v:.6g}" for v in row])
