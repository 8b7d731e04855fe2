"""Truck specification: the numbers of a truck as data (SI units, TOML file).

A :class:`TruckSpec` is composed of small frozen subsystems (chassis, axles,
wheels, driveline) in the manner of Chrono::Vehicle's JSON templates: a new
truck is a new TOML file, not new code.  Every number carries its source (or
"estimate") in ``TruckSpec.sources``, keyed by the dotted TOML name.

Coordinates: x forward, y left, z up; longitudinal positions are measured
backwards from the front axle.  The tire's inflation pressure is *not* part of
the specification: it is an operating condition chosen per run (CTIS).
"""
from __future__ import annotations

import json
import math
from terrain import _toml as tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

from terrain.validation import check_range
from vehicle.tire import TIRES, Tire

#: Gravitational acceleration used by default [m/s^2] (rounded standard gravity).
GRAVITY = 9.81


def _check(name, value, low, high, unit, low_open=False, high_open=False):
    """check_range that also rejects booleans (TOML ``true`` is not a number)."""
    if isinstance(value, bool):
        raise ValueError(f"{name} = {value!r} is not a number")
    return check_range(name, value, low, high, unit, low_open=low_open, high_open=high_open)


@dataclass(frozen=True)
class ChassisSpec:
    """Sprung mass of the truck (frame, cab, body, payload) as one rigid body.

    Parameters
    ----------
    sprung_mass : float
        Mass [kg] carried by the suspension springs.
    roll_inertia, pitch_inertia, yaw_inertia : float
        Moments of inertia about the body's own centre of gravity, axes x, y, z
        [kg m^2].
    cg_behind_front_axle : float
        Horizontal distance of the sprung centre of gravity behind the front
        axle [m]; must lie inside the wheelbase.
    cg_height : float
        Height of the sprung centre of gravity above the (undisturbed) ground
        in the static position [m].
    """

    sprung_mass: float
    roll_inertia: float
    pitch_inertia: float
    yaw_inertia: float
    cg_behind_front_axle: float
    cg_height: float

    def validate(self, prefix="chassis"):
        _check(f"{prefix}.sprung_mass", self.sprung_mass, 0.0, 1e6, "kg", low_open=True)
        for name in ("roll_inertia", "pitch_inertia", "yaw_inertia"):
            _check(f"{prefix}.{name}", getattr(self, name), 0.0, 1e8, "kg m^2", low_open=True)
        _check(f"{prefix}.cg_height", self.cg_height, 0.0, 10.0, "m", low_open=True)


@dataclass(frozen=True)
class AxleSpec:
    """A rigid axle carried by two coil spring-dampers (one per side).

    Parameters
    ----------
    mass : float
        Axle mass without wheels [kg].
    roll_inertia : float
        Moment of inertia about the axle's longitudinal (x) axis [kg m^2].
    track : float
        Lateral distance of the two wheel mid-planes [m].
    spring_stiffness : float
        Stiffness of one spring [N/m].
    spring_damping : float
        Damping coefficient of one damper [N s/m].
    spring_spacing : float
        Lateral distance of the left and right spring [m], at most the track.
    """

    mass: float
    roll_inertia: float
    track: float
    spring_stiffness: float
    spring_damping: float
    spring_spacing: float

    def validate(self, prefix):
        _check(f"{prefix}.mass", self.mass, 0.0, 1e5, "kg", low_open=True)
        _check(f"{prefix}.roll_inertia", self.roll_inertia, 0.0, 1e6, "kg m^2", low_open=True)
        _check(f"{prefix}.track", self.track, 0.0, 5.0, "m", low_open=True)
        _check(f"{prefix}.spring_stiffness", self.spring_stiffness, 0.0, 1e9, "N/m",
               low_open=True)
        _check(f"{prefix}.spring_damping", self.spring_damping, 0.0, 1e8, "N s/m")
        _check(f"{prefix}.spring_spacing", self.spring_spacing, 0.0, self.track, "m",
               low_open=True)


