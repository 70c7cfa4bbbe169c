"""A view's pixels: the row differences summed onto the backdrop, noise added, rounded."""

import math

import numpy as np
from numba import njit

from render.fixed_point import EDGE_UNITS, LEVEL_UNITS, log2_exact
from render.noise import NOISE_STEPS, row_offset

__all__ = ["write_view"]


@njit(cache=True)
def write_view(out, view, diff, backdrop_rows, rays, noise_std, view_key, noise_table):
    """Sum diff down the rows onto the backdrop into out[view], add noise, round; clear diff.

    Row r's noise is noise_table[o : o + width] (render.noise), o keyed by (view_key, r);
    view_key hashes the noise key and the observer (render.raycast).
    """
    height = out.shape[1]
    width = out.shape[2]
    units = rays * EDGE_UNITS * LEVEL_UNITS  # integrated value of a full pixel of one gray level
    shift = log2_exact(units)
    scale = 1.0 / units
    total = np.zeros(width, dtype=np.int32)
    noise_step = noise_std / NOISE_STEPS
    # one pass a row (sum, clear, write), in int32 where exact: twice the lanes of int64
    for row in range(height):
        base = backdrop_rows[row]
        diff_row = diff[row]
        out_row = out[view, row]
        if noise_std > 0.0:
            start = row_offset(view_key, row)
            for col in range(width):
                running = np.int32(total[col] + diff_row[col])
                total[col] = running
                diff_row[col] = 0
                value = (base + running) * scale + noise_step * noise_table[start + col]
                out_row[col] = np.uint8(math.floor(min(max(value, 0.0), 255.0) + 0.5))
        elif shift >= 0:
            # equal to the float rounding below when units is a power of two (a pixel's
            # integral is in [0, 255 units], so below 2**31)
            biased = np.int32(base + (units >> 1))
            shift_u32 = np.uint32(shift)
            for col in range(width):
                running = np.int32(total[col] + diff_row[col])
                total[col] = running
                diff_row[col] = 0
                rounded = np.uint32(np.int32(running + biased)) >> shift_u32
                out_row[col] = np.uint8(min(rounded, np.uint32(255)))
        else:
            for col in range(width):
                running = np.int32(total[col] + diff_row[col])
                total[col] = running
                diff_row[col] = 0
                value = (base + running) * scale
                out_row[col] = np.uint8(math.floor(min(max(value, 0.0), 255.0) + 0.5))
    for col in range(width):
        diff[height, col] = 0
        diff[height + 1, col] = 0
