"""The renderer's inputs: the camera model, what the kernel is given, bad input."""

import math

import numpy as np
import pytest

import render
from test_render import BACKGROUND, CAM, FLOOR, NO_DISCS, NO_WALLS, ORIGIN, random_scene, view


# --- camera -------------------------------------------------------------------------------


def test_camera_defaults_follow_the_colias():
    assert (CAM.width, CAM.height, CAM.fov_deg, CAM.noise_std) == (99, 72, 70.0, 0.0)
    assert CAM.focal_px == pytest.approx(49.5 / math.tan(math.radians(35)))
    assert CAM.vfov_deg == pytest.approx(math.degrees(2 * math.atan(36 / CAM.focal_px)))
    angles = CAM.column_angles_rad
    assert angles[0] > 0 > angles[-1] and angles[49] == 0.0
    assert angles[0] == pytest.approx(math.atan(49 / CAM.focal_px))


def test_views_have_the_camera_shape():
    cam = render.Camera(width=40, height=30, fov_deg=60.0)
    views = render.render_views(cam, np.zeros((3, 3)), NO_DISCS, NO_WALLS)
    assert views.shape == (3, 30, 40) and views.dtype == np.uint8
    assert render.render_views(CAM, np.zeros((0, 3)), NO_DISCS, NO_WALLS).shape == (0, 72, 99)


def test_empty_world_is_background_over_floor():
    image = view()
    assert (image[:36] == BACKGROUND).all() and (image[36:] == FLOOR).all()


# --- what the kernel is given ------------------------------------------------------------


def test_no_shading_is_the_default_shading():
    poses, discs, walls, own = random_scene(10, n=2)
    by_default = render.render_views(CAM, poses, discs, walls, own)
    by_object = render.render_views(CAM, poses, discs, walls, own, shading=render.Shading())
    assert np.array_equal(by_default, by_object)
    shading = render.Shading(texture="checkers", wall_height_m=0.08, rays_per_column=2)
    other = render.render_views(CAM, poses, discs, walls, own, shading=shading)
    assert not np.array_equal(other, by_default)


def test_render_keywords_are_the_shading_and_the_noise_key():
    import inspect
    from dataclasses import fields

    signature = inspect.signature(render.render_views).parameters
    keywords = {name: p.default for name, p in signature.items() if p.kind == p.KEYWORD_ONLY}
    assert keywords == {"shading": None, "noise_key": 0}
    assert not {field.name for field in fields(render.Shading)} & set(signature)


def test_equal_settings_give_the_same_kernel_numbers():
    # the kernel is compiled for the numbers' types: an int or NumPy value must not add a type
    numbers = render.Shading(wall_dark=0, texture_seed=np.int64(3)).kernel_numbers
    assert numbers == render.Shading(wall_dark=0.0, texture_seed=3).kernel_numbers
    assert [type(v) for v in numbers] == [type(v) for v in render.Shading().kernel_numbers]
    camera = render.Camera(mount_height_m=1, noise_std=np.float32(2.0)).kernel_numbers
    assert [type(v) for v in camera] == [float] * 4


