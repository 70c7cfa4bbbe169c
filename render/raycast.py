"""The 1-D extruded raycaster: every observer's view of one frame in one numba call.

Each image column casts ``rays`` rays through evenly spaced points of the
column's footprint on the image plane (tan-spaced in angle, as a pinhole
samples). A ray is ``t * (1, s)`` in the camera frame (forward, left), so its
parameter ``t`` *is* the forward depth and straight walls stay straight. Per
ray the nearest wall and the nearest disc are found; each is a vertical span
from the floor to its top, projected by the pinhole model; a disc nearer than
the wall is drawn over it, so a robot lower than the wall shows the wall above
it; background above the horizon, floor below. The ray's column is a step
function of the row; it is integrated exactly over each pixel (fractional
coverage at span edges) and the rays of a column are averaged.

Fixed point keeps that exact: span edges are placed to 1/EDGE_UNITS of a row
and gray levels held to 1/LEVEL_UNITS of an output level, so every pixel is an
integer sum. The view with neither walls nor discs is computed once; each ray
paints its wall and disc spans over it as steps, two differences down the
column each, and one prefix sum per view adds them up: the same integers as
summing every pixel directly (tests/reference_render.py does that), bit for bit.
"""

import math

import numpy as np
from numba import njit

from render.hashing import _splitmix
from render.noise import NOISE_STEPS, row_offset
from render.texture import CHECKERS, RANDOM, cell_is_light, random_gray, wall_cell

__all__ = ["EDGE_UNITS", "LEVEL_UNITS", "render_kernel"]

EDGE_UNITS = 256  # span edges to 1/256 of a pixel row
_EDGE_SHIFT = 8  # log2(EDGE_UNITS)
LEVEL_UNITS = 64  # gray levels to 1/64 of an output level
_TOUCH = 1e-18  # m^2: a camera this close to a surface does not see it


@njit(cache=True, error_model="numpy")
def render_kernel(
    poses, discs, walls, own, focal, cam_h, cam_fwd,
    kind, half_period, tex_seed, dark, light, wall_h, floor_gray, bg_gray, disc_h_default,
    rays, coverage, checker_rows, noise_std, noise_key, noise_table, out,
):  # fmt: skip
    """Fill out (n, height, width) uint8 with each pose's view (inputs checked by render_views)."""
    n, height, width = out.shape
    cx = 0.5 * width
    cy = 0.5 * height
    slopes = _ray_slopes(width, rays, cx, focal)
    tan_half = cx / focal
    disc_frame = np.empty((discs.shape[0], 6))
    disc_columns = np.empty((discs.shape[0], 2), dtype=np.int64)
    # in-view discs that may cover column c: column_discs[column_start[c] : column_start[c + 1]]
    column_start = np.zeros(width + 1, dtype=np.int64)
    column_discs = np.empty(discs.shape[0] * width, dtype=np.int64)
    wall_frame = np.empty((walls.shape[0], 6))
    wall_index = np.empty(walls.shape[0], dtype=np.int64)
    # diff[r, c]: what walls and discs add to pixel (r, c) minus what they add to pixel (r - 1, c)
    diff = np.zeros((height + 2, width), dtype=np.int32)
    horizon = _edge(cy, height, coverage)
    floor_level = _level(floor_gray)
    bg_level = _level(bg_gray)
    dark_level = _level(dark)
    light_level = _level(light)
    empty = _empty_column(height, horizon, bg_level, floor_level, rays)
    # rows are cy - focal * (h - cam_h) * nearness, nearness = 1 / forward depth
    below_k = focal * cam_h
    wall_top_k = focal * (wall_h - cam_h)
    for i in range(n):
        cos_h = math.cos(poses[i, 2])
        sin_h = math.sin(poses[i, 2])
        cam_x = poses[i, 0] + cam_fwd * cos_h
        cam_y = poses[i, 1] + cam_fwd * sin_h
        nd = _discs_in_view(
            discs, own[i], cam_x, cam_y, cos_h, sin_h, tan_half, focal, cam_h, disc_h_default,
            disc_frame,
        )  # fmt: skip
        _disc_column_ranges(disc_frame, nd, cx, focal, width, disc_columns)
        _bucket_by_column(disc_columns, nd, column_start, column_discs)
        nw = _walls_in_view(
            walls, cam_x, cam_y, cos_h, sin_h, tan_half, 1.0 / half_period, wall_frame, wall_index
        )
        # the per-ray work stays in this body: numba reference-counts arrays handed to
        # non-trivial helpers, which costs more than the work itself at this rate
        for col in range(width):
            for q in range(rays):
                s = slopes[col * rays + q]
                near_w, w_hit = _nearest_wall(wall_frame, nw, s)
                # only a disc nearer than the wall is drawn
                near_d, d_hit = _nearest_disc(
                    disc_frame, column_discs, column_start[col], column_start[col + 1], s, near_w
                )
                # its rows: drawn now, and kept off the wall behind it
                hide_lo = hide_hi = 0
                if d_hit >= 0:
                    hide_lo = _edge(cy - disc_frame[d_hit, 5] * near_d, height, coverage)
                    hide_hi = _edge(cy + below_k * near_d, height, coverage)
                    level = np.int64(disc_frame[d_hit, 4])
                    _paint(diff, col, hide_lo, hide_hi, level, horizon, bg_level, floor_level)
                if w_hit < 0:
                    continue
                # the distance along the wall from its first endpoint picks the texture cell
                u = (wall_frame[w_hit, 0] * s - wall_frame[w_hit, 1]) / (
                    wall_frame[w_hit, 3] - s * wall_frame[w_hit, 2]
                )
                cell_u = wall_cell(u * wall_frame[w_hit, 5])
                wall = wall_index[w_hit]
                top = _edge(cy - wall_top_k * near_w, height, coverage)
                bottom = _edge(cy + below_k * near_w, height, coverage)
                if kind != CHECKERS:
                    if kind == RANDOM:
                        level = _level(random_gray(tex_seed, wall, cell_u, dark, light))
                    else:
                        level = light_level if cell_is_light(cell_u, 0) else dark_level
                    _paint_visible(
                        diff, col, top, bottom, level, hide_lo, hide_hi, horizon, bg_level,
                        floor_level,
                    )  # fmt: skip
                    continue
                # checker cell j spans heights [j, j + 1) * half_period, from the floor up
                for j in range(checker_rows):
                    cell_top = top
                    if j < checker_rows - 1:
                        edge_k = focal * ((j + 1) * half_period - cam_h)
                        cell_top = max(top, _edge(cy - edge_k * near_w, height, coverage))
                    level = light_level if cell_is_light(cell_u, j) else dark_level
                    _paint_visible(
                        diff, col, cell_top, bottom, level, hide_lo, hide_hi, horizon, bg_level,
                        floor_level,
                    )  # fmt: skip
                    bottom = cell_top
        _write_view(out, i, diff, empty, rays, noise_std, noise_key, noise_table)


