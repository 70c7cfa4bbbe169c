"""The open-loop stage: its geometry and look (:class:`Scene`), a course's
results (:class:`Course`), and the scripted paths of the stimulus robot."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

import arena
import neural
import render
from runs.experiments.fields import check_fields, number
from runs.experiments.fields import is_number as is_finite_number
from runs.experiments.pipeline import Eye
from runs.experiments.trial import TrialConfig

__all__ = ["Course", "Scene", "is_finite_number", "sample_path", "straight_paths", "unit_jitter"]


def _positive(default):
    return number(default, 0, low_open=True)


def _as_in_trials(name):
    """The TrialConfig field ``name`` (its default and its range): the stage looks
    like the closed-loop arena and takes what a trial takes."""
    spec = {f.name: f for f in dataclasses.fields(TrialConfig)}[name]
    return dataclasses.field(default=spec.default, metadata=spec.metadata)


@dataclass(frozen=True)
class Scene:
    """Geometry and look of the open-loop stage. A *gap* is shell to shell."""

    observer_x_m: float = number(0.06)
    """Observer centre, near the arena's left end and facing +x, so that about
    60 cm of the long axis lie in front of it."""
    observer_y_m: float = number(0.275)
    arena_width_m: float = _positive(0.70)
    arena_height_m: float = _positive(0.55)
    robot_radius_m: float = _positive(0.02)
    far_gap_m: float = _positive(0.50)
    """Looming starts, recession ends, this far ahead."""
    near_gap_m: float = number(0.04, 0)
    """Looming and angular approaches stop, recession starts, at this gap: one
    body length, as a stimulus robot driven on a course stops short of the
    observer. Closer than ~3 cm the disc fills the view and even a 3 cm/s
    approach fires the LGMDs (30 spikes at a 1 cm gap), which the paper's
    very slow looming does not."""
    crossing_m: float = _positive(0.175)
    """Distance from the observer's centre to the path of a translation."""
    crossing_margin_m: float = number(0.01, 0)
    """A translation starts and ends with its shell this far outside the field of view."""
    angular_gap_m: float = _positive(0.45)
    """Angular approaches start at this gap."""
    start_jitter_m: float = number(0.01, 0)
    """Uniform +- jitter of each repeat's start (of its far end, for recession)."""
    crossing_jitter_m: float = number(0.02, 0)
    """Uniform +- jitter of each repeat's crossing distance."""
    # the look of the closed-loop arena: TrialConfig's defaults and ranges
    fps: float = _as_in_trials("fps")
    camera_noise: float = _as_in_trials("camera_noise")
    """Sensor noise, gray levels (standard deviation)."""
    texture: str = _as_in_trials("texture")
    texture_period_m: float = _as_in_trials("texture_period_m")
    wall_dark: float = _as_in_trials("wall_dark")
    wall_light: float = _as_in_trials("wall_light")
    robot_gray: float = _as_in_trials("robot_gray")

    def __post_init__(self):
        check_fields(self)
        if self.near_gap_m >= min(self.far_gap_m, self.angular_gap_m):
            raise ValueError(f"near_gap_m must be below far_gap_m and angular_gap_m, "
                             f"got {self.near_gap_m!r}")

    @property
    def observer_xy(self) -> np.ndarray:
        return np.array([self.observer_x_m, self.observer_y_m])

    def eye(self, texture_seed: int) -> Eye:
        """The stage's camera, walls and shading (its texture drawn from ``texture_seed``)."""
        shading = render.Shading(texture=self.texture, texture_period_m=self.texture_period_m,
                                 texture_seed=texture_seed, wall_dark=self.wall_dark,
                                 wall_light=self.wall_light)
        walls = arena.arena_walls(self.arena_width_m, self.arena_height_m)
        return Eye(render.Camera(noise_std=self.camera_noise), walls, shading)

    def centre_distance(self, gap_m):
        """Centre-to-centre distance of two robots whose shells are ``gap_m`` apart."""
        return 2.0 * self.robot_radius_m + np.asarray(gap_m, dtype=np.float64)


