"""A view's pixels: the row differences summed onto the backdrop, noise added, rounded."""

import math

import numpy as np
from numba import njit

from render.fixed_point import EDGE_UNITS, LEVEL_UNITS, log2_exact
from render.hashing import _splitmix
from render.noise import NOISE_STEPS, row_offset

__all__ = ["write_view"]


@njit(cache=True)
def write_view(out, view, diff, backdrop_rows, rays, noise_std, noise_key, noise_table):
    """Sum diff down the rows onto the backdrop into out[view], add noise, round; clear diff.

    Row r's noise is noise_table[o : o + width] (render.noise), o keyed by (noise_key, view, r).
    """
    height = out.shape[1]
    width = out.shape[2]
    units = rays * EDGE_UNITS * LEVEL_UNITS  # integrated value of a full pixel of one gray level
    shift = log2_exact(units)
    scale = 1.0 / units
    total = np.zeros(width, dtype=np.int32)
    view_key = _splitmix(_splitmix(noise_key) ^ np.uint64(view))
    noise_step = noise_std / NOISE_STEPS
    for row in range(height):
        for col in range(width):
            total[col] += diff[row, col]
            diff[row, col] = 0
        base = backdrop_rows[row]
        if noise_std > 0.0:
            start = row_offset(view_key, row)
            for col in range(width):
                value = (base + total[col]) * scale + noise_step * noise_table[start + col]
                out[view, row, col] = np.uint8(math.floor(min(max(value, 0.0), 255.0) + 0.5))
        elif shift >= 0:
            # equal to the float rounding below when units is a power of two, and vectorises
            half = np.int32(units >> 1)
            for col in range(width):
                out[view, row, col] = np.uint8(min((base + total[col] + half) >> shift, 255))
        else:
            for col in range(width):
                out[view, row, col] = np.uint8(
                    math.floor(min(max((base + total[col]) * scale, 0.0), 255.0) + 0.5)
                )
    for col in range(width):
        diff[height, col] = 0
        diff[height + 1, col] = 0
