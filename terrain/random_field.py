"""A spatially correlated random soil along the track: one field per track side.

The soil parameters k, n, c, phi, K vary along x around a base soil.  Each is a
transform of a standard Gaussian process Z(x) that is stationary with the
exponential (Ornstein-Uhlenbeck) correlation

    corr(Z(x), Z(x + dx)) = exp(-|dx| / l_c),

l_c the correlation length [m] (Vanmarcke, *Random Fields: Analysis and
Synthesis*, MIT Press 1983, sec. 5; the exponential model is the one used for
soil variability by Fenton & Griffiths, *Risk Assessment in Geotechnical
Engineering*, Wiley 2008, sec. 3.7).  On a grid of spacing h it is exactly an
AR(1) sequence (the OU process sampled at equal steps; Gardiner, *Handbook of
Stochastic Methods*, 4th ed. 2009, sec. 3.8.4):

    Z_{i+1} = rho Z_i + sqrt(1 - rho^2) e_i,   rho = exp(-h / l_c),   Z_0 = e_0,

e_i independent N(0, C).  C is the correlation matrix between the transformed
parameters (identity, or estimated from a samples file); e_i = chol(C) xi_i with
xi_i ~ N(0, I), so every Z_i has the covariance C and lag correlation rho^|j|.
The right track's innovations are xi^R = r xi^L + sqrt(1 - r^2) eta with the
cross-correlation r: corr(Z^L(x), Z^R(x + dx)) = r C exp(-|dx| / l_c).

Transforms keep every value valid without a clamp or a redraw:

* k, c, K: log-normal, X = mu exp(s Z - s^2/2), s^2 = ln(1 + v^2): the mean is mu
  and the coefficient of variation v exactly (Johnson, Kotz & Balakrishnan,
  *Continuous Univariate Distributions* vol. 1, 2nd ed. 1994, ch. 14);
* n in (0, 2) and phi in (0, 60 deg): logistic, X = lo + (hi - lo) / (1 + exp(-u)),
  u = logit(p_mu) + s_u Z with p_mu = (mu - lo)/(hi - lo) and s_u = v mu /
  ((hi - lo) p_mu (1 - p_mu)): the median is mu, the standard deviation v mu to
  first order in v (delta method).

The grid is anchored at x = 0: cells [i h, (i + 1) h), the recursion runs forward
from cell 0 with one random stream and backward from cell 0 with another (the
OU process is time-reversible), so the values at x >= 0 do not depend on how
far back or forward the track reaches.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from terrain.jit import kernel
from terrain.soil import LIMITS, PARAMETERS   # PARAMETERS: the field arrays' column order
from terrain.validation import check_range

#: Bounded parameters and their open interval (lo, hi) of the logistic transform:
#: the soil's valid range (terrain.soil.LIMITS) without its ends.
BOUNDED = {name: LIMITS[name][:2] for name in ("n", "phi")}
#: Largest relative standard deviation of a parameter.
MAX_SPREAD = 1.0


@kernel
def ar1_recursion(z, e, rho, q):
    """Z_i = rho Z_(i-1) + q e_i for i = 1 .. len - 1 along the first axis of ``z``
    (filled in place; ``z[0]`` given), over each track and parameter: the AR(1)
    recursion of the module docstring, q = sqrt(1 - rho^2)."""
    for i in range(1, z.shape[0]):
        for a in range(z.shape[1]):
            for b in range(z.shape[2]):
                z[i, a, b] = rho * z[i - 1, a, b] + q * e[i, a, b]


def to_gaussian(name: str, values):
    """The transform of :data:`PARAMETERS` values to the Gaussian scale: ln x for k,
    c, K; logit((x - lo)/(hi - lo)) for n and phi.  Values on a bound raise."""
    x = np.asarray(values, dtype=float)
    if name in BOUNDED:
        lo, hi = BOUNDED[name]
        p = (x - lo) / (hi - lo)
        if np.any((p <= 0.0) | (p >= 1.0)):
            raise ValueError(f"{name}: values must lie inside ({lo:g}, {hi:g}) for the "
                             f"logistic transform, got {float(x[(p <= 0) | (p >= 1)].flat[0])!r}")
        return np.log(p / (1.0 - p))
    if np.any(x <= 0.0):
        raise ValueError(f"{name}: values must be > 0 for the log-normal transform, got "
                         f"{float(x[x <= 0].flat[0])!r}")
    return np.log(x)


def correlation_from_samples(table: dict) -> np.ndarray:
    """Correlation matrix (5 x 5, :data:`PARAMETERS` order) of the transformed
    parameters (:func:`to_gaussian`) of measured samples ``table`` ({name: array}):
    the sample correlation (numpy.corrcoef) between the columns present, the
    identity for the rest.  Raises ValueError if fewer than 3 rows, a constant
    column or a matrix that is not positive definite."""
    names = [p for p in PARAMETERS if p in table]
    rows = len(table[names[0]]) if names else 0
    if rows < 3:
        raise ValueError(f"samples file: {rows} row(s); a correlation needs at least 3")
    z = np.array([to_gaussian(p, table[p]) for p in names])
    for p, col in zip(names, z):
        if np.ptp(col) == 0.0:
            raise ValueError(f"samples file: column {p} is constant; it has no correlation")
    corr = np.eye(len(PARAMETERS))
    idx = [PARAMETERS.index(p) for p in names]
    if len(names) > 1:
        sample = np.corrcoef(z)
        corr[np.ix_(idx, idx)] = 0.5 * (sample + sample.T)   # symmetric to the last bit
        np.fill_diagonal(corr, 1.0)
    cholesky(corr)
    return corr


def cholesky(corr) -> np.ndarray:
    """Lower Cholesky factor of a correlation matrix; ValueError if not positive definite."""
    try:
        return np.linalg.cholesky(np.asarray(corr, dtype=float))
    except np.linalg.LinAlgError:
        raise ValueError("the parameter correlation matrix is not positive definite "
                         "(more parameters than independent samples?)") from None


@dataclass(frozen=True)
class FieldSpec:
    """What defines a random soil field (SI).

    Parameters
    ----------
    mean : dict
        Mean values of k [N/m^(2+n)] (any positive reference: k is drawn as a
        factor on the base soil's modulus), n [-], c [Pa], phi [rad], K [m].
    spread : dict
        Relative standard deviations v [-] per parameter, in [0, 1]; 0 keeps the
        mean exactly.
    correlation_length : float
        l_c [m] of exp(-|dx|/l_c).
    cell_size : float
        Grid spacing h [m], at most l_c.
    cross_correlation : float
        r [-] between the left and the right track, in [-1, 1].
    correlation : ndarray or None
        5 x 5 correlation matrix of the transformed parameters (None: identity).
    """

    mean: dict
    spread: dict
    correlation_length: float
    cell_size: float = 0.1
    cross_correlation: float = 1.0
    correlation: np.ndarray | None = field(default=None, compare=False)

    def __post_init__(self):
        lc = check_range("[random] correlation_length", self.correlation_length, 0.0, 1e5,
                         "m", low_open=True)
        check_range("[random] cell_size", self.cell_size, 1e-3, lc, "m")
        check_range("[random] cross_correlation", self.cross_correlation, -1.0, 1.0, "-")
        for p in PARAMETERS:
            v = check_range(f"[random] spread.{p}", self.spread.get(p, 0.0), 0.0, MAX_SPREAD,
                            "-")
            if v > 0.0:
                to_gaussian(p, self.mean[p])     # the mean must lie inside the bounds
        if self.correlation is not None:
            cholesky(self.correlation)

    def cells(self, length: float) -> int:
        """Number of cells [-] of the field over ``length`` [m] of track."""
        return int(math.ceil(length / self.cell_size)) + 2

    @property
    def rho(self) -> float:
        """Correlation between neighbouring cells, exp(-h / l_c) [-]."""
        return math.exp(-self.cell_size / self.correlation_length)

    def gaussian(self, cells_forward: int, cells_backward: int, seed) -> np.ndarray:
        """Z of shape (2, cells_backward + cells_forward, 5): [left, right] tracks,
        cells -cells_backward ... cells_forward - 1 (cell i spans [i h, (i+1) h)).
        ``seed``: int or numpy.random.SeedSequence; its two children drive the
        forward and the backward recursion."""
        seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        fwd, bwd = (np.random.default_rng(s) for s in seq.spawn(2))
        chol = cholesky(np.eye(5) if self.correlation is None else self.correlation)
        r = self.cross_correlation
        rho = self.rho
        q = math.sqrt(1.0 - rho * rho)

        def innovations(rng, count):
            xi = rng.standard_normal((count, 2, 5))      # rows drawn in order
            right = r * xi[:, 0] + math.sqrt(1.0 - r * r) * xi[:, 1]
            return np.stack([xi[:, 0], right], axis=1) @ chol.T

        e_f = innovations(fwd, max(cells_forward, 1))
        z_f = np.empty_like(e_f)
        z_f[0] = e_f[0]
        ar1_recursion(z_f, e_f, rho, q)
        e_b = innovations(bwd, cells_backward)
        z_b = np.empty((cells_backward + 1, *e_f.shape[1:]))
        z_b[0] = z_f[0]
        ar1_recursion(z_b, np.concatenate([e_f[:1], e_b]), rho, q)   # cells -1, -2, ...
        z = np.concatenate([z_b[:0:-1], z_f[:cells_forward]], axis=0)
        return np.transpose(z, (1, 0, 2))

    def values(self, z: np.ndarray) -> dict:
        """Parameter arrays from Gaussian values ``z`` (..., 5) by the transforms of the
        module docstring; k is returned as the factor on the mean modulus."""
        out = {}
        for j, p in enumerate(PARAMETERS):
            v = float(self.spread.get(p, 0.0))
            mu = 1.0 if p == "k" else float(self.mean[p])
            if v == 0.0:
                out[p] = np.full(z.shape[:-1], mu)
            elif p in BOUNDED:
                lo, hi = BOUNDED[p]
                pm = (mu - lo) / (hi - lo)
                s_u = v * mu / ((hi - lo) * pm * (1.0 - pm))
                u = math.log(pm / (1.0 - pm)) + s_u * z[..., j]
                out[p] = lo + (hi - lo) / (1.0 + np.exp(-u))
            else:
                s = math.sqrt(math.log1p(v * v))
                out[p] = mu * np.exp(s * z[..., j] - 0.5 * s * s)
        return out
