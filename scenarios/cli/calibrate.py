"""``softsoil calibrate``: the command line of the least-squares calibration.

A thin layer over :mod:`scenarios.calibration_fit`: the options, the parameter
list (``--list``), the fit, the time-domain check, the outputs and the exit
status (0; 2 bad input; 3 a time-domain check failed; 130 interrupted).
"""
from __future__ import annotations

import sys

import terrain
from scenarios import calibration_fit
from scenarios.calibration_fit import (DEFAULT_QUANTITIES, DEFAULT_SIGMA, QUANTITIES, calibrate,
                                       check_rows, format_calibration, time_domain_check,
                                       write_calibration)
from scenarios.cli.options import (add_brake_options, add_model_option, brake_from_args,
                                   brake_options_given, check_workers, model_from_args)
from scenarios.io import calibration_file, output
from scenarios.pressure_study import read_measured
from scenarios.runtime.executor import make_executor
from terrain.soil import resolve_soils
from vehicle.spec import MAN_451, TruckSpec


def parse_start(items) -> dict:
    """``--start NAME=VALUE ...`` -> {name: value [SI]}."""
    out = {}
    for item in items or []:
        name, eq, text = item.partition("=")
        if not eq:
            raise ValueError(f"--start {item!r} is not NAME=VALUE (SI units)")
        out[name.strip()] = output.csv_number(text, f"--start {name.strip()}")
    return out


def add_parser(sub) -> None:
    """Register ``softsoil calibrate``."""
    p = sub.add_parser("calibrate", help="fit soil and tire parameters to measured tow tests",
                       description=calibration_fit.__doc__.split("\n\n")[1])
    p.add_argument("--measured", help="CSV of measured rows (the pressure study's --measured "
                                      "format: soil, inflation_bar, method=experiment, U R T in N)")
    p.add_argument("--fit", nargs="+", metavar="NAME", default=[],
                   help="parameters to fit, e.g. loam.k loam.c "
                        "tire.rolling_resistance_coefficient (see --list)")
    p.add_argument("--list", action="store_true",
                   help="print every parameter name with its unit and current value")
    p.add_argument("--start", nargs="+", metavar="NAME=VALUE",
                   help="start values [SI] (default: the soil's and tire's own values)")
    p.add_argument("--soil-file", help="TOML file with [soil.NAME] tables in SI units")
    p.add_argument("--truck-file", help="truck TOML (default: the MAN 451)")
    p.add_argument("--sigma", type=float, default=DEFAULT_SIGMA,
                   help=f"measurement scale of the residuals [N] (default {DEFAULT_SIGMA:g}, "
                        f"an estimate)")
    p.add_argument("--quantities", nargs="+", default=list(DEFAULT_QUANTITIES),
                   choices=list(QUANTITIES),
                   help="measured quantities fitted (default U T; R = U - T adds nothing)")
    p.add_argument("--out", help="output folder (replaced whole)")
    p.add_argument("--no-check", action="store_true",
                   help="skip the time-domain check of the calibrated values")
    p.add_argument("--workers", type=int, help="processes for the time-domain check "
                                               "(default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_brake_options(p)          # the time-domain check's test procedure
    add_model_option(p)
    p.set_defaults(run=run_command)


def _list_text(soils: dict, truck) -> str:
    lines = [f"{'name':<28} {'value':>14}  unit"]
    for name, (value, unit, note) in calibration_file.parameter_values(soils, truck).items():
        lines.append(f"{name:<28} {value:14.6g}  {unit}" + (f"  ({note})" if note else ""))
    return "\n".join(lines)


def run_command(args) -> int:
    """``softsoil calibrate``."""
    truck = TruckSpec.from_toml(args.truck_file) if args.truck_file else MAN_451
    rows = read_measured(args.measured, truck.tire) if args.measured else []
    available = dict(terrain.SOILS)
    if args.soil_file:
        available.update(terrain.load_soils(args.soil_file))
    if args.list:
        names = sorted({r["soil"] for r in rows}) if rows else sorted(available)
        print(_list_text(resolve_soils(names, args.soil_file), truck))
        return 0
    if not args.measured:
        raise ValueError("--measured FILE is required (or --list)")
    if not rows:
        raise ValueError(f"--measured file {args.measured}: no measured rows")
    check_rows(rows, available, truck, args.measured)
    check_workers(args)
    if args.no_check and brake_options_given(args):
        raise ValueError("--brake-distance and --brake-rate set the time-domain check's "
                         "braking; they cannot go with --no-check")
    brake = brake_from_args(args, truck)
    cal = calibrate(rows, available, truck, args.fit, parse_start(args.start),
                    model=model_from_args(args), sigma=args.sigma,
                    quantities=tuple(args.quantities))
    problems = []
    if not args.no_check:
        problems = time_domain_check(cal, make_executor(args.workers),
                                     progress=False if args.no_progress else None,
                                     brake=brake)
    print(format_calibration(cal))
    if args.out:
        write_calibration(cal, args.out)
        print(f"-> {args.out}/calibration.json, calibration.toml, calibration.png")
    for line in cal.warnings():
        print(f"softsoil calibrate: warning: {line}", file=sys.stderr)
    for line in problems:
        print(f"softsoil calibrate: {line}", file=sys.stderr)
    return 3 if problems else 0

