"""Circumferential (shear) force of a wheel: Janosi shear with Mohr-Coulomb strength.

tau = (c + p tan(phi)) (1 - exp(-j/K))         (paper eq. 6-7; Janosi & Hanamoto 1961)
j(x) = s x, p(x) = p0 (x/L)^(n/2)               (paper eq. 1-2, contact from entry x = 0)
U(s) = B int_0^L tau dx                          (paper eq. 8)

With y = s L / K and m = n/2 the integral has the closed form

U = B c L phi1(y) + B tan(phi) p0 L phi2(y),
phi1(y) = 1 - (1 - e^-y) / y,
phi2(y) = 1/(m+1) - Gamma(m+1) P(m+1, y) / y^(m+1),

P the regularised lower incomplete gamma function.  For s -> inf,
U -> U_max = B L c + F_z tan(phi) (paper eq. 9).  Negative slip (braking)
gives U(-s) = -U(s).

The law is written once, as compiled kernels on floats (:func:`janosi_force_kernel`,
:func:`rut_shear_kernel`; P by Numerical Recipes, :func:`regularized_gamma_p`): the
per-step contact calls them per wheel, the steady state's NumPy functions
(:func:`janosi_circumferential_force`, :func:`rut_shear_force`) run them over arrays.
"""
from __future__ import annotations

import math

import numpy as np

from terrain.jit import kernel
from terrain.sinkage import rut_pressure_kernel

#: Gauss-Legendre nodes per panel of the shear integral in a rut: on the fresh
#: contour 8 nodes reproduce the closed form to about 1e-8 (tests/test_shear.py).
QUADRATURE_NODES = 8

#: Below this y = s L / K the series forms are used (the closed forms cancel).
_SERIES_BELOW = 1e-2
_SERIES_TERMS = 7


#: Gauss-Legendre nodes and weights on [0, 1] of one panel.
_T, _W = np.polynomial.legendre.leggauss(QUADRATURE_NODES)
GL_T = np.array([float(0.5 * (t + 1.0)) for t in _T])
GL_W = np.array([float(0.5 * w) for w in _W])

_FACTORIAL = np.array([float(math.factorial(j)) for j in range(_SERIES_TERMS + 2)])
_EPS = np.finfo(float).eps
_FPMIN = np.finfo(float).tiny / _EPS
_MAX_TERMS = 1000


def _gamma(a) -> np.ndarray:
    """Gamma(a) of each entry (math.gamma; SciPy's import would cost the start-up)."""
    a = np.asarray(a, dtype=float)
    return np.array([math.gamma(x) for x in a.ravel()]).reshape(a.shape)


@kernel
def _gamma_series(a, y, gln):
    """P(a, y) by its series, for y < a + 1 (Numerical Recipes, 3rd ed. 2007, sec.
    6.2, ``gser``): P = e^-y y^a / Gamma(a) sum_k y^k / (a (a+1) ... (a+k))."""
    ap = a
    term = 1.0 / a
    total = term
    for _ in range(_MAX_TERMS):
        ap += 1.0
        term *= y / ap
        total += term
        if abs(term) < abs(total) * _EPS:
            break
    return total * math.exp(-y + a * math.log(y) - gln)


@kernel
def _gamma_continued_fraction(a, y, gln):
    """Q(a, y) = 1 - P(a, y) by its continued fraction, for y >= a + 1, evaluated
    by the modified Lentz method (Numerical Recipes, 3rd ed. 2007, sec. 6.2 and
    5.2, ``gcf``)."""
    b = y + 1.0 - a
    c = 1.0 / _FPMIN
    d = 1.0 / b
    h = d
    for i in range(1, _MAX_TERMS):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        if abs(d) < _FPMIN:
            d = _FPMIN
        c = b + an / c
        if abs(c) < _FPMIN:
            c = _FPMIN
        d = 1.0 / d
        step = d * c
        h *= step
        if abs(step - 1.0) <= _EPS:
            break
    return math.exp(-y + a * math.log(y) - gln) * h


