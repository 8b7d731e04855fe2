"""Fixtures shared by the scenario tests."""
from dataclasses import replace

import pytest

import terrain
from scenarios import tow_test
from scenarios.manoeuvre import BrakeTruck


@pytest.fixture(scope="session")
def short_run():
    """A 4 s tow test (drive-off only): a real log, cheap."""
    settings = tow_test.TowTestSettings(soil=terrain.SOILS["loam"], inflation=7.5e5,
                                        max_time=4.0, soil_name="loam",
                                        brake=replace(BrakeTruck(), start_distance=5.5))
    return tow_test.run_tow_test(settings, progress=False)
