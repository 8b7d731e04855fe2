"""The towrope braking test (the paper's field test) in the time domain.

The MAN 451 (front axle driven, locked differential, rear drive shaft cut)
drives off on soft soil at fixed throttle, reaches its test speed, and after a
short distance the brake truck behind it on the towrope brakes with a rising
force until the test truck stands still with spinning front wheels; the run
ends shortly after.  As in the experiment, the rope force at the end is the
traction T, U comes from the drive torque, and R = U - T.

Run as ``softsoil tow-test --soil loam --pressure 7.5 --out DIR`` or
``python -m scenarios.tow_test ...``.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np

import terrain
from scenarios import output, plots
from scenarios.progress import ProgressBar
from vehicle.binding import SimulationDiverged
from vehicle.model import (WHEEL_NAMES, BrakeTruck, Integration, TowRope, TruckModel,
                           static_wheel_heights, wheel_setups)
from vehicle.spec import MAN_451, TruckSpec
from vehicle.steady_state import solve_vehicle

BAR = 1e5

#: Columns of log.csv, in order (SI units; see README, "Tow test outputs").
LOG_COLUMNS = (
    "time", "distance", "speed", *(f"omega_{w}" for w in WHEEL_NAMES), "slip_front",
    "drive_torque", "rope_force", "circumferential_force_front", "rolling_resistance",
    *(f"sinkage_{w}" for w in WHEEL_NAMES), "rut_depth_front", "rut_depth_rear",
    *(f"load_{w}" for w in WHEEL_NAMES), *(f"slip_{w}" for w in WHEEL_NAMES),
    *(f"deflection_{w}" for w in WHEEL_NAMES), *(f"effective_radius_{w}" for w in WHEEL_NAMES),
    "brake_force", "brake_speed", "pitch",
)


@dataclass(frozen=True)
class TowTestSettings:
    """Everything that defines one tow test (SI units).

    Parameters
    ----------
    soil : terrain.Soil
    inflation : float
        Inflation pressure of all four tires [Pa].
    truck : TruckSpec
    brake : BrakeTruck
        Brake truck: start time [s] and rise rate [N/s] of its braking force.
    rope : TowRope
    integration : Integration
        Time step [s] and logging.
    hold_time : float
        How long [s] the run goes on after the estimated standstill.
    end_time : float or None
        Model time [s]; None = brake start + (1.3 x the steady-state traction
        at full slip) / brake rate + hold_time.
    standstill_speed : float
        Speed [m/s] below which the truck counts as standing.
    """

    soil: terrain.Soil
    inflation: float
    truck: TruckSpec = MAN_451
    brake: BrakeTruck = BrakeTruck()
    rope: TowRope = TowRope()
    integration: Integration = Integration()
    hold_time: float = 2.0
    end_time: float | None = None
    standstill_speed: float = 0.05
    soil_name: str = field(default="", compare=False)

    def __post_init__(self):
        self.truck.tire.check_inflation(self.inflation)
        terrain.validation.check_range("hold_time", self.hold_time, 0.0, 100.0, "s")
        terrain.validation.check_range("standstill_speed", self.standstill_speed, 0.0, 1.0,
                                       "m/s", low_open=True)
        if self.end_time is not None:
            terrain.validation.check_range("end_time", self.end_time, 0.0, 1e4, "s",
                                           low_open=True)


@dataclass
class TowTestRun:
    """What one tow test produced: ``log`` (columns of log.csv), ``summary``
    (summary.json), the steady-state T(s) curve and the rut profiles."""

    settings: TowTestSettings
    log: dict
    summary: dict
    steady_slip: np.ndarray
    steady_traction: np.ndarray
    ruts: dict


def steady_reference(settings: TowTestSettings):
    """Vehicle steady state (MODEL.md; vehicle.steady_state) over slip 0..1."""
    slip = np.linspace(0.0, 1.0, 101)
    return solve_vehicle(settings.truck, settings.soil, settings.inflation, slip)


def planned_end_time(settings: TowTestSettings, full_slip_traction: float) -> float:
    """Model time [s] that covers drive-off, the braking ramp to standstill and the hold."""
    if settings.end_time is not None:
        return settings.end_time
    ramp = 1.3 * max(full_slip_traction, 1.0) / max(settings.brake.force_rate, 1e-9)
    return settings.brake.start_time + ramp + settings.hold_time


def log_columns(log) -> dict:
    """The SimulationLog as the named columns of log.csv (SI)."""
    cols = {"time": log.time, "distance": log.distance, "speed": log.speed}
    for i, w in enumerate(WHEEL_NAMES):
        cols[f"omega_{w}"] = log.omega[:, i]
    cols.update({"slip_front": log.slip_front, "drive_torque": log.drive_torque,
                 "rope_force": log.rope_force, "circumferential_force_front": log.U_front,
                 "rolling_resistance": log.R_total})
    for i, w in enumerate(WHEEL_NAMES):
        cols[f"sinkage_{w}"] = log.sinkage[:, i]
    cols["rut_depth_front"] = log.rut_depth[:, :2].mean(axis=1)
    cols["rut_depth_rear"] = log.rut_depth[:, 2:].mean(axis=1)
    for name, arr in (("load", log.normal), ("slip", log.slip), ("deflection", log.deflection),
                      ("effective_radius", log.effective_radius)):
        for i, w in enumerate(WHEEL_NAMES):
            cols[f"{name}_{w}"] = arr[:, i]
    cols.update({"brake_force": log.brake_force, "brake_speed": log.brake_speed,
                 "pitch": log.pitch})
    return {k: np.asarray(cols[k], dtype=float) for k in LOG_COLUMNS}


def rut_section(contact, x_from: float, x_to: float) -> dict:
    """Mean rut depth [m] after the front and after the rear wheels over the track
    section [x_from, x_to] [m] of the wheels' x, both tracks averaged."""
    out = {}
    for label, wheels in (("front", (0, 1)), ("rear", (2, 3))):
        depths = []
        for i in wheels:
            x, d = contact.rut_profile(i)
            sel = (x >= x_from) & (x <= x_to)
            depths.append(d[sel])
        out[label] = float(np.mean(np.concatenate(depths))) if x_to > x_from else math.nan
    return out


