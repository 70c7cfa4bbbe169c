"""``render_views`` (one scene) and ``render_scenes`` (a batch of independent scenes):
check the input, then run the raycaster."""

import functools

import numpy as np

from render.camera import Camera
from render.raycast import render_kernel
from render.scene import _first_problem, _message, _table, check_keys, check_scenes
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
    return _render(cam, shading, poses, discs, walls, own, view_starts, disc_starts, noise_keys,
                   texture_seeds)  # fmt: skip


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
    noise_keys = check_keys("noise_keys", noise_keys, view_starts.shape[0] - 1)
    scenes = Scenes(cam, walls, own, view_starts, disc_starts, shading=shading,
                    texture_seeds=texture_seeds, observers=poses.shape[0])
    return scenes.render(poses, discs, noise_keys)


class Scenes:
    """What :func:`render_scenes` takes but the poses, discs and noise keys, checked
    once, for a loop that renders the same scenes frame after frame (a batch of
    trials): :meth:`render` then checks only what changes, in one numba pass.

    ``observers``: the number of observers (None: ``view_starts[-1]``) when ``own`` is None.
    """

    def __init__(self, cam: Camera, walls, own, view_starts, disc_starts, *,
                 shading: Shading | None = None, texture_seeds=None, observers=None):
        self.cam = cam
        self.shading = _check_render(cam, shading)
        n = observers if observers is not None else _last(view_starts)
        poses, discs = np.zeros((n, 3)), np.ones((_last(disc_starts), 4))
        _, _, self.walls, self.own, self.view_starts, self.disc_starts = check_scenes(
            poses, discs, walls, own, view_starts, disc_starts)
        self.count = self.view_starts.shape[0] - 1
        if texture_seeds is None:
            seed = self.shading.kernel_numbers.texture_seed
            texture_seeds = np.full(self.count, seed, dtype=np.uint64)
        self.texture_seeds = check_keys("texture_seeds", texture_seeds, self.count)
        # the numbers as plain tuples, cheaper to dispatch on (render.kernel_args)
        self._numbers = (tuple(cam.kernel_numbers), tuple(self.shading.kernel_numbers))

    def render(self, poses, discs, noise_keys) -> np.ndarray:
        """(n, cam.height, cam.width) uint8: every observer's view, as
        :func:`render_scenes` draws it from these poses, discs and noise keys."""
        poses, discs = _table("poses", poses), _table("discs", discs)
        code, i, j = _first_problem(poses, discs, self.walls, self.own, self.view_starts,
                                    self.disc_starts)
        if code:
            raise ValueError(_message(code, i, j, poses, discs, self.walls, self.own,
                                      self.view_starts, self.disc_starts))
        if not (type(noise_keys) is np.ndarray and noise_keys.dtype is _UINT64
                and noise_keys.shape == (self.count,)):
            noise_keys = check_keys("noise_keys", noise_keys, self.count)
        out = np.empty((poses.shape[0], self.cam.height, self.cam.width), dtype=np.uint8)
        render_kernel(poses, discs, self.walls, self.own, self.view_starts, self.disc_starts,
                      *self._numbers, noise_keys, self.texture_seeds, self.cam.noise_table, out)
        return out


_UINT64 = np.dtype(np.uint64)


def _last(starts):
    """starts[-1] as an int, 0 where the starts are not yet checked to be ints."""
    try:
        return max(int(np.asarray(starts).reshape(-1)[-1]), 0)
    except (TypeError, ValueError, IndexError):
        return 0


def _check_render(cam, shading) -> Shading:
    if not isinstance(cam, Camera):
        raise ValueError(f"cam must be a render.Camera, got {type(cam).__name__}")
    if shading is None:
        return _default_shading()
    if not isinstance(shading, Shading):
        raise ValueError(f"shading must be a render.Shading, got {type(shading).__name__}")
    return shading


def _render(cam, shading, poses, discs, walls, own, view_starts, disc_starts, noise_keys,
            texture_seeds):  # fmt: skip
    out = np.empty((poses.shape[0], cam.height, cam.width), dtype=np.uint8)
    # the numbers as plain tuples, cheaper to dispatch on (render.kernel_args)
    render_kernel(
        poses, discs, walls, own, view_starts, disc_starts, tuple(cam.kernel_numbers),
        tuple(shading.kernel_numbers), noise_keys, texture_seeds, cam.noise_table, out,
    )  # fmt: skip
    return out


@functools.lru_cache(maxsize=64)
def _seeds(seed):
    """(seed,) as an array, kept: the kernel only reads it."""
    return np.array((seed,), dtype=np.uint64)


@functools.cache
def _default_shading() -> Shading:
    """``Shading()``, built and checked on first use."""
    return Shading()
