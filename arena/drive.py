"""Colias wheel drive: Eq. 13 motor powers, the power -> wheel speed map, and
differential-drive kinematics.

The paper gives the motor powers of Eq. 13 without a unit. We read them as
wheel speeds in cm/s, because the initial speed ``v_i`` they are built from is
quoted in cm/s (6 and 10 cm/s in the arena tests) and ``g_v = 1``: a robot
wandering with ``TR' = 0`` then drives at exactly ``v_i``. A power beyond the
Colias motors' maximum (35 cm/s) saturates, so the map is

    wheel speed [m/s] = clip(P, -35, 35) / 100.

All functions are vectorised over robots and allocate only their outputs.
"""

import numpy as np

__all__ = [
    "CM_PER_M",
    "motor_powers",
    "powers_to_wheel_speeds",
    "saturate_wheels",
    "wheels_to_twist",
    "twist_to_wheels",
]

CM_PER_M = 100.0


def motor_powers(speed_cm_s, turning, gain_v, gain_w):
    """Eq. 13: ``(P_L, P_R) = (g_v v_i + g_w TR', g_v v_i - g_w TR')`` in cm/s.

    A positive turning response ``TR'`` speeds up the left wheel and slows
    the right one, so the robot turns clockwise (to its right).
    """
    forward = gain_v * np.asarray(speed_cm_s, dtype=np.float64)
    steer = gain_w * np.asarray(turning, dtype=np.float64)
    return forward + steer, forward - steer


def powers_to_wheel_speeds(power_cm_s, max_speed_m_s):
    """Motor power (cm/s of wheel speed) -> saturated wheel speed in m/s."""
    limit = max_speed_m_s * CM_PER_M
    return np.clip(power_cm_s, -limit, limit) / CM_PER_M


def saturate_wheels(speed_m_s, max_speed_m_s):
    """Clip wheel speeds (m/s) to the motors' range ``[-max, max]``."""
    return np.clip(speed_m_s, -max_speed_m_s, max_speed_m_s)


def wheels_to_twist(left_m_s, right_m_s, wheel_base_m):
    """Differential drive: wheel speeds -> (forward m/s, angular rad/s CCW)."""
    left = np.asarray(left_m_s, dtype=np.float64)
    right = np.asarray(right_m_s, dtype=np.float64)
    return 0.5 * (left + right), (right - left) / wheel_base_m


def twist_to_wheels(forward_m_s, angular_rad_s, wheel_base_m):
    """Inverse of :func:`wheels_to_twist`: -> (left m/s, right m/s)."""
    half = 0.5 * wheel_base_m * np.asarray(angular_rad_s, dtype=np.float64)
    forward = np.asarray(forward_m_s, dtype=np.float64)
    return forward - half, forward + half
