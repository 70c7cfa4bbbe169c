"""Ray geometry in the camera frame: the lens's pose and each ray's slope.

A ray is ``t * (1, slope)`` in the camera frame (forward, left), so its
parameter ``t`` is the forward depth and straight walls stay straight.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = ["TOUCH_M2", "LensPose", "lens_pose", "ray_slopes", "to_camera_frame"]

TOUCH_M2 = 1e-18  # m^2: a camera this close to a surface does not see it


class LensPose(NamedTuple):
    """Where one observer's lens is and which way it looks."""

    x: float
    y: float
    cos_heading: float
    sin_heading: float


@njit(cache=True, inline="always")
def lens_pose(poses, view, forward_offset_m):
    """The lens of observer ``view``: ``forward_offset_m`` ahead of its centre."""
    cos_heading = math.cos(poses[view, 2])
    sin_heading = math.sin(poses[view, 2])
    x = poses[view, 0] + forward_offset_m * cos_heading
    y = poses[view, 1] + forward_offset_m * sin_heading
    return LensPose(x, y, cos_heading, sin_heading)


@njit(cache=True, inline="always")
def to_camera_frame(lens, x, y):
    """World point (x, y) as (forward, left) of the lens."""
    dx = x - lens.x
    dy = y - lens.y
    forward = lens.cos_heading * dx + lens.sin_heading * dy
    left = lens.cos_heading * dy - lens.sin_heading * dx
    return forward, left


@njit(cache=True)
def ray_slopes(width, rays, centre_x, focal_px):
    """Left/forward slope of each ray, column-major; ray q of column c at x = c + (q+.5) / rays
    (a box filter of the column's footprint on the image plane)."""
    slopes = np.empty(width * rays)
    for col in range(width):
        for ray in range(rays):
            x_image = col + (ray + 0.5) / rays
            slopes[col * rays + ray] = (centre_x - x_image) / focal_px
    return slopes
