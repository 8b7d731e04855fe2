"""Any truck from a file: N axles, drivelines, tires as data, the built-in MAN family.

Expected numbers come from closed forms (statics of the spring-borne chassis,
the differentials' torque and speed rules), from the steady state
``vehicle.steady_state.solve_vehicle`` or from the data files themselves; never
from an earlier run.  The tow tests here start braking 3 m after the last axle
has entered the ruts (the default is 15 m of travel) with a braking force rising
at 30 kN/s (default 4 kN/s; tests/conftest.py, ``short_brake``): the end state,
the truck standing with spinning wheels, is the same, only the run is shorter.
"""
import dataclasses
import json
import math
import signal

import numpy as np
import pytest

import terrain
import vehicle
from scenarios import cli
from scenarios.tow_test import TowTestSettings, run_tow_test, warnings_of
from terrain.rigid import RigidGround
from vehicle.driveline import Driveline, spin_groups
from vehicle.model import TruckModel, Integration, static_wheel_heights, step_criterion, \
    wheel_setups
from vehicle.spec import GRAVITY, MAN_451, TRUCKS, TruckSpec, load_truck
from vehicle.steady_state import driving_on, driving_slip, solve_vehicle
from vehicle.tire_data import TIRE_DIR, load_tire, tire_from_dict


@pytest.fixture(scope="module")
def short_test(short_brake):
    """``short_test(truck, soil)``: tow-test settings at 2.5 bar with the shorter
    braking of tests/conftest.py (``short_brake``)."""
    def settings(truck, soil, inflation=2.5e5):
        return TowTestSettings(soil=terrain.SOILS[soil], inflation=inflation, truck=truck,
                               soil_name=soil, brake=short_brake(truck))
    return settings


# ------------------------------------------------------------------ tires as data
def test_the_14_00_r_20_file_carries_chronos_data():
    """vehicle.TIRES is read from vehicle/data/tires; the 14.00 R 20 is Project Chrono's
    MAN Kat 1 tire: 1.258 m x 0.385 m, tire 104 kg + wheel 30 kg, and at the load-index
    pressure 7.6 bar the rigid-plate stiffness 49050 N / (0.16 x 0.375 m) = 817.5 kN/m
    (load index 164, Rill's deflection at rated load, ChTMeasyTire GuessTruck80Par)."""
    tire = load_tire(TIRE_DIR / "14.00_R_20.toml")
    assert tire == vehicle.TIRES["14.00 R 20"]
    assert (tire.diameter, tire.width, tire.mass) == (1.258, 0.385, 134.0)
    section = (1.258 - 20 * 0.0254) / 2
    assert tire.stiffness(7.6e5) == pytest.approx(49050.0 / (0.16 * section), rel=1e-12)
    assert tire.rigid_deflection(49050.0, 7.6e5) == pytest.approx(0.16 * section, rel=1e-12)
    assert all(tire.sources[f.name] for f in dataclasses.fields(vehicle.Tire)
               if f.name not in ("name", "sources"))


def test_tire_reader_names_the_bad_key():
    table = {f.name: getattr(MAN_451.tire, f.name) for f in dataclasses.fields(vehicle.Tire)
             if f.name != "sources"}
    with pytest.raises(ValueError, match=r"tire.width = 'wide' is not a number"):
        tire_from_dict({**table, "width": "wide"})
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['tire.widht'\]"):
        tire_from_dict({**table, "widht": 0.3})
    with pytest.raises(ValueError, match=r"missing key 'tire.diameter'"):
        tire_from_dict({k: v for k, v in table.items() if k != "diameter"})


def test_inline_tire_table_in_a_truck_file(tmp_path):
    text = MAN_451.to_toml().replace('tire = "14.00 R 20"', 'tire = { name = "small", '
                                     'diameter = 1.0, width = 0.3, stiffness_base = 2e5, '
                                     'stiffness_slope = 0.8, carcass_pressure = 5e4, '
                                     'rolling_resistance_coefficient = 0.01, '
                                     'rolling_resistance_inflation = 5e5, '
                                     'rolling_resistance_load = 2e4, mass = 120.0 }', 1)
    path = tmp_path / "t.toml"
    path.write_text(text)
    t = TruckSpec.from_toml(path)
    assert t.axles[0].tire.diameter == 1.0 and t.axles[1].tire == MAN_451.tire
    assert t.total_mass == pytest.approx(MAN_451.total_mass - 2 * (MAN_451.tire.mass - 120.0))
    t.to_toml(tmp_path / "again.toml")
    assert TruckSpec.from_toml(tmp_path / "again.toml") == t


