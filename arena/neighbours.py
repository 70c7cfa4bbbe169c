"""Where the nearest robot in view is, and where it is going: the geometry
that explains an avoidance (``synvis explain``)."""

import math
from typing import NamedTuple

import numpy as np

from .view import bearing, robots_in_view

__all__ = ["Neighbour", "nearest_in_view"]


class Neighbour(NamedTuple):
    """The nearest robot (partly) in view; ``other`` is -1 and the rest NaN
    when no robot is in view.

    ``distance_m`` centre to centre; ``bearing_rad`` of its centre from the
    heading (positive to the left); ``bearing_rate_rad_s`` how fast that
    bearing changes (its own motion and the observer's turn both count);
    ``closest_gap_m`` the shell-to-shell gap at the closest approach within
    ``horizon_s`` if both kept their velocities (negative: they would
    overlap, i.e. collide); ``closest_time_s`` when.
    """

    other: int
    distance_m: float
    bearing_rad: float
    bearing_rate_rad_s: float
    closest_gap_m: float
    closest_time_s: float


_NONE = Neighbour(-1, math.nan, math.nan, math.nan, math.nan, math.nan)


def nearest_in_view(robot, poses, velocities, config, horizon_s=1.5) -> Neighbour:
    """The nearest robot in ``robot``'s view at these poses (n, 3) and
    velocities (n, 3: vx, vy, omega)."""
    seen, dist = robots_in_view(robot, poses, config)
    if not seen.any():
        return _NONE
    j = int(np.argmin(np.where(seen, dist, np.inf)))
    x, y, heading = poses[robot]
    px, py = poses[j, 0] - x, poses[j, 1] - y
    ux, uy = velocities[j, 0] - velocities[robot, 0], velocities[j, 1] - velocities[robot, 1]
    d2 = px * px + py * py
    rate = (px * uy - py * ux) / d2 - velocities[robot, 2]
    uu = ux * ux + uy * uy
    t = min(max(-(px * ux + py * uy) / uu, 0.0), horizon_s) if uu > 0 else 0.0
    gap = math.hypot(px + ux * t, py + uy * t) - 2.0 * config.robot_radius_m
    b = float(bearing(px, py, heading))
    return Neighbour(j, float(math.sqrt(d2)), b, float(rate), float(gap), float(t))
