"""Replay of a tow-test record: the record format's checks, and replaying softsoil's
own forward run reproduces it (the imposed kinematics give back its torque and pull)."""
import json

import numpy as np
import pytest

from scenarios import cli, replay

from scenarios.io import figure_workers, output, plots

GOOD = ("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n0.5,0.1,0.2\n1.0,0.2,0.4\n")


@pytest.mark.parametrize("body, message", [
    ("time,speed [m/s],omega_front [rad/s]\n0,0,0\n1,0,0\n", "column 'time' has no unit"),
    ("time [s],speed [km/h],omega_front [rad/s]\n0,0,0\n1,0,0\n",
     r"'speed' is in \[km/h\], must be SI \[m/s\]"),
    ("time [s],speed [m/s]\n0,0\n1,0\n", r"missing column\(s\) omega_front"),
    ("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n1,nan,0\n",
     "column 'speed': 'nan' is not a finite number"),
    ("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n1,0,0\n1,0,0\n",
     "not strictly increasing"),
    ("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n1,x,0\n", "'x' is not a number"),
    ("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n1,90,0\n", "outside the plausible"),
])
def test_malformed_records_are_refused_with_the_reason(tmp_path, body, message):
    f = tmp_path / "r.csv"
    f.write_text(body)
    with pytest.raises(ValueError, match=message):
        replay.read_record(f)