# ----------------------------------------------------------------- specifications
@pytest.mark.parametrize("name", list(TRUCKS))
def test_built_in_trucks_load_and_every_number_has_a_source(name):
    t = load_truck(name)
    assert 2 <= len(t.axles) <= 4
    numbers = [f"chassis.{f.name}" for f in dataclasses.fields(t.chassis)]
    for k, _ in enumerate(t.axles):
        numbers += [f"axle.{k + 1}.{n}" for n in ("mass", "roll_inertia", "track",
                                                  "spring_stiffness", "spring_damping",
                                                  "spring_spacing", "tire")]
    numbers += [f"powertrain.{f.name}" for f in dataclasses.fields(t.driveline)]
    numbers += ["hitch_height", "hitch_behind_rear_axle"]
    missing = [n for n in numbers if not t.sources.get(n)]
    assert not missing


@pytest.mark.parametrize("name", list(TRUCKS))
def test_static_loads_carry_the_weight_and_its_moment(name):
    t = load_truck(name)
    loads = np.array(t.static_axle_loads())
    x = np.array([a.position for a in t.axles])
    assert loads.sum() == pytest.approx(t.total_mass * GRAVITY, rel=1e-12)
    # moment about the front axle: sprung mass at its CG, axles at their positions
    moment = t.chassis.sprung_mass * GRAVITY * t.chassis.cg_behind_front_axle + sum(
        (a.mass + 2 * a.tire.mass) * GRAVITY * a.position for a in t.axles)
    assert (loads * x).sum() == pytest.approx(moment, rel=1e-12)
    # a rope pull F at the hitch height h moves load rearwards: sum dN = 0, sum dN x = F h
    pulled = np.array(t.axle_loads_under_pull(20e3))
    assert (pulled - loads).sum() == pytest.approx(0.0, abs=1e-6)
    assert ((pulled - loads) * x).sum() == pytest.approx(20e3 * t.hitch_height, rel=1e-12)


def test_spin_groups_of_the_drivelines():
    assert [(g.wheels, g.share) for g in spin_groups(MAN_451)] == [((0, 1), 1.0), ((2,), 0.0),
                                                                   ((3,), 0.0)]
    assert [(g.wheels, g.share) for g in spin_groups(load_truck("man-454"))] == [
        (tuple(range(8)), 1.0)]
    a1, a2 = MAN_451.axles
    both_open = dataclasses.replace(
        MAN_451, axles=(dataclasses.replace(a1, differential="open"),
                        dataclasses.replace(a2, driven=True, differential="open")),
        coupling=vehicle.spec.CouplingSpec("open", (0.4, 0.6)))
    assert [(g.wheels, g.share) for g in spin_groups(both_open)] == [
        ((0,), 0.2), ((1,), 0.2), ((2,), 0.3), ((3,), 0.3)]
    with pytest.raises(ValueError, match="axle.1.differential = 'open' with coupling.kind"):
        dataclasses.replace(both_open, coupling=vehicle.spec.CouplingSpec("locked"))


def test_engine_map_step_solves_its_equation():
    d = Driveline(load_truck("man-452").driveline)
    h = 0.005
    for w in (0.0, 1.0, 2.0, 2.6, 2.7, 3.0):
        for b in (-50.0, 0.0, 80.0, 400.0):
            a = 300.0
            dw, m = d.implicit_step(w, a, b, h)
            assert a * dw == pytest.approx(h * m - b, abs=1e-9)
            assert m == pytest.approx(d.axle_torque(w + dw)[0], abs=1e-6)
    # the map's top: 1447.22 N m (Chrono MAN_7t_EngineSimpleMap) x i eta
    spec = load_truck("man-452").driveline
    assert d.max_axle_torque == pytest.approx(1447.22 * spec.gear_ratio * spec.efficiency)


# ------------------------------------------------------------- Exudyn model, rigid
def rigid(spec, inflation=7.5e5, **kw):
    ground = RigidGround()
    setups = wheel_setups(spec, inflation)
    z = static_wheel_heights(spec, lambda i, f: ground.static_penetration(setups[i], f))
    return TruckModel(spec, ground.bind(setups), z, **kw)