# --- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "poses, discs, walls, own, message",
    [
        (
            np.zeros((2, 2)),
            NO_DISCS,
            NO_WALLS,
            None,
            r"poses must have shape \(n, 3\), got \(2, 2\)",
        ),
        (np.zeros(3), NO_DISCS, NO_WALLS, None, r"poses must have shape \(n, 3\), got \(3,\)"),
        (
            np.zeros((1, 3)),
            np.zeros((2, 3)),
            NO_WALLS,
            None,
            r"discs must have shape \(m, 4\) or \(m, 5\), got \(2, 3\)",
        ),
        (
            np.zeros((1, 3)),
            NO_DISCS,
            np.zeros((1, 5)),
            None,
            r"walls must have shape \(k, 4\), got \(1, 5\)",
        ),
        (np.array([[0.0, np.nan, 0.0]]), NO_DISCS, NO_WALLS, None, r"poses\[0, 1\] is not finite"),
        (
            np.zeros((1, 3)),
            [[1.0, 1.0, 0.02, np.inf]],
            NO_WALLS,
            None,
            r"discs\[0, 3\] is not finite",
        ),
        (
            np.zeros((1, 3)),
            [[1.0, 1.0, -0.02, 0.5]],
            NO_WALLS,
            None,
            r"discs\[0, 2\] \(radius\) must be > 0",
        ),
        (
            np.zeros((1, 3)),
            [[1.0, 1.0, 0.02, 1.5]],
            NO_WALLS,
            None,
            r"discs\[0, 3\] \(gray level\) must be in \[0, 1\]",
        ),
        (
            np.zeros((1, 3)),
            [[1.0, 1.0, 0.02, 0.5, 0.0]],
            NO_WALLS,
            None,
            r"discs\[0, 4\] \(height\) must be > 0",
        ),
        (
            np.zeros((1, 3)),
            NO_DISCS,
            [[0.0, 0.0, np.nan, 1.0]],
            None,
            r"walls\[0, 2\] is not finite",
        ),
        (np.zeros((1, 3)), NO_DISCS, [[1.0, 1.0, 1.0, 1.0]], None, r"walls\[0\] has zero length"),
        (np.zeros((2, 3)), NO_DISCS, NO_WALLS, np.array([0]), r"own must have shape \(2,\)"),
        (
            np.zeros((1, 3)),
            [[1.0, 1.0, 0.02, 0.5]],
            NO_WALLS,
            np.array([1]),
            r"own\[0\] = 1 is not -1 or a disc index",
        ),
        (np.zeros((1, 3)), NO_DISCS, NO_WALLS, np.array([0.5]), r"own must hold integers"),
        ("abc", NO_DISCS, NO_WALLS, None, r"poses must be a float array"),
    ],
)
def test_bad_scene_raises_a_value_error_naming_it(poses, discs, walls, own, message):
    with pytest.raises(ValueError, match=message):
        render.render_views(CAM, poses, discs, walls, own)


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"texture": "zigzag"}, "texture must be one of"),
        ({"rays_per_column": 0}, r"rays_per_column must be an int in \[1, 64\], got 0"),
        ({"rays_per_column": 2.0}, "rays_per_column must be an int"),
        ({"wall_height_m": -0.1}, "wall_height_m must be a finite number > 0"),
        ({"texture_period_m": float("nan")}, "texture_period_m must be a finite number > 0"),
        ({"floor_gray": 1.2}, r"floor_gray must be a number in \[0, 1\]"),
        ({"antialias": "yes"}, "antialias must be a bool"),
        ({"texture": "checkers", "texture_period_m": 1e-5}, "checker rows"),
    ],
)
def test_bad_shading_raises_a_value_error_naming_the_field(fields, message):
    with pytest.raises(ValueError, match=message):
        render.Shading(**fields)


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"noise_key": 1.5}, "noise_key must be an int"),
        ({"noise_key": True}, "noise_key must be an int"),
        ({"shading": {"texture": "checkers"}}, "shading must be a render.Shading, got dict"),
    ],
)
def test_bad_keywords_raise_a_value_error_naming_them(keywords, message):
    with pytest.raises(ValueError, match=message):
        render.render_views(CAM, ORIGIN, NO_DISCS, NO_WALLS, **keywords)


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"width": 0}, "Camera.width must be an int >= 1"),
        ({"height": 7.5}, "Camera.height must be an int >= 1"),
        ({"fov_deg": 180.0}, r"Camera.fov_deg must be a number in \(0, 180\)"),
        ({"mount_height_m": 0.0}, "Camera.mount_height_m must be a finite number > 0"),
        ({"noise_std": -1.0}, "Camera.noise_std must be a finite number >= 0"),
        ({"forward_offset_m": float("inf")}, "Camera.forward_offset_m must be a finite number"),
    ],
)
def test_bad_camera_raises_a_value_error_naming_the_field(fields, message):
    with pytest.raises(ValueError, match=message):
        render.Camera(**fields)


def test_camera_is_frozen_and_must_be_a_camera():
    with pytest.raises(AttributeError):
        CAM.width = 10  # type: ignore[misc]
    with pytest.raises(ValueError, match="cam must be a render.Camera"):
        render.render_views("camera", ORIGIN, NO_DISCS, NO_WALLS)
