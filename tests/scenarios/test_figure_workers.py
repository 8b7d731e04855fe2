"""A run's figures drawn in worker processes beside it (scenarios.io.figure_workers)
are the very files drawn in the run's own process; an error in a figure reaches the
writer, which then writes nothing; a lost worker's figures are drawn in-process."""
import os
import signal

import pytest

from scenarios import tow_test
from scenarios.io import figure_workers, plots

FIGURES = ("time_history.png", "traction_slip.png")


def test_figures_drawn_by_the_workers_are_the_files_drawn_in_process(short_run, tmp_path):
    tow_test.write_tow_test(short_run, tmp_path / "here")
    with figure_workers.FigureWorkers(2) as figures:
        workers = set(figures._pool._processes)
        tow_test.write_tow_test(short_run, tmp_path / "workers", figures=figures)
    assert len(workers) == 2 and os.getpid() not in workers
    for name in FIGURES:
        here = (tmp_path / "here" / name).read_bytes()
        assert len(here) > 10_000 and (tmp_path / "workers" / name).read_bytes() == here


def test_an_error_in_a_workers_figure_reaches_the_writer_and_nothing_is_written(
        short_run, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise ValueError("figure: no data")
    # patched before the workers start: they are forks of this process
    monkeypatch.setattr(plots, "traction_slip", broken)
    with pytest.raises(ValueError, match="figure: no data"):
        with figure_workers.FigureWorkers(2) as figures:
            tow_test.write_tow_test(short_run, tmp_path / "out", figures=figures)
    assert not (tmp_path / "out").exists()


def test_the_figures_of_lost_workers_are_drawn_in_this_process(short_run, tmp_path):
    with figure_workers.FigureWorkers(2) as figures:
        processes = list(figures._pool._processes.values())
        for proc in processes:
            os.kill(proc.pid, signal.SIGKILL)
            proc.join(10.0)
        tow_test.write_tow_test(short_run, tmp_path / "out", figures=figures)
    for name in FIGURES:
        assert (tmp_path / "out" / name).stat().st_size > 10_000
