"""Discs (robots) in the camera frame: which may be in view, which image columns each
may cover, and the nearest one on a ray.

Each in-view disc is one row of a frame array, its columns below: the centre
(forward, left), the squared tangent length from the camera
forward^2 + left^2 - radius^2 and its inverse, the gray in level units, and
the rise of its top (render.fixed_point).
"""

import math

import numpy as np
from numba import njit

from render.fixed_point import level, rise_per_near
from render.rays import TOUCH_M2, to_camera_frame

__all__ = [
    "DISC_FRAME_COLUMNS", "DISC_LEVEL", "DISC_TOP_RISE", "bucket_by_column",
    "disc_column_ranges", "discs_in_view", "nearest_disc",
]  # fmt: skip

_FORWARD = 0
_LEFT = 1
_TANGENT_SQ = 2
_INV_TANGENT_SQ = 3
DISC_LEVEL = 4
DISC_TOP_RISE = 5
DISC_FRAME_COLUMNS = 6


@njit(cache=True)
def discs_in_view(
    discs, first, stop, own_index, lens, tan_half_fov, camera, robot_height_m, frame
):
    """Fill frame (above) with the discs[first:stop] but ``own_index`` (a row of discs) that
    may be in view; returns their count."""
    # a disc is wholly beyond an edge |left| = forward tan(fov / 2) of the view wedge when
    # its centre is a radius past it: |left| - tan forward >= radius sqrt(1 + tan^2)
    reach_per_radius = math.sqrt(1.0 + tan_half_fov * tan_half_fov)
    has_height = discs.shape[1] == 5
    count = 0
    for disc in range(first, stop):
        if disc == own_index:
            continue
        forward, left = to_camera_frame(lens, discs[disc, 0], discs[disc, 1])
        radius = discs[disc, 2]
        tangent_sq = forward * forward + left * left - radius * radius
        # a disc holding (or touching) the camera would show only its inside: not drawn
        if tangent_sq <= TOUCH_M2 or forward <= -radius:
            continue
        reach = radius * reach_per_radius
        if left - tan_half_fov * forward >= reach or -left - tan_half_fov * forward >= reach:
            continue
        height = discs[disc, 4] if has_height else robot_height_m
        frame[count, _FORWARD] = forward
        frame[count, _LEFT] = left
        frame[count, _TANGENT_SQ] = tangent_sq
        frame[count, _INV_TANGENT_SQ] = 1.0 / tangent_sq
        frame[count, DISC_LEVEL] = level(discs[disc, 3])
        frame[count, DISC_TOP_RISE] = rise_per_near(camera, height)
        count += 1
    return count


@njit(cache=True, inline="always")
def nearest_disc(frame, candidates, first, stop, slope, beyond):
    """Nearness (1 / depth) and frame row of the nearest disc of candidates[first:stop] on
    ray (1, slope) nearer than nearness ``beyond``; (beyond, -1) if none; of equally near
    discs, the lowest row, whatever the candidates' order.

    |t (1, slope) - centre| = radius has roots t = (B -+ sqrt(B^2 - (1 + slope^2) tangent_sq))
    / (1 + slope^2), B = forward + left slope; the near one is tangent_sq / (B + sqrt(...)), so
    1 / t = (B + sqrt(...)) / tangent_sq <= 2 B / tangent_sq, in floating point too (the
    rounded root is at most B). The candidates come nearest first (nearest_first), so that
    this bound soon skips the discs behind the first one hit.
    """
    ray_length_sq = 1.0 + slope * slope
    best_near = beyond
    best = -1
    for slot in range(first, stop):
        disc = candidates[slot]
        row = np.uint64(disc)  # unsigned: no negative-index wraparound (3 % of a view)
        centre_along = frame[row, _FORWARD] + frame[row, _LEFT] * slope  # B above
        if centre_along <= 0.0:
            continue
        bound = 2.0 * centre_along * frame[row, _INV_TANGENT_SQ]
        if bound < best_near or (bound == best_near and (best < 0 or disc > best)):
            continue
        discriminant = centre_along * centre_along - ray_length_sq * frame[row, _TANGENT_SQ]
        if discriminant < 0.0:
            continue
        near = (centre_along + math.sqrt(discriminant)) * frame[row, _INV_TANGENT_SQ]
        if near > best_near or (near == best_near and best >= 0 and disc < best):
            best_near = near
            best = disc
    return best_near, best


@njit(cache=True)
def disc_column_ranges(frame, count, centre_x, focal_px, width, columns):
    """First and last image column each in-view disc may cover (a column of margin each side).

    Ray (1, s) touches the disc where (left - s forward)^2 = radius^2 (1 + s^2), so at
    s = (forward left -+ radius sqrt(tangent_sq)) / (forward^2 - radius^2); a disc
    reaching beside the camera (forward <= radius) may cover any column.
    """
    for disc in range(count):
        forward = frame[disc, _FORWARD]
        left = frame[disc, _LEFT]
        tangent_sq = frame[disc, _TANGENT_SQ]
        radius_sq = forward * forward + left * left - tangent_sq
        spread = forward * forward - radius_sq
        if forward <= 0.0 or spread <= 1e-3 * radius_sq:
            columns[disc, 0] = 0
            columns[disc, 1] = width - 1
            continue
        root = math.sqrt(radius_sq * tangent_sq)
        x_first = centre_x - focal_px * (forward * left + root) / spread
        x_last = centre_x - focal_px * (forward * left - root) / spread
        columns[disc, 0] = max(0, np.int64(math.floor(max(x_first, -1.0))) - 1)
        columns[disc, 1] = min(width - 1, np.int64(math.floor(min(x_last, width + 1.0))) + 1)


@njit(cache=True)
def nearest_first(frame, count, order):
    """order[:count]: the frame rows by tangent length, nearest first (insertion sort: a
    view holds a few dozen discs at most)."""
    for k in range(count):
        key = frame[k, _TANGENT_SQ]
        slot = k
        while slot > 0 and frame[order[slot - 1], _TANGENT_SQ] > key:
            order[slot] = order[slot - 1]
            slot -= 1
        order[slot] = k


@njit(cache=True)
def bucket_by_column(columns, count, order, start, items):
    """Counting sort of the discs into the columns they may cover, in ``order`` within a
    column: column c's discs are items[start[c] : start[c + 1]]."""
    width = start.shape[0] - 1
    start[:] = 0
    for disc in range(count):
        for col in range(columns[disc, 0], columns[disc, 1] + 1):
            start[col + 1] += 1
    for col in range(width):
        start[col + 1] += start[col]
    cursor = start[:-1].copy()
    for k in range(count):
        disc = order[k]
        for col in range(columns[disc, 0], columns[disc, 1] + 1):
            items[cursor[col]] = disc
            cursor[col] += 1
