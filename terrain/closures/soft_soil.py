"""The ``soft-soil`` tire closure (the default; docs/model.md, step 5 and "Tire closures").

The tire's load per unit half contact length is a property of its deflection, measured
on a rigid plate,

    F_z / L = q(f0),   q(f) = F_plate(f) / L_plate(f),   L_plate(f) = sqrt(f (D - f)),

with the rigid-plate law F_plate(f) = c_z(p_i) f and L = sqrt((z0+f0)(D-z0-f0))
(step 3).  With step 4, F_z / L = 2/(n+2) B k z0^n = P(z0), the closure reads
P(z0) = q(f0): the soil's mean pressure over the contact equals the tire's rigid-plate
load per unit front-half area at the same deflection.  On a rigid surface (k -> inf)
z0 -> 0, L -> L_plate(f0) and f0 -> F_z / c_z exactly; on soft soil L > L_plate(f0), so
F_plate(f0) < F_z: the tire deflects less than on the plate (paper sec. 2.2), the less
the softer the soil, and f0 and z0 (so D*) are solved together (paper sec. 2.3).
Smooth, no mode switch.

The rigid-plate law is linear in f0 (vehicle.Tire.stiffness), so q has the closed form
q(f) = c_z sqrt(f / (D - f)) [N/m] and the inverse f = D r / (1 + r), r = (q / c_z)^2:
f0 is a closed form of z0 and the closure is one monotone scalar root per wheel, solved
by the compiled bracketed Newton (terrain.roots.newton_step) entry by entry.
"""
from __future__ import annotations

import math

import numpy as np

from terrain import sinkage
from terrain.jit import kernel, numpy_form
from terrain.roots import MAX_ITERATIONS, newton_start, newton_step
from terrain.sinkage import rut_line_load_kernel

#: Registry name (terrain.closures).
NAME = "soft-soil"
#: The per-step contact solves it as its line-load law (terrain.closures.KERNEL_LAWS).
TIME_DOMAIN = "line load"


@kernel
def line_load_kernel(stiffness, diameter, deflection):
    """q(f) = c_z f / sqrt(f (D - f)) = c_z sqrt(f / (D - f)) [N/m]: the load per unit
    half contact length of a tire of rigid-plate stiffness c_z [N/m] and diameter D [m]
    deflected by f [m] on a rigid plate (docs/model.md, step 5, soft-soil closure).  A
    NumPy ufunc, also called with floats by the compiled contact."""
    return stiffness * np.sqrt(deflection / (diameter - deflection))


line_load = numpy_form(line_load_kernel)


@kernel
def line_load_and_slope(stiffness, diameter, deflection):
    """q(f) [N/m] (:func:`line_load`) and dq/df = q D / (2 f (D - f)) [N/m^2] at one
    deflection f [m]; (0, 1e300) for f <= 0 (the slope is infinite there)."""
    if deflection <= 0.0:
        return 0.0, 1e300
    q = line_load_kernel(stiffness, diameter, deflection)
    return q, q * diameter / (2.0 * deflection * (diameter - deflection))


@kernel
def deflection_at_line_load_kernel(stiffness, diameter, load_per_length):
    """Inverse of :func:`line_load`: f = D r / (1 + r), r = (q / c_z)^2 [m], and df/dq
    = 2 D q / (c_z^2 (1 + r)^2) [m^2/N], for a line load q [N/m] (floats or arrays)."""
    r = (load_per_length / stiffness) ** 2
    return (diameter * r / (1.0 + r),
            diameter * 2.0 * load_per_length / stiffness ** 2 / (1.0 + r) ** 2)


deflection_at_line_load = numpy_form(deflection_at_line_load_kernel)


@kernel
def _fresh_log_residual(u, args):
    """r = ln(P L / F_z) [-] and dr/du at u = ln z0 on fresh soil: P = A z^n (step 4,
    A = 2/(n+2) B k), f = q^-1(P), L^2 = w (D - w), w = z + f (step 3); args =
    (ln(A / F_z), n, A, D, c_z)."""
    log_c, n, A, D, c_z = args
    z = math.exp(u)
    P = A * math.exp(n * u)         # A z^n
    f, df_dP = deflection_at_line_load_kernel(c_z, D, P)
    w = z + f
    wq = w * (D - w)
    return (log_c + n * u + 0.5 * math.log(wq),
            n + 0.5 * (D - 2.0 * w) / wq * (z + df_dP * n * P))


