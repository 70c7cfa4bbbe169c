"""The top-down picture of the arena (render.topdown) and its pixel framing."""

import math

import numpy as np
import pytest

import render

ORIGIN = np.array([[0.0, 0.0, 0.0]])
NO_DISCS = np.zeros((0, 4))


def arena_walls(width=0.70, depth=0.55):
    return np.array(
        [[0, 0, width, 0], [width, 0, width, depth], [width, depth, 0, depth], [0, depth, 0, 0]],
        float,
    )


def test_topdown_draws_robots_in_their_colours():
    poses = np.array([[0.2, 0.2, 0.0], [0.5, 0.3, math.pi / 2]])
    discs = np.column_stack([poses[:, :2], [0.02, 0.02], [0.15, 0.15]])
    colors = np.array([[0, 0, 255], [0, 255, 0]])
    scale = 500.0
    image = render.topdown(
        arena_walls(), discs, poses, colors, scale_px_per_m=scale, own=np.arange(2)
    )
    margin = 0.02
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.shape[:2] == (
        math.ceil((0.55 + 2 * margin) * scale) + 1,
        math.ceil((0.70 + 2 * margin) * scale) + 1,
    )
    for (x, y, heading), color in zip(poses, colors):
        # beside the centre, off the heading line
        side = (x - 0.01 * math.sin(heading), y + 0.01 * math.cos(heading))
        col = round((side[0] + margin) * scale)
        row = round((0.55 + margin - side[1]) * scale)
        assert np.abs(image[row, col].astype(int) - color).max() <= 10


def test_topdown_rejects_bad_colours():
    with pytest.raises(ValueError, match=r"colors must have shape \(1, 3\)"):
        render.topdown(arena_walls(), NO_DISCS, ORIGIN, colors=np.zeros((2, 3)))


def test_topdown_pixels_land_on_what_topdown_drew():
    walls = arena_walls()
    discs = np.array([[0.30, 0.20, 0.02, 0.1], [0.55, 0.40, 0.02, 0.9]])
    poses = np.array([[0.1, 0.1, 0.0]])
    image = render.topdown(walls, discs, poses)
    (c0, r0), (c1, r1) = render.topdown_pixels(walls, discs, poses, discs[:, :2])
    assert image[r0, c0].max() < 60  # the dark disc
    assert image[r1, c1].min() > 200  # the light one
