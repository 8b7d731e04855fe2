"""``softsoil calibrate``: measured rows made by the model itself at known parameter
values (a round trip by design: it tests the fit, not the model) (plus seeded Gaussian noise) give those values back within their stated
standard errors, and the errors are honest over many seeds; parameters the data
cannot tell apart, more parameters than data and unknown names are refused with
one line (exit 2); the outputs, and ``--calibration`` on the other commands.

Known values: the built-in paper soils (terrain.SOILS: loam and sand, ORIS/IKK
paper Tab. 1) on the MAN 451, 7.5 / 2.5 / 1.5 bar, paper model.
"""
import json
import math
from dataclasses import fields, replace

import numpy as np
import pytest

import terrain
from scenarios import calibration_fit as cal_mod
from scenarios.io import calibration_file as calibration
from scenarios import cli
from scenarios.pressure_study import read_measured
from vehicle.spec import MAN_451
from vehicle.tire import Tire

PRESSURES = (7.5, 2.5, 1.5)
SOILS = {s: terrain.SOILS[s] for s in ("loam", "sand")}
LOAM = SOILS["loam"]
TRUTH = {"loam.k": LOAM.k, "loam.c": LOAM.c, "loam.phi": LOAM.phi}
#: the start: k +50 %, c +100 %, phi -40 % off the truth (each more than 3 stderr)
START = {"loam.k": 1.5 * LOAM.k, "loam.c": 2.0 * LOAM.c, "loam.phi": 0.6 * LOAM.phi}
NOISE = 300.0   # N, sd of the synthetic scatter on U and T


def rows(seed=1, noise=NOISE, pressures=PRESSURES, soils=SOILS):
    return cal_mod.synthetic_rows(soils, MAN_451, pressures, noise, seed)


def write_rows(path, data):
    cols = ("soil", "inflation_bar", "method", "circumferential_force_N",
            "rolling_resistance_N", "traction_N")
    lines = ["# made by the model (test data, not measured)", ",".join(cols)]
    lines += [",".join(str(r[c]) for c in cols) for r in data]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def fitted():
    """loam.k, loam.c, loam.phi from 3 pressures x 2 soils, from a start off the truth."""
    return cal_mod.calibrate(rows(), SOILS, MAN_451, list(TRUTH), START)


# -- recovery ----------------------------------------------------------------------

def test_recovers_loam_k_c_phi_within_3_stderr_from_a_perturbed_start(fitted):
    """A round trip by design: rows made by the model at the truth, fitted by the same
    model, give the truth back (the fit and its errors are tested, not the model)."""
    for name, true in TRUTH.items():
        value, err = fitted[name], fitted.stderr_of(name)
        assert abs(value - true) < 3.0 * err, (name, value, err, true)
        assert abs(fitted.initial[fitted.names.index(name)] - true) > 3.0 * err  # moved
    # only the loam rows enter (3 pressures x U, T), 3 parameters
    assert fitted.points == 6 and fitted.dof == 3
    assert [r["fitted"] for r in fitted.rows] == [True] * 3 + [False] * 3
    # the scatter was 300 N; sigma is 1000 N: s estimates 0.3 (chi^2 with 3 dof)
    assert 0.05 < fitted.residual_scale < 0.8
    assert fitted.condition < cal_mod.CONDITION_LIMIT


def test_noise_free_rows_are_fitted_exactly():
    cal = cal_mod.calibrate(rows(noise=0.0), SOILS, MAN_451, list(TRUTH), START)
    for name, true in TRUTH.items():
        assert cal[name] == pytest.approx(true, rel=1e-6)
    assert cal.rms_N < 1e-3


def test_standard_errors_are_honest_over_many_seeds():
    """Over 10 noisy data sets (loam at 5 pressures: 10 data, 7 degrees of freedom)
    the truth lies within one stated standard error about 65 % of the time (t with
    7 dof) and within two about 91 %: the errors are neither too small nor too large."""
    loam = {"loam": LOAM}
    z = []
    for seed in range(100, 110):
        data = rows(seed=seed, pressures=(7.5, 5.0, 3.5, 2.5, 1.5), soils=loam)
        cal = cal_mod.calibrate(data, loam, MAN_451, list(TRUTH))
        z.append([abs(cal[n] - v) / cal.stderr_of(n) for n, v in TRUTH.items()])
    z = np.array(z)
    assert 0.4 < (z < 1).mean() < 0.9, z
    assert (z < 2).mean() >= 0.75, z
    assert np.all(z < 5), z


