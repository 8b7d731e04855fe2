"""Soft soil whose parameters vary along and across the track (a TerrainMap).

:class:`VaryingSoil` is :class:`terrain.SoftSoil` on a :class:`terrain.terrain_map.TerrainMap`:
before each evaluation every wheel gets the soil under its contact patch
(``SoftSoilContact.set_wheel_soil``), averaged over the contact length as the
terrain map explains (from the wheel centre's x, the bottom of the rut, to the
entry point x + L ahead of it, L = sqrt(d (D - d)) with d the undeformed tire's
penetration below the rut it runs in; softsoil drives forward).  Everything
else is the soft soil's own law.

Ruts remember the soil they were made in: the map is fixed in space, so a
following wheel at x reloads the rut with the soil the leading wheel compacted
at x, and the measured (rebounded) rut uses the soil of each cell.
"""
from __future__ import annotations


import numpy as np

from terrain.contact_kernel import contact_length
from terrain.sinkage import unloaded_depth
from terrain.soft_soil import SoftSoil, SoftSoilContact
from terrain.steady_state import solve_wheel
from terrain.terrain_map import TerrainMap


#: the kernel's contact length as plain Python (called per wheel and step from Python)
_contact_length = contact_length.py_func


def side_of(setup) -> str:
    """Track side of a wheel: "left" for y >= 0, else "right"."""
    return "left" if setup.lateral_position >= 0.0 else "right"


class VaryingSoil(SoftSoil):
    """Soft soil with memory on a soil map (a :class:`terrain.interface.Terrain`).

    Parameters
    ----------
    terrain_map : TerrainMap
    x_min, x_max, cell_size, velocity_floor, model
        As :class:`terrain.SoftSoil`; ``soil`` is the map's reference soil.
    """

    def __init__(self, terrain_map: TerrainMap, x_min: float = -20.0, x_max: float = 400.0,
                 cell_size: float = 0.01, velocity_floor: float = 0.05, model="paper",
                 **options):
        super().__init__(terrain_map.reference_soil, x_min=x_min, x_max=x_max,
                         cell_size=cell_size, velocity_floor=velocity_floor, model=model,
                         **options)
        self.map = terrain_map
        self._tracks = {}

    def track(self, side: str, width: float):
        """The map's TrackSoil of ``side`` for ``width`` [m] over the recorded track."""
        key = (side, width)
        if key not in self._tracks:
            self._tracks[key] = self.map.track(side, width, self.x_min - 5.0, self.x_max + 5.0)
        return self._tracks[key]

    def start_soil(self, setup):
        """The soil under a wheel at its initial x (no average)."""
        t = self.track(side_of(setup), setup.tire.width)
        return t.soil(t.segment(setup.longitudinal_position))

    def static_penetration(self, wheel, load: float) -> float:
        """As SoftSoil.static_penetration, on the soil at the wheel's start."""
        r = solve_wheel(self.start_soil(wheel), wheel.tire, load, wheel.inflation, 0.0,
                        model=self.options)
        return float(r.sinkage + r.deflection)

    def bind(self, wheels) -> "VaryingSoilContact":
        return VaryingSoilContact(self, list(wheels))


class VaryingSoilContact(SoftSoilContact):
    """Wheels bound to a :class:`VaryingSoil`."""

    def __init__(self, terrain: VaryingSoil, setups):
        super().__init__(terrain, setups)
        self.tracks = [terrain.track(side_of(s), s.tire.width) for s in setups]
        for i, s in enumerate(setups):
            self.set_wheel_soil(i, terrain.start_soil(s))

    def contact_window(self, wheel: int, x: float, height: float) -> float:
        """Contact length L [m] of the undeformed tire at ``height`` [m] over the rut
        it runs in (0 when it does not touch)."""
        w = self.wheels[wheel]
        return _contact_length(w.R0, w.D, height, self.prior_rut_depth(wheel, x))

    def evaluate(self, x, height, vertical_velocity, forward_velocity, spin_rate):
        """Set each wheel's soil from the map over its contact, then SoftSoilContact's law."""
        for i in range(len(self.wheels)):
            L = self.contact_window(i, x[i], height[i])
            soil, q = self.tracks[i].over_values(x[i], x[i] + L)
            if soil is not None:
                self.set_wheel_soil(i, soil)
            else:
                self.set_wheel_values(i, *q)
        return super().evaluate(x, height, vertical_velocity, forward_velocity, spin_rate)

    def start_soil(self, wheel: int):
        """The soil at wheel ``wheel``'s start (the soil it stands on; the map behind the
        start is not driven): SoftSoilContact.drive_in and static_penetration use it."""
        return self.terrain.start_soil(self.setups[wheel])

    def unloaded(self, wheel: int, depth, x=None):
        """Loaded rut depth(s) [m] after the elastic rebound (terrain.sinkage.unloaded_depth)
        with the soil at ``x`` [m] (same shape as ``depth``; None: the wheel's current soil)."""
        if x is None:
            return super().unloaded(wheel, depth)
        q = self.tracks[wheel].at(x)
        d = np.asarray(depth, dtype=float)
        safe = np.where(d > 0, d, 1.0)
        return np.where(d > 0, unloaded_depth(q["k"], q["n"], q["reload_base"],
                                              q["reload_slope"], safe), 0.0)

    def rut_profile(self, wheel: int, unloaded: bool = False):
        """(x [m], rut depth [m]) of wheel ``wheel``'s rut; ``unloaded``: rebounded
        with the soil of each cell."""
        x, d = super().rut_profile(wheel)
        return x, (self.unloaded(wheel, d, x) if unloaded else d)

    def soil_under(self, wheel: int, x, contact_length) -> dict:
        """The averaged parameters (terrain_map.BLENDED, arrays) over [x, x + L] and
        the patch index at x (-1: base or field) of wheel ``wheel``."""
        t = self.tracks[wheel]
        x = np.asarray(x, dtype=float)
        out = t.average(x, x + np.asarray(contact_length, dtype=float))
        out["patch"] = t.at(x)["patch"]
        return out