@njit(cache=True)
def _empty_column(height, horizon, bg_level, floor_level, rays):
    """Integrated value of each row of a view with neither walls nor discs (a column's rays)."""
    column = np.zeros(height, dtype=np.int32)
    for r in range(height):
        top = r * EDGE_UNITS
        split = min(max(horizon, top), top + EDGE_UNITS)
        column[r] = rays * (bg_level * (split - top) + floor_level * (top + EDGE_UNITS - split))
    return column


@njit(cache=True, inline="always")
def _paint_visible(diff, col, lo, hi, level, hide_lo, hide_hi, horizon, bg_level, floor_level):
    """Paint rows [lo, hi) but the hidden rows [hide_lo, hide_hi)."""
    if hide_hi <= hide_lo:
        _paint(diff, col, lo, hi, level, horizon, bg_level, floor_level)
    else:
        _paint(diff, col, lo, min(hi, hide_lo), level, horizon, bg_level, floor_level)
        _paint(diff, col, max(lo, hide_hi), hi, level, horizon, bg_level, floor_level)


@njit(cache=True, inline="always")
def _paint(diff, col, lo, hi, level, horizon, bg_level, floor_level):
    """Cover rows [lo, hi) (edge units) of one ray with level, over the empty view."""
    if hi <= lo:
        return
    above = level - bg_level
    below = level - floor_level
    if hi <= horizon:
        _add_step(diff, col, lo, above)
        _add_step(diff, col, hi, -above)
    elif lo >= horizon:
        _add_step(diff, col, lo, below)
        _add_step(diff, col, hi, -below)
    else:
        _add_step(diff, col, lo, above)
        _add_step(diff, col, horizon, below - above)
        _add_step(diff, col, hi, -below)


@njit(cache=True, inline="always")
def _add_step(diff, col, at, jump):
    """A step of jump at edge unit at: rows below gain jump, the row holding it a part."""
    row = at >> _EDGE_SHIFT  # at >= 0
    part = at & (EDGE_UNITS - 1)  # of that row, above the edge
    diff[row, col] += jump * (EDGE_UNITS - part)
    if part:
        diff[row + 1, col] += jump * part