def test_tire_and_soil_parameters_together():
    """A tire field (found generically) and a soil field of each soil."""
    truth = {"loam.k": LOAM.k, "sand.k": SOILS["sand"].k,
             "tire.stiffness_slope": MAN_451.tire.stiffness_slope}
    start = {n: 1.3 * v for n, v in truth.items()}
    cal = cal_mod.calibrate(rows(seed=5), SOILS, MAN_451, list(truth), start)
    for name, true in truth.items():
        assert abs(cal[name] - true) < 3.0 * cal.stderr_of(name), name
    assert all(r["fitted"] for r in cal.rows)     # a tire parameter: every row
    assert cal.truck.tire.stiffness_slope == cal["tire.stiffness_slope"]
    assert MAN_451.tire.stiffness_slope == truth["tire.stiffness_slope"]   # untouched


def test_extended_model_soil_parameters_are_recovered():
    """c enters the extended model twice (the shear and the bow wave's cohesion term):
    from extended-model rows it is recovered; gamma enters only the bow wave's weight
    term, a few per cent of it on these soils, so the data do not determine it and a
    fit of it is refused."""
    data = cal_mod.synthetic_rows(SOILS, MAN_451, PRESSURES, NOISE, 3, model="extended")
    cal = cal_mod.calibrate(data, SOILS, MAN_451, ["loam.c"], {"loam.c": 1.3 * LOAM.c},
                            model="extended")
    assert abs(cal["loam.c"] - LOAM.c) < 3.0 * cal.stderr_of("loam.c")
    with pytest.raises(ValueError, match=r"loam\.gamma"):
        cal_mod.calibrate(data, SOILS, MAN_451, ["loam.gamma", "loam.c"],
                          {"loam.gamma": 1.3 * LOAM.gamma, "loam.c": 1.3 * LOAM.c},
                          model="extended")


# -- refusals ----------------------------------------------------------------------

def test_parameters_the_data_cannot_tell_apart_are_refused():
    """At one pressure the rigid-plate stiffness c_z0 + c_zp p_i is one number: its
    two parameters act only as that sum (both soils, 4 data, 2 parameters)."""
    one = [r for r in rows() if r["inflation_bar"] == 2.5]
    with pytest.raises(ValueError, match=r"cannot tell apart tire\.stiffness_base .*"
                                         r"tire\.stiffness_slope .*condition number"):
        cal_mod.calibrate(one, SOILS, MAN_451, ["tire.stiffness_base", "tire.stiffness_slope"])
    # the same pair is separable at three pressures
    cal = cal_mod.calibrate(rows(), SOILS, MAN_451, ["tire.stiffness_base",
                                                    "tire.stiffness_slope"])
    assert cal.condition < cal_mod.CONDITION_LIMIT


def test_a_parameter_the_steady_state_does_not_see_is_refused():
    # gamma enters the bulldozing term only (extended model); the tire damping only
    # the time domain
    for name in ("loam.gamma", "tire.vertical_damping"):
        with pytest.raises(ValueError, match=rf"do not depend on {name}"):
            cal_mod.calibrate(rows(), SOILS, MAN_451, [name])


def test_more_parameters_than_data_is_refused():
    one = [r for r in rows() if r["soil"] == "loam" and r["inflation_bar"] == 7.5]
    with pytest.raises(ValueError, match=r"3 parameter\(s\) but .* only 2 datum"):
        cal_mod.calibrate(one, SOILS, MAN_451, list(TRUTH))


