"""The pressure study: the paper's trends, time domain vs steady state, and the
same numbers from every executor (serial, all cores, resumed, Dask)."""
import csv
import shutil

import pytest

import terrain
from scenarios import cli, study
from scenarios.executor import ProcessExecutor, SerialExecutor
from scenarios.tow_test import TowTestSettings
from vehicle.spec import MAN_451


def read_rows(folder):
    with open(folder / "study.csv") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in study.COLUMNS[3:]:
            r[k] = float(r[k])
        r["inflation_bar"] = float(r["inflation_bar"])
    return rows


def pick(rows, soil, method, key):
    sel = sorted((r for r in rows if r["soil"] == soil and r["method"] == method),
                 key=lambda r: -r["inflation_bar"])
    return [r[key] for r in sel]


@pytest.fixture(scope="module")
def default_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "default"
    assert cli.main(["pressure-study", "--out", str(out), "--no-progress"]) == 0
    return out, read_rows(out)


def test_writes_table_figures_and_statements(default_study):
    out, rows = default_study
    assert {(r["soil"], r["inflation_bar"], r["method"]) for r in rows} == {
        (s, p, m) for s in ("loam", "sand") for p in (7.5, 2.5, 1.5) for m in study.METHODS}
    for soil in ("loam", "sand"):
        assert (out / f"study_{soil}.png").stat().st_size > 10_000
    text = (out / "statements.md").read_text()
    assert "smaller on sand" in text
    verdicts = [line.rsplit("|", 2)[-2].strip() for line in text.splitlines()[4:]]
    assert verdicts.count("yes") >= 8 and "**no**" in verdicts
    for r in rows:
        if r["inflation_bar"] == 7.5:
            assert r["traction_pct"] == r["rolling_resistance_pct"] == 100.0


@pytest.mark.parametrize("method", study.METHODS)
@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_lower_pressure_raises_u_and_t_and_lowers_r(default_study, soil, method):
    rows = default_study[1]
    U = pick(rows, soil, method, "circumferential_force_N")
    R = pick(rows, soil, method, "rolling_resistance_N")
    T = pick(rows, soil, method, "traction_N")
    assert U[0] < U[1] < U[2] and T[0] < T[1] < T[2] and R[0] > R[1] > R[2]


KNOWN_DIFFERENCE = pytest.mark.xfail(strict=True, reason=(
    "known difference: in the time domain R falls by the same 31.8 % on loam and sand; the "
    "fall is set by the tire's deflection growth (the same estimated 14.00 R 20 law on "
    "both soils), and sand's larger n (0.79) offsets its lower cohesion, so the paper's "
    "'smaller fall of R on sand' is not reproduced beyond the 1-point margin"))


@pytest.mark.parametrize("method, key, sign", [
    ("time_domain", "circumferential_force_N", 1),
    pytest.param("time_domain", "rolling_resistance_N", -1, marks=KNOWN_DIFFERENCE),
    ("time_domain", "traction_N", 1),
    ("steady_state", "circumferential_force_N", 1),
    ("steady_state", "rolling_resistance_N", -1),
    ("steady_state", "traction_N", 1),
])
def test_paper_pressure_helps_less_on_sand(default_study, method, key, sign):
    """Paper: on sand the rise of U, the fall of R and the rise of T are smaller
    (by more than study.COMPARISON_MARGIN_PCT points, as statements.md judges it)."""
    rows = default_study[1]
    change = {s: 100 * (pick(rows, s, method, key)[-1] / pick(rows, s, method, key)[0] - 1)
              for s in ("loam", "sand")}
    assert 0 < sign * change["sand"] < sign * change["loam"] - study.COMPARISON_MARGIN_PCT


@pytest.mark.parametrize("key", ["circumferential_force_N", "rolling_resistance_N",
                                 "traction_N"])
def test_time_domain_agrees_with_steady_state_within_5_percent(default_study, key):
    rows = default_study[1]
    for soil in ("loam", "sand"):
        td = pick(rows, soil, "time_domain", key)
        ss = pick(rows, soil, "steady_state", key)
        for a, b in zip(td, ss):
            assert a == pytest.approx(b, rel=0.05), (soil, key)


def small_cases():
    soils = {"loam": terrain.SOILS["loam"]}
    return study.build_cases(soils, [7.5, 1.5], MAN_451,
                             lambda n, s, p: TowTestSettings(soil=s, inflation=p * 1e5,
                                                             truck=MAN_451, soil_name=n))


def _forces(rows):
    return sorted((r["soil"], r["inflation_bar"], r["method"],
                   *(r[k] for k in (*study.FORCES, "rut_depth_front_m", "rut_depth_rear_m")))
                  for r in rows)


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory):
    return study.run_study(small_cases(), tmp_path_factory.mktemp("serial"), SerialExecutor())


def test_all_cores_give_the_same_numbers(serial_rows, tmp_path):
    rows = study.run_study(small_cases(), tmp_path, ProcessExecutor())
    assert _forces(rows) == _forces(serial_rows)


def test_a_resumed_study_gives_the_same_numbers(serial_rows, tmp_path):
    study.run_study(small_cases()[:2], tmp_path, SerialExecutor())
    shutil.rmtree(tmp_path / "runs" / small_cases()[1].key)          # as if interrupted
    rows = study.run_study(small_cases(), tmp_path, SerialExecutor(), resume=True)
    assert _forces(rows) == _forces(serial_rows)


def test_a_dask_cluster_with_two_workers_gives_the_same_numbers(serial_rows, tmp_path):
    import distributed  # in the test extra: a missing Dask is a failure, not a skip
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        out = tmp_path / "dask"
        assert cli.main(["pressure-study", "--out", str(out), "--soils", "loam",
                         "--pressures", "7.5", "1.5", "--dask", cluster.scheduler_address,
                         "--no-progress"]) == 0
    assert _forces(read_rows(out)) == _forces(serial_rows)


def test_measured_values_stand_as_a_third_bar(tmp_path, serial_rows):
    m = tmp_path / "measured.csv"
    m.write_text("soil,inflation_bar,method,circumferential_force_N,rolling_resistance_N,"
                 "traction_N\nloam,7.5,experiment,21000,11000,10000\n"
                 "loam,1.5,experiment,22000,9500,12500\n")
    out = tmp_path / "with_measured"
    assert cli.main(["pressure-study", "--out", str(out), "--soils", "loam", "--pressures",
                     "7.5", "1.5", "--measured", str(m), "--workers", "1",
                     "--no-progress"]) == 0
    rows = read_rows(out)
    exp = [r for r in rows if r["method"] == "experiment"]
    assert len(exp) == 2 and exp[1]["traction_pct"] == pytest.approx(125.0)
    assert "time_domain vs experiment" in (out / "statements.md").read_text()


@pytest.mark.parametrize("args, message", [
    (["--pressures", "9"], "--pressures = 9.0 bar is outside"),
    (["--soils", "mud"], "soil = 'mud' is unknown"),
    (["--measured", "/nonexistent.csv"], "does not exist"),
    (["--pressures", "2.5", "2.5"], "repeats a pressure"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, args, message):
    assert cli.main(["pressure-study", "--out", str(tmp_path / "x"), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()