def test_eight_wheels_start_in_the_springs_static_equilibrium():
    # statically indeterminate: the spring split of TruckSpec must be the one the
    # preloaded springs of the multibody model hold (nothing moves)
    t = load_truck("man-454")
    t = dataclasses.replace(t, driveline=dataclasses.replace(
        t.driveline, engine_torque=tuple(1e-9 for _ in t.driveline.engine_torque)))
    log = rigid(t, integration=Integration(log_every=1)).run(0.5)
    expected = np.array(t.static_wheel_loads())
    assert np.abs(log.normal[-1] - expected).max() < 1e-3 * expected.max()


def test_open_differential_equal_torque_each_wheel_on_its_own():
    # FL at 7.5 bar, FR at 1.5 bar on rigid ground: different rolling radii; the
    # open differential gives both the same torque and lets them turn at their
    # own speeds (a locked one would force one speed, tests/test_vehicle_model.py)
    a1, a2 = MAN_451.axles
    spec = dataclasses.replace(MAN_451, axles=(dataclasses.replace(a1, differential="open"), a2))
    model = rigid(spec, inflation=[7.5e5, 1.5e5, 7.5e5, 7.5e5],
                  integration=Integration(log_every=1))
    log = model.run(3.0)
    k = -1
    r, U = log.effective_radius[k], log.circumferential[k]
    # steady rolling: each driven wheel's soil torque r U equals its half of M
    assert r[0] * U[0] == pytest.approx(0.5 * log.drive_torque[k], rel=2e-2)
    assert r[1] * U[1] == pytest.approx(0.5 * log.drive_torque[k], rel=2e-2)
    assert abs(log.omega[k, 0] - log.omega[k, 1]) > 0.01 * log.omega[k, 0]


def test_open_differential_on_split_soil_one_wheel_spins_the_other_stands():
    # FL (and RL behind it) on a soil of almost no shear strength: the open front
    # differential gives FR only the torque FL can take, so FL spins (slip -> 1)
    # while FR hardly turns, and the truck creeps (issue 9: "one can spin while the
    # other stands")
    from scenarios.tow_test import build_model
    loam = terrain.SOILS["loam"]
    weak = dataclasses.replace(loam, c=200.0, phi=math.radians(2.0))
    a1, a2 = MAN_451.axles
    spec = dataclasses.replace(MAN_451, axles=(dataclasses.replace(a1, differential="open"), a2))
    model, contact = build_model(TowTestSettings(soil=loam, inflation=2.5e5, truck=spec))
    contact.set_wheel_soil(0, weak)
    contact.set_wheel_soil(2, weak)
    log = model.run(5.0)            # drive-off; the brake start (15 m) is never reached
    k = -1
    torque = log.effective_radius[k] * log.circumferential[k]
    assert log.slip[k, 0] > 0.95 and log.slip[k, 1] < 0.05
    assert torque[0] == pytest.approx(torque[1], rel=1e-3)        # equal torque
    assert torque[0] + torque[1] == pytest.approx(log.drive_torque[k], rel=1e-2)
    assert log.speed[k] < 0.05


def test_open_coupling_shares_the_torque_as_specified():
    # an open inter-axle differential with a 30/70 split and locked axle
    # differentials, accelerating at full torque (a governor far above the speeds
    # reached): each axle's wheels take their share of M, as soil torque r U plus
    # spin inertia I dw/dt
    a1, a2 = MAN_451.axles
    spec = dataclasses.replace(
        MAN_451, axles=(a1, dataclasses.replace(a2, driven=True, differential="locked")),
        coupling=vehicle.spec.CouplingSpec("open", (0.3, 0.7)),
        driveline=dataclasses.replace(MAN_451.driveline, max_torque=100.0,
                                      governed_speed=2000.0))
    h = Integration().step
    log = rigid(spec, integration=Integration(log_every=1)).run(2.0)
    k = -2
    alpha = (log.omega[k + 1] - log.omega[k - 1]) / (2 * h)
    torque = log.effective_radius[k] * log.circumferential[k] + spec.tire.spin_inertia * alpha
    M = log.drive_torque[k]
    assert M == pytest.approx(100.0 * 120.0 * 0.85, rel=1e-9)        # full torque
    assert torque[0] + torque[1] == pytest.approx(0.3 * M, rel=2e-2)
    assert torque[2] + torque[3] == pytest.approx(0.7 * M, rel=2e-2)
    # the powertrain shaft turns at sum c_g w_g (power balance of the differential)
    w = log.omega[k]
    assert log.axle_speed[k] == pytest.approx(0.3 * w[0] + 0.7 * w[2], rel=1e-3)