def end_window(log: dict, seconds: float = 0.5) -> np.ndarray:
    """Mask of the last ``seconds`` [s] of the log."""
    return log["time"] >= log["time"][-1] - seconds


def summarise(settings: TowTestSettings, log: dict, contact, steady, model_time: float,
              wall_time: float) -> dict:
    """summary.json: the experiment's quantities at the end of the run (SI)."""
    end = end_window(log)
    T = float(np.mean(log["rope_force"][end]))
    U = float(np.mean(log["circumferential_force_front"][end]))
    speed = float(np.mean(np.abs(log["speed"][end])))
    slip = float(np.mean(log["slip_front"][end]))
    stopped = bool(speed < settings.standstill_speed and slip > 0.9)
    # ruts over the track both axles crossed after the drive-off (the first metre)
    x_rear_end = float(log["distance"][-1]) - settings.truck.wheelbase
    ruts = rut_section(contact, -settings.truck.wheelbase + 1.0, x_rear_end)
    T_ss = float(steady.traction[-1])
    moving = np.flatnonzero(np.abs(log["speed"]) >= settings.standstill_speed)
    t_stop = float(log["time"][moving[-1]]) if moving.size else 0.0
    return {
        "soil": settings.soil_name or settings.soil.name,
        "inflation_bar": settings.inflation / BAR,
        "model": "paper",
        "truck": settings.truck.name,
        "traction_N": T,
        "circumferential_force_N": U,
        "rolling_resistance_N": U - T,
        "rolling_resistance_model_N": float(np.mean(log["rolling_resistance"][end])),
        "drive_torque_Nm": float(np.mean(log["drive_torque"][end])),
        "rut_depth_front_m": ruts["front"],
        "rut_depth_rear_m": ruts["rear"],
        "stopped": stopped,
        "standstill_time_s": t_stop,
        "final_speed_m_s": speed,
        "final_slip_front": slip,
        "steady_state_traction_full_slip_N": T_ss,
        "traction_vs_steady_state": T / T_ss if T_ss else math.nan,
        "max_rope_force_N": float(np.max(log["rope_force"])),
        "time_step_s": settings.integration.step,
        "model_time_s": model_time,
        "wall_time_s": wall_time,
        "real_time_factor": model_time / wall_time if wall_time > 0 else math.nan,
    }


def build_model(settings: TowTestSettings, replay=None):
    """The TruckModel on soft soil for these settings, at its static equilibrium."""
    setups = wheel_setups(settings.truck, settings.inflation)
    ground = terrain.SoftSoil(settings.soil, x_min=-settings.truck.wheelbase - 10.0,
                              x_max=400.0)
    contact = ground.bind(setups)
    heights = static_wheel_heights(settings.truck,
                                   lambda i, F: ground.static_penetration(setups[i], F))
    model = TruckModel(settings.truck, contact, heights, tow=settings.rope,
                       brake=settings.brake, replay=replay, integration=settings.integration)
    return model, contact


def run_tow_test(settings: TowTestSettings, progress: bool | None = None) -> TowTestRun:
    """Run the tow test; raises SimulationDiverged (time and wheel named) on failure."""
    steady = steady_reference(settings)
    end_time = planned_end_time(settings, float(steady.traction[-1]))
    model, contact = build_model(settings)
    bar = ProgressBar(end_time, label=f"tow test {settings.soil_name or settings.soil.name} "
                                      f"{settings.inflation / BAR:g} bar", enabled=progress)
    if hasattr(model, "set_progress"):
        model.set_progress(bar.update)
    t0 = time.perf_counter()
    try:
        sim = model.run(end_time)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    log = log_columns(sim)
    output.check_finite_columns(log)
    summary = summarise(settings, log, contact, steady, float(log["time"][-1]), wall)
    ruts = {w: contact.rut_profile(i) for i, w in enumerate(WHEEL_NAMES)}
    return TowTestRun(settings, log, summary, steady.slip, steady.traction, ruts)


