"""Vectorised bracketed root finding: safeguarded Newton (Newton inside a bracket,
bisection whenever a step would leave it), as ``rtsafe`` in Press et al.,
*Numerical Recipes*, 3rd ed., sec. 9.4."""
from __future__ import annotations

import numpy as np

#: Iteration cap; bisection alone halves the bracket each time, so 200 steps
#: shrink any finite bracket below machine resolution.
MAX_ITERATIONS = 200


def bracketed_newton(fun, lo, hi, x0=None, rtol=4e-16, atol=0.0, check_bracket=True):
    """Roots of the increasing functions ``fun`` inside ``[lo, hi]`` (arrays).

    ``fun(x)`` returns ``(f, dfdx)``; ``f(lo) <= 0 <= f(hi)`` is the caller's
    contract (checked unless ``check_bracket`` is False because the caller has
    proven it: entries that violate it raise ``ValueError``).  Stops
    when, for every entry, the step or the bracket is below ``rtol*|x| + atol``
    or the residual is zero.
    """
    lo, hi = (a.copy() for a in np.broadcast_arrays(np.asarray(lo, dtype=float),
                                                     np.asarray(hi, dtype=float)))
    x = np.asarray(0.5 * (lo + hi) if x0 is None else
                   np.clip(np.broadcast_to(x0, lo.shape), lo, hi), dtype=float)
    if check_bracket:
        f_lo, _ = fun(lo)
        f_hi, _ = fun(hi)
        if np.any(f_lo > 0) or np.any(f_hi < 0):
            raise ValueError("bracketed_newton: the bracket does not contain a sign change")
    for _ in range(MAX_ITERATIONS):
        f, df = fun(x)
        # shrink the bracket; a zero residual closes it onto the root (lo = hi = x)
        np.copyto(lo, x, where=f <= 0)
        np.copyto(hi, x, where=f >= 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        x_new = np.asarray(x - step)
        # outside the open bracket (a step onto an end point cycles when the
        # residual is rounding noise), or NaN (comparisons are False): bisect
        outside = ~((x_new > lo) & (x_new < hi))
        if np.any(outside):
            np.copyto(x_new, 0.5 * (lo + hi), where=outside)
            step = x - x_new
        x = x_new
        tol = rtol * np.abs(x) + atol
        done = np.abs(step) <= tol
        if np.all(done) or np.all(done | (hi - lo <= tol)):
            break
    else:  # pragma: no cover - bisection guarantees convergence
        raise RuntimeError("bracketed_newton did not converge")
    return x
