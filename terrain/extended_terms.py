"""What the paper's model leaves out (paper, conclusions): bulldozing, side-wall
friction, and slip-sinkage.  Each is a separate term, switched by
:class:`terrain.models.ModelOptions`.

The functions use only arithmetic and ``**`` on their array arguments (soil
constants are prepared once by :func:`soil_constants`), so the same code serves
NumPy arrays in the steady state and plain floats in the time-domain step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SoilConstants:
    """Per-soil constants of the extra terms (SI), see :func:`soil_constants`."""

    c: float
    gamma: float
    tan_phi: float
    K_c: float
    K_gamma: float
    wedge: float        # l_r / z = tan^2(pi/4 - phi/2)
    side_c: float       # 1 + tan(pi/4 + phi/2)
    side_gamma: float   # (pi/2 - phi) / 3
    wall_friction: float  # tan(delta) K_0, delta = 2/3 phi, K_0 = 1 - sin(phi)
    slip_sinkage: float


def bearing_capacity_factors(phi: float):
    """(N_c, N_q, N_gamma) [-] for friction angle phi [rad]: N_q = e^(pi tan phi)
    tan^2(pi/4 + phi/2), N_c = (N_q - 1) cot phi (Prandtl 1921, Reissner 1924;
    N_c -> pi + 2 for phi -> 0), N_gamma = 2 (N_q + 1) tan phi (Vesic 1973).
    Used here in place of Terzaghi's charts that Wong's bulldozing formula cites."""
    t = math.tan(phi)
    Nq = math.exp(math.pi * t) * math.tan(math.pi / 4 + phi / 2) ** 2
    Nc = (Nq - 1.0) / t if t > 1e-12 else math.pi + 2.0
    Ng = 2.0 * (Nq + 1.0) * t
    return Nc, Nq, Ng


def soil_constants(c: float, phi: float, gamma: float, slip_sinkage: float) -> SoilConstants:
    """Prepare the soil's constants: c [Pa], phi [rad], gamma [N/m^3], slip-sinkage
    coefficient S [-].  K_c = (N_c - tan phi) cos^2 phi and K_gamma = (2 N_gamma / tan phi
    + 1) cos^2 phi (Bekker 1956, as in Wong, *Theory of Ground Vehicles*, 4th ed.,
    sec. 2.7.3)."""
    Nc, Nq, Ng = bearing_capacity_factors(phi)
    t = math.tan(phi)
    ng_over_t = Ng / t if t > 1e-12 else 2.0 * (Nq + 1.0)
    cos2 = math.cos(phi) ** 2
    return SoilConstants(
        c=c, gamma=gamma, tan_phi=t, K_c=(Nc - t) * cos2, K_gamma=(2.0 * ng_over_t + 1.0) * cos2,
        wedge=math.tan(math.pi / 4 - phi / 2) ** 2, side_c=1.0 + math.tan(math.pi / 4 + phi / 2),
        side_gamma=(math.pi / 2 - phi) / 3.0,
        wall_friction=math.tan(2.0 * phi / 3.0) * (1.0 - math.sin(phi)),
        slip_sinkage=slip_sinkage)


def bulldozing_resistance(sc: SoilConstants, width, diameter, sinkage):
    """Bulldozing resistance R_b [N] of the bow wave in front of the wheel (Bekker 1956;
    Wong, *Theory of Ground Vehicles*, 4th ed., sec. 2.7.3):

    R_b = b sin(a + phi)/(2 sin a cos phi) (2 z c K_c + gamma z^2 K_gamma)
          + (pi/2 - phi) gamma l_r^3 / 3 + c l_r^2 (1 + tan(pi/4 + phi/2)),

    cos a = 1 - 2 z / D, l_r = z tan^2(pi/4 - phi/2).  sin(a+phi)/(2 sin a cos phi)
    = 1/2 + tan(phi) cos(a) / (2 sin a).  width b [m], diameter D [m] (the undeformed
    tire: its front pushes the bow wave), sinkage z [m] >= 0; R_b -> 0 as z -> 0
    (like sqrt(z)).
    """
    zeta = sinkage / diameter
    cos_a = 1.0 - 2.0 * zeta
    sin_a = 2.0 * (zeta * (1.0 - zeta)) ** 0.5
    front = width * (2.0 * sinkage * sc.c * sc.K_c + sc.gamma * sinkage * sinkage * sc.K_gamma)
    # 0.5 + tan(phi) cos(a) / (2 sin a) multiplies front; front/sin a ~ sqrt(z) -> 0
    ratio = front * cos_a / (2.0 * sin_a + (sin_a == 0)) * sc.tan_phi
    l_r = sinkage * sc.wedge
    return (0.5 * front + ratio + sc.side_gamma * sc.gamma * l_r ** 3
            + sc.c * l_r * l_r * sc.side_c)


def side_wall_resistance(sc: SoilConstants, k, n, sinkage, length):
    """Friction of both tire side walls in the rut, R_s [N]: the lateral earth pressure
    at rest K_0 p (K_0 = 1 - sin phi, Jaky 1944) of p = k zeta^n (paper eq. 1) over the
    side-wall area in the soil, bounded by the contour z(x) = z0 sqrt(x/L) (paper eq. 2),
    with wall friction tan(delta), delta = 2 phi / 3 (a common soil-rubber interface
    angle):

    R_s = 2 tan(delta) K_0 int_0^L int_0^z(x) k zeta^n dzeta dx
        = 4 tan(delta) K_0 k z0^(n+1) L / ((n+1)(n+3)).

    k [N/m^(2+n)], n [-], sinkage z0 [m], contact length L [m]."""
    return 4.0 * sc.wall_friction * k * sinkage ** (n + 1.0) * length / ((n + 1.0) * (n + 3.0))


def slip_sinkage_factor(sc: SoilConstants, slip):
    """z_j / z0 = 1 + S |s| [-]: sinkage grows with slip as soil is carried backwards
    (Lyasko, "Slip sinkage effect in soil-vehicle mechanics", J. Terramechanics 47
    (2010), in the linear form z = z0 + S s z0), S the soil's slip-sinkage coefficient.
    The extra sinkage does not carry load (the vertical equilibrium stays at z0); it
    deepens the rut, and the compaction resistance is charged to the full depth z_j
    (an assumption of this project: the soil moved backwards by the slip is
    compacted again behind the wheel)."""
    return 1.0 + sc.slip_sinkage * abs(slip)