def write_tow_test(run: TowTestRun, out_dir, measured: dict | None = None) -> None:
    """Write log.csv, summary.json, time_history.png and traction_slip.png into
    ``out_dir``, whole or not at all."""
    s = run.summary
    title = (f"{s['truck'].split(',')[0]} on {s['soil']}, {s['inflation_bar']:g} bar: "
             f"T = {s['traction_N'] / 1e3:.1f} kN, U = {s['circumferential_force_N'] / 1e3:.1f} kN")
    with output.atomic_directory(out_dir) as tmp:
        output.write_csv(tmp / "log.csv", run.log)
        output.write_json(tmp / "summary.json", run.summary)
        plots.time_history(run.log, tmp / "time_history.png", title, measured)
        braking = run.log["time"] >= run.settings.brake.start_time
        plots.traction_slip(run.log["slip_front"][braking], run.log["rope_force"][braking],
                            run.steady_slip, run.steady_traction, tmp / "traction_slip.png",
                            title)


# -- command line -----------------------------------------------------------------

def add_parser(sub) -> None:
    """Register ``softsoil tow-test``."""
    p = sub.add_parser("tow-test", help="the towrope braking test in the time domain",
                       description=__doc__.split("\n\n")[1])
    p.add_argument("--soil", default="loam", help="soil name (default loam)")
    p.add_argument("--soil-file", help="TOML file with [soil.NAME] tables in SI units")
    p.add_argument("--pressure", type=float, default=7.5, help="inflation pressure [bar] "
                                                               "(default 7.5)")
    p.add_argument("--truck-file", help="truck TOML (default: the MAN 451)")
    p.add_argument("--out", required=True, help="output folder (replaced whole)")
    p.add_argument("--brake-start", type=float, default=BrakeTruck.start_time,
                   help=f"time the brake truck starts braking [s] (default "
                        f"{BrakeTruck.start_time:g})")
    p.add_argument("--brake-rate", type=float, default=BrakeTruck.force_rate,
                   help=f"rise rate of the braking force [N/s] (default "
                        f"{BrakeTruck.force_rate:g})")
    p.add_argument("--hold", type=float, default=2.0,
                   help="seconds the run goes on after the estimated standstill (default 2)")
    p.add_argument("--end-time", type=float, help="model time [s] (default: automatic)")
    p.add_argument("--step", type=float, default=Integration.step,
                   help=f"time step [s] (default {Integration.step:g})")
    p.add_argument("--replay", help="CSV record with time, speed, omega_front (SI) to impose")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run_command)


def settings_from_args(args) -> TowTestSettings:
    """TowTestSettings from parsed command-line arguments (bar -> Pa here)."""
    from scenarios.cli import check_pressure_bar, resolve_soils
    truck = TruckSpec.from_toml(args.truck_file) if args.truck_file else MAN_451
    soil = resolve_soils([args.soil], args.soil_file)[args.soil]
    brake = replace(BrakeTruck(), start_time=args.brake_start, force_rate=args.brake_rate)
    return TowTestSettings(soil=soil, inflation=check_pressure_bar(args.pressure, truck.tire),
                           truck=truck, brake=brake, integration=replace(Integration(),
                                                                         step=args.step),
                           hold_time=args.hold, end_time=args.end_time, soil_name=args.soil)


def run_command(args) -> int:
    """``softsoil tow-test``: run, write the outputs, print the summary line."""
    settings = settings_from_args(args)
    progress = False if args.no_progress else None
    if args.replay:
        from scenarios import replay
        return replay.run_command(args, settings, progress)
    try:
        run = run_tow_test(settings, progress=progress)
    except SimulationDiverged as err:
        print(f"softsoil tow-test: simulation stopped: {err}; nothing written", file=sys.stderr)
        return 3
    write_tow_test(run, args.out)
    s = run.summary
    print(f"{s['soil']} {s['inflation_bar']:g} bar: T = {s['traction_N']:.0f} N, "
          f"U = {s['circumferential_force_N']:.0f} N, R = U - T = "
          f"{s['rolling_resistance_N']:.0f} N, ruts {s['rut_depth_front_m'] * 100:.1f} / "
          f"{s['rut_depth_rear_m'] * 100:.1f} cm, stopped {s['stopped']}, "
          f"RTF {s['real_time_factor']:.1f} -> {args.out}")
    return 0


def main(argv=None) -> int:
    """``python -m scenarios.tow_test``: the same as ``softsoil tow-test``."""
    from scenarios.cli import main as cli_main
    return cli_main(["tow-test", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
