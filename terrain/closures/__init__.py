"""Tire closures: how the tire deflection f0 follows from the load, the inflation
pressure and the soil (docs/model.md, step 5 and "Tire closures").  One closure per
file, behind one signature, and their registry.

Each closure is a module with ``NAME``, ``TIME_DOMAIN`` (which of the per-step
contact's closure laws, :data:`KERNEL_LAWS`, is this closure in the time domain, or None:
the steady state only) and

    solve(k, n, B, D, F_z, h1, k_0, A_u, tire, inflation) -> (z0, f0)

(k [N/m^(2+n)], n [-], tire width B [m] and diameter D [m], load F_z [N], loaded depth
h1 [m] of an earlier rut (0: fresh soil), reloading k_0 [N/m^3] and A_u [N/m^4], the
tire (vehicle.Tire or compatible) and its inflation [Pa]; sinkage z0 below the local
surface and deflection f0 [m]; arrays broadcast).  A new closure is one file here, its
entry in :data:`REGISTRY`, and its test.

* ``soft-soil`` (default, terrain.closures.soft_soil): F_z / L = q(f0), the tire's
  rigid-plate load per unit half contact length;
* ``stiffness`` (terrain.closures.stiffness): f0 = F_z / c_z(p_i);
* ``pressure`` (terrain.closures.pressure): bottom pressure <= p_i + p_c.
"""
from __future__ import annotations

from terrain.closures import pressure, soft_soil, stiffness

#: Registry: name -> module of the closure, the default first (the order of the
#: comparisons and of the names in messages).
REGISTRY = {m.NAME: m for m in (soft_soil, stiffness, pressure)}
#: Names of the closures, the default first.
CLOSURES = tuple(REGISTRY)
DEFAULT_CLOSURE = soft_soil.NAME
#: The closure laws the compiled per-step contact (terrain.contact_kernel) solves:
#: "line load", F_z / L = q(f0) (terrain.closures.soft_soil), and "rigid plate",
#: f0 = F_z / c_z(p_i) (terrain.closures.stiffness).  A closure's ``TIME_DOMAIN`` names
#: one of them, or is None.
KERNEL_LAWS = LINE_LOAD, RIGID_PLATE = ("line load", "rigid plate")
for _m in REGISTRY.values():
    if _m.TIME_DOMAIN is not None and _m.TIME_DOMAIN not in KERNEL_LAWS:
        raise ValueError(f"{_m.__name__}.TIME_DOMAIN = {_m.TIME_DOMAIN!r} is not a law of "
                         f"the per-step contact; valid: None, {', '.join(KERNEL_LAWS)}")
#: Closures the per-step contact implements (terrain.soft_soil).
TIME_DOMAIN_CLOSURES = tuple(name for name, m in REGISTRY.items() if m.TIME_DOMAIN)


def check_closure(closure: str) -> str:
    """``closure`` if it is a known name, else ValueError listing the valid ones."""
    if closure not in REGISTRY:
        raise ValueError(f"closure = {closure!r} is unknown; valid closures: "
                         f"{', '.join(CLOSURES)}")
    return closure


def get_closure(closure: str):
    """The module of closure ``closure`` (ValueError if the name is unknown)."""
    return REGISTRY[check_closure(closure)]
