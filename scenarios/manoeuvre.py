"""The tow test's manoeuvre: throttle, towrope, brake truck and the end-of-test rule.

A :class:`TowTestManoeuvre` is the *driver* of :class:`vehicle.model.TruckModel`
(the protocol in :mod:`vehicle.binding`, "Drivers"): the vehicle package knows
nothing of the test; the truck's per-step plugin calls the manoeuvre once per
step for the throttle and the force on the hitch, and asks it whether the run
is over.

The test procedure (the field test):

1. drive-off: the driver opens the throttle, i.e. the governor's set speed
   ramps linearly from 0 to full over ``drive_off_time`` (the droop band scales
   with the set speed), so the wheels spin up with the truck instead of taking
   the full torque at t = 0;
2. the truck drives on at its governed speed; the brake truck follows with the
   rope slack: a critically damped follow controller on its own drive,
   implicit Euler in its speed,

       m dv_b = h F,  F = -g m (w_c^2 (e + h e') + 2 w_c e'),  e' = e'_0 + g dv_b,

   on the gap error e = |hitch - rope end| - (length - slack), g = d|gap|/dx_b
   (about -1), so the rope carries nothing;
3. when the test truck has travelled ``BrakeTruck.start_distance`` (or at
   ``BrakeTruck.start_time``) the brake truck's drive is off and it brakes with
   F_b(t) tanh(v_b / v_eps), F_b rising linearly, linearly implicit in v_b; a
   brake only resists: the force is never negative and never more than stops
   the brake truck within the step (a braked truck does not roll backwards);
4. once the truck stands with the drive at its limit and its speed and rope
   force have settled for a window (:class:`Standstill`), the run stops
   cleanly; the time given to :meth:`vehicle.model.TruckModel.run` is only a
   maximum.

The towrope is a tension-only spring-damper, hitch -> brake truck, explicit
(its period 2 pi sqrt(m_eff/k) ~ 1 s is hundreds of steps): it never pushes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import exudyn as exu
from exudyn.itemInterface import (Force, LoadCoordinate, MarkerNodeCoordinate, Node1D,
                                  ObjectMass1D)

from terrain.validation import check_range
from vehicle.spec import GRAVITY


@dataclass(frozen=True)
class TowRope:
    """Towrope from the test truck's hitch to the brake truck.

    Parameters
    ----------
    stiffness : float
        Axial stiffness when stretched [N/m] (estimate: steel wire rope about
        5 m long).
    damping : float
        Axial damping when stretched [N s/m] (estimate, about 10 % of
        critical for the two 11 t masses).
    length : float
        Unstretched length [m] (estimate).
    slack : float
        Slack [m]: the trucks start this much closer than ``length``, and the
        brake truck's follow controller keeps this gap until braking starts.
    """

    stiffness: float = 2.0e5
    damping: float = 1.0e4
    length: float = 5.0
    slack: float = 0.05

    def __post_init__(self):
        check_range("TowRope.stiffness", self.stiffness, 0.0, 1e9, "N/m", low_open=True)
        check_range("TowRope.damping", self.damping, 0.0, 1e8, "N s/m")
        check_range("TowRope.length", self.length, 0.0, 100.0, "m", low_open=True)
        check_range("TowRope.slack", self.slack, 0.0, self.length, "m")


@dataclass(frozen=True)
class BrakeTruck:
    """The braking truck behind the test truck (mass point moving along x).

    Parameters
    ----------
    mass : float
        Mass [kg] (brief: 11 t).
    start_distance : float or None
        Travel [m] of the test truck (chassis, from its start) at which the
        braking starts; default 15 m, so that the rear wheels run more than
        10 m in the front wheels' ruts first (wheelbase 4.5 m).  None: no
        distance trigger.
    start_time : float or None
        Time [s] at which the braking starts (an alternative trigger); None:
        no time trigger.
    force_rate : float
        Rise rate of the braking force dF_b/dt [N/s] (estimate).
    max_force : float
        Largest braking force [N]; default 0.7 m g (friction limit of a braked
        truck on soft soil, estimate).
    velocity_eps : float
        v_eps [m/s] of the regularised Coulomb law F_b tanh(v_b / v_eps).  It
        lets the braked truck creep at v_eps atanh(T / F_b) under the rope
        force T; 1 mm/s keeps the creep's share of the rear wheels' rolling
        resistance in the end-of-test force balance below 1 % (measured: 1 cm/s
        lowered the final rope force by 1-2 %).
    follow_frequency : float
        Natural frequency f [Hz] of the critically damped follow controller
        before braking; its tracking error under the test truck's acceleration
        a is a / (2 pi f)^2 (2 mm at 0.3 m/s^2), inside the rope's slack.
    """

    mass: float = 11000.0
    start_distance: float | None = 15.0
    start_time: float | None = None
    force_rate: float = 4.0e3
    max_force: float = 0.7 * 11000.0 * GRAVITY
    velocity_eps: float = 1e-3
    follow_frequency: float = 2.0

    def __post_init__(self):
        check_range("BrakeTruck.mass", self.mass, 0.0, 1e6, "kg", low_open=True)
        if self.start_distance is not None:
            check_range("BrakeTruck.start_distance", self.start_distance, 0.0, 1e4, "m")
        if self.start_time is not None:
            check_range("BrakeTruck.start_time", self.start_time, 0.0, 1e6, "s")
        check_range("BrakeTruck.force_rate", self.force_rate, 0.0, 1e8, "N/s")
        check_range("BrakeTruck.max_force", self.max_force, 0.0, 1e7, "N")
        check_range("BrakeTruck.velocity_eps", self.velocity_eps, 0.0, 10.0, "m/s",
                    low_open=True)
        check_range("BrakeTruck.follow_frequency", self.follow_frequency, 0.0, 100.0, "Hz",
                    low_open=True)

    def force(self, t, start):
        """Braking force amplitude F_b [N] at time ``t`` [s] for a brake start
        at ``start`` [s] (0 before it)."""
        return min(self.max_force, max(0.0, self.force_rate * (t - start)))


@dataclass(frozen=True)
class Standstill:
    """When the tow test is over: the truck stands, the drive is at its limit, and
    the end state has settled.

    The run ends in two stages:

    1. standstill: speed below ``speed`` and the drive at its limit, i.e. the
       slip of the most-slipping driven spin group above ``slip`` (the groups
       take fixed shares of one powertrain torque, vehicle.driveline, so once
       one group spins the torque, and with it every group's force, cannot
       rise: one wheel spinning behind an open differential is the limit);
    2. settled: from the standstill on, the run goes on until for a window of
       ``hold_time`` the truck's speed has stayed below ``settle_speed`` and the
       rope force inside a band of width 2 max(``settle_force_rel`` T,
       ``settle_force_abs``); the end figures are the means over that window,
       so that they hold no m a of the truck rocking on the rope.  A run that
       never settles before its maximum time is not a valid test.

    Parameters
    ----------
    speed : float
        Speed [m/s] below which the truck counts as standing.
    slip : float
        Slip [-] of a driven spin group above which it counts as spinning.
    hold_time : float
        Length [s] of the settled window; the default 2 s is longer than the
        period 2 pi sqrt(m_b / k) = 1.5 s of the brake truck on the rope (an
        upper bound of the rope mode's period, as m_eff < m_b).
    settle_speed : float
        |v| [m/s] the truck stays below in the settled window.
    settle_force_rel, settle_force_abs : float
        Half-width of the rope force's band in the settled window: the larger
        of this fraction [-] of the rope force and this force [N].
    dig_in_time, dig_in_travel : float
        Before the brake start, a truck whose drive has been at its limit (a
        driven group spinning) for ``dig_in_time`` [s] while it travelled less
        than ``dig_in_travel`` [m] digs in place: the run ends there as an
        invalid test (events ``dug_in``: the reason), instead of spinning on to
        the maximum time.
    """

    speed: float = 0.05
    slip: float = 0.9
    hold_time: float = 2.0
    settle_speed: float = 0.01
    settle_force_rel: float = 0.01
    settle_force_abs: float = 100.0
    dig_in_time: float = 5.0
    dig_in_travel: float = 0.05

    def __post_init__(self):
        check_range("Standstill.speed", self.speed, 0.0, 1.0, "m/s", low_open=True)
        check_range("Standstill.slip", self.slip, 0.0, 1.0, "-")
        check_range("Standstill.hold_time", self.hold_time, 0.0, 100.0, "s")
        check_range("Standstill.settle_speed", self.settle_speed, 0.0, 1.0, "m/s",
                    low_open=True)
        check_range("Standstill.settle_force_rel", self.settle_force_rel, 0.0, 1.0, "-")
        check_range("Standstill.settle_force_abs", self.settle_force_abs, 0.0, 1e6, "N")
        check_range("Standstill.dig_in_time", self.dig_in_time, 0.0, 1e4, "s", low_open=True)
        check_range("Standstill.dig_in_travel", self.dig_in_travel, 0.0, 100.0, "m")


class TowTestManoeuvre:
    """Driver of the tow test (module docstring); one instance per run.

    Parameters
    ----------
    rope : TowRope or None
        None: no rope and no brake truck (drive-off only).
    brake : BrakeTruck
    drive_off_time : float
        Throttle ramp [s] (0: full throttle from t = 0).
    standstill : Standstill or None
        End-of-test rule, armed at the brake start; None: run to the end.
    """

    def __init__(self, rope: TowRope | None = TowRope(), brake: BrakeTruck = BrakeTruck(),
                 drive_off_time: float = 3.0, standstill: Standstill | None = Standstill()):
        self.rope = rope
        self.brake = brake
        self.drive_off_time = check_range("drive_off_time", drive_off_time, 0.0, 1e3, "s")
        self.standstill = standstill
        self.channels = ("rope_force", "brake_force", "brake_speed", "throttle")
        self.values = [0.0, 0.0, 0.0, 0.0]
        self.events = {"brake_start_time": math.nan, "brake_start_distance": math.nan,
                       "standstill_time": math.nan, "settled_time": math.nan,
                       "dug_in": "", "stopped": False}
        self._start_cell = [None]   # [brake start time [s]]
        self._x_cell = [0.0]        # [chassis x [m] at the current step]

    # -- building (TruckModel calls these) ---------------------------------------
    def build(self, mbs, hitch, hitch_marker, chassis_body, hitch_local, step):
        """Add the brake truck (a mass point on x at hitch height, the rope slack
        by ``slack``) and the hitch load; ``hitch``: initial hitch point [m]."""
        self._h = step
        self._body, self._local = chassis_body, list(hitch_local)
        self._get_body = mbs.GetObjectOutputBody
        self._set_load = mbs.SetLoadParameter
        self._POS, self._VEL = exu.OutputVariableType.Position, exu.OutputVariableType.Velocity
        if self.rope is None:
            return
        self._ref = hitch[0] - (self.rope.length - self.rope.slack)
        self._z = hitch[2]
        self._node = mbs.AddNode(Node1D(referenceCoordinates=[self._ref],
                                        initialCoordinates=[0.0], initialVelocities=[0.0]))
        mbs.AddObject(ObjectMass1D(mass=self.brake.mass, nodeNumber=self._node,
                                   referencePosition=[0.0, 0.0, hitch[2]]))
        self._brake_load = mbs.AddLoad(LoadCoordinate(markerNumber=mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=self._node, coordinate=0)), load=0.0))
        self._hitch_load = mbs.AddLoad(Force(markerNumber=hitch_marker,
                                             loadVector=[0.0, 0.0, 0.0]))

    def bind(self, mbs, chassis_index):
        """After ``mbs.Assemble()``: coordinate indices, and the per-step
        :meth:`forces` as a closure over locals (it runs once per step)."""
        self._ic = chassis_index
        if self.rope is not None:
            self._ib = mbs.GetNodeODE2Index(self._node)
        self.forces = self._make_forces()
        self.finished = self._make_finished()

    def forces(self, t, t_end, q, v):
        """Set the rope and brake loads for the step t -> t_end [s] from the state
        (ODE2 coordinates ``q``, velocities ``v``); returns (F_x [N], the rope's
        horizontal force on the truck, and the throttle theta in (0, 1]).
        (Replaced by the closure of :meth:`_make_forces` at :meth:`bind`.)"""
        raise RuntimeError("TowTestManoeuvre.forces before bind()")

    def _make_forces(self):
        t_off = self.drive_off_time
        vals = self.values
        x_cell, ic = self._x_cell, self._ic
        if self.rope is None:
            def forces(t, t_end, q, v):
                x_cell[0] = q[ic]
                th = t_end / t_off if t_end < t_off else 1.0
                vals[3] = th
                return 0.0, th
            return forces
        rope_spec, brake, h = self.rope, self.brake, self._h
        k_rope, c_rope, l_rope = rope_spec.stiffness, rope_spec.damping, rope_spec.length
        gap = rope_spec.length - rope_spec.slack
        ib, ic, ref, z_b = self._ib, self._ic, self._ref, self._z
        body, local, get_body, set_load = self._body, self._local, self._get_body, self._set_load
        POS, VEL = self._POS, self._VEL
        brake_load, hitch_load = self._brake_load, self._hitch_load
        m_b, ve = brake.mass, brake.velocity_eps
        f_max, f_rate = brake.max_force, brake.force_rate
        d_start, t_start = brake.start_distance, brake.start_time
        om = 2.0 * math.pi * brake.follow_frequency
        events = self.events
        start = [None]
        self._start_cell = start
        sqrt, tanh = math.sqrt, math.tanh
        zeros3 = [0.0, 0.0, 0.0]
        slack = [True]                      # the hitch load is zero (as built)

        def forces(t, t_end, q, v):
            x_cell[0] = q[ic]
            th = t_end / t_off if t_end < t_off else 1.0
            vals[3] = th
            ph = get_body(body, POS, local).tolist()
            vh = get_body(body, VEL, local).tolist()
            vb = v[ib]
            dx = ref + q[ib] - ph[0]
            dy = -ph[1]
            dz = z_b - ph[2]
            dist = sqrt(dx * dx + dy * dy + dz * dz)
            rate = (dx * (vb - vh[0]) - dy * vh[1] - dz * vh[2]) / dist
            rope = 0.0
            if dist > l_rope:
                rope = k_rope * (dist - l_rope) + c_rope * rate
                if rope < 0.0:
                    rope = 0.0                       # a rope never pushes
            f_rope_b = -rope * dx / dist             # on the brake truck (forward, > 0)
            if start[0] is None and ((d_start is not None and q[ic] >= d_start) or
                                     (t_start is not None and t >= t_start - 1e-9 * h)):
                start[0] = t
                events["brake_start_time"] = t
                events["brake_start_distance"] = q[ic]
            fb = 0.0
            if start[0] is None:
                # own drive: implicit critically damped follow controller on the gap
                gd = dx / dist
                e = dist - gap
                dvb = -gd * h * (om * om * (e + h * rate) + 2.0 * om * rate) / (
                    1.0 + gd * gd * (h * h * om * om + 2.0 * h * om))
                set_load(brake_load, "load", f_rope_b + m_b * dvb / h)
            else:
                fbt = f_rate * (t_end - start[0])
                if fbt > f_max:
                    fbt = f_max
                tb = tanh(vb / ve)
                kb = fbt * (1.0 - tb * tb) / ve
                fb = fbt * tb + kb * h * (f_rope_b - fbt * tb) / (m_b + h * kb)
                # a brake resists and never pushes: 0 <= F_b <= F_b(t), and no
                # more than stops the brake truck within the step
                if fb < 0.0:
                    fb = 0.0
                elif fb > fbt:
                    fb = fbt
                if vb + h * (f_rope_b - fb) / m_b < 0.0:
                    fb = f_rope_b + m_b * vb / h
                    if fb < 0.0:
                        fb = 0.0
                set_load(brake_load, "load", f_rope_b - fb)
            if rope > 0.0:
                f = rope / dist
                set_load(hitch_load, "loadVector", [f * dx, f * dy, f * dz])
                fx = f * dx
                slack[0] = False
            else:
                if not slack[0]:            # (a slack rope's zero load is set once)
                    set_load(hitch_load, "loadVector", zeros3)
                    slack[0] = True
                fx = 0.0
            vals[0] = rope
            vals[1] = fb
            vals[2] = vb
            return fx, th

        return forces

    def finished(self, t, speed, slip):
        """True when the run is over (:class:`Standstill`): the settled window of
        ``hold_time`` after the first standstill with the drive at its limit
        (``speed`` [m/s]; ``slip`` [-], that of the most-slipping driven spin
        group) after the brake start.  (Replaced by the closure of
        :meth:`_make_finished` at :meth:`bind`.)"""
        raise RuntimeError("TowTestManoeuvre.finished before bind()")

    def _make_finished(self):
        ss, start, events = self.standstill, self._start_cell, self.events
        if ss is None:
            return lambda t, speed, slip: False
        vals = self.values
        still = [None]
        # the settled window: its start [s], the rope force's band [N]
        since, lo, hi = [None], [0.0], [0.0]
        ss_speed, ss_slip, hold, tol = ss.speed, ss.slip, ss.hold_time, 1e-9 * self._h
        v_tol, f_rel, f_abs = ss.settle_speed, ss.settle_force_rel, ss.settle_force_abs

        x_cell, dig_time, dig_travel = self._x_cell, ss.dig_in_time, ss.dig_in_travel
        spin_from = [None, 0.0]            # [time [s], x [m]] the drive reached its limit

        def finished(t, speed, slip):
            if start[0] is None:
                # digging in place before the brake start: the drive at its limit
                # for dig_time while the truck travels less than dig_travel
                if slip <= ss_slip:
                    spin_from[0] = None
                elif spin_from[0] is None:
                    spin_from[0], spin_from[1] = t, x_cell[0]
                elif t >= spin_from[0] + dig_time - tol:
                    travel = x_cell[0] - spin_from[1]
                    if travel < dig_travel:
                        events["dug_in"] = (
                            f"the truck dug in place before the brake start: its driven "
                            f"wheels spun (slip > {ss_slip:g}) from t = {spin_from[0]:.2f} s "
                            f"for {dig_time:g} s while it travelled {travel * 100:+.1f} cm")
                        return True
                    spin_from[0], spin_from[1] = t, x_cell[0]
                return False
            if still[0] is None:
                if abs(speed) < ss_speed and slip > ss_slip:
                    still[0] = t
                    events["standstill_time"] = t
                else:
                    return False
            f = vals[0]
            if since[0] is not None and abs(speed) < v_tol:
                a = lo[0] if f > lo[0] else f
                b = hi[0] if f < hi[0] else f
                half = f_rel * 0.5 * abs(a + b)
                if half < f_abs:
                    half = f_abs
                if b - a <= 2.0 * half:
                    lo[0], hi[0] = a, b
                    if t >= since[0] + hold - tol:
                        events["settled_time"] = since[0]
                        events["stopped"] = True
                        return True
                    return False
            # (re)start the window here, or wait while the truck still moves
            since[0] = t if abs(speed) < v_tol else None
            lo[0] = hi[0] = f
            return False

        return finished