@njit(cache=True)
def _write_view(out, i, diff, empty, rays, noise_std, noise_key, noise_table):
    """Sum diff down the rows onto the empty view into out[i], add noise, round; clear diff.

    Row r's noise is noise_table[o : o + width] (render.noise), o keyed by (noise_key, i, r).
    """
    height = out.shape[1]
    width = out.shape[2]
    units = rays * EDGE_UNITS * LEVEL_UNITS  # integrated value of a full pixel of one gray level
    shift = _log2_exact(units)
    scale = 1.0 / units
    total = np.zeros(width, dtype=np.int32)
    view_key = _splitmix(_splitmix(noise_key) ^ np.uint64(i))
    noise_step = noise_std / NOISE_STEPS
    for r in range(height):
        for c in range(width):
            total[c] += diff[r, c]
            diff[r, c] = 0
        base = empty[r]
        if noise_std > 0.0:
            start = row_offset(view_key, r)
            for c in range(width):
                x = (base + total[c]) * scale + noise_step * noise_table[start + c]
                out[i, r, c] = np.uint8(math.floor(min(max(x, 0.0), 255.0) + 0.5))
        elif shift >= 0:
            # equal to the float rounding below when units is a power of two, and vectorises
            half = np.int32(units >> 1)
            for c in range(width):
                out[i, r, c] = np.uint8(min((base + total[c] + half) >> shift, 255))
        else:
            for c in range(width):
                out[i, r, c] = np.uint8(
                    math.floor(min(max((base + total[c]) * scale, 0.0), 255.0) + 0.5)
                )
    for c in range(width):
        diff[height, c] = 0
        diff[height + 1, c] = 0


@njit(cache=True)
def _log2_exact(value):
    """log2 of a power of two, else -1."""
    shift = 0
    while (1 << shift) < value:
        shift += 1
    return shift if (1 << shift) == value else -1


@njit(cache=True)
def _level(gray):
    """A gray in [0, 1] in fixed-point level units."""
    return np.int64(math.floor(gray * (255.0 * LEVEL_UNITS) + 0.5))


@njit(cache=True)
def _ray_slopes(width, rays, cx, focal):
    """Left/forward slope of each ray, column-major; ray q of column c at x = c + (q+.5) / rays."""
    slopes = np.empty(width * rays)
    for col in range(width):
        for q in range(rays):
            x = col + (q + 0.5) / rays
            slopes[col * rays + q] = (cx - x) / focal
    return slopes


@njit(cache=True)
def _discs_in_view(
    discs, own_index, cam_x, cam_y, cos_h, sin_h, tan_half, focal, cam_h, disc_h_default, frame
):
    """Camera-frame (a fwd, b left, c0 = a^2 + b^2 - r^2, 1 / c0, level, focal (height - cam_h))
    of the discs that may be in view."""
    norm = math.sqrt(1.0 + tan_half * tan_half)
    has_height = discs.shape[1] == 5
    count = 0
    for j in range(discs.shape[0]):
        if j == own_index:
            continue
        dx = discs[j, 0] - cam_x
        dy = discs[j, 1] - cam_y
        a = cos_h * dx + sin_h * dy
        b = cos_h * dy - sin_h * dx
        r = discs[j, 2]
        c0 = a * a + b * b - r * r
        # a disc holding (or touching) the camera would show only its inside: not drawn
        if c0 <= _TOUCH or a <= -r:
            continue
        # wholly beyond either edge of the view wedge |b| <= a tan(fov / 2)
        if b - tan_half * a >= r * norm or -b - tan_half * a >= r * norm:
            continue
        frame[count, 0] = a
        frame[count, 1] = b
        frame[count, 2] = c0
        frame[count, 3] = 1.0 / c0
        frame[count, 4] = _level(discs[j, 3])
        frame[count, 5] = focal * ((discs[j, 4] if has_height else disc_h_default) - cam_h)
        count += 1
    return count


