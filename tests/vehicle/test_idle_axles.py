"""The standing truck's idle axles (vehicle.steady_state._idle_axles): an undriven axle
of a truck at full slip neither rolls (R = 0) nor slips (U = 0 at s = 0, paper
eq. 8), so the rope-pull fixed point may leave it out and solve it once at the
converged loads.  Expected: the same state as with every axle inside the fixed
point (the definition of the steady state), not numbers of an earlier run.
"""
import dataclasses

import numpy as np
import pytest

import terrain
from vehicle import steady_state
from vehicle.spec import load_truck

LOAM = terrain.SOILS["loam"]


def test_only_an_undriven_axle_of_a_standing_truck_is_idle():
    test_truck = load_truck("man-451-test")          # front driven, rear undriven
    assert steady_state._idle_axles(test_truck, np.array([True, True])) == {1}
    assert steady_state._idle_axles(test_truck, np.array([True, False])) == frozenset()
    assert steady_state._idle_axles(load_truck("man-451"), True) == frozenset()
    # an undriven axle whose rut a driven axle runs in stays in the fixed point
    t = load_truck("man-452")
    middle = dataclasses.replace(t.axles[1], driven=False)
    t = dataclasses.replace(t, axles=(t.axles[0], middle, t.axles[2]))
    assert steady_state._idle_axles(t, True) == frozenset()


def every_axle(monkeypatch):
    monkeypatch.setattr(steady_state, "_idle_axles", lambda spec, stands: frozenset())


@pytest.mark.parametrize("soil", ["loam", "sand"])
def test_leaving_the_idle_axle_out_changes_no_result(monkeypatch, soil):
    truck, s = load_truck("man-451-test"), terrain.SOILS[soil]
    p = np.array([7.5e5, 2.5e5, 1.5e5])
    fast = steady_state.solve_vehicle(truck, s, p, 1.0)
    fast_grade = steady_state.gradeability(truck, s, p)
    every_axle(monkeypatch)
    full = steady_state.solve_vehicle(truck, s, p, 1.0)
    full_grade = steady_state.gradeability(truck, s, p)
    np.testing.assert_allclose(fast.traction, full.traction, rtol=1e-9)
    for a, b in zip(fast.axle_loads, full.axle_loads):
        np.testing.assert_allclose(a, b, rtol=1e-9)
    for mine, reference in zip(fast.axles, full.axles):
        for f in dataclasses.fields(reference):
            np.testing.assert_allclose(np.asarray(getattr(mine, f.name), dtype=float),
                                       np.asarray(getattr(reference, f.name), dtype=float),
                                       rtol=1e-9, atol=1e-12, err_msg=f.name)
    np.testing.assert_allclose(fast_grade, full_grade, rtol=0, atol=steady_state.GRADE_TOLERANCE)
    # the idle rear axle carries load and has a rut, but no horizontal force
    assert np.all(np.asarray(fast.rear.circumferential_force) == 0.0)
    assert np.all(np.asarray(fast.rear.rut_depth) > 0.0)
