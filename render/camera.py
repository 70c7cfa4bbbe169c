"""The Colias camera: a pinhole with square pixels on a disc robot."""

import functools
import math
from dataclasses import dataclass

import numpy as np

from render._fields import check_fields, integer, number
from render.kernel_args import CameraNumbers
from render.noise import noise_table

__all__ = ["Camera"]


@dataclass(frozen=True)
class Camera:
    """Monocular camera of a Colias robot (OV7670 at 99 x 72, about 70 degrees).

    Image coordinates are continuous: pixel column ``c`` covers ``[c, c + 1)``
    and row ``r`` covers ``[r, r + 1)``; the principal point is the image
    centre ``(width / 2, height / 2)``; pixels are square, so one focal length
    serves both axes and the vertical field of view follows from the aspect.
    A point at height ``h`` and forward depth ``z`` lands on row
    ``cy - focal_px * (h - mount_height_m) / z``.
    """

    width: int = integer(99, 1)
    height: int = integer(72, 1)
    fov_deg: float = number(70.0, 0, 180, low_open=True, high_open=True)
    mount_height_m: float = number(0.025, 0, low_open=True)  # lens height above the floor
    forward_offset_m: float = number(0.018)  # lens ahead of the centre, inside the 2 cm shell
    noise_std: float = number(0.0, 0)  # sensor noise, gray levels (0-255 scale)

    def __post_init__(self):
        check_fields(self, "Camera.")

    @functools.cached_property
    def noise_table(self) -> np.ndarray:
        """The sensor-noise table (render.noise), built on first use and kept
        by this camera; a tiny stand-in when the camera has no noise."""
        return noise_table(self.width) if self.noise_std > 0.0 else np.zeros(1, np.int8)

    @functools.cached_property
    def kernel_numbers(self) -> CameraNumbers:
        """What the raycaster reads of this camera, built on first use and kept."""
        return CameraNumbers(
            focal_px=float(self.focal_px),
            mount_height_m=float(self.mount_height_m),
            forward_offset_m=float(self.forward_offset_m),
            noise_std=float(self.noise_std),
        )

    @property
    def focal_px(self) -> float:
        """Focal length in pixels, from the horizontal field of view."""
        return 0.5 * self.width / math.tan(math.radians(0.5 * self.fov_deg))

    @property
    def cx(self) -> float:
        return 0.5 * self.width

    @property
    def cy(self) -> float:
        return 0.5 * self.height

    @property
    def vfov_deg(self) -> float:
        """Vertical field of view implied by square pixels."""
        return math.degrees(2.0 * math.atan(0.5 * self.height / self.focal_px))

    @property
    def column_angles_rad(self) -> np.ndarray:
        """Angle of each column's centre ray, counter-clockwise of the heading (column 0 > 0)."""
        x_centres = np.arange(self.width) + 0.5
        return np.arctan((self.cx - x_centres) / self.focal_px)

    def row_of(self, height_m, depth_m):
        """Continuous image row of a point ``height_m`` up at forward depth ``depth_m``."""
        height_m, depth_m = np.asarray(height_m), np.asarray(depth_m)
        return self.cy - self.focal_px * (height_m - self.mount_height_m) / depth_m
