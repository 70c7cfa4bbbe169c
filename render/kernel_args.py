"""What the raycaster reads of a Camera and a Shading, as typed NamedTuples.

numba takes a NamedTuple of plain numbers as one typed argument. Each is built
once per Camera or Shading (their cached ``kernel_numbers``), with every field
converted to one type, so that a camera given ``mount_height_m=1`` or a seed
given as a NumPy int compiles no second kernel. The kernel is handed them as
plain tuples and rebuilds them: numba types a NamedTuple argument in Python
(about 1 us a call each), a plain tuple of numbers from a fast fingerprint.
"""

from typing import NamedTuple

import numpy as np

__all__ = ["CameraNumbers", "ShadingNumbers"]


class CameraNumbers(NamedTuple):
    """A render.Camera's numbers (its noise table is passed beside it, as an array)."""

    focal_px: float
    mount_height_m: float
    forward_offset_m: float
    noise_std: float  # gray levels (0-255 scale)


class ShadingNumbers(NamedTuple):
    """A render.Shading's numbers; grays in [0, 1]."""

    texture_code: int  # render.texture.STRIPES, CHECKERS or RANDOM
    cell_m: float  # half a texture period: a band's width, a checker's width and height
    texture_seed: np.uint64
    wall_dark: float
    wall_light: float
    wall_height_m: float
    floor_gray: float
    background_gray: float
    robot_height_m: float  # of discs given without a height
    rays: int  # cast per column
    coverage: bool  # antialias: weigh pixels cut by a span edge by coverage
    checker_rows: int  # rows of checker cells up a wall; 0 for the other textures
