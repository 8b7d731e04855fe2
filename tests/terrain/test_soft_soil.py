"""The time-domain soft soil reduces to the steady state and remembers its ruts."""

import numpy as np
import pytest

import terrain
from terrain import WheelSetup
from terrain.closures import TIME_DOMAIN_CLOSURES
from terrain.soft_soil import ContactError

V = 1.2  # m/s


def _bind(soil, tire, p, wheels=(("F", 1.0, 4.5), ("R", 1.0, 0.0))):
    return terrain.SoftSoil(soil).bind([WheelSetup(n, tire, p, y, x) for n, y, x in wheels])


def _height(tire, result):
    """Wheel-centre height above z = 0 of a steady state [m]."""
    return float(tire.diameter / 2 - result.surface_depth - result.sinkage - result.deflection)


def _omega(result, slip):
    return V / ((1 - slip) * float(result.effective_radius))


def _drive_front_over(contact, tire, front, x_end, ):
    h = _height(tire, front)
    for x in np.arange(-1.0, x_end, 0.004):
        st = contact.evaluate([float(x), -10.0], [h, 5.0], [0.0, 0.0], [V, V],
                              [_omega(front, 0.0), 0.0])
        contact.commit([float(x), -10.0], st)


@pytest.mark.parametrize("closure", TIME_DOMAIN_CLOSURES)
@pytest.mark.parametrize("p", [7.5e5, 2.5e5, 1.5e5])
def test_fresh_soil_contact_equals_the_steady_state(paper_soil, tire, p, closure):
    """Every closure the time domain offers (its TIME_DOMAIN law in the kernel) gives
    the steady state of that closure's own ``solve`` (a new closure that kept another
    closure's TIME_DOMAIN fails here)."""
    ss = terrain.solve_wheel(paper_soil, tire, 29430.0, p, 0.3, closure=closure)
    c = terrain.SoftSoil(paper_soil, closure=closure).bind([WheelSetup("F", tire, p, 1.0, 0.0)])
    st = c.evaluate([0.0], [_height(tire, ss)], [0.0], [V], [_omega(ss, 0.3)])
    assert st.normal[0] == pytest.approx(29430.0, rel=1e-12)
    assert st.slip[0] == pytest.approx(0.3, rel=1e-12)
    for got, want in ((st.circumferential, ss.circumferential_force),
                      (st.rolling_resistance, ss.rolling_resistance),
                      (st.sinkage, ss.sinkage), (st.deflection, ss.deflection),
                      (st.contact_length, ss.contact_length)):
        assert got[0] == pytest.approx(float(want), rel=1e-10)


def test_rear_wheel_in_the_rut_equals_the_multipass_steady_state(paper_soil, tire):
    p = 2.5e5
    front = terrain.solve_wheel(paper_soil, tire, 29430.0, p, 0.0)
    rear = terrain.solve_wheel(paper_soil, tire, 26490.0, p, 0.05, rut_depth=front.rut_depth)
    c = _bind(paper_soil, tire, p)
    _drive_front_over(c, tire, front, 6.0)
    assert c.prior_rut_depth(1, 2.0) == pytest.approx(float(front.rut_depth), rel=1e-12)
    st = c.evaluate([6.0, 2.0], [5.0, _height(tire, rear)], [0.0, 0.0], [V, V],
                    [0.0, _omega(rear, 0.05)])
    assert st.normal[1] == pytest.approx(26490.0, rel=1e-10)
    assert st.circumferential[1] == pytest.approx(float(rear.circumferential_force), rel=1e-9)
    assert st.rolling_resistance[1] == pytest.approx(float(rear.rolling_resistance), rel=1e-9)
    assert st.rut_depth[1] == pytest.approx(float(rear.rut_depth), rel=1e-10)


def test_a_wheel_spinning_in_place_does_not_dig_itself_in(tire):
    soil = terrain.SOILS["loam"]
    ss = terrain.solve_wheel(soil, tire, 29430.0, 2.5e5, 1.0)
    c = _bind(soil, tire, 2.5e5, wheels=(("F", 1.0, 0.0),))
    for _ in range(50):
        st = c.evaluate([0.0], [_height(tire, ss)], [0.0], [0.0], [3.0])
        c.commit([0.0], st)
    assert st.normal[0] == pytest.approx(29430.0, rel=1e-12)
    assert st.slip[0] == 1.0
    assert c.rut_profile(0)[1].max() == pytest.approx(float(ss.rut_depth), rel=1e-12)


def test_wheels_share_tracks_front_first(tire):
    c = _bind(terrain.SOILS["loam"], tire, 2.5e5,
              wheels=(("RL", 1.0, 0.0), ("FL", 1.0, 4.5), ("FR", -1.0, 4.5), ("RR", -1.0, 0.0)))
    assert c.lanes() == [(0, 1), (0, None), (1, None), (1, 2)]


def test_spin_stiffness_is_the_derivative_of_u(tire):
    soil = terrain.SOILS["sand"]
    ss = terrain.solve_wheel(soil, tire, 29430.0, 2.5e5, 0.2)
    c = _bind(soil, tire, 2.5e5, wheels=(("F", 1.0, 0.0),))
    h, w = _height(tire, ss), _omega(ss, 0.2)
    st = c.evaluate([0.0], [h], [0.0], [V], [w])
    dw = 1e-6 * w
    up = c.evaluate([0.0], [h], [0.0], [V], [w + dw]).circumferential[0]
    down = c.evaluate([0.0], [h], [0.0], [V], [w - dw]).circumferential[0]
    assert st.spin_stiffness[0] == pytest.approx((up - down) / (2 * dw), rel=1e-6)