def test_a_record_far_coarser_than_the_step_is_refused(tmp_path, capsys):
    """2 rows spanning 10 000 s would run 10 000 s of invented kinematics: refused,
    one line naming the rows and the gap, exit 2, nothing written."""
    f = tmp_path / "coarse.csv"
    f.write_text("time [s],speed [m/s],omega_front [rad/s]\n0,1,2\n10000,1,2\n")
    out = tmp_path / "out"
    assert cli.main(["tow-test", "--replay", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "10000 s apart" in err[0] and "data rows 2 and 3" in err[0]
    assert not out.exists()
    # one row per MAX_RECORD_INTERVAL is still a record
    f.write_text(f"time [s],speed [m/s],omega_front [rad/s]\n0,1,2\n"
                 f"{replay.MAX_RECORD_INTERVAL},1,2\n")
    assert replay.read_record(f)["time"].size == 2


def test_a_good_record_reads(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("# comment\n" + GOOD)
    rec = replay.read_record(f)
    assert list(rec["speed"]) == [0, 0.1, 0.2]


def test_bad_record_via_cli_is_one_line_exit_2_nothing_written(tmp_path, capsys):
    f = tmp_path / "r.csv"
    f.write_text("time,speed,omega_front\n0,0,0\n1,0,0\n")
    out = tmp_path / "out"
    assert cli.main(["tow-test", "--replay", str(f), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "has no unit" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.fixture(scope="module")
def own_replay(tmp_path_factory):
    """A record made now from the default forward tow test (replay.make_example_record)
    and its replay by ``softsoil tow-test --replay``, made once for the tests that
    check it: (record, replay folder, what traction_slip drew)."""
    folder = tmp_path_factory.mktemp("own")
    record, out = folder / "record.csv", folder / "replay"
    replay.make_example_record(record)
    drawn = {}
    real = plots.traction_slip
    with pytest.MonkeyPatch.context() as monkeypatch:
        monkeypatch.setattr(plots, "traction_slip",
                            lambda *a, **kw: drawn.setdefault("fig", real(*a, **kw)))
        # the figures drawn in this process, where the patched function can count them
        monkeypatch.setattr(figure_workers, "for_this_machine", figure_workers.InProcess)
        assert cli.main(["tow-test", "--replay", str(record), "--out", str(out),
                         "--no-progress"]) == 0
    return record, out, drawn["fig"]


def test_replaying_softsoils_own_record_reproduces_it(own_replay):
    """A record made now from the default forward tow test: imposing its speed and
    front-wheel speed must give back its drive torque and rope force (RMS within 3 %
    of their peaks) and its ruts (within 2 mm)."""
    record, out, figure = own_replay
    errors = json.loads((out / "summary.json").read_text())["replay"]["errors"]
    assert errors["drive_torque"]["rms_relative_to_peak"] < 0.03
    assert errors["rope_force"]["rms_relative_to_peak"] < 0.03
    # traction_slip.png shows the whole record (it was empty: no brake start)
    log_rows = len((out / "log.csv").read_text().splitlines()) - 1
    assert figure["points"] == log_rows > 100
    assert errors["rut_depth_front"]["rms"] < 2e-3 and errors["rut_depth_rear"]["rms"] < 2e-3
    assert {p.name for p in out.iterdir()} == {"log.csv", "summary.json", "time_history.png",
                                                "traction_slip.png", output.MANIFEST}
    summary = json.loads((out / "summary.json").read_text())
    # a record has no test procedure: those fields are left out, the definitions given
    assert not set(replay.PROCEDURE_FIELDS) & set(summary)
    assert "last second" in summary["definitions"]["traction_N"]
    assert summary["record"]["rows"] == replay.read_record(record)["time"].size
    assert summary["definitions"] == replay.DEFINITIONS


def test_softsoils_own_replay_log_replays_as_it_is(own_replay, tmp_path):
    """softsoil's own log.csv replays as it is and gives back its own torque and pull
    (RMS within 3 % of their peaks): a round trip through the same model.  The log's
    speed is the one the hitch's controller reached, start-up wiggles included; the
    spin step must predict the speed the controller makes, or the wheels' loads,
    stiff in the speed below v_0, jolt the truck (docs/model.md sec. 9, replay)."""
    _, out, _ = own_replay
    again = tmp_path / "again"
    assert cli.main(["tow-test", "--replay", str(out / "log.csv"), "--out", str(again),
                     "--no-progress"]) == 0
    errors = json.loads((again / "summary.json").read_text())["replay"]["errors"]
    assert errors["drive_torque"]["rms_relative_to_peak"] < 0.03
    assert errors["rope_force"]["rms_relative_to_peak"] < 0.03


def test_the_shipped_example_record_reads_and_says_it_is_not_measured():
    assert "NOT measured data" in replay.EXAMPLE_RECORD.read_text().splitlines()[0]
    assert replay.read_record(replay.EXAMPLE_RECORD)["time"].size > 100


def test_excel_csv_utf8_with_bom_and_semicolons_reads(tmp_path):
    """Excel's "CSV UTF-8" writes a byte-order mark; in many locales ';' separates."""
    f = tmp_path / "r.csv"
    f.write_bytes(b"\xef\xbb\xbf" + GOOD.replace(",", ";").encode())
    rec = replay.read_record(f)
    assert list(rec["time"]) == [0, 0.5, 1.0] and list(rec["omega_front"]) == [0, 0.2, 0.4]


def test_a_decimal_comma_is_named_in_the_error(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("time [s];speed [m/s];omega_front [rad/s]\n0;0;0\n0,5;0,1;0,2\n")
    with pytest.raises(ValueError, match=r"'0,5' is not a number \(a decimal comma"):
        replay.read_record(f)


def test_a_softsoil_log_is_read_by_its_known_columns(tmp_path):
    """omega_front is the mean of omega_FL and omega_FR; the other columns by name."""
    from scenarios.tow_test import LOG_COLUMNS
    cols = {n: np.zeros(3) for n in LOG_COLUMNS}
    cols["time"] = np.array([0.0, 0.1, 0.2])
    cols["omega_FL"], cols["omega_FR"] = np.array([1.0, 2.0, 3.0]), np.array([3.0, 4.0, 5.0])
    cols["rope_force"] = np.array([10.0, 20.0, 30.0])
    output.write_csv(tmp_path / "log.csv", cols)
    rec = replay.read_record(tmp_path / "log.csv")
    assert list(rec["omega_front"]) == [2.0, 3.0, 4.0]
    assert list(rec["rope_force"]) == [10.0, 20.0, 30.0]
    assert set(rec) == set(replay.COLUMNS)


def test_a_two_row_record_replays_without_a_flag_it_was_not_given(tmp_path, capsys):
    """The default drive-off time (3 s) is the tow test's procedure; a 0.05 s record
    must not fail on it."""
    f = tmp_path / "r.csv"
    f.write_text("time [s],speed [m/s],omega_front [rad/s]\n0,0,0\n0.05,0,0\n")
    out = tmp_path / "out"
    code = cli.main(["tow-test", "--replay", str(f), "--out", str(out), "--no-progress"])
    assert "drive_off_time" not in capsys.readouterr().err
    assert code == 0 and (out / "summary.json").exists()
