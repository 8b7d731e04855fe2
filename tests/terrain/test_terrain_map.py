"""Soil that varies along and across the track: the terrain map, the random field,
the soil per wheel and the runs on it.

Expected numbers come from closed forms (AR(1) correlations, log-normal moments,
the box average of a step), from the steady-state wheel (terrain.solve_wheel)
or from the uniform-soil run; none from an earlier run of the same code.
"""
import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import terrain
from scenarios import cli
from scenarios.io import terrain_file
from scenarios.io.soil_samples import read_samples_file
from scenarios.field_monte_carlo import sample_maps
from scenarios.tow_test import TowTestSettings, build_model, run_tow_test
from terrain.random_field import FieldSpec, correlation_from_samples
from terrain.terrain_map import MixedSoil, Patch, TerrainMap
from terrain.varying_soil import VaryingSoil
from scenarios.manoeuvre import BrakeTruck
from vehicle.model import wheel_setups
from vehicle.spec import MAN_451

LOAM = terrain.SOILS["loam"]
#: loam at half its k and c: the weaker soil of the split and two-patch tests
WEAK = LOAM.with_(k=0.5 * LOAM.k, c=0.5 * LOAM.c, name="weak loam")
#: the weaker track of the left/right split: Wong's clayey soil (Tab. 2.3), lower c and phi
CLAY = terrain.SOILS["clayey_soil"]
MEAN = {"k": 1.0, "n": LOAM.n, "c": LOAM.c, "phi": LOAM.phi, "K": LOAM.K}
SAMPLES_CSV = "scenarios/data/example_soil_samples.csv"
EXAMPLE = "scenarios/data/example_terrain.toml"

#: a short tow test: throttle open in 1 s, braking from 5 s at 30 kN/s
SHORT = dict(drive_off_time=1.0, hold_time=1.0, max_time=15.0,
             brake=BrakeTruck(start_distance=None, start_time=5.0, force_rate=3e4))


def spec(**kw):
    base = dict(mean=MEAN, spread={"k": 0.3, "c": 0.3}, correlation_length=1.0,
                cell_size=0.1, cross_correlation=1.0)
    base.update(kw)
    return FieldSpec(**base)


# ----------------------------------------------------------------- the random field
def test_ar1_field_has_the_exponential_correlation_and_unit_variance():
    f = spec()
    z = f.gaussian(200_000, 0, seed=3)[0, :, 0]
    rho = math.exp(-0.1 / 1.0)
    for lag in (1, 5, 10):
        r = np.corrcoef(z[:-lag], z[lag:])[0, 1]
        assert r == pytest.approx(rho ** lag, abs=0.02)        # exp(-lag h / l_c)
    assert np.var(z) == pytest.approx(1.0, abs=0.06)           # stationary from cell 0
    assert np.mean(z) == pytest.approx(0.0, abs=0.06)


def test_left_right_and_parameter_correlations_are_the_given_ones():
    C = np.eye(5)
    C[0, 2] = C[2, 0] = 0.6                                     # k and c
    f = spec(cross_correlation=0.4, correlation=C)
    z = f.gaussian(100_000, 0, seed=4)
    assert np.corrcoef(z[0, :, 0], z[1, :, 0])[0, 1] == pytest.approx(0.4, abs=0.03)
    assert np.corrcoef(z[0, :, 0], z[0, :, 2])[0, 1] == pytest.approx(0.6, abs=0.03)
    assert np.corrcoef(z[0, :, 0], z[0, :, 1])[0, 1] == pytest.approx(0.0, abs=0.03)


def test_transforms_give_the_mean_and_spread_and_stay_inside_the_bounds():
    f = spec(spread={"k": 0.3, "n": 1.0, "phi": 1.0, "c": 0.3, "K": 0.2},
             correlation_length=0.1)      # h = l_c: nearly independent cells
    v = f.values(f.gaussian(200_000, 0, seed=5)[0])
    # log-normal: mean mu and coefficient of variation v exactly
    assert np.mean(v["k"]) == pytest.approx(1.0, rel=0.01)
    assert np.std(v["k"]) / np.mean(v["k"]) == pytest.approx(0.3, rel=0.03)
    assert np.mean(v["c"]) == pytest.approx(LOAM.c, rel=0.01)
    # logistic: median mu; no value on or beyond a bound even at a spread of 1
    assert np.median(v["n"]) == pytest.approx(LOAM.n, rel=0.02)
    assert 0.0 < v["n"].min() and v["n"].max() < 2.0
    assert 0.0 < v["phi"].min() and v["phi"].max() < math.radians(60.0)


