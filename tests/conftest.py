"""Shared fixtures: the paper's soils and the MAN 451's tire."""
import pytest

import terrain
import vehicle


@pytest.fixture(params=["loam", "sand"])
def paper_soil(request):
    """Each of the paper's two test soils."""
    return terrain.SOILS[request.param]


@pytest.fixture
def tire():
    """The MAN 451's 14.00 R 20."""
    return vehicle.TIRES["14.00 R 20"]