@kernel
def regularized_gamma_p(a, y):
    """P(a, y) = gamma_lower(a, y) / Gamma(a) [-] for 0 < a < 100, y >= 0 (Numerical
    Recipes, 3rd ed. 2007, sec. 6.2: series below y = a + 1, continued fraction
    above; about 1e-15 relative, tests/test_contact_kernel.py)."""
    if y <= 0.0:
        return 0.0
    gln = math.lgamma(a)
    if y < a + 1.0:
        return _gamma_series(a, y, gln)
    return 1.0 - _gamma_continued_fraction(a, y, gln)


@kernel
def janosi_terms(y, a, gamma_a):
    """(phi1, phi1', phi2, phi2') at y = |s| L / K >= 0 for a = n/2 + 1, gamma_a =
    Gamma(a): the closed forms of paper eq. 8 (terrain.shear module docstring),
    phi1 = 1 - (1 - e^-y)/y, phi2 = 1/a - Gamma(a) P(a, y) / y^a, and their series
    sum_j (-1)^(j+1) y^j / (j+1)!, sum_j (-1)^(j+1) y^j / (j! (a+j)) below y = 1e-2
    (where the closed forms cancel)."""
    if y < _SERIES_BELOW:
        f1 = d1 = f2 = d2 = 0.0
        for j in range(_SERIES_TERMS, 0, -1):
            sign = 1.0 if j % 2 else -1.0
            c1 = sign / _FACTORIAL[j + 1]
            c2 = sign / (_FACTORIAL[j] * (a + j))
            f1 = f1 * y + c1
            d1 = d1 * y + j * c1
            f2 = f2 * y + c2
            d2 = d2 * y + j * c2
        return f1 * y, d1, f2 * y, d2
    e = math.exp(-y)
    g = regularized_gamma_p(a, y) * gamma_a / y ** a
    return (1.0 + math.expm1(-y) / y, (1.0 - e * (1.0 + y)) / (y * y),
            1.0 / a - g, a * g / y - e / y)


@kernel
def janosi_force_kernel(s, width, length, bottom_pressure, cohesion, tan_phi, K, a, gamma_a):
    """U(s) [N] and dU/ds [N] of the parabolic contact, the closed form of paper eq. 8
    (module docstring): slip s [-], width B [m], contact length L [m], bottom pressure
    p0 [Pa], cohesion c [Pa], tan(phi) [-], Janosi modulus K [m], a = n/2 + 1 and
    gamma_a = Gamma(a)."""
    y = abs(s) * length / K
    f1, d1, f2, d2 = janosi_terms(y, a, gamma_a)
    cohesive = width * cohesion * length
    frictional = width * tan_phi * bottom_pressure * length
    U = cohesive * f1 + frictional * f2
    return (U if s >= 0 else -U), (cohesive * d1 + frictional * d2) * length / K


@kernel
def rut_shear_kernel(s, width, length, cohesion, tan_phi, K, k, n, rut_depth, ku, ze, dz):
    """U(s) [N] and dU/ds [N] of a contact of depth dz [m] below a rut of loaded depth h1
    [m] (reloading k_u [N/m^3], z_e [m]; terrain.sinkage.rut_pressure): paper eq. 8 by
    Gauss-Legendre quadrature (QUADRATURE_NODES per panel) in t = sqrt(x/L), x = L t^2,
    on two panels split at the end of the elastic range t_e = z_e/dz (0.5 if it is not
    inside); on the fresh contour (h1 = z_e = 0) 8 nodes reproduce the closed form to
    about 1e-8 (tests/test_shear.py)."""
    t_e = ze / dz if 0.0 < ze < dz else 0.5
    a_s = abs(s)
    U = dU = 0.0
    for panel in range(2):
        a = 0.0 if panel == 0 else t_e
        span = (t_e if panel == 0 else 1.0) - a
        for m in range(GL_T.size):
            t = a + span * GL_T[m]
            p = rut_pressure_kernel(k, n, rut_depth, ku, ze, dz * t)
            x = length * t * t
            decay = math.exp(-a_s * x / K)
            weight = span * GL_W[m] * 2.0 * length * t * (cohesion + p * tan_phi)
            U += (1.0 - decay) * weight
            dU += x / K * decay * weight
    U *= width
    return (U if s >= 0 else -U), width * dU


