"""A ray's vertical spans painted as steps into a view's row-difference array.

``diff[row, col]`` holds what walls and discs add to pixel (row, col) minus
what they add to pixel (row - 1, col), in level x edge units; one prefix sum
down each column (render.pixels) adds them up. Spans are painted over the
backdrop, the view with neither walls nor discs: background above the
horizon, floor below.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from render.fixed_point import EDGE_SHIFT, EDGE_UNITS

__all__ = ["Backdrop", "add_step", "backdrop_column", "paint", "paint_visible"]


class Backdrop(NamedTuple):
    """The view with neither walls nor discs."""

    horizon: int  # edge units: background above, floor below
    background_level: int  # level units
    floor_level: int


@njit(cache=True)
def backdrop_column(height, backdrop, rays):
    """Integrated value of each row of the backdrop, summed over a column's rays."""
    column = np.zeros(height, dtype=np.int32)
    for row in range(height):
        top = row * EDGE_UNITS
        split = min(max(backdrop.horizon, top), top + EDGE_UNITS)
        column[row] = rays * (
            backdrop.background_level * (split - top)
            + backdrop.floor_level * (top + EDGE_UNITS - split)
        )
    return column


@njit(cache=True, inline="always")
def paint_visible(diff, col, lo, hi, level, hidden, backdrop):
    """Paint rows [lo, hi) but the hidden rows [hide_lo, hide_hi) (a nearer disc's)."""
    hide_lo, hide_hi = hidden
    if hide_hi <= hide_lo:
        paint(diff, col, lo, hi, level, backdrop)
    else:
        paint(diff, col, lo, min(hi, hide_lo), level, backdrop)
        paint(diff, col, max(lo, hide_hi), hi, level, backdrop)


@njit(cache=True, inline="always")
def paint(diff, col, lo, hi, level, backdrop):
    """Cover rows [lo, hi) (edge units) of one ray with level, over the backdrop."""
    if hi <= lo:
        return
    above = level - backdrop.background_level
    below = level - backdrop.floor_level
    horizon = backdrop.horizon
    if hi <= horizon:
        add_step(diff, col, lo, above)
        add_step(diff, col, hi, -above)
    elif lo >= horizon:
        add_step(diff, col, lo, below)
        add_step(diff, col, hi, -below)
    else:
        add_step(diff, col, lo, above)
        add_step(diff, col, horizon, below - above)
        add_step(diff, col, hi, -below)


@njit(cache=True, inline="always")
def add_step(diff, col, at, jump):
    """A step of jump at edge unit at: rows below gain jump, the row holding it a part."""
    # at >= 0: an unsigned row spares numba's negative-index wraparound (7 % of a view)
    row = np.uint64(at) >> np.uint64(EDGE_SHIFT)
    part = at & (EDGE_UNITS - 1)  # of that row, above the edge
    diff[row, col] += jump * (EDGE_UNITS - part)
    if part:
        diff[row + np.uint64(1), col] += jump * part
