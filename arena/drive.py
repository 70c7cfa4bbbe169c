"""Colias wheel drive, compiled: Eq. 13 as wheel speeds, and the body twist
of a pair of wheel speeds.

The paper gives the motor powers of Eq. 13 without a unit. We read them as
wheel speeds in cm/s, because the initial speed ``v_i`` they are built from is
quoted in cm/s (6 and 10 cm/s in the arena tests) and ``g_v = 1``: a robot
wandering with ``TR' = 0`` then drives at exactly ``v_i``. A power beyond the
Colias motors' maximum saturates. In m/s, with ``forward = g_v v_i / 100``
and ``steering = g_w TR' / 100``::

    (left, right) = clip(forward + steering, +-top), clip(forward - steering, +-top)

These are the only implementations: :func:`arena.behaviour.behaviour_step`
calls :func:`eq13_wheels`, :class:`arena.World` calls
:func:`wheels_to_twists` and ``arena.behaviour_state.avoid_turn_rate_rad_s``
calls :func:`wheels_to_twist` for the avoidance turn rate.
"""

import numpy as np
from numba import njit

__all__ = ["CM_PER_M", "eq13_wheels", "wheels_to_twist", "wheels_to_twists"]

CM_PER_M = 100.0


@njit(cache=True)
def eq13_wheels(forward, steering, top):
    """Eq. 13: -> (left, right) wheel speeds in m/s, saturated at ``+-top``.

    A positive steering term (``TR' > 0``) speeds up the left wheel and
    slows the right one, so the robot turns clockwise (to its right).
    """
    left = min(max(forward + steering, -top), top)
    right = min(max(forward - steering, -top), top)
    return left, right


@njit(cache=True)
def wheels_to_twist(left, right, top, base):
    """Differential drive: wheel speeds (m/s), saturated at ``+-top``, ->
    (forward m/s, angular rad/s CCW) for wheels ``base`` metres apart."""
    left = min(max(left, -top), top)
    right = min(max(right, -top), top)
    return 0.5 * (left + right), (right - left) / base


@njit(cache=True)
def wheels_to_twists(left, right, top, base, speed, omega):
    """:func:`wheels_to_twist` of every robot into ``speed`` and ``omega``;
    -> False, writing nothing, when a wheel speed is not finite."""
    n = left.shape[0]
    for i in range(n):
        if not (np.isfinite(left[i]) and np.isfinite(right[i])):
            return False
    for i in range(n):
        speed[i], omega[i] = wheels_to_twist(left[i], right[i], top, base)
    return True