def test_resistance_fades_at_rest_and_no_contact_means_no_force(tire):
    soil = terrain.SOILS["loam"]
    ss = terrain.solve_wheel(soil, tire, 29430.0, 2.5e5, 0.0)
    c = _bind(soil, tire, 2.5e5, wheels=(("F", 1.0, 0.0),))
    at_rest = c.evaluate([0.0], [_height(tire, ss)], [0.0], [0.0], [0.0])
    assert at_rest.rolling_resistance[0] == 0.0 and at_rest.normal[0] > 0
    airborne = c.evaluate([0.0], [tire.diameter], [0.0], [V], [2.0])
    assert airborne.normal[0] == airborne.circumferential[0] == 0.0


def test_sinking_to_the_axle_or_leaving_the_track_raises_naming_the_wheel(tire):
    c = _bind(terrain.SOILS["loam"], tire, 2.5e5, wheels=(("FR", 1.0, 0.0),))
    with pytest.raises(ContactError, match="wheel FR: .*axle"):
        c.evaluate([0.0], [-0.1], [0.0], [V], [2.0])
    with pytest.raises(ContactError, match="wheel FR: x = 1000.000 m is off the recorded track"):
        c.evaluate([1000.0], [0.5], [0.0], [V], [2.0])


def test_multipass_increment_in_the_time_domain_equals_the_steady_state_and_the_law(
        paper_soil, tire):
    """A rear wheel in the front wheel's rut with the multi-pass increment on: its rut is
    Saarilahti's z_2 = z_1 2^(1/a) (docs/model.md sec. 5), the same in the time domain
    and in the steady state, and the extra depth is compacted (more R than without)."""
    p, mp = 2.5e5, terrain.models.ModelOptions(multipass=True, name="multipass")
    front = terrain.solve_wheel(paper_soil, tire, 29430.0, p, 0.0)
    rear = terrain.solve_wheel(paper_soil, tire, 29430.0, p, 0.05, rut_depth=front.rut_depth,
                               model=mp, passes=1)
    plain = terrain.solve_wheel(paper_soil, tire, 29430.0, p, 0.05, rut_depth=front.rut_depth)
    assert float(rear.rut_depth) == pytest.approx(
        float(front.rut_depth) * 2 ** (1 / paper_soil.multipass), rel=1e-12)
    assert rear.rolling_resistance > plain.rolling_resistance
    c = terrain.SoftSoil(paper_soil, model=mp).bind(
        [WheelSetup(n, tire, p, 1.0, x) for n, x in (("F", 4.5), ("R", 0.0))])
    _drive_front_over(c, tire, front, 6.0)
    st = c.evaluate([6.0, 2.0], [5.0, _height(tire, rear)], [0.0, 0.0], [V, V],
                    [0.0, _omega(rear, 0.05)])
    assert st.rut_depth[1] == pytest.approx(float(rear.rut_depth), rel=1e-10)
    assert st.rolling_resistance[1] == pytest.approx(float(rear.rolling_resistance), rel=1e-9)


def test_bekker_bulldozing_in_the_time_domain_equals_the_steady_state(paper_soil, tire):
    model = terrain.models.get_model("extended", "bekker")
    ss = terrain.solve_wheel(paper_soil, tire, 29430.0, 2.5e5, 0.3, model=model)
    c = terrain.SoftSoil(paper_soil, model=model).bind([WheelSetup("F", tire, 2.5e5, 1.0, 0.0)])
    st = c.evaluate([0.0], [_height(tire, ss)], [0.0], [V], [_omega(ss, 0.3)])
    assert st.rolling_resistance[0] == pytest.approx(float(ss.rolling_resistance), rel=1e-10)
    assert ss.bulldozing_resistance > 0.5 * ss.compaction_resistance


# ------------------------------------- R at zero forward speed (docs/model.md)
@pytest.mark.parametrize("compiled", [True, False])
def test_rolling_resistance_at_zero_forward_speed(paper_soil, tire, compiled):
    """At v = 0: a wheel spinning in place pays its full R (paper: T = U - R at full
    slip); a wheel that creeps (omega r_e = 0.2 v_0, slip 0.2) under its drive's push
    U bears on its rut's front wall with min(R, U); a wheel that neither turns nor
    is pushed pays none.  R itself does not depend on the slip in the paper model,
    so the spinning wheel's R is the R of the creeping one too."""
    p, load = 2.5e5, 29430.0
    ss = terrain.solve_wheel(paper_soil, tire, load, p, 1.0)
    soft = terrain.SoftSoil(paper_soil, compiled=compiled)
    v0 = soft.velocity_floor
    h = _height(tire, ss)

    def state(rolling_speed):
        c = soft.bind([WheelSetup("F", tire, p, 1.0, 0.0)])
        return c.evaluate([0.0], [h], [0.0], [0.0],
                          [rolling_speed / float(ss.effective_radius)])

    spinning, creeping, standing = state(1.0), state(0.2 * v0), state(0.0)
    R = spinning.rolling_resistance[0]
    assert spinning.slip[0] == pytest.approx(1.0)
    assert R == pytest.approx(float(ss.rolling_resistance), rel=1e-9)
    assert creeping.slip[0] == pytest.approx(0.2, rel=1e-6)
    assert creeping.circumferential[0] > 0.0
    assert creeping.rolling_resistance[0] == pytest.approx(
        min(R, creeping.circumferential[0]), rel=1e-9)
    assert standing.rolling_resistance[0] == 0.0
