"""Rolling resistance: soil compaction and the tire's own loss."""
from __future__ import annotations

import numpy as np


def compaction_resistance(k, n, width, sinkage):
    """R_c = B k z0^(n+1) / (n+1) [N] (paper eq. 5; Bekker 1956): the work of
    compacting the rut per metre travelled.  k [N/m^(2+n)], n [-], width B [m],
    sinkage z0 [m]."""
    return width * k * sinkage ** (n + 1.0) / (n + 1.0)


def compaction_resistance_in_rut(k, n, width, rut_depth, new_depth):
    """R_c = B k (h2^(n+1) - h1^(n+1)) / (n+1) [N]: compaction from an earlier rut
    depth h1 [m] to h2 [m] on the virgin curve (paper eq. 5 integrated from h1;
    the elastic reloading is recovered behind the wheel and costs nothing)."""
    h2 = np.maximum(new_depth, rut_depth)
    return width * k * (h2 ** (n + 1.0) - rut_depth ** (n + 1.0)) / (n + 1.0)


def tire_resistance(hysteresis, load, deflection, diameter):
    """R_t = C_h F_z f0 / D [N] (paper sec. 2.2): hysteresis C_h [-], load F_z [N],
    deflection f0 [m], diameter D [m]."""
    return hysteresis * load * deflection / diameter
