"""The open-loop courses that the paper's claims (Figs. 4-6) are checked on,
rendered once: what the camera sees never depends on the vision parameters,
so a calibration renders the bank once and runs only the vision system.

Courses (the stage and look of ``runs.experiments.openloop``: a motionless observer
unless said, the closed-loop arena's walls, camera noise and robot gray):
looming and recession at each speed; crossings both ways at each speed and
crossing distance; straight approaches from angles off the axis; a still
scene with a robot 20 cm ahead; the observer's own straight run past a
textured wall; its own turn on the spot at each rate of a ladder; and its
own approach to a wall, head-on and at small angles of incidence.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from runs.experiments import openloop, stage
from runs.experiments.fields import check_fields, integer

__all__ = ["BankSpec", "Course", "TURN_RATES_RAD_S", "course_list", "render_bank"]

#: Rates of the own-turn courses, rad/s; the last is the largest tracking
#: turn of Eq. 13 at g_w = 0.1 (2 g_w sigma_1 / wheel base, TR' -> sigma_1).
TURN_RATES_RAD_S = (0.05, 0.1, 0.15, 0.2, 0.3, 0.45, 0.6, 0.857)

_BANK_KEY = 3  # keeps the bank's random streams apart from openloop's


@dataclass(frozen=True)
class BankSpec:
    """Which courses, how many repeats, which seed (the bank is a function of this)."""

    repeats: int = integer(3, 1, 50)
    seed: int = 0
    speeds_cm_s: tuple = (3.0, 6.0, 10.0, 15.0)
    crossings_m: tuple = (0.10, 0.175, 0.25)
    angles_deg: tuple = (-30, -15, 0, 15, 30)
    """Approaches beyond 30 degrees stop (4 cm gap) before the disc enters the view."""
    angular_speed_cm_s: float = 10.0
    run_speeds_cm_s: tuple = (6.0, 10.0)
    run_wall_gap_m: float = 0.08
    """Shell-to-wall gap of the own straight run."""
    turn_rates_rad_s: tuple = TURN_RATES_RAD_S
    approach_speeds_cm_s: tuple = (6.0, 10.0)
    approach_angles_deg: tuple = (0, 30)
    """Incidence of the own approach to a wall (0: head-on); direct and small
    angles, which Fig. 6 gives to the LGMDs."""
    approach_m: float = 0.30
    """Path length of the own approach, ending with the shell at the wall."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Course:
    """One course's rendered repeats: ``frames`` (T, R, H, W) uint8; counted
    over frames [``count_from``, ``length[r]``) of repeat r."""

    name: str
    kind: str
    value: float  # speed (cm/s), angle (deg) or turn rate (rad/s)
    crossing_m: float  # the crossing distance, or an approach's incidence (deg)
    frames: np.ndarray
    length: np.ndarray
    count_from: int


def course_list(spec: BankSpec) -> list[tuple]:
    """(name, kind, value, extra) of every course of the bank, in order; extra is
    the crossing distance (m) of a crossing, the incidence (deg) of an approach."""
    out = []
    for v in spec.speeds_cm_s:
        out += [(f"looming_{v:g}", "looming", v, 0.0), (f"recession_{v:g}", "recession", v, 0.0)]
        for d in spec.crossings_m:
            for side in ("right", "left"):
                out.append((f"{side}_{v:g}_{100 * d:g}cm", side, v, d))
    out += [(f"angular_{a:+d}", "angular", a, 0.0) for a in spec.angles_deg]
    out.append(("still", "still", 0.0, 0.0))
    out += [(f"run_{v:g}", "run", v, 0.0) for v in spec.run_speeds_cm_s]
    out += [(f"turn_{w:g}", "turn", w, 0.0) for w in spec.turn_rates_rad_s]
    out += [(f"approach_{v:g}_{a:d}deg", "approach", v, float(a))
            for v in spec.approach_speeds_cm_s for a in spec.approach_angles_deg]
    return out


def _stimulus_course(scene, kind, value, crossing, spec, rng):
    """(observer poses (R, T, 3), stimulus xy (R, T, 2), lengths (R,))."""
    r = spec.repeats
    if kind == "angular":
        far = scene.centre_distance(scene.angular_gap_m
                                    + scene.start_jitter_m * rng.uniform(-1, 1, r))
        near = np.full(r, float(scene.centre_distance(scene.near_gap_m)))
        zero = np.zeros(r)
        starts, ends = np.stack([far, zero], 1), np.stack([near, zero], 1)
        heading = -math.radians(value)
        speed = spec.angular_speed_cm_s
    else:
        staged = dataclasses.replace(scene, crossing_m=crossing) if crossing else scene
        starts, ends = stage.straight_paths(staged, kind, r, rng)
        heading, speed = 0.0, value
    local, lengths = stage.sample_path(starts, ends, speed, scene.fps)
    observer = np.tile([scene.observer_x_m, scene.observer_y_m, heading], (r, local.shape[1], 1))
    return observer, local + scene.observer_xy, lengths


