"""The ``stiffness`` tire closure (docs/model.md, step 5 and "Tire closures").

F_z = c_z(p_i) f0 in series with the soil, f0 = F_z / c_z(p_i): the rigid-plate
deflection on any soil (kept for comparison; it contradicts paper sec. 2.2, where the
tire deflects less on soft soil than on a rigid plate).
"""
from __future__ import annotations

import numpy as np

from terrain import sinkage

#: Registry name (terrain.closures).
NAME = "stiffness"
#: The per-step contact solves it as its rigid-plate law (terrain.closures.KERNEL_LAWS).
TIME_DOMAIN = "rigid plate"


def stiffness_closure(k, n, B, D, Fz, h1, k_0, A_u, c_z):
    """z0 and f0 [m] of the ``stiffness`` closure: f0 = F_z / c_z(p_i) [m], the
    rigid-plate deflection (c_z [N/m]), then the sinkage of that deflected tire
    (steps 3-4; terrain.sinkage.sinkage_at).  Other arguments as in
    terrain.closures.soft_soil.soft_soil_closure."""
    f0 = Fz / c_z
    if np.any(f0 >= 0.5 * D):
        bad = f0 >= 0.5 * D
        Fz_bad, cz_bad = sinkage._first(bad, Fz, c_z)
        raise ValueError(f"load = {Fz_bad!r} N would deflect the tire beyond its radius "
                         f"{float(np.max(D)) / 2:g} m (stiffness {cz_bad:.4g} N/m); valid "
                         f"range: 0 < load < {cz_bad * float(np.max(D)) / 2:.4g} N")
    z0 = sinkage.sinkage_at(k, n, B, D, Fz, f0, h1, k_0, A_u)
    return z0, f0


def solve(k, n, B, D, Fz, h1, k_0, A_u, tire, inflation):
    """(z0, f0) [m] behind the registry's signature (terrain.closures): c_z(p_i) [N/m]
    from ``tire.stiffness``."""
    return stiffness_closure(k, n, B, D, Fz, h1, k_0, A_u, tire.stiffness(inflation))
