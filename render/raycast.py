"""The 1-D extruded raycaster: every observer's view of one frame, of one or many
independent scenes, in one numba call.

Each image column casts ``rays`` rays through evenly spaced points of the
column's footprint on the image plane (tan-spaced in angle, as a pinhole
samples; render.rays). Per ray the nearest wall and the nearest disc are found
(render.walls, render.discs); each is a vertical span from the floor to its
top, projected by the pinhole model; a disc nearer than the wall is drawn over
it, so a robot lower than the wall shows the wall above it; background above
the horizon, floor below. The ray's column is a step function of the row; it
is integrated exactly over each pixel (fractional coverage at span edges) and
the rays of a column are averaged.

Fixed point keeps that exact (render.fixed_point): every pixel is an integer
sum. The backdrop, the view with neither walls nor discs, is computed once;
each ray paints its wall and disc spans over it as steps, two differences down
the column each (render.spans), and one prefix sum per view adds them up
(render.pixels): the same integers as summing every pixel directly
(tests/reference_render.py does that), bit for bit.
"""

import numpy as np
from numba import njit

from render.discs import (
    DISC_FRAME_COLUMNS,
    DISC_LEVEL,
    DISC_TOP_RISE,
    bucket_by_column,
    disc_column_ranges,
    discs_in_view,
    nearest_disc,
    nearest_first,
)
from render.fixed_point import Rows, edge, level, rise_per_near, span_edge
from render.hashing import _splitmix
from render.kernel_args import CameraNumbers, ShadingNumbers
from render.pixels import write_view
from render.rays import lens_pose, ray_slopes
from render.spans import Backdrop, backdrop_column, paint, paint_visible
from render.texture import CHECKERS, RANDOM, cell_is_light, random_gray
from render.walls import (
    WALL_FRAME_COLUMNS,
    nearest_wall,
    wall_cell_on_ray,
    walls_in_view,
)

__all__ = ["DEPENDENCIES", "DEPENDENCY_DIGEST", "render_kernel"]

#: The modules whose code or constants the disk cache of :func:`render_kernel` holds:
#: numba keys that cache on this file alone (numba issue 1833), so this file
#: carries their digest, and an edit to one of them changes it too
#: (tests/test_kernel_caches.py fails until DEPENDENCY_DIGEST is set anew).
DEPENDENCIES = ("discs", "fixed_point", "hashing", "kernel_args", "noise",
                "pixels", "rays", "spans", "texture", "walls")
DEPENDENCY_DIGEST = "208a4306d6917fc8"


