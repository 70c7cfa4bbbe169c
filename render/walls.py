"""Walls in the camera frame: which may be in view, and the nearest one on a ray.

Each in-view wall is one row of a frame array, its columns below: the first
endpoint (forward, left) p0, the wall's run e = p1 - p0, 1 / (p0 x e), and its
length in texture cells.
"""

import math

from numba import njit

from render.rays import TOUCH_M2, to_camera_frame
from render.texture import wall_cell

__all__ = ["WALL_FRAME_COLUMNS", "nearest_wall", "wall_cell_on_ray", "walls_in_view"]

_FORWARD0 = 0
_LEFT0 = 1
_RUN_FORWARD = 2
_RUN_LEFT = 3
_INV_CROSS = 4
_CELLS = 5
WALL_FRAME_COLUMNS = 6


@njit(cache=True)
def walls_in_view(walls, lens, tan_half_fov, cells_per_m, frame, index):
    """Fill frame (above) and index (row in walls) with the walls that may be in view;
    returns their count."""
    count = 0
    for wall in range(walls.shape[0]):
        forward0, left0 = to_camera_frame(lens, walls[wall, 0], walls[wall, 1])
        forward1, left1 = to_camera_frame(lens, walls[wall, 2], walls[wall, 3])
        if forward0 <= 0.0 and forward1 <= 0.0:
            continue
        if (left0 > tan_half_fov * forward0 and left1 > tan_half_fov * forward1) or (
            -left0 > tan_half_fov * forward0 and -left1 > tan_half_fov * forward1
        ):
            continue
        run_forward = forward1 - forward0
        run_left = left1 - left0
        # the wall's length times the camera's distance from the wall's line
        cross = forward0 * run_left - left0 * run_forward
        if abs(cross) <= TOUCH_M2:
            continue  # seen edge-on from on its line
        frame[count, _FORWARD0] = forward0
        frame[count, _LEFT0] = left0
        frame[count, _RUN_FORWARD] = run_forward
        frame[count, _RUN_LEFT] = run_left
        frame[count, _INV_CROSS] = 1.0 / cross
        length_m = math.hypot(walls[wall, 2] - walls[wall, 0], walls[wall, 3] - walls[wall, 1])
        frame[count, _CELLS] = length_m * cells_per_m
        index[count] = wall
        count += 1
    return count


@njit(cache=True, inline="always")
def nearest_wall(frame, count, slope):
    """Nearness (1 / depth, 0 for none) and frame row of the nearest wall on ray (1, slope).

    The ray meets the wall's line where t (1, slope) = p0 + u e:
    1 / t = (e_left - slope e_forward) / cross, u = (p0_forward slope - p0_left) /
    (e_left - slope e_forward); a hit needs t > 0 and 0 <= u <= 1.
    """
    best_near = 0.0
    best = -1
    for wall in range(count):
        denom = frame[wall, _RUN_LEFT] - slope * frame[wall, _RUN_FORWARD]
        near = denom * frame[wall, _INV_CROSS]
        if near <= best_near:
            continue
        u_times_denom = frame[wall, _FORWARD0] * slope - frame[wall, _LEFT0]
        if (denom > 0.0 and 0.0 <= u_times_denom <= denom) or (
            denom < 0.0 and denom <= u_times_denom <= 0.0
        ):
            best_near = near
            best = wall
    return best_near, best


@njit(cache=True, inline="always")
def wall_cell_on_ray(frame, hit, slope):
    """The texture cell along wall ``hit`` (frame row) that ray (1, slope) meets, counted
    from the wall's first endpoint."""
    fraction_along = (frame[hit, _FORWARD0] * slope - frame[hit, _LEFT0]) / (
        frame[hit, _RUN_LEFT] - slope * frame[hit, _RUN_FORWARD]
    )  # u of nearest_wall
    return wall_cell(fraction_along * frame[hit, _CELLS])
