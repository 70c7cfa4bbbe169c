"""A view's pixels: the row differences summed onto the backdrop, noise added, rounded.

A pixel's integral S (level x edge units, summed over the column's rays) is
shown as floor(clip(S / units + noise, 0, 255) + 0.5), noise = noise_step t
for the table entry t. When units is a power of two and noise_step a whole
number m of 1 / units, every step of that is exact in float64, so it equals
the integer clip(S + m t + units / 2, 0, 256 units - 1) >> log2(units): 8
int32 lanes a vector instead of 4 float64 ones, and no float rounding.
"""

import math

import numpy as np
from numba import njit

from render.fixed_point import EDGE_UNITS, LEVEL_UNITS, log2_exact
from render.noise import NOISE_STEPS, row_offset

__all__ = ["noise_units", "write_view"]

_INT32_MAX = 2**31 - 1
_ENTRY_MAX = 128  # |an int8 table entry| at most


@njit(cache=True)
def noise_units(noise_std, units):
    """noise_step in 1 / units when the integer path is exact (above), else -1.

    With units a power of two, noise_step * units is exact; a whole number m of
    them makes m t exact and S / units + m t / units = (S + m t) / units exact.
    """
    scaled = noise_std / NOISE_STEPS * units
    if log2_exact(units) < 0 or scaled != math.floor(scaled):
        return -1
    if scaled * _ENTRY_MAX + 256.0 * units > _INT32_MAX:
        return -1
    return np.int64(scaled)


@njit(cache=True)
def write_view(out, view, diff, backdrop_rows, rays, noise_std, view_key, noise_table):
    """Sum diff down the rows onto the backdrop into out[view], add noise, round; clear diff.

    Row r's noise is noise_table[o : o + width] (render.noise), o keyed by (view_key, r);
    view_key hashes the noise key and the observer (render.raycast).
    """
    units = rays * EDGE_UNITS * LEVEL_UNITS  # integrated value of a full pixel of one gray level
    step = noise_units(noise_std, units)
    if step >= 0:
        _write_exact(out, view, diff, backdrop_rows, units, log2_exact(units), step, view_key,
                     noise_table)  # fmt: skip
        return
    _write_float(out, view, diff, backdrop_rows, units, noise_std, view_key, noise_table)


@njit(cache=True)
def _write_exact(out, view, diff, backdrop_rows, units, shift, step, view_key, noise_table):
    """The integer path (module docstring); step = m, 0 without noise."""
    height = out.shape[1]
    width = out.shape[2]
    total = np.zeros(width, dtype=np.int32)
    # below 32, as LLVM is shown by the mask: a 32-bit shift, not one of zero-extended values
    shift_u32 = np.uint32(shift) & np.uint32(31)
    top = np.int32(256 * units - 1)
    step_i32 = np.int32(step)
    # one pass a row (sum, clear, write), in int32: a pixel's integral is in [0, 255 units] and
    # |m t| < 2**31 - 256 units (noise_units), so no sum leaves int32
    for row in range(height):
        biased = np.int32(backdrop_rows[row] + (units >> 1))
        diff_row = diff[row]
        out_row = out[view, row]
        if step > 0:
            start = row_offset(view_key, row)
            noise_row = noise_table[start : start + width]
            for col in range(width):
                running = np.int32(total[col] + diff_row[col])
                total[col] = running
                diff_row[col] = 0
                # each sum cut to int32 at once, so that LLVM keeps 8 lanes (numba widens to int64)
                noise = np.int32(step_i32 * np.int32(noise_row[col]))
                value = np.int32(np.int32(running + biased) + noise)
                clipped = np.uint32(min(max(value, np.int32(0)), top))
                out_row[col] = np.uint8(clipped >> shift_u32)
        else:
            for col in range(width):
                running = np.int32(total[col] + diff_row[col])
                total[col] = running
                diff_row[col] = 0
                rounded = np.uint32(np.int32(running + biased)) >> shift_u32
                out_row[col] = np.uint8(min(rounded, np.uint32(255)))
    _clear_tail(diff, height, width)


@njit(cache=True)
def _write_float(out, view, diff, backdrop_rows, units, noise_std, view_key, noise_table):
    """Any units and noise: the rounding in float64, as written."""
    height = out.shape[1]
    width = out.shape[2]
    scale = 1.0 / units
    total = np.zeros(width, dtype=np.int32)
    noise_step = noise_std / NOISE_STEPS
    for row in range(height):
        base = backdrop_rows[row]
        diff_row = diff[row]
        out_row = out[view, row]
        start = row_offset(view_key, row) if noise_std > 0.0 else 0
        for col in range(width):
            running = np.int32(total[col] + diff_row[col])
            total[col] = running
            diff_row[col] = 0
            value = np.int32(base + running) * scale
            if noise_std > 0.0:
                value += noise_step * noise_table[start + col]
            # np.floor and int32: vector conversions (math.floor gives an int64, scalar)
            out_row[col] = np.uint8(np.int32(np.floor(min(max(value, 0.0), 255.0) + 0.5)))
    _clear_tail(diff, height, width)


@njit(cache=True, inline="always")
def _clear_tail(diff, height, width):
    for col in range(width):
        diff[height, col] = 0
        diff[height + 1, col] = 0
