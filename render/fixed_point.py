"""Fixed point of the raycaster: span edges in 1/EDGE_UNITS of a row, grays in
1/LEVEL_UNITS of an output level, so that every pixel is an exact integer sum.

A surface at height h and nearness 1 / (forward depth) lands on the continuous
row ``centre_y - rise * nearness``, rise = focal_px * (h - mount height).
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "EDGE_SHIFT", "EDGE_UNITS", "LEVEL_UNITS", "Rows", "edge", "level", "log2_exact",
    "rise_per_near", "span_edge",
]  # fmt: skip

EDGE_UNITS = 256  # span edges to 1/256 of a pixel row
EDGE_SHIFT = 8  # log2(EDGE_UNITS): an edge's row is edge >> EDGE_SHIFT
LEVEL_UNITS = 64  # gray levels to 1/64 of an output level


class Rows(NamedTuple):
    """How a view's rows are placed."""

    centre_y: float  # the horizon's continuous row
    height: int
    coverage: bool  # edges to 1/EDGE_UNITS of a row, else at whole rows


@njit(cache=True, inline="always")
def rise_per_near(camera, height_m):
    """Rows above centre_y of a point ``height_m`` up, at unit nearness."""
    return camera.focal_px * (height_m - camera.mount_height_m)


@njit(cache=True, inline="always")
def span_edge(rows, rise, near):
    """Edge (edge units) of a surface point of ``rise`` (rise_per_near) at nearness near."""
    return edge(rows.centre_y - rise * near, rows.height, rows.coverage)


@njit(cache=True)
def level(gray):
    """A gray in [0, 1] in fixed-point level units."""
    return np.int64(math.floor(gray * (255.0 * LEVEL_UNITS) + 0.5))


@njit(cache=True)
def edge(y, height, coverage):
    """Continuous row y clipped to the image, in edge units; without coverage snapped to
    a whole row, so that each pixel shows the surface at its centre."""
    if coverage:
        units = y * EDGE_UNITS + 0.5  # rounded below by truncation, being >= 1
        end = height * EDGE_UNITS
        if units < 1.0:
            return 0
        if units >= end:
            return end
        return np.int64(units)
    y = min(max(y, 0.0), float(height))
    return np.int64(math.ceil(y - 0.5)) * EDGE_UNITS


@njit(cache=True)
def log2_exact(value):
    """log2 of a power of two, else -1."""
    shift = 0
    while (1 << shift) < value:
        shift += 1
    return shift if (1 << shift) == value else -1
