"""Wall textures: gray level of a wall cell.

A period is one dark and one light cell: cells are half a period wide along
the wall (counted from its first endpoint) and, for checkers, half a period
tall (counted up from the floor). Cell 0 at the wall's start is dark.
"""

import math

import numpy as np
from numba import njit

from render.hashing import hash3, unit_uniform

__all__ = ["TEXTURES", "STRIPES", "CHECKERS", "RANDOM", "wall_cell", "cell_is_light", "random_gray"]

STRIPES = 0  # vertical bands alternating dark / light
CHECKERS = 1  # squares alternating dark / light along and up the wall
RANDOM = 2  # vertical bands, each a seeded uniform gray between dark and light
TEXTURES = {"stripes": STRIPES, "checkers": CHECKERS, "random": RANDOM}


@njit(cache=True)
def wall_cell(u_cells):
    """Index of the cell holding a point ``u_cells`` cell widths along a wall."""
    return np.int64(math.floor(u_cells))


@njit(cache=True)
def cell_is_light(cell_along, cell_up):
    """Stripes (cell_up = 0) and checkers: cells alternate, dark first."""
    return (cell_along + cell_up) & 1 == 1


@njit(cache=True)
def random_gray(seed, wall_index, cell_along, dark, light):
    """Gray of band cell_along of wall wall_index, random texture: uniform in [dark, light)."""
    hashed = hash3(seed, np.uint64(wall_index), np.uint64(cell_along))
    return dark + (light - dark) * unit_uniform(hashed)
