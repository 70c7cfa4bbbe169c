"""``render_views``: checks the scene, then runs the raycaster."""

import functools

import numpy as np

from render.camera import Camera
from render.hashing import as_key
from render.raycast import render_kernel
from render.scene import check_scene
from render.shading import Shading

__all__ = ["render_views"]


def render_views(
    cam: Camera,
    poses,
    discs,
    walls,
    own=None,
    *,
    shading: Shading | None = None,
    noise_key: int = 0,
) -> np.ndarray:
    """Render the camera view of every observer; returns (n, cam.height, cam.width) uint8.

    poses: (n, 3) x, y (m), heading (rad, 0 = +x, counter-clockwise) of each observer.
    discs: (m, 4) x, y, radius (m), gray in [0, 1] of each robot, or (m, 5) with a
        height (m); without it every disc is ``shading.robot_height_m`` tall.
    walls: (k, 4) x0, y0, x1, y1 (m); textured from (x0, y0) on.
    own: (n,) index into discs of each observer's own body (never drawn), or -1;
        None excludes nothing. A disc that contains the camera is not drawn either.
    shading: how the arena looks (render.Shading: wall texture, heights, gray
        levels, anti-aliasing), checked when it is built; None is ``Shading()``.
        Build it once and pass it every frame.
    noise_key: with ``cam.noise_std > 0``, the key of this frame's sensor noise
        (same key, same noise); a pixel's noise depends only on (noise_key,
        observer index, pixel index). Each row reads a keyed run of the camera's
        fixed noise table (render.noise).
    Column 0 is the left edge of the view, row 0 the top.
    """
    if not isinstance(cam, Camera):
        raise ValueError(f"cam must be a render.Camera, got {type(cam).__name__}")
    if shading is None:
        shading = _default_shading()
    elif not isinstance(shading, Shading):
        raise ValueError(f"shading must be a render.Shading, got {type(shading).__name__}")
    if isinstance(noise_key, bool) or not isinstance(noise_key, (int, np.integer)):
        raise ValueError(f"noise_key must be an int, got {noise_key!r}")
    poses, discs, walls, own = check_scene(poses, discs, walls, own)
    out = np.empty((poses.shape[0], cam.height, cam.width), dtype=np.uint8)
    render_kernel(
        poses, discs, walls, own, cam.kernel_numbers, shading.kernel_numbers, as_key(noise_key),
        cam.noise_table, out,
    )  # fmt: skip
    return out


@functools.cache
def _default_shading() -> Shading:
    """``Shading()``, built and checked on first use."""
    return Shading()