@kernel
def _rut_residual(z, args):
    """G = P L - F_z [N] and dG/dz at the sinkage z [m] below an earlier rut: P(z) =
    2 B I(z)/z^2 (docs/model.md, multi-pass; terrain.sinkage), f = q^-1(P), L^2 =
    w (D - w), w = z + f; args = (k, n, B, D, c_z, F_z, h1, k_u, z_e)."""
    k, n, B, D, c_z, Fz, h1, ku, ze = args
    P, dP = rut_line_load_kernel(k, n, B, h1, ku, ze, z)
    f, df_dP = deflection_at_line_load_kernel(c_z, D, P)
    w = z + f
    L = math.sqrt(w * (D - w))
    dL = 0.5 * (D - 2.0 * w) / L if L > 0.0 else 0.0
    return P * L - Fz, dP * L + P * dL * (1.0 + df_dP * dP)


@kernel
def _solve_all(k, n, B, D, c_z, Fz, h1, ku, ze, z_hi, z0, f0, ok):
    """z0, f0 of every entry (flat arrays).  ``z_hi`` > 0: a proven upper bracket (the
    rigid wheel's sinkage); 0 on fresh soil: bracket [z_lo, z_up] found here, z_lo from
    L <= D/2, z_up from L(z_lo) <= L(z0), valid while w(z_up) <= D/2 (then L, so the
    residual, increases on the bracket); ``ok`` False where it is not (the caller
    gives a z_hi for those)."""
    for i in range(Fz.size):
        if h1[i] > 0.0:
            args = (k[i], n[i], B[i], D[i], c_z[i], Fz[i], h1[i], ku[i], ze[i])
            lo, hi, tol = 0.0, z_hi[i], 1e-14 * z_hi[i]
            z = newton_start(lo, hi, 0.5 * hi)
            for _ in range(MAX_ITERATIONS):
                g, dg = _rut_residual(z, args)
                z, lo, hi, done = newton_step(z, g, dg, lo, hi, tol)
                if done:
                    break
            P = rut_line_load_kernel(k[i], n[i], B[i], h1[i], ku[i], ze[i], z)[0]
        else:
            A = 2.0 / (n[i] + 2.0) * B[i] * k[i]
            inv_n = 1.0 / n[i]
            z_lo = (2.0 * Fz[i] / (A * D[i])) ** inv_n       # P(z) L <= P(z) D / 2
            if z_hi[i] > 0.0:
                hi = z_hi[i]
            else:
                w = z_lo + deflection_at_line_load_kernel(c_z[i], D[i], A * z_lo ** n[i])[0]
                hi = (Fz[i] / (A * math.sqrt(w * (D[i] - w)))) ** inv_n
                w = hi + deflection_at_line_load_kernel(c_z[i], D[i], A * hi ** n[i])[0]
                L_hi = math.sqrt(w * (D[i] - w))
                if not (w <= 0.5 * D[i] and A * hi ** n[i] * L_hi >= Fz[i]):
                    ok[i] = False
                    continue
                z_lo = max(z_lo, min((Fz[i] / (A * L_hi)) ** inv_n, hi))
            args = (math.log(A / Fz[i]), n[i], A, D[i], c_z[i])
            lo, hi = math.log(z_lo), math.log(hi)
            u = newton_start(lo, hi, 0.5 * (lo + hi))
            for _ in range(MAX_ITERATIONS):
                g, dg = _fresh_log_residual(u, args)
                u, lo, hi, done = newton_step(u, g, dg, lo, hi, 1e-14)
                if done:
                    break
            z = math.exp(u)
            P = A * z ** n[i]
        z0[i] = z
        f0[i] = deflection_at_line_load_kernel(c_z[i], D[i], P)[0]
        ok[i] = True