def _own_course(scene, kind, value, extra, spec, rng):
    """The observer's own motion, no stimulus: (observer (R, T, 3), None, lengths)."""
    r, fps = spec.repeats, scene.fps
    warm = int(round(0.5 * fps))
    if kind == "approach":
        return _approach(scene, value, extra, spec, rng, warm)
    if kind == "still":
        t = int(round(2.0 * fps))
        pose = np.array([scene.observer_x_m, scene.observer_y_m, 0.0])
        return np.tile(pose, (r, t, 1)), "ahead", np.full(r, t)
    if kind == "run":
        t = warm + int(round(2.5 * fps))
        y = scene.robot_radius_m + spec.run_wall_gap_m + 0.01 * rng.uniform(-1, 1, r)
        x = 0.10 + (value / 100.0 / fps) * np.arange(t)
        poses = np.zeros((r, t, 3))
        poses[:, :, 0], poses[:, :, 1] = x, y[:, None]
        return poses, None, np.full(r, t)
    t = warm + int(round(1.5 * fps))
    start = rng.uniform(-math.pi, math.pi, r)  # a different stretch of wall each repeat
    turned = value / fps * np.maximum(np.arange(t) - warm, 0)
    poses = np.zeros((r, t, 3))
    poses[:, :, 0], poses[:, :, 1] = 0.35, 0.275
    poses[:, :, 2] = np.angle(np.exp(1j * (start[:, None] - turned[None, :])))
    return poses, None, np.full(r, t)


def _approach(scene, speed, incidence_deg, spec, rng, warm):
    """Straight at the right-hand wall (x = width) at ``incidence_deg`` from its
    normal, over ``approach_m`` of path to the shell touching the wall, after
    ``warm`` frames (not counted) of the same run from further back."""
    r, fps = spec.repeats, scene.fps
    a = math.radians(incidence_deg)
    step = speed / 100.0 / fps
    travel = spec.approach_m + warm * step
    t = warm + int(math.ceil(spec.approach_m / step)) + 1
    end_x = scene.arena_width_m - scene.robot_radius_m
    end_y = 0.30 + 0.01 * rng.uniform(-1, 1, r)
    s = np.minimum(np.arange(t) * step, travel)  # along the path from its start
    poses = np.zeros((r, t, 3))
    poses[:, :, 0] = end_x - (travel - s) * math.cos(a)
    poses[:, :, 1] = end_y[:, None] - (travel - s) * math.sin(a)
    poses[:, :, 2] = a
    return poses, None, np.full(r, t)


def _render(scene, observer, stimulus, keys, seed):
    """(T, R, H, W) uint8 views of every repeat; stimulus None (nobody else) or
    'ahead' (a robot parked 20 cm in front of the observer)."""
    r, t = observer.shape[:2]
    eye = scene.eye(seed)
    cam = eye.camera
    with_robot = stimulus is not None
    discs = np.array([[0.0, 0.0, scene.robot_radius_m, scene.robot_gray]] * (1 + with_robot))
    own = np.zeros(1, np.int64)
    out = np.empty((t, r, cam.height, cam.width), np.uint8)
    for k in range(r):
        for f in range(t):
            pose = observer[k, f]
            discs[0, :2] = pose[:2]
            if isinstance(stimulus, str):
                discs[1, :2] = pose[:2] + 0.24 * np.array([math.cos(pose[2]), math.sin(pose[2])])
            elif with_robot:
                discs[1, :2] = stimulus[k, f]
            out[f, k] = eye.alone(pose, discs, own, keys[k] + f)
    return out


def render_bank(spec: BankSpec, scene: stage.Scene | None = None, progress=None) -> list:
    """Every course of ``course_list(spec)``, rendered: a list of :class:`Course`."""
    scene = scene or stage.Scene()
    bank = []
    for index, (name, kind, value, crossing) in enumerate(course_list(spec)):
        entropy = (spec.seed, _BANK_KEY, index)
        rng = np.random.default_rng(entropy)
        if kind in ("still", "run", "turn", "approach"):
            observer, stimulus, lengths = _own_course(scene, kind, value, crossing, spec, rng)
            count_from = 0 if kind == "still" else int(round(0.5 * scene.fps))
        else:
            observer, stimulus, lengths = _stimulus_course(scene, kind, value, crossing, spec, rng)
            count_from = 0
        frames = _render(scene, observer, stimulus, openloop.noise_keys(entropy, spec.repeats),
                         spec.seed)
        bank.append(Course(name, kind, float(value), float(crossing), frames,
                           np.asarray(lengths, np.int64), count_from))
        if progress is not None:
            progress(name)
    return bank