@dataclass(frozen=True)
class WheelSpec:
    """The wheels: one tire type for all four (single tires).

    Parameters
    ----------
    tire : str
        Designation, a key of ``vehicle.TIRES`` (e.g. ``"14.00 R 20"``).  Mass
        [kg] and spin inertia [kg m^2] of tire plus rim come from the Tire.
    """

    tire: str

    def validate(self, prefix="wheels"):
        if not isinstance(self.tire, str) or self.tire not in TIRES:
            raise ValueError(f"{prefix}.tire = {self.tire!r} is not a known tire; "
                             f"valid: {sorted(TIRES)}")

    @property
    def tire_data(self) -> Tire:
        """The :class:`vehicle.Tire` named by ``tire``."""
        return TIRES[self.tire]


@dataclass(frozen=True)
class DrivelineSpec:
    """Engine with an all-speed governor at fixed throttle, and the gear train.

    Parameters
    ----------
    max_torque : float
        Full-load engine torque T_max [N m] (taken constant below the governed
        speed).
    governed_speed : float
        Engine speed omega_gov [rad/s] at which the governor starts cutting
        fuel.
    droop : float
        Governor droop [-]: the torque falls linearly from T_max at omega_gov to
        0 at omega_gov * (1 + droop).
    gear_ratio : float
        Total ratio i = engine speed / wheel (axle shaft) speed [-].
    efficiency : float
        Mechanical efficiency eta of the gear train, engine to wheels [-].
    """

    max_torque: float
    governed_speed: float
    droop: float
    gear_ratio: float
    efficiency: float

    def validate(self, prefix="driveline"):
        _check(f"{prefix}.max_torque", self.max_torque, 0.0, 1e5, "N m", low_open=True)
        _check(f"{prefix}.governed_speed", self.governed_speed, 0.0, 2e3, "rad/s",
               low_open=True)
        _check(f"{prefix}.droop", self.droop, 0.0, 1.0, "-", low_open=True)
        _check(f"{prefix}.gear_ratio", self.gear_ratio, 0.0, 1e4, "-", low_open=True)
        _check(f"{prefix}.efficiency", self.efficiency, 0.0, 1.0, "-", low_open=True)


_SECTIONS = {"chassis": ChassisSpec, "front_axle": AxleSpec, "rear_axle": AxleSpec,
             "wheels": WheelSpec, "driveline": DrivelineSpec}
_TOP = ("wheelbase", "hitch_height", "hitch_behind_rear_axle")