# ------------------------------------------------------------- the built-in family
@pytest.fixture(scope="module")
def family(short_test):
    """Every built-in truck's tow test on loam and sand at 2.5 bar."""
    return {(n, soil): run_tow_test(short_test(load_truck(n), soil), progress=False)
            for n in TRUCKS for soil in ("loam", "sand")}


@pytest.mark.parametrize("name", list(TRUCKS))
@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_every_truck_stops_with_traction_matching_its_steady_state(family, name, soil):
    s = family[(name, soil)].summary
    assert s["stopped"] and s["valid"] and s["traction_N"] > 0.0
    assert s["final_slip_driven"] > 0.9
    # steady state of the same truck at full slip (vehicle.steady_state), within 2 %
    v = solve_vehicle(load_truck(name), terrain.SOILS[soil], 2.5e5, 1.0)
    assert s["traction_N"] == pytest.approx(float(v.traction), rel=0.02)


@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_both_axles_driven_pull_more_than_the_test_configuration(family, soil):
    both, front = family[("man-451", soil)].summary, family[("man-451-test", soil)].summary
    # the rear axle adds its own U_max on top (more than the front's R_rear it saved)
    assert both["traction_N"] > 1.5 * front["traction_N"]


@pytest.mark.parametrize("name", ["man-452", "man-454"])
@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_more_passes_leave_deeper_ruts(family, name, soil):
    passes = family[(name, soil)].summary["rut_depth_after_passes_m"]
    assert len(passes) == len(load_truck(name).axles)
    assert all(b >= a - 1e-6 for a, b in zip(passes, passes[1:]))
    assert passes[-1] > passes[0]               # the following axles deepen the rut
    # the steady state's driving-on ruts do not get shallower with a pass either
    # (a following, lighter axle hardly deepens the rut: it reloads it elastically
    # up to the pressure it carried, Wong 2010, 2.4.3)
    d = [float(x) for x in driving_on(load_truck(name), terrain.SOILS[soil], 2.5e5).rut_depths]
    assert all(b >= a - 1e-9 for a, b in zip(d, d[1:]))


@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_eight_wheeler_ruts_deepen_with_each_pass_by_saarilahtis_law(soil):
    """With the multi-pass increment (docs/model.md sec. 5) the loaded rut after pass n
    is z_1 n^(1/a) (Saarilahti 1991; a = 3.5: 4^(1/3.5) = 1.486 after four passes);
    without it a following axle hardly deepens the rut (elastic reload, Wong 2010)."""
    truck, s = load_truck("man-454"), terrain.SOILS[soil]
    mp = terrain.models.ModelOptions(multipass=True, name="multipass")
    with_law = [float(a.rut_depth) for a in solve_vehicle(truck, s, 2.5e5, 0.99, model=mp).axles]
    without = [float(a.rut_depth) for a in solve_vehicle(truck, s, 2.5e5, 0.99).axles]
    for n, depth in enumerate(with_law, start=1):
        assert depth == pytest.approx(with_law[0] * n ** (1 / s.multipass), rel=1e-9)
    assert with_law[3] / with_law[0] == pytest.approx(1.486, abs=5e-4)
    assert without[3] / without[0] < 1.05


def assert_every_axle_is_drawn(figure, run):
    """The side view of the animation's last frame (the run's end) shows each axle's
    wheel where the log puts it: ahead of the front axle by -position, at the logged
    height, with the tire's radius, and one rut line per axle."""
    from matplotlib.patches import Circle
    truck, side = run.settings.truck, figure.axes[0]
    wheels = [p for p in side.patches if isinstance(p, Circle)]
    assert len(wheels) == len(truck.axles)
    distance = run.log["distance"][-1]
    for axle, wheel, name in zip(truck.axles, wheels, truck.wheel_names[::2]):
        assert wheel.center[0] == pytest.approx(distance - axle.position)
        assert wheel.center[1] == pytest.approx(run.wheel_heights[name][-1])
        assert wheel.radius == pytest.approx(0.5 * axle.tire.diameter)
    ruts = [line for line in side.lines if line.get_color() == "saddlebrown"]
    assert len(ruts) == len(truck.axles) and all(len(line.get_xdata()) for line in ruts)


