"""Synthetic camera clips: looming, receding and translating objects, no renderer.

Used by the tests of the vision system, the digest test and the benchmarks.
Objects are drawn anti-aliased (pixel coverage) so that slow motion changes
gray levels smoothly; mild seeded Gaussian camera noise is added.
"""

from __future__ import annotations

import numpy as np

__all__ = ["STIMULI", "bar_clip", "disc_clip", "make_clip", "static_clip"]

#: Names accepted by ``make_clip``.
STIMULI = ("looming", "recession", "right", "left", "light-looming", "static")

FOCAL_PX = 49.5 / np.tan(np.radians(35.0))  # 99 columns over 70 degrees


def _finish(frames: np.ndarray, noise: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    frames = frames + rng.normal(0.0, noise, frames.shape)
    return np.clip(np.rint(frames), 0, 255).astype(np.uint8)


def _coverage(distance_px: np.ndarray) -> np.ndarray:
    """Fraction of a pixel inside an edge at signed distance (negative inside)."""
    return np.clip(0.5 - distance_px, 0.0, 1.0)


def disc_clip(radii_px, height=72, width=99, centre=None, object_gray=40.0,
              background_gray=200.0, noise=1.0, seed=0) -> np.ndarray:
    """One frame a radius: a disc of ``object_gray`` on ``background_gray``."""
    cy, cx = centre if centre is not None else ((height - 1) / 2, (width - 1) / 2)
    yy, xx = np.mgrid[0:height, 0:width]
    dist = np.hypot(yy - cy, xx - cx)
    radii = np.asarray(radii_px, float)[:, None, None]
    cover = _coverage(dist[None] - radii)
    frames = background_gray + (object_gray - background_gray) * cover
    return _finish(frames, noise, seed)


def bar_clip(lefts_px, bar_width_px=12.0, height=72, width=99, object_gray=40.0,
             background_gray=200.0, noise=1.0, seed=0, bar_height_px=None) -> np.ndarray:
    """One frame a left edge position: a vertical dark bar translating along x."""
    xx = np.arange(width)[None, :] + 0.0
    lefts = np.asarray(lefts_px, float)[:, None]
    cover_x = _coverage(lefts - xx) * _coverage(xx - (lefts + bar_width_px))
    if bar_height_px is None:
        cover_y = np.ones(height)
    else:
        top = (height - bar_height_px) / 2
        yy = np.arange(height) + 0.0
        cover_y = _coverage(top - yy) * _coverage(yy - (top + bar_height_px))
    cover = cover_x[:, None, :] * cover_y[None, :, None]
    frames = background_gray + (object_gray - background_gray) * cover
    return _finish(frames, noise, seed)


def static_clip(n_frames=60, height=72, width=99, noise=1.0, seed=0) -> np.ndarray:
    """A still scene: a disc and a bar that never move."""
    radii = np.full(n_frames, 10.0)
    frames = disc_clip(radii, height, width, noise=0.0).astype(float)
    frames[:, :, 5:15] = 60.0
    return _finish(frames, noise, seed)


def approach_radii(speed_cm_s, start_cm=60.0, stop_cm=6.0, radius_cm=2.0, fps=30.0):
    """Image radius (px) of a 4 cm robot approaching at constant speed."""
    n = int(np.ceil((start_cm - stop_cm) / speed_cm_s * fps)) + 1
    distance = np.linspace(start_cm, stop_cm, n)
    return FOCAL_PX * radius_cm / distance


def make_clip(name: str, speed_cm_s: float = 20.0, noise: float = 1.0, seed: int = 0,
              height=72, width=99) -> np.ndarray:
    """A named stimulus course, (frames, height, width) uint8."""
    if name not in STIMULI:
        raise ValueError(f"unknown stimulus {name!r}; choose one of {', '.join(STIMULI)}")
    if name == "static":
        return static_clip(60, height, width, noise, seed)
    if name in ("looming", "recession", "light-looming"):
        radii = approach_radii(speed_cm_s)
        radii = np.concatenate([np.full(5, radii[0]), radii])
        if name == "recession":
            radii = radii[::-1]
        grays = (220.0, 60.0) if name == "light-looming" else (40.0, 200.0)
        return disc_clip(radii, height, width, object_gray=grays[0],
                         background_gray=grays[1], noise=noise, seed=seed)
    px_per_frame = speed_cm_s / 30.0 * FOCAL_PX / 30.0  # a robot 30 cm away
    lefts = np.arange(-12.0, width + 1.0, px_per_frame)
    lefts = np.concatenate([np.full(5, lefts[0]), lefts])
    if name == "left":
        lefts = (width - 12.0) - lefts
    return bar_clip(lefts, height=height, width=width, noise=noise, seed=seed,
                    bar_height_px=0.4 * height)