@njit(cache=True, error_model="numpy")
def render_kernel(
    poses, discs, walls, own, view_starts, disc_starts, camera_numbers, shading_numbers,
    noise_keys, texture_seeds, noise_table, out,
):  # fmt: skip
    """Fill out (n, height, width) uint8 with each pose's view (inputs checked by render.views).

    Scene s: observers view_starts[s]:view_starts[s + 1], discs disc_starts[s]:disc_starts[s + 1]
    (own[view] indexes the latter), noise key noise_keys[s], texture seed texture_seeds[s] (both
    uint64); the walls are every scene's. camera_numbers, shading_numbers: the fields of a
    render.kernel_args.CameraNumbers and ShadingNumbers (its texture_seed unread) as plain
    tuples; noise_table: the camera's (render.noise).
    """
    camera = CameraNumbers(*camera_numbers)
    shading = ShadingNumbers(*shading_numbers)
    n_views, height, width = out.shape
    rays = shading.rays
    centre_x = 0.5 * width
    rows = Rows(0.5 * height, height, shading.coverage)
    slopes = ray_slopes(width, rays, centre_x, camera.focal_px)
    tan_half_fov = centre_x / camera.focal_px
    most_discs = 0
    for scene in range(view_starts.shape[0] - 1):
        most_discs = max(most_discs, disc_starts[scene + 1] - disc_starts[scene])
    disc_frame = np.empty((most_discs, DISC_FRAME_COLUMNS))
    disc_columns = np.empty((most_discs, 2), dtype=np.int64)
    # in-view discs that may cover column c: column_discs[column_start[c] : column_start[c + 1]]
    column_start = np.zeros(width + 1, dtype=np.int64)
    column_discs = np.empty(most_discs * width, dtype=np.int64)
    disc_order = np.empty(most_discs, dtype=np.int64)
    wall_frame = np.empty((walls.shape[0], WALL_FRAME_COLUMNS))
    wall_index = np.empty(walls.shape[0], dtype=np.int64)
    # diff[r, c]: what walls and discs add to pixel (r, c) minus what they add to pixel (r - 1, c)
    diff = np.zeros((height + 2, width), dtype=np.int32)
    backdrop = Backdrop(
        edge(rows.centre_y, height, rows.coverage), level(shading.background_gray),
        level(shading.floor_gray),
    )  # fmt: skip
    backdrop_rows = backdrop_column(height, backdrop, rays)
    wall_levels = (level(shading.wall_dark), level(shading.wall_light))
    floor_rise = rise_per_near(camera, 0.0)
    wall_top_rise = rise_per_near(camera, shading.wall_height_m)
    scene = -1
    scene_stop = 0
    for view in range(n_views):
        while view >= scene_stop:  # skips scenes without observers
            scene += 1
            scene_stop = view_starts[scene + 1]
        first_disc = disc_starts[scene]
        own_disc = own[view] + first_disc if own[view] >= 0 else -1
        lens = lens_pose(poses, view, camera.forward_offset_m)
        disc_count = discs_in_view(
            discs, first_disc, disc_starts[scene + 1], own_disc, lens, tan_half_fov, camera,
            shading.robot_height_m, disc_frame,
        )  # fmt: skip
        disc_column_ranges(disc_frame, disc_count, centre_x, camera.focal_px, width, disc_columns)
        nearest_first(disc_frame, disc_count, disc_order)
        bucket_by_column(disc_columns, disc_count, disc_order, column_start, column_discs)
        wall_count = walls_in_view(
            walls, lens, tan_half_fov, 1.0 / shading.cell_m, wall_frame, wall_index
        )
        texture_seed = texture_seeds[scene]
        # the per-ray work stays in this body (helpers inlined): numba reference-counts arrays
        # handed to non-trivial helpers, which costs more than the work itself at this rate
        for col in range(width):
            for ray in range(rays):
                slope = slopes[col * rays + ray]
                wall_near, wall_hit = nearest_wall(wall_frame, wall_count, slope)
                # only a disc nearer than the wall is drawn
                disc_near, disc_hit = nearest_disc(
                    disc_frame, column_discs, column_start[col], column_start[col + 1], slope,
                    wall_near,
                )  # fmt: skip
                # its rows: drawn now, and kept off the wall behind it
                hidden = (0, 0)
                if disc_hit >= 0:
                    hidden = (
                        span_edge(rows, disc_frame[disc_hit, DISC_TOP_RISE], disc_near),
                        span_edge(rows, floor_rise, disc_near),
                    )
                    disc_level = np.int64(disc_frame[disc_hit, DISC_LEVEL])
                    paint(diff, col, hidden[0], hidden[1], disc_level, backdrop)
                if wall_hit < 0:
                    continue
                span = (
                    span_edge(rows, wall_top_rise, wall_near),
                    span_edge(rows, floor_rise, wall_near),
                )
                cell_along = wall_cell_on_ray(wall_frame, wall_hit, slope)
                _paint_wall(
                    diff, col, span, hidden, wall_near, wall_index[wall_hit], cell_along, camera,
                    shading, texture_seed, wall_levels, rows, backdrop,
                )  # fmt: skip
        # an observer's noise is keyed by its index within its scene, as if rendered alone
        view_key = _splitmix(
            _splitmix(noise_keys[scene]) ^ np.uint64(view - view_starts[scene])
        )
        write_view(out, view, diff, backdrop_rows, rays, camera.noise_std, view_key, noise_table)


@njit(cache=True, inline="always")
def _paint_wall(
    diff, col, span, hidden, near, wall, cell_along, camera, shading, texture_seed, wall_levels,
    rows, backdrop,
):
    """Paint one ray's wall span (top, bottom) in its texture, but for the hidden rows
    (hide_lo, hide_hi).

    wall: its row in walls; cell_along: the texture cell the ray meets (render.walls);
    wall_levels: (dark, light) in level units.
    """
    top, bottom = span
    dark_level, light_level = wall_levels
    kind = shading.texture_code
    if kind != CHECKERS:
        if kind == RANDOM:
            gray = random_gray(
                texture_seed, wall, cell_along, shading.wall_dark, shading.wall_light
            )
            wall_level = level(gray)
        else:
            wall_level = light_level if cell_is_light(cell_along, 0) else dark_level
        paint_visible(diff, col, top, bottom, wall_level, hidden, backdrop)
        return
    # checker cell k up the wall spans heights [k, k + 1) * cell_m, from the floor up
    checker_rows = shading.checker_rows
    for cell_up in range(checker_rows):
        cell_top = top
        if cell_up < checker_rows - 1:
            cell_top_rise = rise_per_near(camera, (cell_up + 1) * shading.cell_m)
            cell_top = max(top, span_edge(rows, cell_top_rise, near))
        wall_level = light_level if cell_is_light(cell_along, cell_up) else dark_level
        paint_visible(diff, col, cell_top, bottom, wall_level, hidden, backdrop)
        bottom = cell_top