def test_a_mean_on_a_bound_cannot_spread():
    with pytest.raises(ValueError, match="phi"):
        spec(mean={**MEAN, "phi": 0.0}, spread={"phi": 0.1})


def test_correlation_from_samples_is_that_of_the_transformed_columns():
    table, _ = read_samples_file(SAMPLES_CSV)
    C = correlation_from_samples(table)
    direct = np.corrcoef(np.log(table["k"]), np.log(table["c"]))[0, 1]
    assert C[0, 2] == pytest.approx(direct, rel=1e-12)
    # n lies in (0, 2) (terrain.random_field.BOUNDED): its Gaussian is logit(n / 2), by hand
    logit_n = np.log(table["n"] / (2.0 - table["n"]))
    assert C[0, 1] == pytest.approx(np.corrcoef(np.log(table["k"]), logit_n)[0, 1], rel=1e-12)
    assert np.array_equal(C, C.T) and np.all(np.diag(C) == 1.0)


def test_correlation_from_samples_gives_back_the_correlation_of_the_gaussians():
    """Big sample: Gaussians with a known correlation rho (numpy's generator, not the
    code under test), made into k (log-normal) and n, phi (logistic on their bounds) by
    hand; the correlation read back is that of the Gaussians (to rounding, the inverse
    transforms are exact) and rho within 4 of its standard errors, (1 - rho^2)/sqrt(N)."""
    rho, N = {"k-n": 0.6, "k-phi": -0.4, "n-phi": 0.0}, 20_000
    cov = np.array([[1.0, rho["k-n"], rho["k-phi"]], [rho["k-n"], 1.0, rho["n-phi"]],
                    [rho["k-phi"], rho["n-phi"], 1.0]])
    z = np.random.default_rng(7).multivariate_normal(np.zeros(3), cov, size=N).T
    logistic = 1.0 / (1.0 + np.exp(-z))
    table = {"k": 1.5e6 * np.exp(0.3 * z[0]), "n": 2.0 * logistic[1],
             "phi": math.radians(60.0) * logistic[2]}
    C = correlation_from_samples(table)
    k, n, phi = 0, 1, 3                                    # PARAMETERS order
    for (a, b), (i, j) in zip(((0, 1), (0, 2), (1, 2)), ((k, n), (k, phi), (n, phi))):
        assert C[i, j] == pytest.approx(np.corrcoef(z[a], z[b])[0, 1], abs=1e-9)
    for (i, j), r in zip(((k, n), (k, phi), (n, phi)), rho.values()):
        assert C[i, j] == pytest.approx(r, abs=4 * (1 - r * r) / math.sqrt(N))
    assert C[0, 2] == C[0, 4] == 0.0                       # c and K absent: identity


def field_map(seed=1, **kw):
    return TerrainMap(field=spec(**kw), field_soil=LOAM, seed=seed, name="field")


def test_field_ahead_does_not_depend_on_how_far_the_track_reaches():
    m = field_map()
    short = m.track("left", 0.375, -10.0, 50.0).at(np.arange(-9.95, 49.9, 0.1))["k"]
    long = field_map().track("left", 0.375, -20.0, 120.0).at(np.arange(-9.95, 49.9, 0.1))["k"]
    assert np.array_equal(short, long)


def test_same_seed_same_field_and_other_seed_other_field():
    x = np.arange(0.05, 30.0, 0.1)
    a = field_map(7).track("right", 0.375, 0.0, 30.0).at(x)["c"]
    b = field_map(7).track("right", 0.375, 0.0, 30.0).at(x)["c"]
    c = field_map(8).track("right", 0.375, 0.0, 30.0).at(x)["c"]
    assert np.array_equal(a, b) and not np.allclose(a, c)
    kids = sample_maps(field_map(7), 3)
    vals = [m.track("left", 0.375, 0.0, 30.0).at(x)["k"] for m in kids]
    assert not np.allclose(vals[0], vals[1])
    again = sample_maps(field_map(7), 5)[1].track("left", 0.375, 0.0, 30.0).at(x)["k"]
    assert np.array_equal(vals[1], again)      # spawn child i does not depend on N


