"""The ``pressure`` tire closure (Bekker 1956; Wong, *Theory of Ground Vehicles*, 4th ed.
2008, sec. 2.4 "flexible tyres"; docs/model.md, "Tire closures").

The ground pressure at the rut bottom cannot exceed p_g = p_i + p_c (inflation plus
carcass pressure); a rigid wheel stands while its bottom pressure is <= p_g.  Steady
state only.
"""
from __future__ import annotations

import numpy as np

from terrain import sinkage

#: Registry name (terrain.closures).
NAME = "pressure"
#: The per-step contact does not implement it: the steady state only.
TIME_DOMAIN = None


def pressure_closure(k, n, B, D, Fz, h1, k_0, A_u, p_g):
    """z0 and f0 [m] of the ``pressure`` closure (Bekker/Wong): the rigid wheel stands
    if its bottom pressure is <= p_g = p_i + p_c [Pa]; otherwise the bottom pressure is
    p_g, L follows from F_z, and f0 from (z0+f0)(D-z0-f0) = L^2 (smaller root).  Other
    arguments as in terrain.closures.soft_soil.soft_soil_closure."""
    p1, ku, ze = sinkage.reload_parameters(k, n, k_0, A_u, h1)
    zero = np.zeros(np.broadcast(Fz, h1).shape)
    dz_rigid = sinkage.sinkage_at(k, n, B, D, Fz, zero, h1, k_0, A_u)
    p_rigid = sinkage.rut_pressure(k, n, h1, ku, ze, dz_rigid)
    elastic = p_rigid > p_g
    # depth below the rut bottom at which the pressure reaches p_g
    dz_g = np.where(p_g <= p1, p_g / np.where(ku > 0, ku, 1.0),
                    ze + (p_g / k) ** (1.0 / n) - h1)
    dz_g = np.where(elastic, dz_g, dz_rigid)
    I, _ = sinkage.rut_moment(k, n, h1, ku, ze, dz_g)
    L = np.where(elastic, Fz * dz_g ** 2 / (2.0 * B * np.where(I > 0, I, 1.0)), 0.0)
    if np.any(elastic & (L >= 0.5 * D)):
        bad = elastic & (L >= 0.5 * D)
        Fz_bad, L_bad = sinkage._first(bad, Fz, L)
        limit = Fz_bad * 0.5 * float(np.max(D)) / L_bad  # L grows linearly with F_z here
        raise ValueError(f"load = {Fz_bad!r} N needs a contact length {L_bad:.4g} m longer than "
                         f"the tire radius under the pressure closure's ground-pressure limit; "
                         f"valid range: 0 < load < {limit:.6g} N")
    w = 0.5 * D - np.sqrt(np.maximum(0.25 * D * D - L * L, 0.0))
    f0 = np.where(elastic, np.maximum(w - dz_g, 0.0), 0.0)
    return dz_g, f0


def solve(k, n, B, D, Fz, h1, k_0, A_u, tire, inflation):
    """(z0, f0) [m] behind the registry's signature (terrain.closures): p_g = p_i +
    ``tire.carcass_pressure`` [Pa]."""
    return pressure_closure(k, n, B, D, Fz, h1, k_0, A_u, inflation + tire.carcass_pressure)