def test_animation_of_an_eight_wheeler(family, tmp_path):
    from PIL import Image
    from scenarios.io.animation import write_animation
    run = family[("man-454", "sand")]
    figure = write_animation(run, tmp_path / "a.gif", "8x8", max_frames=3)
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 3
    assert_every_axle_is_drawn(figure, run)


def test_open_front_differential_on_uniform_soil_matches_the_locked_one(family, short_test):
    a1, a2 = MAN_451.axles
    spec = dataclasses.replace(MAN_451, axles=(dataclasses.replace(a1, differential="open"), a2))
    s = run_tow_test(short_test(spec, "loam"), progress=False).summary
    locked = family[("man-451-test", "loam")].summary
    assert s["valid"]
    assert s["traction_N"] == pytest.approx(locked["traction_N"], rel=0.01)


def test_extended_model_digging_in_place_is_an_invalid_test():
    # issue 8: on Wong's clayey soil the drawbar pull of the test truck is negative at
    # every slip (vehicle.steady_state.driving_slip refuses it); with the extended model
    # the truck stands with spinning wheels before any braking: an invalid test
    clay = terrain.SOILS["clayey_soil"]
    with pytest.raises(ValueError, match="cannot drive on"):
        driving_slip(MAN_451, clay, 7.5e5, model="extended")
    settings = TowTestSettings(soil=clay, inflation=7.5e5, model="extended", max_time=5.0)
    s = run_tow_test(settings, progress=False).summary
    assert s["valid"] is False and not s["stopped"]
    assert "dug in before the brake start" in s["invalid_reason"]


# ------------------------------------------------------------------ command line
def test_per_axle_pressure_and_truck_flags_reach_the_settings():
    from scenarios.cli.tow_test import settings_from_args
    parser = cli.build_parser()
    s = settings_from_args(parser.parse_args(["tow-test", "--out", "x", "--truck", "man-452",
                                              "--pressure", "2.5,1.5,1.5"]))
    assert s.truck.name.startswith("MAN 452") and s.inflation == (2.5e5, 1.5e5, 1.5e5)
    assert s.inflation_bar == [2.5, 1.5, 1.5]
    s = settings_from_args(parser.parse_args(["tow-test", "--out", "x", "--pressure", "2.5"]))
    assert s.inflation == 2.5e5 and s.truck == MAN_451


