"""A top-down picture of the arena (OpenCV, BGR): walls, robots, headings, view wedges."""

import math

import cv2
import numpy as np

from render.camera import Camera
from render.scene import check_scene

__all__ = ["topdown", "topdown_pixels"]

_FLOOR_GRAY = 225  # one gray level in all three channels: fill() is ~10x faster than a BGR tuple
_WALL_BGR = (40, 40, 40)
_DEFAULT_BGR = (200, 120, 0)  # observers when no colours are given
_SHIFT = 4  # OpenCV sub-pixel bits: smooth motion in videos


def topdown(
    walls,
    discs,
    poses,
    colors=None,
    cam=None,
    scale_px_per_m: float = 1000.0,
    *,
    own=None,
    wedge_m: float = 0.12,
    margin_m: float = 0.02,
    body_radius_m: float = 0.02,
) -> np.ndarray:
    """Draw the scene seen from above; returns an (H, W, 3) BGR uint8 image, +y up.

    walls (k, 4), discs (m, 4|5), poses (n, 3) as in ``render_views``. Every disc
    is drawn in its gray level; every observer as a body of ``body_radius_m``
    (or its own disc's radius, if ``own`` is given) filled with ``colors[i]``
    (n, 3) BGR 0-255 (e.g. by behaviour state), with a heading line and a
    translucent view wedge of ``wedge_m`` from the camera of ``cam``
    (default ``Camera()``). The image frames all walls, discs and observers
    plus ``margin_m``.
    """
    poses, discs, walls, own = check_scene(poses, discs, walls, own)
    cam = Camera() if cam is None else cam
    if not isinstance(cam, Camera):
        raise ValueError(f"cam must be a render.Camera, got {type(cam).__name__}")
    colors = _colors(colors, poses.shape[0])
    for name, value in (("scale_px_per_m", scale_px_per_m), ("wedge_m", wedge_m),
                        ("margin_m", margin_m), ("body_radius_m", body_radius_m)):  # fmt: skip
        if not math.isfinite(value) or value < 0.0 or (name == "scale_px_per_m" and value == 0.0):
            raise ValueError(f"{name} must be a finite number >= 0 (scale > 0), got {value!r}")
    low, high = _bounds(walls, discs, poses, margin_m)  # corners (x, y) of the picture
    size = np.ceil((high - low) * scale_px_per_m).astype(int) + 1
    if size.max() > 20000:
        raise ValueError(f"topdown image would be {size[0]} x {size[1]} px; lower scale_px_per_m")
    image = np.empty((size[1], size[0], 3), dtype=np.uint8)
    image.fill(_FLOOR_GRAY)

    def to_pixel(x, y):
        col = (x - low[0]) * scale_px_per_m
        row = (high[1] - y) * scale_px_per_m
        return (int(round(col * (1 << _SHIFT))), int(round(row * (1 << _SHIFT))))

    def length(metres):
        return int(round(metres * scale_px_per_m * (1 << _SHIFT)))

    _draw_wedges(image, poses, cam, wedge_m, colors, to_pixel, length)
    for x0, y0, x1, y1 in walls:
        cv2.line(image, to_pixel(x0, y0), to_pixel(x1, y1), _WALL_BGR, 3, cv2.LINE_AA, _SHIFT)
    for disc in discs:
        shade = int(round(255 * disc[3]))
        centre, radius = to_pixel(disc[0], disc[1]), length(disc[2])
        cv2.circle(image, centre, radius, (shade,) * 3, -1, cv2.LINE_AA, _SHIFT)
        cv2.circle(image, centre, radius, (0, 0, 0), 1, cv2.LINE_AA, _SHIFT)
    for i, (x, y, heading) in enumerate(poses):
        radius = discs[own[i], 2] if own[i] >= 0 else body_radius_m
        color = colors[i]
        tip = (x + radius * math.cos(heading), y + radius * math.sin(heading))
        cv2.circle(image, to_pixel(x, y), length(radius), color, -1, cv2.LINE_AA, _SHIFT)
        cv2.circle(image, to_pixel(x, y), length(radius), (0, 0, 0), 1, cv2.LINE_AA, _SHIFT)
        cv2.line(image, to_pixel(x, y), to_pixel(*tip), (255, 255, 255), 2, cv2.LINE_AA, _SHIFT)
    return image


def topdown_pixels(walls, discs, poses, points, scale_px_per_m: float = 1000.0,
                   margin_m: float = 0.02) -> np.ndarray:
    """(k, 2) int (column, row) of ``points`` (k, 2) metres in the image that
    :func:`topdown` draws of the same scene with the same scale and margin (to
    draw labels on it without re-deriving its framing)."""
    poses, discs, walls, _ = check_scene(poses, discs, walls, None)
    low, high = _bounds(walls, discs, poses, margin_m)
    points = np.asarray(points, np.float64).reshape(-1, 2)
    col = np.rint((points[:, 0] - low[0]) * scale_px_per_m)
    row = np.rint((high[1] - points[:, 1]) * scale_px_per_m)
    return np.stack([col, row], 1).astype(np.int64)


def _colors(colors, n):
    if colors is None:
        return [_DEFAULT_BGR] * n
    arr = np.asarray(colors, dtype=np.float64)
    if arr.shape != (n, 3):
        raise ValueError(f"colors must have shape ({n}, 3) (BGR per observer), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or arr.min(initial=0) < 0 or arr.max(initial=0) > 255:
        raise ValueError("colors must be BGR values in [0, 255]")
    return [tuple(int(round(v)) for v in row) for row in arr]


def _bounds(walls, discs, poses, margin_m):
    xs = [
        walls[:, 0],
        walls[:, 2],
        discs[:, 0] - discs[:, 2],
        discs[:, 0] + discs[:, 2],
        poses[:, 0],
    ]
    ys = [
        walls[:, 1],
        walls[:, 3],
        discs[:, 1] - discs[:, 2],
        discs[:, 1] + discs[:, 2],
        poses[:, 1],
    ]
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    if x.size == 0:
        x = y = np.zeros(1)
    low = np.array([x.min(), y.min()]) - margin_m
    high = np.array([x.max(), y.max()]) + margin_m
    return low, high


def _draw_wedges(image, poses, cam, wedge_m, colors, to_pixel, length):
    """Translucent field-of-view sectors from each camera, blended under everything else."""
    if wedge_m <= 0.0 or poses.shape[0] == 0:
        return
    overlay = image.copy()
    half = 0.5 * cam.fov_deg
    for i, (x, y, heading) in enumerate(poses):
        cam_x = x + cam.forward_offset_m * math.cos(heading)
        cam_y = y + cam.forward_offset_m * math.sin(heading)
        # OpenCV angles run clockwise on screen (rows down), so negate the heading
        centre = -math.degrees(heading)
        cv2.ellipse(overlay, to_pixel(cam_x, cam_y), (length(wedge_m),) * 2, 0.0,
                    centre - half, centre + half, colors[i], -1, cv2.LINE_AA, _SHIFT)  # fmt: skip
    cv2.addWeighted(overlay, 0.35, image, 0.65, 0.0, dst=image)
