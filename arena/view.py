"""What a robot sees: bearings and the field of view of the ground truth.

Every "in view" of the arena is :func:`in_view`, on the field of view of
``ArenaConfig.field_of_view_deg`` centred on the heading. Robot ``j`` is in
robot ``i``'s view when any part of ``j``'s disc lies within it, seen from
``i``'s centre: ``|bearing| <= fov / 2 + asin(r / distance)``. Occlusion is
ignored.
"""

import math

import numpy as np

__all__ = ["bearing", "in_view", "robots_in_view"]


def bearing(dx, dy, heading):
    """Angle of (dx, dy) relative to ``heading``, in [-pi, pi)."""
    return np.mod(np.arctan2(dy, dx) - heading + math.pi, 2 * math.pi) - math.pi


def in_view(bearing_rad, config, margin_rad=0.0):
    """Is a bearing within the field of view widened by ``margin_rad`` on
    each side?"""
    return np.abs(bearing_rad) <= config.half_fov_rad + margin_rad


def robots_in_view(robot, poses, config):
    """(n,) bool: which robots are (partly) in ``robot``'s view; and the
    (n,) distances between centres. The robot itself is never in view."""
    x, y, heading = poses[robot]
    dx, dy = poses[:, 0] - x, poses[:, 1] - y
    dist = np.hypot(dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        half_width = np.arcsin(np.minimum(1.0, config.robot_radius_m / dist))
        seen = in_view(bearing(dx, dy, heading), config, half_width)
    seen[robot] = False
    return seen, dist
