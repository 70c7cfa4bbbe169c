"""A noisy view's rounding, on each of the kernel's paths, against the slow reference.

render.pixels rounds in int32 when the noise step is a whole number of fixed-point
units (the trials' 1 gray level among them) and in float64 otherwise; both must give
the reference's float64 bits, also where the noise drives pixels past 0 and 255.
"""

import numpy as np
import pytest

import render
from reference_render import reference_views
from render.fixed_point import EDGE_UNITS, LEVEL_UNITS
from render.pixels import noise_units

UNITS = EDGE_UNITS * LEVEL_UNITS  # of one ray


def scene(seed, n=2, m=5):
    rng = np.random.default_rng(seed)
    discs = np.column_stack([rng.uniform(0.05, 0.65, m), rng.uniform(0.05, 0.50, m),
                             rng.uniform(0.015, 0.04, m), rng.uniform(0, 1, m)])
    poses = np.column_stack([discs[:n, :2], rng.uniform(-np.pi, np.pi, n)])
    walls = np.array([[0, 0, 0.7, 0], [0.7, 0, 0.7, 0.55], [0.7, 0.55, 0, 0.55],
                      [0, 0.55, 0, 0], [0.2, 0.2, 0.45, 0.3]])
    return poses, discs, walls, np.arange(n)


@pytest.mark.parametrize(
    "noise_std, rays, exact",
    [
        (1.0, 4, True),  # the trials' camera
        (0.5, 1, True),
        (1.3, 4, False),  # not a whole number of units: float64
        (2.0, 3, False),  # rays not a power of two: float64
        (1e-9, 4, False),  # a fraction of a unit
    ],
)
def test_the_kernels_rounding_path(noise_std, rays, exact):
    assert (noise_units(noise_std, rays * UNITS) >= 0) == exact


def test_a_step_too_large_for_int32_takes_the_float_path():
    assert noise_units(2.0**14, 4 * UNITS) < 0
    assert noise_units(8.0, 4 * UNITS) == 8 * 4 * UNITS // 32


@pytest.mark.parametrize(
    "seed, noise_std, keywords",
    [
        (0, 1.0, {"wall_dark": 0.6, "wall_light": 0.8}),  # the trials' camera and walls
        (1, 1.3, {}),
        (2, 2.0, {"rays_per_column": 3}),
        (3, 0.5, {"antialias": False}),
        # past 0 and 255 on either path
        (4, 40.0, {"floor_gray": 0.0, "background_gray": 1.0, "wall_dark": 0.0,
                   "wall_light": 1.0}),
        (5, 37.7, {"floor_gray": 1.0, "background_gray": 0.0, "wall_dark": 1.0,
                   "wall_light": 0.0}),
    ],
)
def test_noisy_views_match_the_reference(seed, noise_std, keywords):
    cam = render.Camera(width=48, height=36, noise_std=noise_std)
    poses, discs, walls, own = scene(seed)
    shading = render.Shading(**keywords)
    fast = render.render_views(cam, poses, discs, walls, own, shading=shading, noise_key=seed)
    slow = reference_views(cam, poses, discs, walls, own, noise_key=seed, **keywords)
    assert np.array_equal(fast, slow)
    if noise_std >= 30:
        assert (fast == 0).any() and (fast == 255).any()


def test_the_trials_camera_matches_the_reference():
    cam = render.Camera(noise_std=1.0)
    poses, discs, walls, own = scene(6, n=1)
    look = {"wall_dark": 0.6, "wall_light": 0.8}
    fast = render.render_views(cam, poses, discs, walls, own, shading=render.Shading(**look),
                               noise_key=(7 << 32) | 99)
    slow = reference_views(cam, poses, discs, walls, own, noise_key=(7 << 32) | 99, **look)
    assert np.array_equal(fast, slow)