@pytest.mark.parametrize("argv, words", [
    (["--pressure", "2.5,1.5,1.5"], ["--pressure", "3 values", "2 axles"]),
    (["--pressure", "2.5,9"], ["--pressure (axle 2)", "9", "14.00 R 20"]),
    (["--truck", "man-451", "--truck-file", "x.toml"], ["--truck", "not both"]),
])
def test_bad_truck_flags_are_one_line(tmp_path, capsys, argv, words):
    out = tmp_path / "bad"
    code = cli.main(["tow-test", *argv, "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    for w in words:
        assert w in err[0]
    assert not out.exists()


def test_step_criterion_from_the_wheel_hop_mode():
    # omega = sqrt(c_z / m_u): c_z(7.5 bar) of the tire, m_u = wheel + half the rear
    # axle = 134 + 300 kg (the stiffest wheel per unit mass)
    tire = MAN_451.tire
    omega = math.sqrt(tire.stiffness(7.5e5) / (tire.mass + 300.0))
    c = step_criterion(MAN_451, 7.5e5, 0.02)
    assert c["omega_h"] == pytest.approx(omega * 0.02) and c["too_coarse"]
    assert not step_criterion(MAN_451, 7.5e5, 0.005)["too_coarse"]
    lines = warnings_of({"time_step_s": 0.02, "time_step_criterion": c})
    assert len(lines) == 1 and "--step 0.02 s is too coarse" in lines[0]


def test_over_deflection_and_invalid_run_are_reported(tmp_path, capsys, monkeypatch):
    # a tire allowed only 1 cm of deflection, fitted to every axle with --tire-file;
    # 4 s do not reach the brake start: outputs written, "valid": false, exit 4
    table = (TIRE_DIR / "14.00_R_20.toml").read_text().replace("max_deflection = 0.125",
                                                               "max_deflection = 0.01")
    tire = tmp_path / "stiff.toml"
    tire.write_text(table)
    out = tmp_path / "run"
    import scenarios.io.animation
    monkeypatch.setattr(scenarios.io.animation, "MAX_FRAMES", 6)   # a short GIF for the test
    drawn = {}
    write = scenarios.io.animation.write_animation

    def keep_figure(run, *args, **kw):
        drawn["run"], drawn["figure"] = run, write(run, *args, **kw)
        return drawn["figure"]
    monkeypatch.setattr(scenarios.io.animation, "write_animation", keep_figure)
    code = cli.main(["tow-test", "--tire-file", str(tire), "--max-time", "4", "--out", str(out),
                     "--no-progress", "--animate"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 4
    assert any(line.startswith("warning: tire deflection") and "allowed 1.0 cm" in line
               for line in err)
    s = json.loads((out / "summary.json").read_text())
    assert s["deflection_exceeded"] and s["valid"] is False
    # --animate: a small GIF beside the other outputs
    from PIL import Image
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == 6
    assert_every_axle_is_drawn(drawn["figure"], drawn["run"])


def test_interrupt_is_one_line_exit_130_and_writes_nothing(tmp_path, on_terminal):
    out = tmp_path / "run"
    # a long run (braking only after 1 km), interrupted while it integrates: the
    # progress bar (stderr on a terminal) draws only once the time integration runs
    run = on_terminal("tow-test", "--out", str(out), "--brake-distance", "1000",
                      "--max-time", "1000")
    run.wait_for_progress(120)
    run.proc.send_signal(signal.SIGINT)
    code, stdout, stderr = run.finish(120)
    assert code == 130, stderr
    assert stderr.splitlines()[-1] == "softsoil tow-test: interrupted"
    assert "Traceback" not in stderr and stdout == ""
    assert not out.exists() and not any(tmp_path.iterdir())


# ------------------------------------------------------------ vehicle steady state
def test_closure_and_per_axle_inflation_reach_every_wheel():
    loam = terrain.SOILS["loam"]
    t = load_truck("man-452")
    v = solve_vehicle(t, loam, (2.5e5, 1.5e5, 1.5e5), 0.5, closure="pressure")
    for k, (axle, p) in enumerate(zip(t.axles, (2.5e5, 1.5e5, 1.5e5))):
        a = v.axles[k]
        again = terrain.solve_wheel(loam, axle.tire, a.load, p, 0.5, closure="pressure",
                                    rut_depth=a.prior_rut_depth)
        assert float(a.deflection) == pytest.approx(float(again.deflection), rel=1e-12)
        assert float(a.inflation) == p
    # force balance of the vehicle: T = U - R over all wheels, loads sum to the weight
    assert float(v.traction) == pytest.approx(float(v.circumferential_force
                                                    - v.rolling_resistance), rel=1e-12)
    assert sum(float(x) for x in v.axle_loads) == pytest.approx(t.total_mass * GRAVITY,
                                                                rel=1e-12)


def test_split_soil_pair():
    """A (left, right) pair of two soil objects takes the split path (each side solved,
    the axle results averaged); two equal soils give the uniform soil's truck exactly,
    two different ones a traction between theirs."""
    loam, sand = terrain.SOILS["loam"], terrain.SOILS["sand"]
    one = solve_vehicle(MAN_451, loam, 2.5e5, 1.0)
    twin = dataclasses.replace(loam)                 # equal values, another object
    assert twin is not loam and twin == loam
    pair = solve_vehicle(MAN_451, (loam, twin), 2.5e5, 1.0)
    assert float(pair.traction) == float(one.traction)
    for mine, uniform in zip(pair.axles, one.axles):
        for f in dataclasses.fields(uniform):
            assert np.array_equal(np.asarray(getattr(mine, f.name)),
                                  np.asarray(getattr(uniform, f.name))), f.name
    left = solve_vehicle(MAN_451, (loam, sand), 2.5e5, 1.0)
    lo, hi = sorted([float(one.traction), float(solve_vehicle(MAN_451, sand, 2.5e5, 1.0).traction)])
    assert lo < float(left.traction) < hi


def test_undriven_axles_roll_and_stand():
    # the test truck's rear axle: no U at any slip; its R counts while rolling
    # and is 0 once the truck stands (s = 1)
    v = solve_vehicle(MAN_451, terrain.SOILS["loam"], 2.5e5, np.array([0.5, 1.0]))
    assert np.all(np.asarray(v.rear.circumferential_force) == 0.0)
    R_f = 2 * np.asarray(v.front.rolling_resistance)
    R_r = 2 * np.asarray(v.rear.rolling_resistance)
    assert float(v.rolling_resistance[0]) == pytest.approx(float(R_f[0] + R_r[0]))
    assert float(v.rolling_resistance[1]) == pytest.approx(float(R_f[1]))