# --------------------------------------------------------- the soil over a contact
def two_patches(boundary=8.0, left=LOAM, right=None):
    patches = [Patch(-100.0, boundary, "both", LOAM), Patch(boundary, 1000.0, "both", WEAK)]
    if right is not None:
        patches = [Patch(-100.0, 1000.0, "left", left), Patch(-100.0, 1000.0, "right", right)]
    return TerrainMap(patches=tuple(patches), name="two patches")


def test_a_contact_over_two_soils_keeps_their_multipass_coefficient():
    """Saarilahti's a (terrain.multipass) is averaged over the contact like the other
    soil parameters: two soils with a = 2 and 3, half the contact on each, give 2.5,
    not the default 3.5 of a Soil built without it."""
    soft, firm = LOAM.with_(multipass=2.0), WEAK.with_(multipass=3.0)
    m = TerrainMap(patches=(Patch(-100.0, 8.0, "both", soft), Patch(8.0, 1000.0, "both", firm)),
                   name="two multipass soils")
    t = m.track("left", 0.375, -20.0, 50.0)
    assert t.over(7.8, 8.2).multipass == pytest.approx(2.5, rel=1e-12)
    assert t.over(7.9, 8.3).multipass == pytest.approx(0.25 * 2.0 + 0.75 * 3.0, rel=1e-12)


def test_contact_average_is_the_box_average_of_the_step():
    t = two_patches().track("left", 0.375, -20.0, 50.0)
    L, xb = 0.4, 8.0
    k1, k2 = LOAM.k, WEAK.k
    for x in np.linspace(xb - L, xb, 9):
        share = (x + L - xb) / L                       # part of [x, x + L] on the weak soil
        soil = t.over(x, x + L)
        assert soil.k == pytest.approx(k1 + share * (k2 - k1), rel=1e-12)
        assert soil.c == pytest.approx(LOAM.c + share * (WEAK.c - LOAM.c), rel=1e-12)
    assert t.over(2.0, 2.0 + L) is LOAM                # inside one patch: that soil itself
    assert t.over(9.0, 9.0 + L) is WEAK
    assert isinstance(t.over(7.9, 8.3), MixedSoil)


def test_a_patch_boundary_ramps_in_over_the_contact_not_in_one_step():
    """A wheel at fixed height moved across a boundary by v h per step (test speed
    1.1 m/s, step 5 ms): its normal force goes from the loam value to the weak-soil
    value over about L / (v h) steps; without the average it would jump in one."""
    setups = wheel_setups(MAN_451, 2.5e5)
    contact = VaryingSoil(two_patches(8.0), x_min=-20.0, x_max=50.0).bind(setups)
    z = 0.5 * MAN_451.tire.diameter - 0.10                  # 10 cm penetration
    dx = 1.1 * 5e-3
    xs = np.arange(7.0, 9.0, dx)
    F = []
    for x in xs:
        st = contact.evaluate([x, x, x - 4.5, x - 4.5], [z] * 4, [0.0] * 4, [1.1] * 4,
                              [2.0] * 4)
        F.append(st.normal[0])
    F = np.array(F)
    L = contact.contact_window(0, 7.0, z)
    assert F[0] > F[-1] > 0.0                               # weaker soil: less support
    steps = np.abs(np.diff(F))
    assert steps.max() < 2.0 * (F[0] - F[-1]) * dx / L      # spread over L, not one step
    ramp = np.sum(steps > 1e-6 * F[0])
    assert 0.9 * L / dx <= ramp <= 1.1 * L / dx + 1          # the ramp lasts L / (v h) steps


def test_track_under_no_patch_and_no_base_is_an_error():
    m = TerrainMap(patches=(Patch(0.0, 10.0, "both", LOAM),), name="gap")
    with pytest.raises(ValueError, match="under no patch"):
        m.track("left", 0.375, -5.0, 20.0)


