"""The truck as an Exudyn multibody model, and the tow test around it.

Bodies (all ``NodeRigidBodyRotVecLG``, Lie-group rotation vectors): chassis
(sprung mass), front and rear rigid axle, four wheels; plus the brake truck, a
1-DOF mass moving along x.  Joints and force elements:

* axle - chassis: ``GenericJoint`` with free vertical translation (z) and free
  roll (x); two coil spring-dampers (``SpringDamper``) per axle carry it, with
  the static spring force as preload (so the model starts in equilibrium);
* wheel - axle: ``RevoluteJointZ``, spin axis y (left);
* locked differential: a ``GenericJoint`` FL - FR locking only the relative
  rotation about the spin axis (an exact constraint instead of a stiff
  torsional spring: no extra stiff mode, both front wheels spin exactly
  alike);
* front drive: ``Torque`` loads, half of the axle torque M on each front wheel
  and the reaction -M on the front axle; rear wheels roll free;
* terrain: a ``Force`` (global) at each wheel centre and a body-fixed
  ``Torque`` about the axle, set once per step by
  :class:`vehicle.binding.TerrainBinding`;
* towrope: tension-only spring-damper hitch -> brake truck, explicit in the
  pre-step (its period, 2 pi sqrt(m_eff/k) ~ 1 s, is hundreds of steps);
* brake truck: until braking starts it drives along by itself, a critically
  damped follow controller on its own drive (implicit Euler in its speed)
  that keeps the rope just slack (gap = length - slack), so the rope carries
  nothing; from the brake start (a travel distance of the test truck, or a
  time) its drive is off and it brakes with F_b(t) tanh(v_b / v_eps), F_b
  rising linearly;
* straight-line guide: the terrain interface has longitudinal forces only, so
  nothing would resist yaw and side drift (measured: with unequal front
  pressures the truck yawed 14 deg in 4 s).  A ``GenericJoint`` ground - chassis
  locks the lateral translation and the yaw of a point on the ground below the
  chassis CG (where tire side forces would act); heave, pitch and roll stay
  free.

The test procedure (the field test; :meth:`TruckModel.run`):

1. drive-off: the driver opens the throttle, i.e. the governor's set speed
   ramps linearly from 0 to full over ``drive_off_time`` (the droop band
   scales with the set speed), so the wheels spin up with the truck instead of
   taking the full torque at t = 0;
2. the truck drives on at its governed speed; the brake truck follows with the
   rope slack;
3. when the test truck has travelled ``BrakeTruck.start_distance`` (or at
   ``BrakeTruck.start_time``) the brake truck brakes with a rising force;
4. once the truck stands with spinning front wheels (:class:`Standstill`:
   speed below ``speed`` and front slip above ``slip``) the run goes on for
   ``hold_time`` and stops cleanly from the pre-step; the time given to
   :meth:`TruckModel.run` is only a maximum.

Solver: generalized-alpha, spectral radius 0.8 (spinning Lie-group wheels,
``shared/EXUDYN_NOTES.md``), fixed step, no solution files, no graphics.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import exudyn as exu
from exudyn.itemInterface import (Force, GenericJoint, LoadCoordinate, MarkerBodyPosition,
                                  MarkerBodyRigid, MarkerNodeCoordinate, Node1D,
                                  NodeRigidBodyRotVecLG,
                                  ObjectConnectorCartesianSpringDamper, ObjectGround,
                                  ObjectMass1D, ObjectRigidBody, RevoluteJointZ, SpringDamper,
                                  Torque)
from exudyn.utilities import RotationMatrixX

from terrain.interface import WheelSetup
from terrain.validation import check_range
from vehicle.binding import ModelItems, Replay, SimulationDiverged, SimulationLog, TerrainBinding
from vehicle.driveline import Driveline
from vehicle.spec import GRAVITY, TruckSpec

__all__ = ["WHEEL_NAMES", "TowRope", "BrakeTruck", "Standstill", "Integration", "Replay",
           "TruckModel", "wheel_setups", "static_wheel_heights", "SimulationDiverged",
           "SimulationLog"]

#: Wheel order used everywhere (binding order of the terrain contact).
WHEEL_NAMES = ("FL", "FR", "RL", "RR")

_SPIN_AXIS = RotationMatrixX(-0.5 * math.pi)  # joint z-axis -> body y-axis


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

    Until braking starts it drives along by itself: a follow controller on its
    own drive keeps the rope gap at ``TowRope.length - TowRope.slack`` (rope
    slack, no force on the test truck).  Braking starts when the first of the
    two triggers is reached; from then on its drive is off and it brakes.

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
        force T; the creep rolls the test truck's rear wheels a little and so
        adds a part (creep / soil velocity floor) of their rolling resistance
        to the end-of-test force balance: 1 mm/s keeps that below 1 %
        (measured: 1 cm/s lowered the final rope force by 1-2 %).
    follow_frequency : float
        Natural frequency f [Hz] of the critically damped follow controller
        before braking (gains m (2 pi f)^2 and 2 m (2 pi f)); its tracking
        error under the test truck's acceleration a is a / (2 pi f)^2: 2 mm at
        the 0.3 m/s^2 of a drive-off on soft soil, 1.6 cm at 2.5 m/s^2 on a
        road, inside the rope's slack.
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
    """When the tow test is over: the truck stands with spinning front wheels.

    Checked once braking has started: the first time the chassis speed is
    below ``speed`` and the mean front slip above ``slip`` is the standstill
    time; the run ends ``hold_time`` later.

    Parameters
    ----------
    speed : float
        Speed [m/s] below which the truck counts as standing.
    slip : float
        Front slip [-] above which the front wheels count as spinning.
    hold_time : float
        How long [s] the run goes on after the standstill.
    """

    speed: float = 0.05
    slip: float = 0.9
    hold_time: float = 2.0

    def __post_init__(self):
        check_range("Standstill.speed", self.speed, 0.0, 1.0, "m/s", low_open=True)
        check_range("Standstill.slip", self.slip, 0.0, 1.0, "-")
        check_range("Standstill.hold_time", self.hold_time, 0.0, 100.0, "s")


@dataclass(frozen=True)
class Integration:
    """Time integration settings.

    Parameters
    ----------
    step : float
        Fixed time step h [s].
    spectral_radius : float
        Generalized-alpha rho_inf [-]; <= 0.8 with spinning Lie-group wheels.
    log_every : int
        Record every n-th step.
    stabilise : bool
        Linearly implicit spin step in the binding (True); False only to
        measure what it does.
    newton_tolerance : float
        Relative Newton tolerance of Exudyn's solver [-] (1e-6: 2.4 instead of
        4 iterations per step, results equal to 4 digits).
    newton_slip : float
        Predicted front slip change per step [-] above which the binding takes
        a second Newton iteration of the spin step.
    """

    step: float = 5e-3
    spectral_radius: float = 0.8
    log_every: int = 4
    stabilise: bool = True
    newton_tolerance: float = 1e-6
    newton_slip: float = 0.01

    def __post_init__(self):
        check_range("Integration.step", self.step, 0.0, 0.1, "s", low_open=True)
        check_range("Integration.spectral_radius", self.spectral_radius, 0.0, 1.0, "-")
        if int(self.log_every) != self.log_every or self.log_every < 1:
            raise ValueError(f"Integration.log_every = {self.log_every!r} must be an "
                             f"integer >= 1")


def wheel_setups(spec: TruckSpec, inflation, x_front=0.0):
    """The four :class:`terrain.WheelSetup` (order FL, FR, RL, RR) to bind.

    Parameters
    ----------
    spec : TruckSpec
    inflation : float or sequence of 4 floats
        Inflation pressure(s) [Pa].
    x_front : float
        Initial x of the front axle [m]; the rear axle is a wheelbase behind.
    """
    p = list(inflation) if hasattr(inflation, "__len__") else [inflation] * 4
    if len(p) != 4:
        raise ValueError(f"inflation must be one pressure or 4, got {len(p)}")
    tire = spec.tire
    for name, pi in zip(WHEEL_NAMES, p):
        check_range(f"inflation of wheel {name}", pi, tire.min_inflation, tire.max_inflation,
                    "Pa")
    tf, tr = spec.front_axle.track, spec.rear_axle.track
    xr = x_front - spec.wheelbase
    return [WheelSetup("FL", tire, float(p[0]), 0.5 * tf, x_front),
            WheelSetup("FR", tire, float(p[1]), -0.5 * tf, x_front),
            WheelSetup("RL", tire, float(p[2]), 0.5 * tr, xr),
            WheelSetup("RR", tire, float(p[3]), -0.5 * tr, xr)]


def static_wheel_heights(spec: TruckSpec, static_penetration, g=GRAVITY):
    """Wheel-centre heights [m] of the truck at rest, order FL, FR, RL, RR.

    Parameters
    ----------
    spec : TruckSpec
    static_penetration : callable (wheel_index, load [N]) -> penetration [m]
        Depth of the undeformed tire's lowest point below z = 0 (sinkage plus
        tire deflection) under the static wheel load, e.g.
        ``lambda i, F: ground.static_penetration(setups[i], F)``.
    g : float
        Gravitational acceleration [m/s^2].

    Returns
    -------
    list of 4 floats: D/2 - penetration [m].
    """
    loads = spec.static_wheel_loads(g)
    r = 0.5 * spec.tire.diameter
    heights = []
    for i, load in enumerate(loads):
        pen = float(static_penetration(i, load))
        check_range(f"static penetration of wheel {WHEEL_NAMES[i]}", pen, 0.0, r, "m")
        heights.append(r - pen)
    return heights


class TruckModel:
    """The truck on a terrain, optionally towing a brake truck.

    Parameters
    ----------
    spec : TruckSpec
    contact : terrain.WheelContact
        Bound wheels, order FL, FR, RL, RR (see :func:`wheel_setups`).
    wheel_heights : sequence of 4 floats
        Initial (static) wheel-centre heights [m], see
        :func:`static_wheel_heights`; springs are preloaded for them.
    x_front : float
        Initial x of the front axle [m] (the one used for the setups).
    tow : TowRope or None
        Towrope; None: no brake truck.
    brake : BrakeTruck
        The brake truck (only with a rope).
    replay : Replay or None
        Prescribed chassis speed and front spin; the rope and brake truck are
        then left out and the speed controller's force is reported as the
        rope force.
    drive_off_time : float
        Time [s] over which the throttle (the governor's set speed) ramps
        linearly from 0 to full at the start; 0: full throttle from t = 0.
    standstill : Standstill or None
        End of the test: once braking has started and the truck stands with
        spinning front wheels, the run ends ``hold_time`` later.  None: run to
        the time given to :meth:`run`.
    integration : Integration
    guide : bool
        Keep the truck on a straight line (lateral position and yaw locked,
        see the module docstring).
    g : float
        Gravitational acceleration [m/s^2].

    Notes
    -----
    One model runs once (:meth:`run`); build a new one for another run.
    """

    def __init__(self, spec: TruckSpec, contact, wheel_heights, *, x_front=0.0,
                 tow: TowRope | None = TowRope(), brake: BrakeTruck = BrakeTruck(),
                 replay: Replay | None = None, drive_off_time: float = 3.0,
                 standstill: Standstill | None = Standstill(),
                 integration: Integration = Integration(), guide=True, g=GRAVITY):
        if list(getattr(contact, "names", WHEEL_NAMES)) != list(WHEEL_NAMES):
            raise ValueError(f"contact wheels must be bound in the order {WHEEL_NAMES}, "
                             f"got {list(contact.names)}")
        if len(wheel_heights) != 4:
            raise ValueError("wheel_heights needs 4 values (FL, FR, RL, RR)")
        self.spec = spec
        self.contact = contact
        self.tow = None if replay is not None else tow
        self.brake = brake
        self.replay = replay
        self.drive_off_time = check_range("drive_off_time", drive_off_time, 0.0, 1e3, "s")
        self.standstill = standstill
        self.integration = integration
        self.g = g
        self.guide = bool(guide)
        self.wheel_heights = [float(z) for z in wheel_heights]
        self.x_front = float(x_front)
        self.driveline = Driveline(spec.driveline)
        self._sc = exu.SystemContainer()
        self.mbs = self._sc.AddSystem()
        self.items = self._build()
        self._ran = False
        self._progress = None
        self.binding = None
        self.wall_time = math.nan

    def set_progress(self, callback):
        """Call ``callback(t)`` with the model time t [s] every 50 steps of
        :meth:`run` (e.g. a progress bar); None switches it off."""
        self._progress = callback

    # ---------------------------------------------------------------- building
    def _rigid(self, mass, inertia, position, rotation_x=0.0, velocity=(0.0, 0.0, 0.0),
               omega_local=(0.0, 0.0, 0.0)):
        """Rigid body of ``mass`` [kg] and principal ``inertia`` [kg m^2] about its
        CG at global ``position`` [m], rolled by ``rotation_x`` [rad], with its
        weight as a force at the CG.  Returns (node, body, marker at the CG)."""
        mbs = self.mbs
        node = mbs.AddNode(NodeRigidBodyRotVecLG(
            referenceCoordinates=[*position, rotation_x, 0.0, 0.0],
            initialVelocities=[*velocity, *omega_local]))
        body = mbs.AddObject(ObjectRigidBody(mass=mass, inertia=[*inertia, 0.0, 0.0, 0.0],
                                             nodeNumber=node))
        marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body))
        mbs.AddLoad(Force(markerNumber=marker, loadVector=[0.0, 0.0, -mass * self.g]))
        return node, body, marker

    def _on_chassis(self, point, position_only=False):
        """Marker on the chassis at the global (initial) ``point`` [m]."""
        local = [point[i] - self._cg[i] for i in range(3)]
        kind = MarkerBodyPosition if position_only else MarkerBodyRigid
        return self.mbs.AddMarker(kind(bodyNumber=self._chassis_body, localPosition=local))

    def _add_axle(self, axle, x_axle, z_left, z_right, static_load, velocity, spin):
        """Rigid axle on a vertical/roll joint with two preloaded springs, and its
        two wheels on revolute joints.  ``static_load``: ground reaction of
        the axle at rest [N]; ``spin``: initial spin of its wheels [rad/s].
        Returns (axle node, axle body, [wheel nodes], [wheel markers])."""
        mbs, g = self.mbs, self.g
        tire, m_w = self.spec.tire, self.spec.wheel_mass
        t = axle.track
        roll = math.asin((z_left - z_right) / t)
        cr, sr = math.cos(roll), math.sin(roll)
        za = 0.5 * (z_left + z_right)
        centre = [x_axle, 0.0, za]
        # axle: roll inertia from the spec, yaw alike, pitch 1/10 (estimates;
        # yaw and pitch are locked to the chassis by the joint)
        n_a, b_a, m_a = self._rigid(axle.mass, [axle.roll_inertia, 0.1 * axle.roll_inertia,
                                                axle.roll_inertia], centre, roll, velocity)
        mbs.AddObject(GenericJoint(markerNumbers=[self._on_chassis(centre), m_a],
                                   constrainedAxes=[1, 1, 0, 0, 1, 1]))
        # springs carry the sprung share: preload = (axle load - unsprung weight) / 2
        f_spring = 0.5 * (static_load - (axle.mass + 2.0 * m_w) * g)
        for side in (1.0, -1.0):
            ya = side * 0.5 * axle.spring_spacing
            bottom = [x_axle, ya * cr, za + ya * sr]
            top = [x_axle, ya, za + 0.5]
            m_bottom = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_a,
                                                        localPosition=[0.0, ya, 0.0]))
            mbs.AddObject(SpringDamper(markerNumbers=[self._on_chassis(top, True), m_bottom],
                                       referenceLength=math.dist(bottom, top),
                                       stiffness=axle.spring_stiffness,
                                       damping=axle.spring_damping, force=-f_spring))
        # wheels: spin inertia from the tire; about x and z a thick ring,
        # I_spin / 2 + m B^2 / 12 (estimate)
        i_tilt = 0.5 * tire.spin_inertia + m_w * tire.width ** 2 / 12.0
        nodes, markers = [], []
        for side in (1.0, -1.0):
            yw = side * 0.5 * t
            n_w, _, m_w_r = self._rigid(m_w, [i_tilt, tire.spin_inertia, i_tilt],
                                        [x_axle, yw * cr, za + yw * sr], roll, velocity,
                                        (0.0, spin[len(nodes)], 0.0))
            m_side = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b_a, localPosition=[0.0, yw, 0.0]))
            mbs.AddObject(RevoluteJointZ(markerNumbers=[m_side, m_w_r],
                                         rotationMarker0=_SPIN_AXIS, rotationMarker1=_SPIN_AXIS))
            nodes.append(n_w)
            markers.append(m_w_r)
        return n_a, b_a, nodes, markers

    def _build(self):
        spec, mbs = self.spec, self.mbs
        l, ch, xf, zw = spec.wheelbase, spec.chassis, self.x_front, self.wheel_heights
        v0, w0 = 0.0, [0.0] * 4
        if self.replay is not None:
            v0, wf = self.replay.at_start()
            w0 = [wf, wf, v0 / zw[2], v0 / zw[3]]   # rear: rolling, r_e ~ centre height
        vel = (v0, 0.0, 0.0)
        ground = mbs.AddObject(ObjectGround())
        # chassis, level, CG a behind the front axle at cg_height
        self._cg = cg = [xf - ch.cg_behind_front_axle, 0.0, ch.cg_height]
        n_c, b_c, _ = self._rigid(ch.sprung_mass,
                                  [ch.roll_inertia, ch.pitch_inertia, ch.yaw_inertia], cg,
                                  velocity=vel)
        self._chassis_body = b_c
        front, rear = spec.static_axle_loads(self.g)
        n_fa, b_fa, wn_f, wm_f = self._add_axle(spec.front_axle, xf, zw[0], zw[1], front, vel,
                                                w0[0:2])
        _, _, wn_r, wm_r = self._add_axle(spec.rear_axle, xf - l, zw[2], zw[3], rear, vel,
                                          w0[2:4])
        wheel_nodes, wheel_markers = wn_f + wn_r, wm_f + wm_r
        # locked differential: relative rotation FL - FR about the spin axis
        # (joint y = wheel y) locked, an exact constraint
        mbs.AddObject(GenericJoint(markerNumbers=wm_f, constrainedAxes=[0, 0, 0, 0, 1, 0]))
        # loads written by the binding every step
        wheel_force = [mbs.AddLoad(Force(markerNumber=m, loadVector=[0.0, 0.0, 0.0]))
                       for m in wheel_markers]
        wheel_torque = [mbs.AddLoad(Torque(markerNumber=m, loadVector=[0.0, 0.0, 0.0],
                                           bodyFixed=True)) for m in wheel_markers]
        axle_torque = mbs.AddLoad(Torque(markerNumber=mbs.AddMarker(
            MarkerBodyRigid(bodyNumber=b_fa)), loadVector=[0.0, 0.0, 0.0], bodyFixed=True))
        if self.guide:
            # straight-line guide at ground level below the CG: y and yaw locked
            m_guide = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground,
                                                    localPosition=[cg[0], 0.0, 0.0]))
            mbs.AddObject(GenericJoint(markerNumbers=[m_guide, self._on_chassis([cg[0], 0, 0])],
                                       constrainedAxes=[0, 1, 0, 0, 0, 1]))
        hitch = [xf - l - spec.hitch_behind_rear_axle, 0.0, spec.hitch_height]
        m_hitch = self._on_chassis(hitch, True)
        extra = {}
        if self.tow is not None:
            # brake truck: mass point on x at hitch height, the rope slack by `slack`
            brake_ref = hitch[0] - (self.tow.length - self.tow.slack)
            n_b = mbs.AddNode(Node1D(referenceCoordinates=[brake_ref], initialCoordinates=[0.0],
                                     initialVelocities=[0.0]))
            mbs.AddObject(ObjectMass1D(mass=self.brake.mass, nodeNumber=n_b,
                                       referencePosition=[0.0, 0.0, spec.hitch_height]))
            extra.update(
                brake_ref_x=brake_ref, brake_hitch_z=spec.hitch_height,
                brake_load=mbs.AddLoad(LoadCoordinate(markerNumber=mbs.AddMarker(
                    MarkerNodeCoordinate(nodeNumber=n_b, coordinate=0)), load=0.0)),
                hitch_force=mbs.AddLoad(Force(markerNumber=m_hitch, loadVector=[0.0, 0.0, 0.0])))
        if self.replay is not None:
            # implicit speed controller at the hitch (x only), critically damped
            # on the total mass: k = m (2 pi f)^2, d = 2 m (2 pi f)
            om = 2.0 * math.pi * self.replay.speed_frequency
            k, d = spec.total_mass * om * om, 2.0 * spec.total_mass * om
            m_g = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0] * 3))
            extra.update(controller_gains=(k, d), controller=mbs.AddObject(
                ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m_g, m_hitch], stiffness=[k, 0.0, 0.0],
                    damping=[d, 0.0, 0.0], offset=[hitch[0] + d / k * v0, 0.0, 0.0])))
        mbs.Assemble()
        if self.tow is not None:
            extra["brake_index"] = mbs.GetNodeODE2Index(n_b)
        ref = [mbs.GetNodeOutput(n, exu.OutputVariableType.Position).tolist()
               for n in wheel_nodes]
        return ModelItems(
            wheel_names=WHEEL_NAMES, wheel_index=[mbs.GetNodeODE2Index(n) for n in wheel_nodes],
            wheel_ref=[(p[0], p[2]) for p in ref], wheel_force=wheel_force,
            wheel_torque=wheel_torque, axle_torque=axle_torque,
            front_axle_index=mbs.GetNodeODE2Index(n_fa),
            chassis_index=mbs.GetNodeODE2Index(n_c), chassis_node=n_c, chassis_body=b_c,
            hitch_local=[hitch[i] - cg[i] for i in range(3)], hitch_ref_x=hitch[0],
            spin_inertia=[spec.tire.spin_inertia] * 4, total_mass=spec.total_mass,
            wheel_radius=[0.5 * spec.tire.diameter] * 4, **extra)

    # ----------------------------------------------------------------- running
    def settings(self, max_time):
        """Exudyn SimulationSettings for a run of at most ``max_time`` [s]."""
        h = self.integration.step
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.endTime = max_time
        ti.numberOfSteps = max(1, int(round(max_time / h)))  # fixed step h
        ti.adaptiveStep = False
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = self.integration.spectral_radius
        # the terrain loads are set by the first pre-step, i.e. after Exudyn would
        # compute initial accelerations (with zero tire forces, -g everywhere);
        # the model starts in static equilibrium, so start from zero instead
        ti.generalizedAlpha.computeInitialAccelerations = False
        ti.newton.relativeTolerance = self.integration.newton_tolerance
        ti.newton.useModifiedNewton = True
        ss.solution.file.write = False
        ss.solution.sensors.active = False
        return ss

    def run(self, max_time) -> SimulationLog:
        """Run the test procedure (module docstring) for at most ``max_time`` [s].

        The run ends ``standstill.hold_time`` after the truck stands still
        with spinning front wheels (braking started; the binding stops the
        solver from its pre-step), or at ``max_time``.  The log tells which:
        ``stopped`` (standstill reached), ``standstill_time``,
        ``brake_start_time`` and ``brake_start_distance`` (NaN if not reached).

        Raises
        ------
        SimulationDiverged
            when a wheel state or force becomes non-finite, a wheel sinks
            beyond the terrain's limit, the chassis tilts over, or Newton fails;
            its ``log`` attribute holds the records up to then.
        """
        if self._ran:
            raise RuntimeError("TruckModel.run may be called once; build a new model")
        self._ran = True
        check_range("max_time", max_time, 0.0, 1e6, "s", low_open=True)
        ss = self.settings(max_time)
        n_steps = int(round(max_time / self.integration.step))
        self.binding = TerrainBinding(self.mbs, self.items, self.contact, self.driveline,
                                      self.integration.step, n_steps,
                                      self.integration.log_every, tow=self.tow,
                                      brake=self.brake, replay=self.replay,
                                      stabilise=self.integration.stabilise,
                                      newton_slip=self.integration.newton_slip,
                                      drive_off_time=self.drive_off_time,
                                      standstill=self.standstill)
        self.binding.progress[0] = self._progress
        self.mbs.SetPreStepUserFunction(self.binding.pre_step)
        # the solver object itself rather than mbs.SolveDynamic: the same
        # generalized-alpha solver, without the banner SolveDynamic prints to
        # stdout on failure, and with its convergence flags for the message
        solver = exu.MainSolverImplicitSecondOrder()
        t0 = _time.perf_counter()
        try:
            ok = solver.SolveSystem(self.mbs, ss)
        except Exception as err:  # e.g. a failing linear solve
            ok = False
            if not self.binding.message:
                t = self.mbs.systemData.GetTime()
                self.binding.message = (f"diverged at t = {t:.3f} s: solver failed "
                                        f"({_last_line(err)}); {self.binding.deepest_wheel()}")
        self.wall_time = _time.perf_counter() - t0
        if not ok and not self.binding.message:
            t = self.mbs.systemData.GetTime()
            why = ("Newton did not converge" if solver.conv.newtonSolutionDiverged
                   or solver.conv.stepReductionFailed else "solver failed")
            self.binding.message = (f"diverged at t = {t:.3f} s: {why} at step "
                                    f"h = {self.integration.step:g} s; "
                                    f"{self.binding.deepest_wheel()}")
        log = self.binding.log.trimmed()
        if self.binding.message:
            log.message = self.binding.message
            err = SimulationDiverged(self.binding.message)
            err.log = log           # what was recorded up to the divergence
            raise err
        return log

    @property
    def model_time(self):
        """Model time [s] reached by the last :meth:`run` (its end)."""
        return self.mbs.systemData.GetTime()

    @property
    def real_time_factor(self):
        """Model seconds per wall-clock second of the last :meth:`run`."""
        return self.mbs.systemData.GetTime() / self.wall_time


def _last_line(err) -> str:
    """The last non-empty line of an exception's text, at most 200 characters."""
    lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
    return (lines[-1] if lines else type(err).__name__)[:200]