@dataclass(frozen=True)
class Course:
    """One scripted course, all its repeats; per-frame arrays are (repeats, frames, ...).

    Jitter makes repeats differ in length: ``frames[r]`` frames are repeat
    r's own course; after them its stimulus rests at the end and is not counted.
    """

    label: str  # the pattern, or "angular +30" and the like
    speed_cm_s: float
    observer_pose: np.ndarray  # (3,) x, y (m), heading (rad)
    stimulus_xy: np.ndarray  # (R, T, 2) m
    frames: np.ndarray  # (R,) int
    potentials: np.ndarray  # (R, T, 4), columns as neural.NEURONS
    spikes: np.ndarray  # (R, T, 4)
    pattern: np.ndarray  # (R, T) values of neural.Pattern, the switch's outcome
    collision: np.ndarray  # (R, T) bool, Eq. 11 confirmed
    gap_m: np.ndarray  # (R, T) shell-to-shell distance to the observer
    params: neural.VisionParams

    @property
    def repeats(self) -> int:
        return len(self.frames)

    @property
    def counts(self) -> np.ndarray:
        """(R, 4) spikes accumulated over each repeat's own course (Fig. 5)."""
        own = np.arange(self.spikes.shape[1])[None, :] < self.frames[:, None]
        return (self.spikes * own[:, :, None]).sum(axis=1)


# ---------------------------------------------------------------- checks


def unit_jitter(rng, repeats):
    """(R, 2) uniform draws in [-1, 1), one row a repeat, so repeat r's jitter
    does not depend on how many repeats are drawn."""
    return rng.uniform(-1.0, 1.0, (repeats, 2))


def straight_paths(scene, pattern, repeats, rng):
    """(R, 2) starts and ends of the observer-frame paths (x ahead, y to the left)."""
    u = unit_jitter(rng, repeats)
    if pattern in ("looming", "recession"):
        far = scene.centre_distance(scene.far_gap_m + scene.start_jitter_m * u[:, 0])
        near = np.full(repeats, float(scene.centre_distance(scene.near_gap_m)))
        zero = np.zeros(repeats)
        a, b = np.stack([far, zero], 1), np.stack([near, zero], 1)
        return (a, b) if pattern == "looming" else (b, a)
    cross = scene.crossing_m + scene.crossing_jitter_m * u[:, 1]
    half = _crossing_half_width(scene, cross)
    # start a little earlier or later, but always out of view
    start = half + scene.start_jitter_m * (1.0 + u[:, 0])
    start_y, end_y = (start, -half) if pattern == "right" else (-start, half)
    return np.stack([cross, start_y], 1), np.stack([cross, end_y], 1)


def _crossing_half_width(scene, cross):
    """Lateral offset at which the stimulus's shell is just out of the field of view."""
    depth = cross - render.Camera().forward_offset_m  # the lens sits ahead of the centre
    half_fov = math.radians(0.5 * render.Camera().fov_deg)
    reach = scene.robot_radius_m / math.cos(half_fov) + scene.crossing_margin_m
    return depth * math.tan(half_fov) + reach


def sample_path(starts, ends, speed_cm_s, fps):
    """(R, T, 2) positions at constant speed, resting at the end; (R,) own frame counts."""
    lengths = np.linalg.norm(ends - starts, axis=1)
    step = speed_cm_s / 100.0 / fps
    frames = np.ceil(lengths / step).astype(np.int64) + 1  # the last frame is at the end
    travelled = np.minimum(np.arange(frames.max())[None, :] * step, lengths[:, None])
    unit = (ends - starts) / np.maximum(lengths, 1e-12)[:, None]
    return starts[:, None, :] + travelled[:, :, None] * unit[:, None, :], frames
