"""Driveline: engine with an all-speed governor at fixed throttle, and gears.

Pure scalar ``math`` (called once per time step).  Engine characteristic
(proportional governor with droop, e.g. Heywood, *Internal Combustion Engine
Fundamentals*, governor curves):

    T_e(w_e) = T_max                                  for w_e <= w_gov
    T_e(w_e) = T_max (1 - (w_e - w_gov) / (w_gov d))  for w_gov < w_e < w_gov (1 + d)
    T_e(w_e) = 0                                      for w_e >= w_gov (1 + d)

with droop d.  Through the gear train of ratio i (engine speed / axle speed)
and efficiency eta the axle receives

    M(w) = i eta T_e(i w),    dM/dw = i^2 eta T_e'(i w).

The engine's own rotating inertia is not modelled (it would appear at the
axle as i^2 J_e).

In a time step the governor is treated implicitly (:meth:`Driveline.implicit_step`):
its droop is stiff (|dM/dw| / I ~ 1e4 1/s for the MAN 451), and a tangent
taken at a corner of the characteristic would let one step jump across the
whole droop band; the piecewise-linear M(w) is solved exactly instead.
"""
from __future__ import annotations

from vehicle.spec import DrivelineSpec


def governor_torque(engine_speed, max_torque, governed_speed, droop):
    """Engine torque T_e [N m] at engine speed ``engine_speed`` [rad/s].

    Parameters
    ----------
    engine_speed : float
        w_e [rad/s].
    max_torque : float
        T_max [N m], full-load torque below the governed speed.
    governed_speed : float
        w_gov [rad/s], where the governor starts to cut fuel.
    droop : float
        d [-]; the torque reaches 0 at w_gov (1 + d).

    Returns
    -------
    (torque, slope) : (float, float)
        T_e [N m] and dT_e/dw_e [N m s/rad] (one-sided, the value of the
        segment that contains ``engine_speed``; 0 at and beyond the corners).
    """
    if engine_speed <= governed_speed:
        return max_torque, 0.0
    band = governed_speed * droop
    excess = engine_speed - governed_speed
    if excess >= band:
        return 0.0, 0.0
    slope = -max_torque / band
    return max_torque + slope * excess, slope


class Driveline:
    """Axle-side torque of the governed engine through the gear train.

    Parameters
    ----------
    spec : DrivelineSpec
        Engine and gear data (SI).
    """

    __slots__ = ("spec", "_i", "_ieta", "_i2eta", "_tmax", "_wgov", "_band")

    def __init__(self, spec: DrivelineSpec):
        self.spec = spec
        self._i = spec.gear_ratio
        self._ieta = spec.gear_ratio * spec.efficiency
        self._i2eta = spec.gear_ratio * self._ieta
        self._tmax = spec.max_torque
        self._wgov = spec.governed_speed
        self._band = spec.governed_speed * spec.droop

    @property
    def max_axle_torque(self):
        """Largest axle torque i eta T_max [N m]."""
        return self._ieta * self._tmax

    @property
    def no_load_axle_speed(self):
        """Axle speed [rad/s] at which the torque reaches zero, w_gov (1 + d) / i."""
        return (self._wgov + self._band) / self._i

    def axle_torque(self, axle_speed):
        """Torque M [N m] on the axle shaft and its slope dM/dw [N m s/rad].

        Parameters
        ----------
        axle_speed : float
            Rotational speed w of the axle shaft relative to the axle housing
            [rad/s], positive driving forward.

        Returns
        -------
        (M, dM_dw) : (float, float)
            M = i eta T_e(i w) [N m], dM/dw = i^2 eta T_e'(i w) [N m s/rad].
        """
        excess = self._i * axle_speed - self._wgov
        if excess <= 0.0:
            return self._ieta * self._tmax, 0.0
        if excess >= self._band:
            return 0.0, 0.0
        # T_e = T_max (1 - excess / band)
        return (self._ieta * self._tmax * (1.0 - excess / self._band),
                -self._i2eta * self._tmax / self._band)

    def implicit_step(self, axle_speed, stiffness, offset, step):
        """Implicit Euler spin increment with the governor at the end of the step.

        Solves  A dw = h M(w + dw) - B  for dw, where the caller has collected
        the spin inertia and the linearised load torque of the step in
        A = I + h dT_load/dw [kg m^2] (> 0) and B = h T_load [N m s]
        (vehicle.binding).  A dw is increasing and h M(w + dw) is
        non-increasing in dw, so the root is unique; M is piecewise linear, so
        each of its three segments is tried in closed form.

        Parameters
        ----------
        axle_speed : float
            w [rad/s], shaft speed at the start of the step.
        stiffness : float
            A [kg m^2].
        offset : float
            B [N m s].
        step : float
            h [s].

        Returns
        -------
        (dw, M) : (float, float)
            Speed increment [rad/s] and axle torque at the end of the step
            M(w + dw) [N m].
        """
        w, A, B, h = axle_speed, stiffness, offset, step
        m_max = self._ieta * self._tmax
        w1 = self._wgov / self._i            # full torque up to here
        w2 = (self._wgov + self._band) / self._i   # zero torque from here
        # full-torque segment
        dw = (h * m_max - B) / A
        if w + dw <= w1:
            return dw, m_max
        # zero-torque segment
        dw = -B / A
        if w + dw >= w2:
            return dw, 0.0
        # droop: M(w') = m_max (w2 - w') / (w2 - w1)
        slope = -m_max / (w2 - w1)
        dw = (h * (m_max + slope * (w - w1)) - B) / (A - h * slope)
        return dw, m_max + slope * (w + dw - w1)