@njit(cache=True)
def _walls_in_view(walls, cam_x, cam_y, cos_h, sin_h, tan_half, cells_per_m, frame, index):
    """Camera-frame (a0, b0, ea, eb, 1 / (a0 eb - b0 ea), cells along) of walls maybe in view."""
    count = 0
    for j in range(walls.shape[0]):
        dx0 = walls[j, 0] - cam_x
        dy0 = walls[j, 1] - cam_y
        dx1 = walls[j, 2] - cam_x
        dy1 = walls[j, 3] - cam_y
        a0 = cos_h * dx0 + sin_h * dy0
        b0 = cos_h * dy0 - sin_h * dx0
        a1 = cos_h * dx1 + sin_h * dy1
        b1 = cos_h * dy1 - sin_h * dx1
        if a0 <= 0.0 and a1 <= 0.0:
            continue
        if (b0 > tan_half * a0 and b1 > tan_half * a1) or (
            -b0 > tan_half * a0 and -b1 > tan_half * a1
        ):
            continue
        ea = a1 - a0
        eb = b1 - b0
        cross = a0 * eb - b0 * ea  # wall length times the camera's distance from the wall's line
        if abs(cross) <= _TOUCH:
            continue  # seen edge-on from on its line
        frame[count, 0] = a0
        frame[count, 1] = b0
        frame[count, 2] = ea
        frame[count, 3] = eb
        frame[count, 4] = 1.0 / cross
        frame[count, 5] = (
            math.hypot(walls[j, 2] - walls[j, 0], walls[j, 3] - walls[j, 1]) * cells_per_m
        )
        index[count] = j
        count += 1
    return count


@njit(cache=True, inline="always")
def _nearest_wall(frame, count, s):
    """Nearness (1 / depth, 0 for none) and frame row of the nearest wall on ray (1, s).

    The ray meets the wall's line where t (1, s) = p0 + u e: 1 / t = (eb - s ea) / cross,
    u = (a0 s - b0) / (eb - s ea); a hit needs t > 0 and 0 <= u <= 1.
    """
    best_near = 0.0
    best = -1
    for w in range(count):
        denom = frame[w, 3] - s * frame[w, 2]
        near = denom * frame[w, 4]
        if near <= best_near:
            continue
        num = frame[w, 0] * s - frame[w, 1]
        if (denom > 0.0 and 0.0 <= num <= denom) or (denom < 0.0 and denom <= num <= 0.0):
            best_near = near
            best = w
    return best_near, best


@njit(cache=True, inline="always")
def _nearest_disc(frame, candidates, first, stop, s, beyond):
    """Nearness (1 / depth) and frame row of the nearest candidate disc on ray (1, s) nearer than
    nearness ``beyond``; (beyond, -1) if none.

    |t (1, s) - (a, b)| = r has roots t = (B -+ sqrt(B^2 - (1 + s^2) c0)) / (1 + s^2), B = a + b s;
    the near one is c0 / (B + sqrt(...)), so 1 / t = (B + sqrt(...)) / c0 <= 2 B / c0.
    """
    qq = 1.0 + s * s
    best_near = beyond
    best = -1
    for k in range(first, stop):
        d = candidates[k]
        half_b = frame[d, 0] + frame[d, 1] * s
        if half_b <= 0.0 or 2.0 * half_b * frame[d, 3] <= best_near:
            continue
        disc = half_b * half_b - qq * frame[d, 2]
        if disc < 0.0:
            continue
        near = (half_b + math.sqrt(disc)) * frame[d, 3]
        if near > best_near:
            best_near = near
            best = d
    return best_near, best


@njit(cache=True)
def _disc_column_ranges(frame, count, cx, focal, width, columns):
    """First and last image column each in-view disc may cover (a column of margin each side).

    Ray (1, s) touches the disc where (b - s a)^2 = r^2 (1 + s^2), so at
    s = (a b -+ r sqrt(c0)) / (a^2 - r^2); a disc reaching beside the camera
    (a <= r) may cover any column.
    """
    for d in range(count):
        a = frame[d, 0]
        b = frame[d, 1]
        c0 = frame[d, 2]
        r2 = a * a + b * b - c0
        spread = a * a - r2
        if a <= 0.0 or spread <= 1e-3 * r2:
            columns[d, 0] = 0
            columns[d, 1] = width - 1
            continue
        root = math.sqrt(r2 * c0)
        x_first = cx - focal * (a * b + root) / spread
        x_last = cx - focal * (a * b - root) / spread
        columns[d, 0] = max(0, np.int64(math.floor(max(x_first, -1.0))) - 1)
        columns[d, 1] = min(width - 1, np.int64(math.floor(min(x_last, width + 1.0))) + 1)


@njit(cache=True)
def _bucket_by_column(columns, count, start, items):
    """Counting sort of the discs into the columns they may cover, in disc order within a column."""
    width = start.shape[0] - 1
    start[:] = 0
    for d in range(count):
        for c in range(columns[d, 0], columns[d, 1] + 1):
            start[c + 1] += 1
    for c in range(width):
        start[c + 1] += start[c]
    cursor = start[:-1].copy()
    for d in range(count):
        for c in range(columns[d, 0], columns[d, 1] + 1):
            items[cursor[c]] = d
            cursor[c] += 1


@njit(cache=True)
def _edge(y, height, coverage):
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