@kernel
def _residuals(k, n, B, D, c_z, Fz, h1, ku, ze, z, out):
    """G(z) = P(z) L - F_z [N] of every entry (flat arrays; fresh soil where h1 <= 0)."""
    for i in range(Fz.size):
        if h1[i] > 0.0:
            out[i] = _rut_residual(z[i], (k[i], n[i], B[i], D[i], c_z[i], Fz[i], h1[i],
                                          ku[i], ze[i]))[0]
        else:
            P = 2.0 / (n[i] + 2.0) * B[i] * k[i] * z[i] ** n[i]
            w = z[i] + deflection_at_line_load_kernel(c_z[i], D[i], P)[0]
            out[i] = P * math.sqrt(w * (D[i] - w)) - Fz[i]


def soft_soil_closure(k, n, B, D, Fz, h1, k_0, A_u, c_z):
    """Sinkage z0 [m] (below the local surface) and deflection f0 [m] of the soft-soil
    closure: roots of F_z = P(z0) L(z0, f0) with f0 = q^-1(P(z0)) (module docstring).

    G(z) = P(z) L(z + f(z)) - F_z increases with z on [0, z_r], z_r the sinkage of a
    rigid wheel (f0 = 0 there, so the same load needs more sinkage): G(0) = -F_z and
    G(z_r) >= 0, so Newton kept in that bracket converges.  On fresh soil a tighter
    bracket from closed forms avoids solving for z_r (:func:`_solve_all`).  k
    [N/m^(2+n)], n [-], width B [m], diameter D [m], load F_z [N], prior rut depth h1 [m],
    reloading k_0 [N/m^3] and A_u [N/m^4], rigid-plate stiffness c_z [N/m]; arrays
    broadcast.  Raises ValueError if the soil cannot carry the load (as the rigid wheel)."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                   (k, n, B, D, Fz, h1, k_0, A_u, c_z)))
    shape = arrays[0].shape
    k, n, B, D, Fz, h1, k_0, A_u, c_z = (np.ascontiguousarray(a).ravel() for a in arrays)
    if np.any(h1 > 0):
        _, ku, ze = sinkage.reload_parameters(k, n, k_0, A_u, h1)
    else:                   # fresh soil: no reloading (k_u and z_e are not used)
        ku = ze = np.zeros(Fz.size)
    z_hi = np.zeros(Fz.size)
    z0, f0 = np.empty(Fz.size), np.empty(Fz.size)
    ok = np.zeros(Fz.size, dtype=np.bool_)
    rigid = h1 > 0
    for attempt in range(2):
        if np.any(rigid):
            z_hi[rigid] = _rigid_bracket(*(a[rigid] for a in (k, n, B, D, c_z, Fz, h1, k_0,
                                                              A_u, ku, ze)))
        _solve_all(k, n, B, D, c_z, Fz, h1, ku, ze, z_hi, z0, f0, ok)
        rigid = ~ok
        if not np.any(rigid):
            break
    return z0.reshape(shape), f0.reshape(shape)


def _rigid_bracket(k, n, B, D, c_z, Fz, h1, k_0, A_u, ku, ze):
    """The rigid wheel's sinkage z_r [m] of the entries given (flat arrays), checked to
    bracket the closure's root (G(z_r) >= 0), else ValueError."""
    z_rigid = sinkage.sinkage_at(k, n, B, D, Fz, np.zeros_like(Fz), h1, k_0, A_u)
    g = np.empty_like(Fz)
    _residuals(k, n, B, D, c_z, Fz, h1, ku, ze, z_rigid, g)
    if np.any(g < 0):
        Fz_bad, z_bad = sinkage._first(g < 0, Fz, z_rigid)
        raise ValueError(f"load = {Fz_bad!r} N: the soft-soil closure finds no equilibrium "
                         f"below the rigid-wheel sinkage {z_bad:.4g} m (the deflected tire "
                         f"would reach past its own axle height); valid range: smaller loads")
    return z_rigid


def solve(k, n, B, D, Fz, h1, k_0, A_u, tire, inflation):
    """(z0, f0) [m] behind the registry's signature (terrain.closures): the tire's
    rigid-plate stiffness c_z(p_i) [N/m] from ``tire.stiffness``."""
    return soft_soil_closure(k, n, B, D, Fz, h1, k_0, A_u, tire.stiffness(inflation))