@pytest.mark.parametrize("args, message", [
    (["--fit", "loam.kk"], "'kk' is not a numeric field of soil 'loam'"),
    (["--fit", "clay.k"], "soil 'clay' is unknown"),
    (["--fit", "tire.nothing"], "'nothing' is not a numeric field of the tire"),
    (["--fit", "loamk"], "is not of the form"),
    (["--fit", "lll_dry_sand.k"], "soil 'lll_dry_sand' has no measured row"),
    (["--fit", "loam.k", "loam.k"], "names 'loam.k' twice"),
    (["--fit", "loam.k", "--start", "loam.k=-1"], "must be > 0"),
    (["--fit", "loam.k", "--start", "loam.c=1"], "--start 'loam.c' is not among"),
    (["--fit", "loam.k", "--sigma", "0"], "--sigma = 0.0 N is outside"),
    (["--fit", "loam.gamma"], "do not depend on loam.gamma"),
    (["--fit", "loam.k", "--brake-rate", "3e4"], "they cannot go with --no-check"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, args, message):
    measured = write_rows(tmp_path / "m.csv", rows())
    code = cli.main(["calibrate", "--measured", str(measured), "--no-check", *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_a_brake_distance_inside_the_wheelbase_is_refused_before_the_fit(tmp_path, capsys):
    measured = write_rows(tmp_path / "m.csv", rows())
    code = cli.main(["calibrate", "--measured", str(measured), "--fit", "loam.k",
                     "--brake-distance", "1"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "--brake-distance = 1.0 m is outside the valid range" in err
    assert f"[{MAN_451.wheelbase + 1.0:g}, " in err


def test_a_measured_soil_that_is_unknown_is_refused(tmp_path, capsys):
    data = rows()
    data[0] = dict(data[0], soil="clay")
    code = cli.main(["calibrate", "--measured", str(write_rows(tmp_path / "m.csv", data)),
                     "--fit", "loam.k", "--no-check"])
    assert code == 2 and "soil 'clay' is unknown" in capsys.readouterr().err


# -- the parameter list --------------------------------------------------------------

def test_list_names_every_numeric_soil_and_tire_field_with_its_unit(capsys):
    assert cli.main(["calibrate", "--list"]) == 0
    text = capsys.readouterr().out
    listed = {ln.split()[0]: ln.split()[2] for ln in text.splitlines()[1:]}
    tire = MAN_451.tire
    for f in fields(Tire):            # generic: a field added to Tire is listed too
        v = getattr(tire, f.name)
        if isinstance(v, float) and math.isfinite(v):
            assert f"tire.{f.name}" in listed
    assert listed["loam.phi"] == "rad" and listed["loam.k"] == "N/m^(2+n)"
    assert listed["tire.stiffness_slope"] == "N/m"  # "N/m per Pa", first word
    assert "sand.slip_sinkage" in listed and "loam.gamma" in listed
    assert f"{LOAM.c:g}" in text


def test_units_come_from_the_docstring_of_a_new_field():
    class Demo:
        """A demo.

        Parameters
        ----------
        a, b : float
            First [m] and second [Pa] thing.
        c : float
            Third [-], see [1].
        d : str
            Name.

        Notes
        -----
        e : not a parameter [kg]
        """
    assert calibration.docstring_units(Demo) == {"a": "m", "b": "Pa", "c": "-"}


# -- outputs and --calibration ---------------------------------------------------------

@pytest.fixture(scope="module")
def written(tmp_path_factory):
    base = tmp_path_factory.mktemp("cal")
    measured = write_rows(base / "m.csv", rows())
    out = base / "out"
    code = cli.main(["calibrate", "--measured", str(measured), "--fit", "loam.k", "loam.c",
                     "loam.phi", "tire.rolling_resistance_coefficient", "--no-check",
                     "--out", str(out)])
    assert code == 0
    return out


def test_out_writes_json_toml_and_figure(written):
    assert sorted(p.name for p in written.iterdir()) == [".softsoil-manifest.json", "calibration.json",
                                                       "calibration.png", "calibration.toml"]
    data = json.loads((written / "calibration.json").read_text())
    assert set(data["parameters"]) == {"loam.k", "loam.c", "loam.phi",
                                       "tire.rolling_resistance_coefficient"}
    for p in data["parameters"].values():
        assert p["stderr"] > 0 and set(p) >= {"value", "stderr", "initial"}
    assert data["parameters"]["loam.c"]["initial"] == LOAM.c
    assert len(data["rows"]) == 6 and data["rms_N"] > 0
    r = data["rows"][0]
    assert r["measured_R_N"] == pytest.approx(r["measured_U_N"] - r["measured_T_N"])
    assert r["model_R_N"] == pytest.approx(r["model_U_N"] - r["model_T_N"], rel=1e-9)
    # the rms is that of the fitted U and T in N
    res = [r[f"model_{q}_N"] - r[f"measured_{q}_N"] for r in data["rows"] for q in "UT"]
    assert data["rms_N"] == pytest.approx(math.sqrt(np.mean(np.square(res))))


def test_toml_is_a_soil_file_with_the_calibrated_values(written):
    data = json.loads((written / "calibration.json").read_text())
    soils = terrain.load_soils(written / "calibration.toml")
    assert set(soils) == {"loam"}
    for f in ("k", "c", "phi"):
        assert getattr(soils["loam"], f) == data["parameters"][f"loam.{f}"]["value"]
    assert soils["loam"].n == LOAM.n and soils["loam"].K == LOAM.K
    text = (written / "calibration.toml").read_text()
    assert "[tire]" in text and "rolling_resistance_coefficient = " in text


def from_the_file(written):
    """The loam and the tire that ``calibration.json`` of ``written`` gives, built here
    from its values (not by apply_calibration, the code under test)."""
    data = json.loads((written / "calibration.json").read_text())["parameters"]
    loam = replace(LOAM, **{f: data[f"loam.{f}"]["value"] for f in ("k", "c", "phi")})
    tire = replace(MAN_451.tire, rolling_resistance_coefficient=data[
        "tire.rolling_resistance_coefficient"]["value"])
    assert (loam.k, loam.c, loam.phi) != (LOAM.k, LOAM.c, LOAM.phi) and tire != MAN_451.tire
    return loam, tire


@pytest.mark.parametrize("name", ["calibration.json", "calibration.toml"])
def test_apply_calibration_sets_soil_and_tire_everywhere_the_truck_names_it(written, name):
    loam, tire = from_the_file(written)
    soils, truck = calibration.apply_calibration(written / name, dict(SOILS), MAN_451)
    assert soils["loam"] == loam                        # every field, the calibrated three
    assert soils["sand"] is SOILS["sand"]
    assert all(a.tire == tire for a in truck.axles)
    assert [a.tire.name for a in truck.axles] == [a.tire.name for a in MAN_451.axles]
    assert truck.tire.diameter == MAN_451.tire.diameter
    assert MAN_451.tire.rolling_resistance_coefficient == 0.008   # the registry is untouched


def test_a_calibration_of_another_tire_or_a_bad_file_is_refused(written, tmp_path, capsys):
    other = json.loads((written / "calibration.json").read_text())
    other["tire_designation"] = "20.5 R 25"
    (tmp_path / "other.json").write_text(json.dumps(other))
    (tmp_path / "empty.json").write_text("{}")
    for name, message in (("other.json", "are for the tire '20.5 R 25', the truck has "
                                         "'14.00 R 20'"),
                          ("empty.json", 'no "parameters" object'),
                          ("missing.json", "does not exist")):
        code = cli.main(["steady", "--soil", "loam", "--calibration", str(tmp_path / name)])
        err = capsys.readouterr().err
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_calibration_flag_on_steady(written, capsys):
    cal_file = str(written / "calibration.json")
    args = ["steady", "--soil", "loam", "--pressure", "2.5", "--load", "25000", "--json"]
    assert cli.main(args) == 0
    before = json.loads(capsys.readouterr().out)
    assert cli.main(args + ["--calibration", cal_file]) == 0
    after = json.loads(capsys.readouterr().out)
    loam, tire = from_the_file(written)
    expect = terrain.solve_wheel(loam, tire, 25000.0, 2.5e5, 1.0)
    for key in ("rolling_resistance", "circumferential_force", "sinkage", "deflection"):
        assert after[key] == pytest.approx(float(getattr(expect, key))), key   # k, c, phi, tire
    assert after["rolling_resistance"] != pytest.approx(before["rolling_resistance"])
    assert after["circumferential_force"] != pytest.approx(before["circumferential_force"])


def test_calibration_flag_on_tow_test_monte_carlo_and_pressure_study(written, monkeypatch):
    from scenarios.cli import monte_carlo as monte_carlo_cli, pressure_study as study_cli
    from scenarios.cli import tow_test as tow_test_cli
    from scenarios import pressure_study as study
    cal_file = str(written / "calibration.toml")
    loam, tire = from_the_file(written)
    parser = cli.build_parser()
    s = tow_test_cli.settings_from_args(parser.parse_args(
        ["tow-test", "--out", "x", "--calibration", cal_file]))
    assert s.soil == loam and all(a.tire == tire for a in s.truck.axles)
    m = monte_carlo_cli.settings_from_args(parser.parse_args(
        ["monte-carlo", "--out", "x", "--spread", "k=0.1", "--calibration", cal_file]))
    assert m.soil == loam and all(a.tire == tire for a in m.truck.axles)
    seen = {}

    def capture(cases, *a, **k):
        seen["cases"] = cases
        raise ValueError("stop here")
    monkeypatch.setattr(study, "run_study", capture)
    args = parser.parse_args(["pressure-study", "--out", str(written.parent / "ps"),
                              "--calibration", cal_file, "--workers", "1"])
    with pytest.raises(ValueError, match="stop here"):
        study_cli.run_command(args)
    by_soil = {c.soil_name: c.settings for c in seen["cases"]}
    assert by_soil["loam"].soil == loam and by_soil["sand"].soil == SOILS["sand"]
    assert all(a.tire == tire for c in by_soil.values() for a in c.truck.axles)


def test_with_tire_replaces_the_tire_on_every_axle():
    """The walk reaches every axle's tire of an N-axle truck (vehicle.spec.AxleSpec.tire)
    and leaves the rest alone."""
    from vehicle.spec import load_truck
    truck = load_truck("man-454")
    new = replace(truck.axles[0].tire, rolling_resistance_coefficient=0.03)
    out = calibration.with_tire(truck, new.name, new)
    assert [a.tire.rolling_resistance_coefficient for a in out.axles] == [0.03] * len(truck.axles)
    assert out.chassis == truck.chassis and len(out.axles) == 4


# -- the time-domain check and the example ---------------------------------------------

def test_time_domain_check_agrees_with_the_steady_state(short_brake):
    """The tow test at the calibrated values ends where the steady state at full slip
    is (the study's time-domain vs steady-state agreement, within 5 %), here with the
    shorter test procedure, which calibration.json records.  A round trip by design:
    both share the same wheel-soil code (terrain), so this checks the time
    integration and the end rule, not the soil law."""
    loam = {"loam": LOAM}
    data = rows(seed=2, pressures=(7.5, 1.5), soils=loam)
    cal = cal_mod.calibrate(data, loam, MAN_451, ["loam.k"], {"loam.k": 1.3 * LOAM.k})
    brake = short_brake(MAN_451)
    assert cal_mod.time_domain_check(cal, progress=False, brake=brake) == []
    assert cal.check_brake is brake
    recorded = cal_mod.summary(cal)["time_domain_check"]["brake"]
    assert (recorded["start_distance_m"], recorded["force_rate_N_s"]) == \
        (brake.start_distance, brake.force_rate)
    for r in cal.rows:
        assert r["time_domain_stopped"]
        for q in ("U", "T"):
            assert r[f"time_domain_{q}_N"] == pytest.approx(r[f"model_{q}_N"], rel=0.05), q


def test_example_measured_file_is_labelled_and_readable():
    text = cal_mod.EXAMPLE_MEASURED.read_text()
    assert text.startswith("# NOT MEASURED DATA")
    data = read_measured(cal_mod.EXAMPLE_MEASURED)
    assert {(r["soil"], r["inflation_bar"]) for r in data} == \
        {(s, p) for s in ("loam", "sand") for p in PRESSURES}
    for r in data:
        assert r["rolling_resistance_N"] == pytest.approx(
            r["circumferential_force_N"] - r["traction_N"], abs=0.11)
    # it is the model plus 300 N of noise: within 5 sd of the model
    model = cal_mod.steady_forces(MAN_451, LOAM, PRESSURES)
    loam = [r for r in data if r["soil"] == "loam"]
    assert np.all(np.abs(np.array([r["traction_N"] for r in loam]) - model["T"]) < 1500)