# ---------------------------------------------------------------------- runs
def test_one_patch_of_loam_runs_bit_for_bit_as_soil_loam(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text('[[patch]]\nfrom = -100.0\nto = 1000.0\nsoil = "loam"\n')
    uniform = TowTestSettings(soil=LOAM, inflation=7.5e5, soil_name="loam", **SHORT)
    m = terrain_file.load_terrain(f)
    mapped = dataclasses.replace(uniform, soil=m.reference_soil, terrain_map=m)
    a, b = run_tow_test(uniform, progress=False), run_tow_test(mapped, progress=False)
    skip = {"wall_time_s", "real_time_factor", "terrain"}
    physics = {k: v for k, v in a.summary.items() if k not in skip}
    assert physics == {k: v for k, v in b.summary.items() if k not in skip}
    for name, col in a.log.items():
        assert np.array_equal(col, b.log[name]), name
    assert b.summary["terrain"]["patches_crossed"] == [0]
    assert np.all(b.log["k_FL"] == LOAM.k) and np.all(b.log["patch_RR"] == 0)


def field_run(seed):
    m = TerrainMap(field=spec(spread={"k": 0.3, "c": 0.3}, correlation_length=2.0),
                   field_soil=LOAM, seed=seed, name="field")
    s = TowTestSettings(soil=LOAM, inflation=7.5e5, terrain_map=m, **SHORT)
    return run_tow_test(s, progress=False)


def test_random_field_run_repeats_with_its_seed_and_differs_with_another():
    a, b, c = field_run(11), field_run(11), field_run(12)
    assert np.array_equal(a.log["rope_force"], b.log["rope_force"])
    assert a.summary["traction_N"] == b.summary["traction_N"]
    assert not np.array_equal(a.log["k_FL"], c.log["k_FL"])
    assert a.summary["traction_N"] != c.summary["traction_N"]


def test_ruts_are_deeper_on_the_weaker_patch_as_the_steady_state_says():
    from terrain.sinkage import unloaded_depth
    # no braking: the truck drives on at its test speed over loam, then weak loam from 6 m
    s = TowTestSettings(soil=LOAM, inflation=2.5e5, terrain_map=two_patches(6.0),
                        drive_off_time=1.0, max_time=13.0, hold_time=1.0,
                        brake=BrakeTruck(start_distance=None, start_time=100.0))
    model, contact = build_model(s)
    sim = model.run(13.0)
    assert sim.distance[-1] > 12.0
    x, d = contact.rut_profile(0)                            # FL, loaded depth
    firm, soft = (x > 2.0) & (x < 5.0), (x > 8.0) & (x < 11.0)
    load = MAN_451.static_wheel_loads()[0]
    slip = float(np.mean(sim.slip_front[sim.time > 3.0]))
    for where, soil in ((firm, LOAM), (soft, WEAK)):
        steady = terrain.solve_wheel(soil, MAN_451.tire, load, 2.5e5, slip)
        assert np.mean(d[where]) == pytest.approx(float(steady.rut_depth), rel=0.10)
    assert np.mean(d[soft]) > 1.15 * np.mean(d[firm])
    # the measured (rebounded) rut remembers the soil it was made in, cell by cell
    _, du = contact.rut_profile(0, unloaded=True)
    for where, soil in ((firm, LOAM), (soft, WEAK)):
        want = unloaded_depth(soil.k, soil.n, soil.reload_base, soil.reload_slope, d[where])
        assert np.allclose(du[where], want, rtol=1e-12)


def split_settings(**kw):
    return TowTestSettings(soil=LOAM, inflation=2.5e5, terrain_map=two_patches(right=CLAY),
                           **{**SHORT, **kw})


def test_split_soil_wheel_on_the_weaker_side_has_the_smaller_U_max():
    model, contact = build_model(split_settings())
    assert contact.wheels[0].soil is LOAM and contact.wheels[1].soil is CLAY   # FL, FR
    load = MAN_451.static_wheel_loads()[0]
    U = [float(terrain.solve_wheel(contact.wheels[i].soil, MAN_451.tire, load, 2.5e5,
                                   1.0).circumferential_force) for i in (0, 1)]
    assert U[1] < U[0]
    # in the time domain, at the standstill with spinning front wheels (locked axle)
    sim = model.run(15.0)
    end = sim.time > sim.time[-1] - 0.5
    U_FL, U_FR = (float(np.mean(sim.circumferential[end, i])) for i in (0, 1))
    assert sim.stopped and U_FR < U_FL
    for i, u in ((0, U_FL), (1, U_FR)):
        Fz = float(np.mean(sim.normal[end, i]))
        steady = terrain.solve_wheel(contact.wheels[i].soil, MAN_451.tire, Fz, 2.5e5, 1.0,
                                     rut_depth=0.0)
        assert u == pytest.approx(float(steady.circumferential_force), rel=0.15)


def test_locked_front_differential_pulls_more_than_an_open_one_on_split_soil(tmp_path):
    """Left loam, right clayey soil: the open front differential gives both front wheels
    the same torque, so the weaker wheel's U_max limits the axle; the locked one adds
    both wheels' U at one slip.  Needs the truck file's per-axle ``differential`` key
    (N-axle truck branch: vehicle/data/man_451_test.toml, front axle first)."""
    from pathlib import Path
    from vehicle.spec import TruckSpec
    path = Path("vehicle/data/man_451_test.toml")
    text = path.read_text()
    f = tmp_path / "open_front.toml"
    f.write_text(text.replace('differential = "locked"', 'differential = "open"', 1))
    locked_truck, open_truck = TruckSpec.from_toml(path), TruckSpec.from_toml(f)
    locked = run_tow_test(split_settings(truck=locked_truck, hold_time=2.0), progress=False)
    opened = run_tow_test(split_settings(truck=open_truck, hold_time=2.0), progress=False)
    assert locked.summary["traction_N"] > opened.summary["traction_N"]


# --------------------------------------------------------------- command line
def test_cli_tow_test_on_the_example_terrain(tmp_path):
    out = tmp_path / "out"
    code = cli.main(["tow-test", "--terrain", EXAMPLE, "--out", str(out), "--no-progress",
                     "--max-time", "22", "--brake-distance", "10", "--brake-rate", "3e4",
                     "--drive-off-time", "1"])
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["soil"] == "example test way"
    assert s["terrain"]["patches"][0]["crossed_by"] == ["FL", "RL"]     # left track only
    assert s["terrain"]["random_field"]["seed"] == 1
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert {"k_FL", "c_FR", "patch_RL"} <= set(header)
    assert (out / "time_history.png").stat().st_size > 0


@pytest.mark.parametrize("text, words", [
    ('soil = "loam"\n[[patch]]\nfrom = 5\nto = 2\nsoil = "sand"\n', ["patch 1", "to", "2"]),
    ('soil = "loam"\n[[patch]]\nfrom = 1\nto = 2\nsoil = "mud"\n', ["patch 1", "mud"]),
    ('soil = "loam"\n[[patch]]\nfrom = 1\nto = 2\ntrack = "middle"\nsoil = "sand"\n',
     ["track", "middle"]),
    ('soil = "loam"\nfoo = 1\n', ["unknown", "foo"]),
    ('name = "empty"\n', ["no soil at all"]),
    ('[random]\nsoil = "loam"\ncorrelation_length = 2.0\nspread = { k = 1.5 }\n',
     ["spread.k", "1.5", "[0, 1]"]),
    ('[random]\nsoil = "loam"\ncorrelation_length = -1\n', ["correlation_length", "-1"]),
    ('soil = "loam"\n[random]\nsoil = "loam"\ncorrelation_length = 2\n', ["not both"]),
    ('[random]\nsoil = "loam"\ncorrelation_length = 2\nsamples_file = "nope.csv"\n',
     ["samples_file", "nope.csv", "does not exist"]),
    ('[[patch]]\nfrom = 0\nto = 2\nsoil = { k = 1e6, n = 0.5, c = 1e4, phi_deg = 90, K = 0.02 }\n',
     ["patch 1", "phi"]),
])
def test_bad_terrain_file_is_one_line_and_exit_2(tmp_path, capsys, text, words):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    code = cli.main(["tow-test", "--terrain", str(f), "--out", str(tmp_path / "o"),
                     "--no-progress", "--max-time", "5", "--drive-off-time", "1"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    for w in words:
        assert w in err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------- Monte Carlo
def test_field_monte_carlo_is_the_same_serial_and_on_dask(tmp_path, dask_cluster,
                                                          short_brake):
    brake = short_brake(MAN_451)            # a shorter test procedure, recorded
    common = ["monte-carlo", "--method", "tow-test", "--terrain", EXAMPLE, "--samples", "2",
              "--pressures", "7.5", "--no-progress", "--brake-distance",
              repr(brake.start_distance), "--brake-rate", repr(brake.force_rate)]
    assert cli.main([*common, "--out", str(tmp_path / "serial"), "--workers", "1"]) == 0
    ref = (tmp_path / "serial" / "samples.csv").read_text()
    assert cli.main([*common, "--out", str(tmp_path / "dask"), "--dask", dask_cluster]) == 0
    assert (tmp_path / "dask" / "samples.csv").read_text() == ref
    rows = [r.split(",") for r in ref.splitlines()]
    T = rows[0].index("traction_N")
    assert rows[1][T] != rows[2][T]                      # two fields, two results
    s = json.loads((tmp_path / "serial" / "percentiles.json").read_text())
    assert s["distribution"]["kind"] == "random field" and s["seed"] == 1
    assert s["brake"]["start_distance_m"] == brake.start_distance
    assert s["brake"]["force_rate_N_s"] == brake.force_rate


def test_field_monte_carlo_needs_a_field_and_the_tow_test(tmp_path, capsys):
    f = tmp_path / "plain.toml"
    f.write_text('soil = "loam"\n')
    base = ["monte-carlo", "--terrain", str(f), "--samples", "2", "--out", str(tmp_path / "o")]
    assert cli.main([*base, "--method", "tow-test"]) == 2
    assert "no [random] field" in capsys.readouterr().err
    assert cli.main([*base, "--method", "steady"]) == 2
    assert "--method tow-test" in capsys.readouterr().err


def test_replay_on_a_one_patch_terrain_is_the_replay_on_the_soil(tmp_path):
    """The settings of ``tow-test --replay`` from the command line, with ``--soil`` and
    with ``--terrain`` (scenarios.cli.tow_test), replayed in this process without
    writing the outputs (other tests write a replay's folder)."""
    from scenarios.cli.tow_test import settings_from_args
    from scenarios.replay import read_record, run_replay
    f = tmp_path / "t.toml"
    f.write_text('[[patch]]\nfrom = -100.0\nto = 1000.0\nsoil = "loam"\n')
    record = "scenarios/data/example_record.csv"
    common = ["tow-test", "--replay", record, "--no-progress", "--out", str(tmp_path / "o")]
    parser = cli.build_parser()
    a, b = (run_replay(settings_from_args(parser.parse_args([*common, *args])),
                       read_record(record), progress=False).summary
            for args in (["--soil", "loam"], ["--terrain", str(f)]))
    skip = {"wall_time_s", "real_time_factor", "terrain", "soil", "settings", "provenance"}
    assert {k: v for k, v in a.items() if k not in skip} == \
        {k: v for k, v in b.items() if k not in skip}
    assert b["terrain"]["patches_crossed"] == [0]


def test_the_random_field_is_sized_to_the_run_and_checked_before_allocating(tmp_path,
                                                                            capsys):
    """The field covers the track the truck can cover in --max-time at its top speed
    (not a fixed 400 m), and a field too large for memory is refused before it is
    drawn: one line naming --max-time and the cell size, exit 2, nothing written."""
    from scenarios import tow_test
    from vehicle.driveline import Driveline
    fine = tmp_path / "fine.toml"
    fine.write_text(Path(EXAMPLE).read_text().replace("cell_size = 0.1 ", "cell_size = 0.001")
                    .replace('"example_soil_samples.csv"',
                             f'"{Path(SAMPLES_CSV).resolve().as_posix()}"'))
    m = terrain_file.load_terrain(str(fine))
    v_max = Driveline(MAN_451.driveline).no_load_axle_speed * 0.5 * MAN_451.tire.diameter
    length = 1.2 * v_max * 1000.0 + 10.0 + MAN_451.wheelbase + 10.0
    need = m.field.cells(length) * tow_test.FIELD_BYTES_PER_CELL
    assert need > tow_test.FIELD_MEMORY_LIMIT        # --max-time 1000 s at 1 mm: too large
    out = tmp_path / "out"
    code = cli.main(["tow-test", "--terrain", str(fine), "--max-time", "1000", "--out",
                     str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "--max-time 1000 s" in err[0] and "cell_size = 0.001 m" in err[0]
    assert not out.exists()
    # a short run's field ends a little beyond what the truck can reach
    settings = TowTestSettings(soil=m.reference_soil, inflation=7.5e5, terrain_map=m,
                               max_time=5.0)
    model, contact = build_model(dataclasses.replace(
        settings, terrain_map=terrain_file.load_terrain(EXAMPLE)))
    assert contact.terrain.x_max == pytest.approx(1.2 * v_max * 5.0 + 10.0)



def _run_on_field(tmp_path, capsys, random_table: str, max_time: str):
    """``tow-test --terrain`` on a file holding the ``[random]`` table given:
    (exit status, stderr lines, summary.json or None, output folder)."""
    f = tmp_path / "field.toml"
    f.write_text(random_table)
    out = tmp_path / "out"
    code = cli.main(["tow-test", "--terrain", str(f), "--max-time", max_time, "--out",
                     str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    summary = out / "summary.json"
    return code, err, json.loads(summary.read_text()) if summary.is_file() else None, out


def _assert_invalid_test(code, err, summary, reason_pattern: str) -> None:
    """Exit 4, one stderr line: the invalid-test line around a reason matching
    ``reason_pattern`` (a regular expression), the reason also in summary.json."""
    assert code == 4 and len(err) == 1, err
    assert re.fullmatch(r"softsoil tow-test: invalid test: " + reason_pattern +
                        r' \(summary\.json: "valid": false\)', err[0]), err[0]
    assert summary["valid"] is False and summary["invalid_reason"] in err[0]


def test_a_truck_digging_in_on_a_random_field_is_an_invalid_test(tmp_path, capsys):
    """Issue 15, item 5: a truck digging in on a valid random field (Wong's clayey soil
    as its mean, on which the test truck spins in place from the start) ends as on
    uniform soil: an invalid test, exit 4, outputs written with "valid": false, and
    the uniform soil's one line (not "simulation stopped", exit 3, nothing written)."""
    from scenarios.manoeuvre import Standstill
    code, err, s, out = _run_on_field(
        tmp_path, capsys, '[random]\nsoil = "clayey_soil"\n'
        'spread = { k = 0.2, n = 0.03, c = 0.2, phi = 0.05, K = 0.1 }\n'
        'correlation_length = 3.0\ncell_size = 0.1\ncross_correlation = 0.5\n', "20")
    # the uniform soil's line, word for word but for the numbers (scenarios.manoeuvre)
    _assert_invalid_test(code, err, s, r"the truck dug in place before the brake start: its "
                         r"driven wheels spun \(slip > 0\.9\) from t = [0-9.]+ s for 5 s "
                         r"while it travelled [-+][0-9.]+ cm")
    assert s["terrain"]["random_field"]
    assert s["model_time_s"] < Standstill.dig_in_time + 3.0 < s["max_time_s"]
    assert (out / "log.csv").is_file()


def test_a_wheel_sinking_to_its_axle_on_a_random_field_is_an_invalid_test(tmp_path, capsys):
    """Issue 15, item 5, as it reproduced: on a valid random field of loam with a wide
    spread of k (CV 1, correlation length 1 m, seed 2) the front-right wheel meets a
    spot that cannot carry it and sinks to its axle at x = 2.6 m.  That is the truck
    digging in, an invalid test (exit 4, outputs written, the invalid-test line), not
    "simulation stopped ... diverged" (exit 3, nothing written) as before."""
    code, err, s, out = _run_on_field(
        tmp_path, capsys, '[random]\nsoil = "loam"\n'
        'spread = { k = 1.0, n = 0.03, c = 0.3, phi = 0.05, K = 0.1 }\n'
        'correlation_length = 1.0\ncell_size = 0.1\nseed = 2\ncross_correlation = 0.5\n',
        "6")
    _assert_invalid_test(code, err, s, r"the truck dug in at t = [0-9.]+ s: wheel \w+ sank "
                         r"[0-9.]+ m below z = 0 \(limit [0-9.]+ m\) at x = [0-9.]+ m "
                         r"\(the soil there cannot carry it\)")
    assert s["stopped"] is False and s["model_time_s"] < s["max_time_s"]
    assert (out / "log.csv").is_file() and (out / "time_history.png").is_file()