@dataclass(frozen=True)
class TruckSpec:
    """A two-axle truck (4x4, front drive in the test configuration).

    Parameters
    ----------
    name : str
        Designation.
    wheelbase : float
        Distance front axle to rear axle [m].
    hitch_height : float
        Height of the towrope's hitch at the rear above the ground [m].
    hitch_behind_rear_axle : float
        Horizontal distance of the hitch behind the rear axle [m].
    chassis, front_axle, rear_axle, wheels, driveline :
        The subsystems, see their classes.
    sources : dict
        Source of every number, keyed by dotted name (``"chassis.cg_height"``);
        not compared by ``==``.
    """

    name: str
    wheelbase: float
    hitch_height: float
    hitch_behind_rear_axle: float
    chassis: ChassisSpec
    front_axle: AxleSpec
    rear_axle: AxleSpec
    wheels: WheelSpec
    driveline: DrivelineSpec
    sources: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ValueError(f"name = {self.name!r} is not a string")
        _check("wheelbase", self.wheelbase, 0.0, 20.0, "m", low_open=True)
        _check("hitch_height", self.hitch_height, 0.0, 3.0, "m", low_open=True)
        _check("hitch_behind_rear_axle", self.hitch_behind_rear_axle, 0.0, 10.0, "m")
        self.chassis.validate()
        _check("chassis.cg_behind_front_axle", self.chassis.cg_behind_front_axle,
               0.0, self.wheelbase, "m", low_open=True, high_open=True)
        self.front_axle.validate("front_axle")
        self.rear_axle.validate("rear_axle")
        self.wheels.validate()
        self.driveline.validate()

    # ------------------------------------------------------------------ masses
    @property
    def tire(self) -> Tire:
        """The tire of all four wheels."""
        return self.wheels.tire_data

    @property
    def wheel_mass(self) -> float:
        """Mass of one wheel, tire plus rim [kg] (from the Tire)."""
        return self.tire.mass

    @property
    def total_mass(self) -> float:
        """Sprung mass + both axles + four wheels [kg]."""
        return (self.chassis.sprung_mass + self.front_axle.mass + self.rear_axle.mass
                + 4.0 * self.wheel_mass)

    def static_axle_loads(self, g=GRAVITY):
        """Static ground reaction of the front and rear axle [N], truck at rest.

        Lever rule for the sprung mass (centre of gravity a behind the front
        axle, wheelbase l): front = m_s g (l - a)/l, rear = m_s g a/l, plus each
        axle's own and its wheels' weight.

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s^2].

        Returns
        -------
        (front, rear) : tuple of float [N]
        """
        l = self.wheelbase
        a = self.chassis.cg_behind_front_axle
        ms = self.chassis.sprung_mass
        mw = self.wheel_mass
        front = (ms * (l - a) / l + self.front_axle.mass + 2.0 * mw) * g
        rear = (ms * a / l + self.rear_axle.mass + 2.0 * mw) * g
        return front, rear

    def static_wheel_loads(self, g=GRAVITY):
        """Static vertical load of each wheel [N] in the order FL, FR, RL, RR.

        Half of each axle load (symmetric truck).

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s^2].
        """
        front, rear = self.static_axle_loads(g)
        return [0.5 * front, 0.5 * front, 0.5 * rear, 0.5 * rear]

    def axle_loads_under_pull(self, pull, g=GRAVITY):
        """Axle loads [N] with a horizontal rope pull at the hitch, steady state.

        Free-body diagram of the whole truck at constant speed (no inertia
        forces): weights, ground normal forces N_f (front axle, x = 0) and N_r
        (rear axle, x = -l), traction +F at the ground (z = 0), rope force -F
        (backwards) at height h_hitch.  Moment balance about the rear contact
        line, M_y = r_z F_x - r_x F_z summed over all forces:
        -N_f l + sum(m_i g (x_i + l)) + h_hitch (-F) = 0, so
        N_f l = N_f,static l - F h_hitch.  The backward pull above the
        ground pitches the nose up:

            N_f = N_f,static - F h_hitch / l   (front axle unloads)
            N_r = N_r,static + F h_hitch / l   (rear axle loads; vertical
                                                 balance N_f + N_r = W holds)

        Ground-level tractions have no moment about a ground-level point, and
        the hitch's longitudinal position does not enter for a horizontal rope.

        Parameters
        ----------
        pull : float
            Rope force F [N], > 0 when the rope pulls the truck backwards.
        g : float
            Gravitational acceleration [m/s^2].

        Returns
        -------
        (front, rear) : tuple of float [N]
        """
        front, rear = self.static_axle_loads(g)
        transfer = pull * self.hitch_height / self.wheelbase
        return front - transfer, rear + transfer

    # --------------------------------------------------------------------- TOML
    @classmethod
    def from_toml(cls, path) -> "TruckSpec":
        """Read a specification from a TOML file (layout as written by
        :meth:`to_toml`).  Missing, unknown or impossible values raise
        ``ValueError`` naming the key, the value and the valid range."""
        data = tomllib.read(path, "truck file")
        return cls.from_dict(data, where=str(path))

    @classmethod
    def from_dict(cls, data, where="specification") -> "TruckSpec":
        """Build from a nested dict (the parsed TOML), see :meth:`from_toml`."""
        known = {"name", "sources", *_TOP, *_SECTIONS}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; valid: {sorted(known)}")
        for key in ("name", *_TOP, *_SECTIONS):
            if key not in data:
                raise ValueError(f"{where}: missing key '{key}'")
        parts = {}
        for section, klass in _SECTIONS.items():
            table = data[section]
            if not isinstance(table, dict):
                raise ValueError(f"{where}: '{section}' must be a table, got {table!r}")
            names = [f.name for f in fields(klass)]
            extra = sorted(set(table) - set(names))
            if extra:
                raise ValueError(f"{where}: unknown key(s) {[f'{section}.{e}' for e in extra]}; "
                                 f"valid: {[f'{section}.{n}' for n in names]}")
            for n in names:
                if n not in table:
                    raise ValueError(f"{where}: missing key '{section}.{n}'")
                v = table[n]
                if n != "tire" and (isinstance(v, bool) or not isinstance(v, (int, float))):
                    raise ValueError(f"{section}.{n} = {v!r} is not a number")
            kwargs = {n: (table[n] if n == "tire" else float(table[n])) for n in names}
            parts[section] = klass(**kwargs)
        sources = data.get("sources", {})
        if not isinstance(sources, dict) or not all(isinstance(v, str) for v in sources.values()):
            raise ValueError(f"{where}: 'sources' must be a table of strings")
        top = {}
        for key in _TOP:
            v = data[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"{key} = {v!r} is not a number")
            top[key] = float(v)
        return cls(name=data["name"], sources=dict(sources), **top, **parts)

    def to_toml(self, path=None) -> str:
        """Write the specification as TOML (hand-written, no dependency).

        Returns the text; also writes it to ``path`` if given."""
        q = lambda s: json.dumps(s, ensure_ascii=False)  # noqa: E731 - TOML basic string
        num = lambda v: repr(float(v))  # noqa: E731 - shortest round-trip float
        lines = ["# Truck specification (SI units: m, kg, N, s, rad)",
                 f"name = {q(self.name)}"]
        for key in _TOP:
            lines.append(f"{key} = {num(getattr(self, key))}")
        for section in _SECTIONS:
            lines += ["", f"[{section}]"]
            part = getattr(self, section)
            for f in fields(part):
                v = getattr(part, f.name)
                lines.append(f"{f.name} = {q(v) if isinstance(v, str) else num(v)}")
        lines += ["", "[sources]"]
        for key, text in self.sources.items():
            lines.append(f"{q(key)} = {q(text)}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text


def _man_451() -> TruckSpec:
    """MAN type 451 (KAT I 5 t mil gl 4x4) in the paper's test configuration."""
    tire = TIRES["14.00 R 20"]
    l = 4.5
    m_total, m_front_static = 11400.0, 6000.0
    m_fa, m_ra, m_w = 700.0, 600.0, tire.mass
    m_s = m_total - m_fa - m_ra - 4.0 * m_w
    # Lever rule: m_front_static = m_fa + 2 m_w + m_s (l - a)/l  ->  a
    a = l * (1.0 - (m_front_static - m_fa - 2.0 * m_w) / m_s)
    g = GRAVITY
    # springs: about 0.1 m static deflection under the sprung share per side
    k_f = round(0.5 * (m_s * (l - a) / l) * g / 0.1, -4)
    k_r = round(0.5 * (m_s * a / l) * g / 0.1, -4)
    # dampers: damping ratio ~0.3 of the quarter-car body mode, c = 2 zeta sqrt(k m)
    c_f = round(2 * 0.3 * math.sqrt(k_f * 0.5 * m_s * (l - a) / l), -3)
    c_r = round(2 * 0.3 * math.sqrt(k_r * 0.5 * m_s * a / l), -3)
    return TruckSpec(
        name="MAN 451 (KAT I 5 t mil gl 4x4), test configuration",
        wheelbase=l,
        hitch_height=0.9,
        hitch_behind_rear_axle=1.6,
        chassis=ChassisSpec(sprung_mass=m_s, roll_inertia=6.3e3, pitch_inertia=4.0e4,
                            yaw_inertia=4.3e4, cg_behind_front_axle=a, cg_height=1.2),
        front_axle=AxleSpec(mass=m_fa, roll_inertia=250.0, track=2.07,
                            spring_stiffness=k_f, spring_damping=c_f, spring_spacing=1.0),
        rear_axle=AxleSpec(mass=m_ra, roll_inertia=215.0, track=2.07,
                           spring_stiffness=k_r, spring_damping=c_r, spring_spacing=1.0),
        wheels=WheelSpec(tire="14.00 R 20"),
        driveline=DrivelineSpec(max_torque=1000.0, governed_speed=2200 * math.pi / 30,
                                droop=0.08, gear_ratio=120.0, efficiency=0.85),
        sources={
            "wheelbase": "paper (MAN type 451, wheelbase 4.5 m)",
            "hitch_height": "estimate (towing jaw height 0.9 m)",
            "hitch_behind_rear_axle": "estimate (rear overhang)",
            "chassis.sprung_mass": "derived: total 11400 kg (estimate; paper gives no loads) "
                                   "minus axles 700 + 600 kg and 4 wheels of 180 kg",
            "chassis.roll_inertia": "estimate: box 2.4 m wide, 1.5 m high, m (b^2+h^2)/12",
            "chassis.pitch_inertia": "estimate: box 7 m long, 1.5 m high, m (l^2+h^2)/12",
            "chassis.yaw_inertia": "estimate: box 7 m x 2.4 m, m (l^2+b^2)/12",
            "chassis.cg_behind_front_axle": "derived: static axle loads 6000 kg front / "
                                            "5400 kg rear (estimate), lever rule",
            "chassis.cg_height": "estimate",
            "front_axle.mass": "estimate (without wheels)",
            "front_axle.roll_inertia": "estimate: m track^2 / 12",
            "front_axle.track": "MAN 451 data sheet: track 2.07 m",
            "front_axle.spring_stiffness": "estimate: 0.1 m static deflection, rounded",
            "front_axle.spring_damping": "estimate: damping ratio 0.3 of the body mode, rounded",
            "front_axle.spring_spacing": "estimate",
            "rear_axle.mass": "estimate (without wheels)",
            "rear_axle.roll_inertia": "estimate: m track^2 / 12",
            "rear_axle.track": "MAN 451 data sheet: track 2.07 m",
            "rear_axle.spring_stiffness": "estimate: 0.1 m static deflection, rounded",
            "rear_axle.spring_damping": "estimate: damping ratio 0.3 of the body mode, rounded",
            "rear_axle.spring_spacing": "estimate",
            "wheels.tire": "paper: 14.00 R 20 single tires",
            "driveline.max_torque": "estimate (brief: 1000 N m)",
            "driveline.governed_speed": "estimate: 2200 rpm",
            "driveline.droop": "estimate: 8 % governor droop",
            "driveline.gear_ratio": "estimate: crawler gear x transfer box x axle, chosen for "
                                    "about 1 m/s at 10-20 % slip (r_e about 0.58 m) and "
                                    "wheel torque capacity i eta T_max = 102 kN m, "
                                    "several times what the soil can take on two wheels "
                                    "(U_max = B L c + F_z tan(phi), MODEL.md eq. 9: "
                                    "about 10-15 kN per wheel, < 20 kN m for the axle)",
            "driveline.efficiency": "estimate",
        },
    )


#: The MAN type 451 in the paper's test configuration (see ``sources``).
MAN_451 = _man_451()

#: Path of the TOML file with the same numbers as :data:`MAN_451`.
MAN_451_TOML = Path(__file__).with_name("data") / "man_451.toml"