@kernel
def _janosi_all(s, B, L, p0, c, tan_phi, K, a, gamma_a, U, dU):
    for i in range(U.size):
        U[i], dU[i] = janosi_force_kernel(s[i], B[i], L[i], p0[i], c[i], tan_phi[i], K[i],
                                          a[i], gamma_a[i])


@kernel
def _rut_shear_all(s, B, L, c, tan_phi, K, k, n, h1, ku, ze, dz, U, dU):
    for i in range(U.size):
        U[i], dU[i] = rut_shear_kernel(s[i], B[i], L[i], c[i], tan_phi[i], K[i], k[i], n[i],
                                       h1[i], ku[i], ze[i], dz[i])


def _over_arrays(loop, *args):
    """Run the kernel ``loop`` over the broadcast arguments: (U, dU) arrays of their
    shape."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
    shape = arrays[0].shape
    U, dU = np.empty(arrays[0].size), np.empty(arrays[0].size)
    loop(*(np.ascontiguousarray(a).ravel() for a in arrays), U, dU)
    return U.reshape(shape), dU.reshape(shape)


def janosi_circumferential_force(slip, width, contact_length, bottom_pressure, n, c, phi, K,
                                 derivative=False):
    """Circumferential force U(s) [N] of the parabolic contact (closed form of paper eq. 8;
    :func:`janosi_force_kernel` over arrays).

    Parameters
    ----------
    slip : array_like
        Slip s [-] (any real; the model is odd in s).
    width : array_like
        Contact width B [m].
    contact_length : array_like
        Horizontal contact length L [m].
    bottom_pressure : array_like
        Pressure at the rut bottom p0 = k z0^n [Pa].
    n : array_like
        Sinkage exponent [-] (the contact pressure grows as (x/L)^(n/2)).
    c, phi, K : array_like
        Cohesion [Pa], friction angle [rad], Janosi modulus [m].
    derivative : bool
        Also return dU/ds [N].

    Returns
    -------
    U [N] (and dU/ds [N] if ``derivative``).
    """
    a = 0.5 * np.asarray(n, dtype=float) + 1.0
    U, dU = _over_arrays(_janosi_all, slip, width, contact_length, bottom_pressure, c,
                         np.tan(phi), K, a, _gamma(a))
    return (U, dU) if derivative else U


def rut_shear_force(slip, width, contact_length, c, phi, K, k, n, rut_depth, ku, ze, dz,
                    derivative=False):
    """U(s) [N] (and dU/ds [N]) of a contact of depth dz [m] below a rut of loaded depth
    h1 [m] (:func:`rut_shear_kernel` over arrays; reloading k_u [N/m^3], z_e [m] of
    terrain.sinkage.reload_parameters, k [N/m^(2+n)], n [-]); other parameters as in
    :func:`janosi_circumferential_force`."""
    U, dU = _over_arrays(_rut_shear_all, slip, width, contact_length, c, np.tan(phi), K, k,
                         n, rut_depth, ku, ze, dz)
    return (U, dU) if derivative else U


def max_circumferential_force(width, contact_length, load, c, phi):
    """U_max = B L c + F_z tan(phi) [N] (paper eq. 9), the limit of U for s -> inf.

    width B [m], contact_length L [m], load F_z [N], c [Pa], phi [rad]."""
    return width * contact_length * c + load * np.tan(phi)
