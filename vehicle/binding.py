"""The terrain force plugin: binds a :class:`terrain.WheelContact` to the truck.

Once per time step (``mbs.SetPreStepUserFunction``) the plugin reads the wheel
states, asks the contact for forces, stabilises the stiff spin dynamics (see
below), writes forces and torques into Exudyn ``Force``/``Torque`` loads,
commits the ruts, logs, and checks for divergence.  The per-step path is one
closure of scalar ``math`` on Python lists; Exudyn's state is read with two
calls (``GetODE2Coordinates`` and ``_t``, ~3 us) instead of one call per
quantity.  Exudyn calls the pre-step with the step's *end* time t + h; the
state it sees is the one at t.

Linearly implicit spin step
---------------------------
Loads set in the pre-step are explicit: they stay constant over the step.  The
wheel spin is stiff: with k_U = dU/dw (``ContactState.spin_stiffness``) the
soil torque r U damps the spin at the rate r k_U / I (time constants ~1e-4 s at
low slip), and the governor droop gives |dM/dw| / I ~ 1e4 1/s.  Applied as they
are, such loads chatter for h > 2 I / (r k_U - dM/dw): measured on loam, the
spin limit-cycles and the mean speeds are wrong from h = 0.5 ms on.  The plugin
therefore takes one implicit Euler step of the spin and forward-speed equations,
with U linearised (a Rosenbrock-Euler step):

    I_f dw_f = h (M(w_f + dw_f) - sum_front r_i (U_i + k_Ui dw_f + k_Vi dv))
    I_j dw_j = h (-r_j (U_j + k_Uj dw_j + k_Vj dv))             (rear wheels)
    m dv     = h (F_x,explicit + sum_all (U_i + k_Ui dw_i + k_Vi dv))

front: both wheels together (the differential is locked); dv: the truck's
forward speed change, k_V = dU/dv = (dU/ds)(ds/dv), stiff at standstill where
ds/dv = -1/v_eps; m: the truck's total mass; F_x,explicit: rope force and
rolling resistances.  The governor M(w) is piecewise linear and solved exactly
(:meth:`vehicle.driveline.Driveline.implicit_step`).  The plugin applies the
end-of-step values U_i + k_Ui dw_i + k_Vi dv and M(w_f + dw_f) as the loads of
the step.  Because U(s) saturates, a tangent taken at the start of a step in
which the slip moves far (> ``newton_slip``, e.g. the start from rest)
overshoots; then a second Newton iteration re-linearises the driven front
pair at the predicted end of step (one more terrain evaluation, in transients
only).  At a steady state dw = dv = 0 and the loads equal the terrain's forces:
steady states are unchanged, transients are damped as by implicit Euler.

Test procedure
--------------
Throttle: the governor's set speed is theta(t) w_gov with theta ramping from 0
to 1 over ``drive_off_time`` (the droop band scales with it, M_theta(w) =
M(w / theta)); the implicit governor step is solved in the scaled speed
u = w / theta.  Brake truck: before the brake start a follow controller on its
own drive keeps the rope gap e = |hitch - rope end| - (length - slack) at
zero, critically damped, implicit Euler in its speed,

    m dv_b = h F,  F = -g m (w_c^2 (e + h e') + 2 w_c e'),  e' = e'_0 + g dv_b,

(g = d|gap|/dx_b, about -1), so the rope is slack and carries nothing; from
the brake start (test-truck travel ``start_distance`` or time ``start_time``)
the drive is off and the braking force rises.  End: once braking has started,
the first state with speed < ``Standstill.speed`` and front slip >
``Standstill.slip`` is the standstill; ``hold_time`` later the pre-step
returns False, which stops Exudyn's solver after that step as a success.

Imposed kinematics (replay)
---------------------------
With a :class:`Replay` the front spin increment is prescribed,
dw_f = w_ref(t+h) - w_ref(t) + (w_ref(t) - w(t)) h/(h + tau), and the drive
torque is what the spin equation above needs for it:
M = (I_f dw_f + h sum_front r_i U_i,applied) / h.  The forward speed is held by
an implicit (C++) spring-damper at the hitch (:mod:`vehicle.model`) whose
force is reported as the rope force (the pull the truck delivers).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


class SimulationDiverged(RuntimeError):
    """The time integration left the model's valid range; the message names the
    time and the wheel (or body)."""


@dataclass
class SimulationLog:
    """Every ``log_every``-th step of a run, preallocated NumPy arrays (SI).

    Per-wheel arrays have shape (n, 4), wheel order FL, FR, RL, RR; the values
    are those of the state at ``time`` (the loads applied in the step after it
    for ``drive_torque``).

    Attributes
    ----------
    time [s]; distance: chassis travel since start [m]; speed: chassis forward
    speed [m/s]; omega: wheel spin rates about the axle [rad/s]; axle_speed:
    front shaft speed relative to the axle housing [rad/s]; slip [-];
    slip_front: mean slip of FL and FR [-]; drive_torque: front axle torque M
    [N m]; rope_force: towrope tension, or the replay controller's pull [N];
    brake_force: braking force on the brake truck [N]; brake_speed [m/s];
    circumferential: U per wheel [N]; U_front: U_FL + U_FR [N];
    rolling_resistance: R per wheel [N]; R_total [N]; normal [N]; sinkage [m];
    rut_depth [m]; deflection [m]; effective_radius [m]; height: wheel-centre
    heights [m]; pitch: chassis pitch angle, nose down positive [rad];
    throttle: governor set speed / full set speed [-].
    count: number of records; message: divergence message or "".
    brake_start_time [s], brake_start_distance [m]: when and where braking
    started (NaN: never); standstill_time [s]: first standstill with spinning
    front wheels after the brake start (NaN: never); stopped: the run ended
    ``hold_time`` after that standstill (not at the maximum time).
    """

    time: np.ndarray
    distance: np.ndarray
    speed: np.ndarray
    axle_speed: np.ndarray
    slip_front: np.ndarray
    drive_torque: np.ndarray
    rope_force: np.ndarray
    brake_force: np.ndarray
    brake_speed: np.ndarray
    U_front: np.ndarray
    R_total: np.ndarray
    pitch: np.ndarray
    omega: np.ndarray
    slip: np.ndarray
    circumferential: np.ndarray
    rolling_resistance: np.ndarray
    normal: np.ndarray
    sinkage: np.ndarray
    rut_depth: np.ndarray
    deflection: np.ndarray
    effective_radius: np.ndarray
    height: np.ndarray
    throttle: np.ndarray
    count: int = 0
    message: str = ""
    brake_start_time: float = math.nan
    brake_start_distance: float = math.nan
    standstill_time: float = math.nan
    stopped: bool = False

    SCALARS = ("time", "distance", "speed", "axle_speed", "slip_front", "drive_torque",
               "rope_force", "brake_force", "brake_speed", "U_front", "R_total", "pitch",
               "throttle")
    EVENTS = ("brake_start_time", "brake_start_distance", "standstill_time", "stopped")
    WHEELS = ("omega", "slip", "circumferential", "rolling_resistance", "normal",
              "sinkage", "rut_depth", "deflection", "effective_radius", "height")

    @classmethod
    def allocate(cls, n):
        """Empty log with room for ``n`` records (NaN-filled)."""
        arrays = {k: np.full(n, np.nan) for k in cls.SCALARS}
        arrays.update({k: np.full((n, 4), np.nan) for k in cls.WHEELS})
        return cls(**arrays)

    def trimmed(self):
        """A copy holding only the recorded rows."""
        n = self.count
        arrays = {k: getattr(self, k)[:n].copy() for k in self.SCALARS + self.WHEELS}
        events = {k: getattr(self, k) for k in self.EVENTS}
        return SimulationLog(**arrays, count=n, message=self.message, **events)


@dataclass(frozen=True)
class Replay:
    """Prescribed kinematics, from measured arrays (linear interpolation).

    Parameters
    ----------
    time : array
        Strictly increasing sample times [s]; values outside are held.
    speed : array
        Chassis forward speed v(t) [m/s].
    front_spin : array
        Front wheel spin rate relative to the axle w(t) [rad/s].
    speed_frequency : float
        Bandwidth f_c [Hz] of the implicit speed controller at the hitch
        (critically damped spring-damper on the total mass).
    spin_time_constant : float
        tau [s] with which a spin tracking error is corrected (the reference's
        own increments are followed exactly).
    """

    time: np.ndarray
    speed: np.ndarray
    front_spin: np.ndarray
    speed_frequency: float = 5.0
    spin_time_constant: float = 0.02

    def __post_init__(self):
        t = np.asarray(self.time, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"Replay.time must be a 1-D array of >= 2 samples, got shape "
                             f"{t.shape}")
        for name in ("time", "speed", "front_spin"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != t.shape:
                raise ValueError(f"Replay.{name} has shape {a.shape}, Replay.time {t.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"Replay.{name} contains non-finite values")
        if not np.all(np.diff(t) > 0):
            raise ValueError("Replay.time must be strictly increasing")
        if not self.speed_frequency > 0 or not self.spin_time_constant >= 0:
            raise ValueError(f"Replay.speed_frequency = {self.speed_frequency!r} must be > 0 Hz "
                             f"and Replay.spin_time_constant = {self.spin_time_constant!r} "
                             f">= 0 s")

    def at_start(self):
        """(v(0) [m/s], w(0) [rad/s])."""
        t = np.asarray(self.time, float)
        return (float(np.interp(0.0, t, np.asarray(self.speed, float))),
                float(np.interp(0.0, t, np.asarray(self.front_spin, float))))

    def tables(self, step, n_steps):
        """Reference v [m/s], travel s [m] and w [rad/s] at t_k = k h,
        k = 0 .. n_steps + 1, as Python lists; s is the trapezoidal integral
        of v from t = 0."""
        t = np.asarray(self.time, float)
        v = np.asarray(self.speed, float)
        w = np.asarray(self.front_spin, float)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        tk = np.arange(n_steps + 2) * step
        s0 = np.interp(0.0, t, s)
        # before the first / after the last sample v is held constant
        s_k = np.interp(tk, t, s) - s0 + np.where(tk < t[0], (tk - t[0]) * v[0], 0.0) \
            + np.where(tk > t[-1], (tk - t[-1]) * v[-1], 0.0)
        return np.interp(tk, t, v).tolist(), s_k.tolist(), np.interp(tk, t, w).tolist()


@dataclass
class ModelItems:
    """Exudyn numbers and constants the plugin needs (filled by the model).

    Wheel order FL, FR, RL, RR.  ``*_index``: first ODE2 coordinate index of a
    node; positions [m], inertias [kg m^2], masses [kg]."""

    wheel_names: tuple
    wheel_index: list
    wheel_ref: list              # (x, z) reference position of each wheel node
    wheel_force: list            # Force load (global) at each wheel centre
    wheel_torque: list           # Torque load (body-fixed) on each wheel
    axle_torque: int             # Torque load (body-fixed) on the front axle
    front_axle_index: int
    chassis_index: int
    chassis_node: int
    chassis_body: int
    hitch_local: list            # hitch in chassis coordinates
    hitch_ref_x: float
    hitch_force: int | None = None       # Force load at the hitch (rope)
    brake_index: int | None = None       # ODE2 index of the brake truck
    brake_ref_x: float = 0.0
    brake_hitch_z: float = 0.0           # height of the rope end at the brake truck
    brake_load: int | None = None        # LoadCoordinate on the brake truck
    controller: int | None = None        # replay speed controller
    controller_gains: tuple = (0.0, 0.0)  # (stiffness [N/m], damping [N s/m])
    spin_inertia: list = field(default_factory=list)
    total_mass: float = 0.0
    wheel_radius: list = field(default_factory=list)   # unloaded D/2


def slip_velocity_of(contact):
    """The slip regularisation speed v_eps [m/s] of a bound contact, if it
    exposes one (``slip_velocity``, or its terrain's ``velocity_floor``), else
    None."""
    v = getattr(contact, "slip_velocity", None)
    if v is None:
        v = getattr(getattr(contact, "terrain", None), "velocity_floor", None)
    return None if v is None else float(v)


def slip_speed_derivative(w, r, v, s, veps):
    """ds/dv [s/m] of the regularised slip s = (w r - v) / d,
    d = max(|w r|, |v|, v_eps) (MODEL.md, slip; r held constant):

    d = |w r|:  ds/dv = -1/d
    d = |v|:    ds/dv = -(1 + s sign(v)) / d      (s = (w r - v)/|v|)
    d = v_eps:  ds/dv = -1/d

    Parameters: spin rate ``w`` [rad/s], rolling radius ``r`` [m], forward
    speed ``v`` [m/s], the terrain's slip ``s`` [-], ``veps`` [m/s] or None
    (then d is recovered from the slip, d = |w r - v| / |s|)."""
    vr = w * r
    avr = abs(vr)
    av = abs(v)
    if veps is None:
        d = abs((vr - v) / s) if abs(s) > 1e-9 else (avr if avr > av else av)
        if d <= 0.0:
            return 0.0
        if av >= avr and abs(d - av) <= 1e-9 * d:
            return -(1.0 + s * (1.0 if v >= 0.0 else -1.0)) / d
        return -1.0 / d
    if avr >= av and avr >= veps:
        return -1.0 / avr
    if av >= veps:
        return -(1.0 + s * (1.0 if v >= 0.0 else -1.0)) / av
    return -1.0 / veps


class TerrainBinding:
    """Pre-step plugin applying terrain, drive, rope and brake forces.

    Parameters
    ----------
    mbs : exudyn MainSystem
        The assembled system (bound methods of it are cached).
    items : ModelItems
        Node, load and coordinate numbers of the truck model.
    contact : terrain.WheelContact
        Wheels bound to the terrain (order FL, FR, RL, RR).
    driveline : vehicle.driveline.Driveline
        Governor and gears (not used in replay).
    step : float
        Time step h [s].
    n_steps : int
        Number of steps of the run (sizes the log).
    log_every : int
        Record every ``log_every``-th step.
    tow : TowRope or None, brake : BrakeTruck or None
        Rope and brake truck (:mod:`vehicle.model`).
    replay : Replay or None
        Prescribed kinematics.
    stabilise : bool
        Linearly implicit spin step (True).  False applies the terrain forces
        and the governor torque as they are (only to measure what the
        stabilisation does).
    newton_slip : float
        Predicted front slip change [-] above which the second Newton
        iteration is taken.
    drive_off_time : float
        Throttle ramp time [s] (0: full throttle from the start).
    standstill : vehicle.model.Standstill or None
        End-of-test rule, armed at the brake start; None: run to the end.

    Attributes
    ----------
    pre_step : callable (mbs, t) -> bool, for ``mbs.SetPreStepUserFunction``
    log : SimulationLog
    message : str, the divergence message ("" while all is well)
    newton_steps : [int], how many steps took the second Newton iteration
    progress : [callable or None], progress callback (model time [s])
    """

    def __init__(self, mbs, items, contact, driveline, step, n_steps, log_every,
                 tow=None, brake=None, replay=None, stabilise=True, newton_slip=0.01,
                 drive_off_time=0.0, standstill=None):
        self.items = items
        self.contact = contact
        self.step = step
        self.log = SimulationLog.allocate(int(n_steps) // int(log_every) + 2)
        self.message = ""
        self.newton_steps = [0]
        #: [callable(t [s]) or None], called every 50 steps with the model time
        self.progress = [None]
        #: [x, height] of the wheel centres at the last pre-step (for messages)
        self.last_state = [None, None]
        self.pre_step = self._make_pre_step(mbs, items, contact, driveline, step, int(n_steps),
                                            int(log_every), tow, brake, replay, stabilise,
                                            newton_slip, float(drive_off_time), standstill)

    def deepest_wheel(self) -> str:
        """Text naming the wheel that sank deepest relative to its limit at the
        last pre-step (for solver failures that name no wheel themselves)."""
        x, z = self.last_state
        if x is None:
            return "no wheel state recorded"
        names = list(self.items.wheel_names)
        r0 = list(self.items.wheel_radius)
        limits = getattr(self.contact, "max_penetration", None)
        limit = list(limits) if limits is not None else [0.999 * r for r in r0]
        i = max(range(len(names)), key=lambda j: (r0[j] - z[j]) / limit[j])
        return (f"deepest wheel {names[i]}: {r0[i] - z[i]:.3f} m below z = 0 (limit "
                f"{limit[i]:.3f} m) at x = {x[i]:.2f} m")

    def _make_pre_step(self, mbs, it, contact, driveline, h, n_steps, log_every, tow, brake,
                       replay, stabilise, newton_slip, drive_off_time, standstill):
        """Build the per-step closure (locals and cell variables only)."""
        import exudyn as exu
        isfinite, tanh, sqrt = math.isfinite, math.tanh, math.sqrt
        get_q = mbs.systemData.GetODE2Coordinates
        get_v = mbs.systemData.GetODE2Coordinates_t
        set_load = mbs.SetLoadParameter
        get_body = mbs.GetObjectOutputBody
        get_node = mbs.GetNodeOutput
        get_object = mbs.GetObjectOutput
        set_object = mbs.SetObjectParameter
        ovt = exu.OutputVariableType
        POS, VEL, ROT, FORCE = ovt.Position, ovt.Velocity, ovt.RotationMatrix, ovt.Force
        evaluate, commit = contact.evaluate, contact.commit
        axle_torque, implicit_step = driveline.axle_torque, driveline.implicit_step
        dsdv = slip_speed_derivative
        veps = slip_velocity_of(contact)
        names = list(it.wheel_names)
        r0 = list(it.wheel_radius)
        limits = getattr(contact, "max_penetration", None)
        pen_limit = list(limits) if limits is not None else [0.999 * r for r in r0]
        ix = list(it.wheel_index)
        iz = [i + 2 for i in ix]
        iw = [i + 4 for i in ix]      # local angular velocity y = spin (Lie-group node)
        ix0, ix1, ix2, ix3 = ix
        iz0, iz1, iz2, iz3 = iz
        iw0, iw1, iw2, iw3 = iw
        xr0, xr1, xr2, xr3 = (p[0] for p in it.wheel_ref)
        zr0, zr1, zr2, zr3 = (p[1] for p in it.wheel_ref)
        fl0, fl1, fl2, fl3 = it.wheel_force
        tl0, tl1, tl2, tl3 = it.wheel_torque
        la = it.axle_torque
        ia_w = it.front_axle_index + 4
        ic_x = it.chassis_index
        inertia = list(it.spin_inertia)
        i_front = inertia[0] + inertia[1]
        mass = it.total_mass
        hitch = list(it.hitch_local)
        chassis_body, chassis_node = it.chassis_body, it.chassis_node
        has_rope = tow is not None and it.hitch_force is not None
        if has_rope:
            k_rope, c_rope, l_rope = tow.stiffness, tow.damping, tow.length
            gap = tow.length - tow.slack          # follow controller's set gap
            ib, bref, z_brake = it.brake_index, it.brake_ref_x, it.brake_hitch_z
            m_b, ve_b = brake.mass, brake.velocity_eps
            f_max, f_rate = brake.max_force, brake.force_rate
            d_start, t_start = brake.start_distance, brake.start_time
            om_f = 2.0 * math.pi * brake.follow_frequency
            l_hitch, l_brake = it.hitch_force, it.brake_load
        #: [brake start time or None, standstill time or None]
        events = [None, None]
        if standstill is not None:
            ss_speed, ss_slip, ss_hold = standstill.speed, standstill.slip, standstill.hold_time
        t_off = drive_off_time
        if replay is not None:
            v_tab, s_tab, w_tab = replay.tables(h, n_steps)
            k_c, d_c = it.controller_gains
            ctrl = it.controller
            x_hitch0 = it.hitch_ref_x
            w_gain = h / (h + replay.spin_time_constant)
            kk_max = len(v_tab) - 2
        log = self.log
        L = {k: getattr(log, k) for k in SimulationLog.SCALARS + SimulationLog.WHEELS}
        n_log = len(L["time"])
        counter = [0]
        n_newton = self.newton_steps
        progress = self.progress
        zeros3 = [0.0, 0.0, 0.0]
        zeros4 = [0.0, 0.0, 0.0, 0.0]
        binding = self
        last_state = self.last_state

        def diverged(t, text):
            binding.message = log.message = f"diverged at t = {t:.3f} s: {text}"
            return False

        def solve(U, r, kU, kV, fx_other, w_axle, dv_ref, dwf_ref, th):
            """Linearly implicit step (module docstring): rear dw_j = a_j + b_j dv,
            truck dv = p + q dw_f, front A dw_f = h M_th(w + dw_f) - B, throttle
            th in (0, 1].  Returns dw_f, dw_RL, dw_RR [rad/s], dv [m/s], axle
            torque M [N m]."""
            rU_f = r[0] * U[0] + r[1] * U[1]
            rkU_f = r[0] * kU[0] + r[1] * kU[1]
            rkV_f = r[0] * kV[0] + r[1] * kV[1]
            d2 = inertia[2] + h * r[2] * kU[2]
            d3 = inertia[3] + h * r[3] * kU[3]
            a2, b2 = -h * r[2] * U[2] / d2, -h * r[2] * kV[2] / d2
            a3, b3 = -h * r[3] * U[3] / d3, -h * r[3] * kV[3] / d3
            if replay is None:
                den = mass - h * (kU[2] * b2 + kU[3] * b3 + kV[0] + kV[1] + kV[2] + kV[3])
                p_ = h * (fx_other + U[0] + U[1] + U[2] + U[3] + kU[2] * a2 + kU[3] * a3) / den
                q_ = h * (kU[0] + kU[1]) / den
                A_ = i_front + h * (rkU_f + rkV_f * q_)
                B_ = h * (rU_f + rkV_f * p_)
                if th >= 1.0:
                    if stabilise:
                        dwf, M = implicit_step(w_axle, A_, B_, h)
                    else:
                        M = axle_torque(w_axle)[0]
                        dwf = (h * M - B_) / A_
                elif stabilise:
                    # M_th(w) = M(w / th): solve for du = dw / th in u = w / th
                    du, M = implicit_step(w_axle / th, A_ * th, B_, h)
                    dwf = du * th
                else:
                    M = axle_torque(w_axle / th)[0]
                    dwf = (h * M - B_) / A_
                dv = p_ + q_ * dwf
            else:
                dv, dwf = dv_ref, dwf_ref
                M = ((i_front + h * rkU_f) * dwf + h * (rU_f + rkV_f * dv)) / h
            return dwf, a2 + b2 * dv, a3 + b3 * dv, dv, M

        def record(t, distance, speed, w_axle, M, rope, fb, vb, x, z, w, st, th):
            n = log.count
            L["throttle"][n] = th
            U, R, s = st.circumferential, st.rolling_resistance, st.slip
            rot = get_node(chassis_node, ROT).tolist()
            L["time"][n] = t
            L["distance"][n] = distance
            L["speed"][n] = speed
            L["axle_speed"][n] = w_axle
            L["slip_front"][n] = 0.5 * (s[0] + s[1])
            L["drive_torque"][n] = M
            L["rope_force"][n] = rope
            L["brake_force"][n] = fb
            L["brake_speed"][n] = vb
            L["U_front"][n] = U[0] + U[1]
            L["R_total"][n] = R[0] + R[1] + R[2] + R[3]
            L["pitch"][n] = math.asin(max(-1.0, min(1.0, rot[2])))
            L["omega"][n] = w
            L["slip"][n] = s
            L["circumferential"][n] = U
            L["rolling_resistance"][n] = R
            L["normal"][n] = st.normal
            L["sinkage"][n] = st.sinkage
            L["rut_depth"][n] = st.rut_depth
            L["deflection"][n] = st.deflection
            L["effective_radius"][n] = st.effective_radius
            L["height"][n] = z
            log.count = n + 1

        def pre_step(mbs_, t_end):
            t = t_end - h                       # time of the state seen here
            k = counter[0]
            counter[0] = k + 1
            q = get_q().tolist()
            v = get_v().tolist()
            x = [xr0 + q[ix0], xr1 + q[ix1], xr2 + q[ix2], xr3 + q[ix3]]
            z = [zr0 + q[iz0], zr1 + q[iz1], zr2 + q[iz2], zr3 + q[iz3]]
            vx = [v[ix0], v[ix1], v[ix2], v[ix3]]
            vz = [v[iz0], v[iz1], v[iz2], v[iz3]]
            w = [v[iw0], v[iw1], v[iw2], v[iw3]]
            last_state[0] = x
            last_state[1] = z
            if not isfinite(sum(x) + sum(z) + sum(vx) + sum(vz) + sum(w)):
                for i in range(4):
                    if not isfinite(x[i] + z[i] + vx[i] + vz[i] + w[i]):
                        return diverged(t, f"wheel {names[i]}: state is not finite")
            for i in range(4):
                if r0[i] - z[i] > pen_limit[i]:
                    return diverged(t, f"wheel {names[i]} sank {r0[i] - z[i]:.3f} m below z = 0 "
                                       f"(limit {pen_limit[i]:.3f} m) at x = {x[i]:.2f} m")
            w_axle = w[0] - v[ia_w]             # shaft speed relative to the housing
            try:
                st = evaluate(x, z, vz, vx, w)
            except Exception as err:            # e.g. terrain.soft_soil.ContactError
                return diverged(t, str(err))
            U, N, R = st.circumferential, st.normal, st.rolling_resistance
            r, s, ks = st.effective_radius, st.slip, st.slip_stiffness
            if not isfinite(sum(U) + sum(N) + sum(R) + sum(r) + sum(ks)
                            + sum(st.spin_stiffness)):
                for i in range(4):
                    if not isfinite(U[i] + N[i] + R[i] + r[i] + ks[i] + st.spin_stiffness[i]):
                        return diverged(t, f"wheel {names[i]}: terrain force is not finite "
                                           f"(U = {U[i]}, N = {N[i]}, R = {R[i]})")
            # R acts against forward travel at the centre; the terrain signs it
            # and fades it in near standstill (terrain.soft_soil, terrain.rigid)
            fx_other = -(R[0] + R[1] + R[2] + R[3])
            rope = fb = vb = 0.0
            if has_rope:
                # tension-only rope, explicit (period ~1 s >> h)
                ph = get_body(chassis_body, POS, hitch).tolist()
                vh = get_body(chassis_body, VEL, hitch).tolist()
                vb = v[ib]
                dx = bref + q[ib] - ph[0]
                dy = -ph[1]
                dz = z_brake - ph[2]
                dist = sqrt(dx * dx + dy * dy + dz * dz)
                if dist > l_rope:
                    rope = k_rope * (dist - l_rope) + c_rope * (
                        dx * (vb - vh[0]) - dy * vh[1] - dz * vh[2]) / dist
                    if rope < 0.0:
                        rope = 0.0
                f_rope_b = -rope * dx / dist
                if events[0] is None and ((d_start is not None and q[ic_x] >= d_start) or
                                          (t_start is not None and t >= t_start - 1e-9 * h)):
                    events[0] = t                       # brake start
                    log.brake_start_time = t
                    log.brake_start_distance = q[ic_x]
                if events[0] is None:
                    # own drive: implicit critically damped follow controller on the
                    # gap error e (module docstring); g = d|gap|/dx_b
                    gd = dx / dist
                    e = dist - gap
                    de = (dx * (vb - vh[0]) - dy * vh[1] - dz * vh[2]) / dist
                    dvb = -gd * h * (om_f * om_f * (e + h * de) + 2.0 * om_f * de) / (
                        1.0 + gd * gd * (h * h * om_f * om_f + 2.0 * h * om_f))
                    set_load(l_brake, "load", f_rope_b + m_b * dvb / h)
                else:
                    # brake: F_b(t) tanh(v_b / v_eps), F_b rising linearly from the
                    # brake start; linearly implicit in the brake truck's speed
                    fbt = f_rate * (t_end - events[0])
                    if fbt > f_max:
                        fbt = f_max
                    tb = tanh(vb / ve_b)
                    kb = fbt * (1.0 - tb * tb) / ve_b
                    fb = fbt * tb + kb * h * (f_rope_b - fbt * tb) / (m_b + h * kb)
                    set_load(l_brake, "load", f_rope_b - fb)
                if rope > 0.0:
                    f = rope / dist
                    set_load(l_hitch, "loadVector", [f * dx, f * dy, f * dz])
                    fx_other += f * dx
                else:
                    set_load(l_hitch, "loadVector", zeros3)
            vc = v[ic_x]
            if replay is not None:
                kk = int(t / h + 0.5)           # state at t_kk, target at t_kk+1
                if kk > kk_max:
                    kk = kk_max
                dv_ref = v_tab[kk + 1] - vc
                dwf_ref = (w_tab[kk + 1] - w_tab[kk]) + (w_tab[kk] - w_axle) * w_gain
                rope = get_object(ctrl, FORCE)[0]      # pull at this state
                # implicit controller f = k (x_h - x_h0 - s_ref) + d (v_h - v_ref) at t + h
                set_object(ctrl, "offset", [x_hitch0 + s_tab[kk + 1] + d_c / k_c * v_tab[kk + 1],
                                            0.0, 0.0])
            else:
                dv_ref = dwf_ref = 0.0
            if stabilise:
                kU = list(st.spin_stiffness)
                kV = [ks[0] * dsdv(w[0], r[0], vx[0], s[0], veps),
                      ks[1] * dsdv(w[1], r[1], vx[1], s[1], veps),
                      ks[2] * dsdv(w[2], r[2], vx[2], s[2], veps),
                      ks[3] * dsdv(w[3], r[3], vx[3], s[3], veps)]
            else:
                kU = kV = zeros4
            th = t_end / t_off if t_end < t_off else 1.0
            Ub = U
            dwf, dw2, dw3, dv, M = solve(Ub, r, kU, kV, fx_other, w_axle, dv_ref, dwf_ref, th)
            if stabilise:
                # second Newton iteration for the driven front pair when its slip
                # moves far: re-linearise U at the predicted end of step.  On the
                # concave branch of U(s) this converges from below without
                # overshoot; the rear wheels keep the start tangent (they cross
                # the inflection at s = 0, where Newton from the far side would
                # overshoot).
                ds0 = abs(kU[0] * dwf + kV[0] * dv) / ks[0] if ks[0] > 0.0 else 0.0
                ds1 = abs(kU[1] * dwf + kV[1] * dv) / ks[1] if ks[1] > 0.0 else 0.0
                if ds0 > newton_slip or ds1 > newton_slip:
                    vp = [vx[0] + dv, vx[1] + dv, vx[2] + dv, vx[3] + dv]
                    wp = [w[0] + dwf, w[1] + dwf, w[2] + dw2, w[3] + dw3]
                    try:
                        st2 = evaluate(x, z, vz, vp, wp)
                    except Exception as err:
                        return diverged(t, str(err))
                    Ub = list(U)
                    for i in (0, 1):
                        kU[i] = st2.spin_stiffness[i]
                        kV[i] = st2.slip_stiffness[i] * dsdv(wp[i], st2.effective_radius[i],
                                                             vp[i], st2.slip[i], veps)
                        # U ~ U2 + kU (w' - w_p) + kV (v' - v_p), as increments from now
                        Ub[i] = st2.circumferential[i] - kU[i] * dwf - kV[i] * dv
                    dwf, dw2, dw3, dv, M = solve(Ub, r, kU, kV, fx_other, w_axle, dv_ref,
                                                 dwf_ref, th)
                    n_newton[0] += 1
            u0 = Ub[0] + kU[0] * dwf + kV[0] * dv
            u1 = Ub[1] + kU[1] * dwf + kV[1] * dv
            u2 = Ub[2] + kU[2] * dw2 + kV[2] * dv
            u3 = Ub[3] + kU[3] * dw3 + kV[3] * dv
            if not isfinite(M + u0 + u1 + u2 + u3):
                return diverged(t, f"drive torque {M} N m or U [{u0}, {u1}, {u2}, {u3}] N "
                                   f"not finite")
            half = 0.5 * M
            set_load(fl0, "loadVector", [u0 - R[0], 0.0, N[0]])
            set_load(fl1, "loadVector", [u1 - R[1], 0.0, N[1]])
            set_load(fl2, "loadVector", [u2 - R[2], 0.0, N[2]])
            set_load(fl3, "loadVector", [u3 - R[3], 0.0, N[3]])
            set_load(tl0, "loadVector", [0.0, half - r[0] * u0, 0.0])
            set_load(tl1, "loadVector", [0.0, half - r[1] * u1, 0.0])
            set_load(tl2, "loadVector", [0.0, -r[2] * u2, 0.0])
            set_load(tl3, "loadVector", [0.0, -r[3] * u3, 0.0])
            set_load(la, "loadVector", [0.0, -M, 0.0])
            try:
                commit(x, st)
            except Exception as err:
                return diverged(t, str(err))
            if k % 10 == 0:
                rot = get_node(chassis_node, ROT).tolist()
                if rot[8] < 0.5:   # body z-axis more than 60 deg from vertical
                    return diverged(t, f"chassis tilted by "
                                       f"{math.degrees(math.acos(max(-1.0, rot[8]))):.0f} deg")
                if k % 50 == 0 and progress[0] is not None:
                    try:
                        progress[0](t)
                    except Exception:       # a broken progress display must not stop a run
                        progress[0] = None
            go_on = True
            if standstill is not None and events[0] is not None:
                if events[1] is None and abs(vc) < ss_speed and 0.5 * (s[0] + s[1]) > ss_slip:
                    events[1] = t
                    log.standstill_time = t
                if events[1] is not None and t >= events[1] + ss_hold - 1e-9 * h:
                    log.stopped = True
                    go_on = False               # Exudyn stops after this step, as a success
            if (k % log_every == 0 or not go_on or k == n_steps - 1) and log.count < n_log:
                record(t, q[ic_x], vc, w_axle, M, rope, fb, vb, x, z, w, st, th)
            return go_on

        return pre_step
