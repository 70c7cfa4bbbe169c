"""``render_views``: checks the scene and the keywords, then runs the raycaster."""

import numpy as np

from render.camera import Camera
from render.hashing import as_key
from render.raycast import render_kernel
from render.scene import check_scene
from render.shading import Shading

__all__ = ["render_views"]

_DEFAULT = Shading()
_FIELDS = (
    "texture", "texture_period_m", "texture_seed", "wall_height_m", "wall_dark", "wall_light",
    "floor_gray", "background_gray", "robot_height_m", "antialias", "rays_per_column",
)  # fmt: skip
_DEFAULT_VALUES = tuple(getattr(_DEFAULT, name) for name in _FIELDS)


def render_views(
    cam: Camera,
    poses,
    discs,
    walls,
    own=None,
    *,
    texture: str = "stripes",
    texture_period_m: float = 0.04,
    texture_seed: int = 0,
    wall_height_m: float = 0.10,
    wall_dark: float = 0.45,
    wall_light: float = 0.88,
    floor_gray: float = 0.55,
    background_gray: float = 0.80,
    robot_height_m: float = 0.03,
    antialias: bool = True,
    rays_per_column: int = 4,
    noise_key: int = 0,
    shading: Shading | None = None,
) -> np.ndarray:
    """Render the camera view of every observer; returns (n, cam.height, cam.width) uint8.

    poses: (n, 3) x, y (m), heading (rad, 0 = +x, counter-clockwise) of each observer.
    discs: (m, 4) x, y, radius (m), gray in [0, 1] of each robot, or (m, 5) with a
        height (m); without it every disc is ``robot_height_m`` tall.
    walls: (k, 4) x0, y0, x1, y1 (m); textured from (x0, y0) on.
    own: (n,) index into discs of each observer's own body (never drawn), or -1;
        None excludes nothing. A disc that contains the camera is not drawn either.
    texture, texture_period_m, texture_seed, wall_dark, wall_light: wall pattern
        ("stripes", "checkers", "random"; see render.texture).
    wall_height_m, floor_gray, background_gray: the arena.
    antialias: cast ``rays_per_column`` rays a column and weigh pixels cut by a
        span edge by coverage; False casts one ray through each column centre and
        gives each pixel the surface at its centre.
    noise_key: with ``cam.noise_std > 0``, the key of this frame's sensor noise
        (same key, same noise); a pixel's noise depends only on (noise_key,
        observer index, pixel index). Each row reads a keyed run of the camera's
        fixed noise table (render.noise).
    shading: a prebuilt (already checked) render.Shading that replaces all the
        appearance keywords above; the per-frame way to call this in a loop.
    Column 0 is the left edge of the view, row 0 the top.
    """
    if not isinstance(cam, Camera):
        raise ValueError(f"cam must be a render.Camera, got {type(cam).__name__}")
    if shading is None:
        values = (
            texture, texture_period_m, texture_seed, wall_height_m, wall_dark, wall_light,
            floor_gray, background_gray, robot_height_m, antialias, rays_per_column,
        )  # fmt: skip
        # the defaults are checked once, at import; anything else is checked here
        shading = (_DEFAULT if _same(values, _DEFAULT_VALUES)
                   else Shading(**dict(zip(_FIELDS, values))))
    elif not isinstance(shading, Shading):
        raise ValueError(f"shading must be a render.Shading, got {type(shading).__name__}")
    if isinstance(noise_key, bool) or not isinstance(noise_key, (int, np.integer)):
        raise ValueError(f"noise_key must be an int, got {noise_key!r}")
    poses, discs, walls, own = check_scene(poses, discs, walls, own)
    out = np.empty((poses.shape[0], cam.height, cam.width), dtype=np.uint8)
    render_kernel(
        poses, discs, walls, own,
        cam.focal_px, float(cam.mount_height_m), float(cam.forward_offset_m),
        shading.texture_code, 0.5 * shading.texture_period_m, as_key(shading.texture_seed),
        float(shading.wall_dark), float(shading.wall_light), float(shading.wall_height_m),
        float(shading.floor_gray), float(shading.background_gray), float(shading.robot_height_m),
        shading.rays, bool(shading.antialias), shading.checker_rows,
        float(cam.noise_std), as_key(noise_key), cam.noise_table, out,
    )  # fmt: skip
    return out


def _same(values, defaults):
    """Identical values of identical types (so 1 is not taken for True, nor 4.0 for 4)."""
    return all(type(a) is type(b) and a == b for a, b in zip(values, defaults))
