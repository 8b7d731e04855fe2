"""Output folders never lose a file or a link (issue 15, item 4): a linked --out is
written through, an output folder moved into another is a stranger's, --out is
checked before any work, workers get absolute paths, Ctrl-C cancels the Dask
tasks and is one line in calibrate, and a study locks only its own folder."""
import os
import re
import shutil
import signal
import threading
import time

import pytest

from scenarios import cli, fit_soil
from scenarios.calibration_fit import EXAMPLE_MEASURED
from scenarios.io import output

FIT = ["fit-soil", "--plates", str(fit_soil.EXAMPLE_PLATES), "--shear",
       str(fit_soil.EXAMPLE_SHEAR)]
#: a tow test that would take a while if --out were checked only at the end
TOW = ["tow-test", "--soil", "sand", "--max-time", "4", "--brake-distance", "5.5",
       "--no-progress"]
#: upper bound [s] of the poll loops (the machine is shared)
PATIENCE = 120.0


def one_error_line(capsys, *words):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    for w in words:
        assert w in err[0], (w, err[0])


def test_a_linked_out_is_written_through_and_the_link_stays(tmp_path):
    real = tmp_path / "real"
    link = tmp_path / "link"
    real.mkdir()
    link.symlink_to(real, target_is_directory=True)
    for _ in range(2):                                   # new, then replaced
        assert cli.main([*FIT, "--out", str(link)]) == 0
        assert link.is_symlink() and os.readlink(link) == str(real)
        assert (real / "soil.toml").is_file() and output.read_manifest(real) is not None


def test_an_output_folder_moved_into_another_is_not_deleted(tmp_path, capsys):
    outer, inner = tmp_path / "outer", tmp_path / "inner"
    assert cli.main([*FIT, "--out", str(outer)]) == 0
    assert cli.main([*FIT, "--out", str(inner)]) == 0
    shutil.move(str(inner), str(outer / "inner"))       # the user files one run in another
    capsys.readouterr()
    assert cli.main([*FIT, "--out", str(outer)]) == 2
    one_error_line(capsys, "inner/", "never deletes your files")
    assert (outer / "inner" / "soil.toml").is_file()


def test_a_dangling_link_and_a_too_long_name_fail_before_the_work(tmp_path, capsys):
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "gone")
    assert cli.main([*TOW, "--out", str(dangling)]) == 2
    one_error_line(capsys, "dangling", "does not exist")
    for n in (246, 255):
        assert cli.main([*TOW, "--out", str(tmp_path / ("x" * n))]) == 2
        one_error_line(capsys, f"{n} bytes", f"at most {output.MAX_NAME_BYTES}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling"]   # nothing written


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_a_read_only_out_fails_before_the_work(tmp_path, capsys):
    ro = tmp_path / "ro"
    assert cli.main([*FIT, "--out", str(ro)]) == 0
    ro.chmod(0o555)
    try:
        assert cli.main([*TOW, "--out", str(ro)]) == 2
    finally:
        ro.chmod(0o755)
    one_error_line(capsys, "read-only")


def test_out_is_made_absolute_for_workers_elsewhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    checked = output.check_target("rel/study", "pressure-study")
    assert checked.is_absolute() and checked == tmp_path / "rel" / "study"


def slow_square(x):
    time.sleep(0.2)
    return x * x


def test_an_interrupted_dask_map_cancels_the_tasks_it_submitted():
    distributed = pytest.importorskip("distributed")
    from scenarios.runtime.executor import DaskExecutor
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        executor = DaskExecutor(cluster.scheduler_address)
        try:
            submitted = []
            real_map = executor.client.map
            executor.client.map = lambda *a, **k: submitted.extend(real_map(*a, **k)) or \
                submitted
            runs = executor.map(slow_square, range(20))
            next(runs)                                    # one finished, 19 on the cluster
            with pytest.raises(KeyboardInterrupt):
                runs.throw(KeyboardInterrupt)
            deadline = time.monotonic() + PATIENCE
            while sum(f.status == "cancelled" for f in submitted) < 15 and \
                    time.monotonic() < deadline:
                time.sleep(0.05)
            # at most the run in flight (one worker thread) finishes after the interrupt
            assert sum(f.status == "cancelled" for f in submitted) >= 17
        finally:
            executor.close()


def test_a_study_locks_its_own_folder_not_the_parent(tmp_path):
    notes = []
    with output.exclusive(tmp_path / "a", note=notes.append):
        other = threading.Event()

        def run_into_b():
            with output.exclusive(tmp_path / "b", note=notes.append):
                other.set()
        threading.Thread(target=run_into_b, daemon=True).start()
        assert other.wait(PATIENCE) and notes == []              # b does not wait for a
        waited = threading.Event()
        done = threading.Event()

        def second_run_into_a():
            with output.exclusive(tmp_path / "a", note=lambda text: waited.set()):
                done.set()
        thread = threading.Thread(target=second_run_into_a, daemon=True)
        thread.start()
        assert waited.wait(PATIENCE) and not done.is_set()       # the same folder waits
    assert done.wait(PATIENCE)
    thread.join(PATIENCE)
    assert sorted(p.name for p in tmp_path.iterdir()) == []     # no lock file beside it


#: one drawing of a progress bar on a terminal (scenarios.io.progress): CR, label, bar
PROGRESS_DRAW = re.compile(r"\r[^\r\n]*\[[#.]+\] +[0-9.]+ % +[0-9.]+ s elapsed, "
                           r"+(?:[0-9.]+ s left|estimating) ?")


def test_calibrate_prints_one_line_on_ctrl_c(tmp_path, on_terminal):
    # the fit takes seconds, the time-domain check (six tow tests) much longer:
    # interrupt in between, once the check's progress bar (stderr on a terminal) has
    # counted its first tow test
    out = tmp_path / "cal"
    run = on_terminal("calibrate", "--measured", str(EXAMPLE_MEASURED), "--fit", "loam.k",
                      "--workers", "1", "--out", str(out))
    run.wait_for_progress(PATIENCE)
    run.proc.send_signal(signal.SIGINT)
    code, stdout, stderr = run.finish(PATIENCE)
    # a calibration that finished before the signal came tested nothing: a failure
    assert code != 0, "the calibration finished before the interrupt arrived"
    assert code == 130, stderr
    assert PROGRESS_DRAW.sub("", stderr) == "softsoil calibrate: interrupted\n"
    assert stdout == "" and not out.exists()
