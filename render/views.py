"""``render_views`` (one scene) and ``render_scenes`` (a batch of independent scenes):
check the input, then run the raycaster."""

import functools

import numpy as np

from render.camera import Camera
from render.raycast import render_kernel
from render.scene import check_frame, check_keys, check_scenes
from render.shading import Shading

__all__ = ["Scenes", "render_scenes", "render_views"]

_KEY_MASK = (1 << 64) - 1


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
    shading = _check_render(cam, shading)
    if isinstance(noise_key, bool) or not isinstance(noise_key, (int, np.integer)):
        raise ValueError(f"noise_key must be an int, got {noise_key!r}")
    poses, discs, walls, own, view_starts, disc_starts = check_scenes(poses, discs, walls, own)
    noise_keys = np.array((int(noise_key) & _KEY_MASK,), dtype=np.uint64)  # as_key's bits
    texture_seeds = _seeds(shading.kernel_numbers.texture_seed)
    return _render(cam, _numbers(cam, shading), poses, discs, walls, own, view_starts,
                   disc_starts, noise_keys, texture_seeds)  # fmt: skip


def render_scenes(
    cam: Camera,
    poses,
    discs,
    walls,
    own,
    view_starts,
    disc_starts,
    *,
    shading: Shading | None = None,
    noise_keys,
    texture_seeds=None,
) -> np.ndarray:
    """Render every observer of K independent scenes in one call; returns
    (n, cam.height, cam.width) uint8.

    Scene s is observers poses[view_starts[s] : view_starts[s + 1]] among discs
    discs[disc_starts[s] : disc_starts[s + 1]]: an observer sees only its own scene's discs.
    view_starts, disc_starts: (K + 1,) ints, from 0 up (non-decreasing) to n and to m.
    own: (n,) index of each observer's own body among its scene's discs (0 is the scene's
        first disc), or -1; None excludes nothing.
    walls: (k, 4), every scene's. shading: every scene's but for its texture seed.
    noise_keys: (K,) ints, scene s's noise key. texture_seeds: (K,) ints, scene s's seed of
        the "random" texture; None is shading.texture_seed for every scene.
    View j of scene s is, bit for bit, render_views(cam, poses[a:b], discs[c:d], walls,
    own[a:b], shading=dataclasses.replace(shading, texture_seed=texture_seeds[s]),
    noise_key=noise_keys[s])[j - a], (a, b) and (c, d) scene s's observer and disc ranges:
    noise is keyed by (scene's key, observer index within its scene, pixel).
    """
    shading = _check_render(cam, shading)
    poses, discs, walls, own, view_starts, disc_starts = check_scenes(
        poses, discs, walls, own, view_starts, disc_starts
    )
    scenes = view_starts.shape[0] - 1
    noise_keys = check_keys("noise_keys", noise_keys, scenes)
    texture_seeds = _texture_seeds(shading, texture_seeds, scenes)
    return _render(cam, _numbers(cam, shading), poses, discs, walls, own, view_starts,
                   disc_starts, noise_keys, texture_seeds)  # fmt: skip


class Scenes:
    """What :func:`render_scenes` takes but the poses, discs and noise keys, checked
    once, for a loop that renders the same scenes frame after frame (a batch of
    trials): :meth:`render` then checks only what changes (render.scene.check_frame)."""

    def __init__(self, cam: Camera, walls, own, view_starts, disc_starts, *,
                 shading: Shading | None = None, texture_seeds=None):
        self.cam = cam
        self.shading = _check_render(cam, shading)
        # the layout is checked with stand-ins for the poses and discs, sized by the starts
        stand_in = np.zeros((_last(view_starts), 3)), np.ones((_last(disc_starts), 4))
        _, _, self.walls, self.own, self.view_starts, self.disc_starts = check_scenes(
            *stand_in, walls, own, view_starts, disc_starts)
        self.count = self.view_starts.shape[0] - 1
        self.texture_seeds = _texture_seeds(self.shading, texture_seeds, self.count)
        self._numbers = _numbers(cam, self.shading)

    def render(self, poses, discs, noise_keys) -> np.ndarray:
        """(n, cam.height, cam.width) uint8: every observer's view, as
        :func:`render_scenes` draws it from these poses, discs and noise keys."""
        poses, discs = check_frame(poses, discs, self.walls, self.own, self.view_starts,
                                   self.disc_starts)
        if not (type(noise_keys) is np.ndarray and noise_keys.dtype is _UINT64
                and noise_keys.shape == (self.count,)):
            noise_keys = check_keys("noise_keys", noise_keys, self.count)
        return _render(self.cam, self._numbers, poses, discs, self.walls, self.own,
                       self.view_starts, self.disc_starts, noise_keys, self.texture_seeds)


_UINT64 = np.dtype(np.uint64)


def _last(starts):
    """starts[-1] as an int, 0 where the starts are not yet checked to be ints."""
    try:
        return max(int(np.asarray(starts).reshape(-1)[-1]), 0)
    except (TypeError, ValueError, IndexError):
        return 0


def _texture_seeds(shading, texture_seeds, scenes):
    """(scenes,) uint64: the given seeds, checked, or the shading's for every scene."""
    if texture_seeds is None:
        return np.full(scenes, shading.kernel_numbers.texture_seed, dtype=np.uint64)
    return check_keys("texture_seeds", texture_seeds, scenes)


def _numbers(cam, shading):
    """The kernel's camera and shading numbers as plain tuples, cheaper to dispatch
    on (render.kernel_args)."""
    return tuple(cam.kernel_numbers), tuple(shading.kernel_numbers)


def _check_render(cam, shading) -> Shading:
    if not isinstance(cam, Camera):
        raise ValueError(f"cam must be a render.Camera, got {type(cam).__name__}")
    if shading is None:
        return _default_shading()
    if not isinstance(shading, Shading):
        raise ValueError(f"shading must be a render.Shading, got {type(shading).__name__}")
    return shading


def _render(cam, numbers, poses, discs, walls, own, view_starts, disc_starts, noise_keys,
            texture_seeds):  # fmt: skip
    """The one call of the kernel, on checked input; ``numbers``: :func:`_numbers`."""
    out = np.empty((poses.shape[0], cam.height, cam.width), dtype=np.uint8)
    render_kernel(poses, discs, walls, own, view_starts, disc_starts, *numbers, noise_keys,
                  texture_seeds, cam.noise_table, out)
    return out


@functools.lru_cache(maxsize=64)
def _seeds(seed):
    """(seed,) as an array, kept: the kernel only reads it."""
    return np.array((seed,), dtype=np.uint64)


@functools.cache
def _default_shading() -> Shading:
    """``Shading()``, built and checked on first use."""
    return Shading()
