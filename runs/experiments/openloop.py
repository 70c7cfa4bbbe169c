"""The paper's open-loop robot tests (Section IV.A, Figs. 4-6).

A motionless observer robot watches a stimulus robot on a scripted path:
head-on approach (``looming``), retreat (``recession``), crossing the view
left to right (``right``) and right to left (``left``), or a straight
approach from an angle off the optical axis (:func:`angular_sweep`). Every
frame is rendered with ``render.render_views`` and fed to
``neural.VisionSystem`` (all repeats of a course in one vision step).

Repeats differ by the camera noise and a small seeded jitter of the path.
Every random draw is keyed by ``seed`` and the course (pattern or angle,
speed) alone, so a course gives the same numbers alone or inside a grid, and
repeat r is the same whatever the number of repeats.
"""

from __future__ import annotations

import csv
import math

import numpy as np

import neural
from runs.experiments.bars import BarFactory, bar_or_silent
from runs.experiments.fields import check_value, field_meta, is_integer
from runs.experiments.pipeline import Sight
from runs.experiments.stage import (Course, Scene, is_finite_number, sample_path,
                                    straight_paths, unit_jitter)
from runs.experiments.trial_config import TrialConfig

__all__ = [
    "grid_batch",
    "ANGLES_DEG",
    "GRID_SPEEDS_CM_S",
    "PATTERNS",
    "Course",
    "Scene",
    "angular_sweep",
    "check_pattern",
    "check_repeats",
    "check_seed",
    "check_speed",
    "noise_keys",
    "openloop_grid",
    "run_course",
    "vision_params",
    "write_course_csv",
    "write_rows",
]

#: Stimulus paths of :func:`run_course`; ``right`` / ``left`` name the image direction.
PATTERNS = ("looming", "recession", "right", "left")

#: Speeds of ``synvis openloop --all``: 3 cm/s is the paper's 'very slow' looming.
GRID_SPEEDS_CM_S = (3.0, 6.0, 10.0, 15.0)

#: Approach angles of Fig. 6, degrees; positive = from the observer's left.
ANGLES_DEG = tuple(range(-60, 61, 15))

DEFAULT_SPEED_CM_S = 10.0
MAX_SPEED_CM_S = 35.0  # the Colias top speed (paper Section III)
MIN_SPEED_CM_S = 0.5  # a 50 cm course then takes 100 s; slower ones run for hours
MAX_REPEATS = 1000
_OPENLOOP, _ANGULAR = 1, 2  # keep the two experiments' random streams apart


def check_speed(speed_cm_s) -> float:
    if not is_finite_number(speed_cm_s) or not MIN_SPEED_CM_S <= speed_cm_s <= MAX_SPEED_CM_S:
        raise ValueError(f"speed must be in [{MIN_SPEED_CM_S:g}, {MAX_SPEED_CM_S:g}] cm/s, "
                         f"got {speed_cm_s!r}")
    return float(speed_cm_s)


def check_repeats(repeats) -> int:
    if not is_integer(repeats) or not 1 <= repeats <= MAX_REPEATS:
        raise ValueError(f"repeats must be an int in [1, {MAX_REPEATS}], got {repeats!r}")
    return int(repeats)


def check_seed(seed) -> int:
    # one range for every seed: a trial's
    return check_value(field_meta(TrialConfig, "seed"), seed, "seed")


def check_pattern(pattern) -> str:
    if pattern not in PATTERNS:
        raise ValueError(f"unknown pattern {pattern!r}; choose one of {', '.join(PATTERNS)}")
    return pattern


def vision_params(model, fps, vision=None) -> neural.VisionParams:
    # names an unknown model or override
    return neural.with_overrides(neural.VisionParams(model=model, fps=fps), dict(vision or {}))


# ---------------------------------------------------------------- simulation


def noise_keys(entropy, repeats) -> list[int]:
    """One 64-bit base key a repeat; frame f of repeat r uses keys[r] + f."""
    keys = []
    for r in range(repeats):
        hi, lo = np.random.SeedSequence([*entropy, r]).generate_state(2, np.uint32)
        keys.append((int(hi) << 32) | int(lo))
    return keys


def _simulate(scene, label, speed_cm_s, heading, xy, frames, params, entropy, seed,
              hook=None) -> Course:
    """Render every frame of every repeat and run the vision system on them.

    ``hook`` (a :class:`CourseRecorder`) sees repeat 0 of every frame.
    """
    repeats, total = xy.shape[:2]
    sight = Sight(scene.eye(seed), params, repeats)
    pose = np.array([[scene.observer_x_m, scene.observer_y_m, heading]])
    discs = np.array([[scene.observer_x_m, scene.observer_y_m, scene.robot_radius_m,
                       scene.robot_gray], [0.0, 0.0, scene.robot_radius_m, scene.robot_gray]])
    own = np.zeros(1, np.int64)
    keys = noise_keys(entropy, repeats)
    potentials = np.zeros((repeats, total, 4))
    spikes = np.zeros((repeats, total, 4), np.int64)
    pattern = np.zeros((repeats, total), np.int8)
    collision = np.zeros((repeats, total), np.bool_)
    for f in range(total):
        # one scene per repeat: a shared scene would show every repeat's stimulus
        for r in range(repeats):
            discs[1, :2] = xy[r, f]
            sight.look_alone(r, pose[0], discs, own, keys[r] + f)
        out = sight.see(record=0 if hook is not None and hook.wants_layers(f) else None)
        if hook is not None:
            discs[1, :2] = xy[0, f]
            hook.frame(f, pose, discs, sight.views, out)
        potentials[:, f], spikes[:, f] = out.potentials, out.spikes
        pattern[:, f], collision[:, f] = out.pattern, out.collision
    if hook is not None:
        hook.end(f"{label}, {speed_cm_s:g} cm/s", total)
    gap = np.linalg.norm(xy - scene.observer_xy, axis=-1) - 2.0 * scene.robot_radius_m
    return Course(label=label, speed_cm_s=speed_cm_s, observer_pose=pose[0].copy(),
                  stimulus_xy=xy, frames=frames, potentials=potentials, spikes=spikes,
                  pattern=pattern, collision=collision, gap_m=gap, params=params)


def _speed_key(speed_cm_s) -> int:
    return int(round(speed_cm_s * 1000))  # micrometres per second: distinct keys per speed


def run_course(pattern, speed_cm_s, repeats=1, seed=0, model="lgmds+dsns",
               scene: Scene | None = None, hook=None, vision=None) -> Course:
    """One open-loop course (``looming``, ``recession``, ``right``, ``left``), all repeats.

    The observer sits at ``scene.observer_*`` facing +x; ``right`` moves the
    stimulus across the view from the observer's left to its right.
    ``vision``: vision parameter overrides by dotted name (a profile's).
    """
    scene = scene or Scene()
    pattern, speed = check_pattern(pattern), check_speed(speed_cm_s)
    repeats, seed = check_repeats(repeats), check_seed(seed)
    params = vision_params(model, scene.fps, vision)
    entropy = (seed, _OPENLOOP, PATTERNS.index(pattern), _speed_key(speed))
    rng = np.random.default_rng(entropy)
    starts, ends = straight_paths(scene, pattern, repeats, rng)
    local, frames = sample_path(starts, ends, speed, scene.fps)
    xy = local + scene.observer_xy  # the observer faces +x: its frame is the arena's, shifted
    return _simulate(scene, pattern, speed, 0.0, xy, frames, params, entropy, seed, hook)


def _angular_course(scene, angle_deg, speed, repeats, seed, params, hook=None) -> Course:
    """The stimulus drives along +x toward the observer, which is turned by -angle.

    Turning the observer instead of the path keeps a 45 cm run inside the
    55 cm wide arena at +-60 degrees; the scene is the same in the observer's frame.
    """
    entropy = (seed, _ANGULAR, int(angle_deg) + 180, _speed_key(speed))
    rng = np.random.default_rng(entropy)
    far = scene.centre_distance(scene.angular_gap_m
                                + scene.start_jitter_m * unit_jitter(rng, repeats)[:, 0])
    near = np.full(repeats, float(scene.centre_distance(scene.near_gap_m)))
    zero = np.zeros(repeats)
    local, frames = sample_path(np.stack([far, zero], 1), np.stack([near, zero], 1),
                                 speed, scene.fps)
    xy = local + scene.observer_xy  # world frame: along +x from the observer
    heading = -math.radians(angle_deg)
    return _simulate(scene, f"angular {angle_deg:+d}", speed, heading, xy, frames, params,
                     entropy, seed, hook)


def openloop_grid(patterns=PATTERNS, speeds=GRID_SPEEDS_CM_S, repeats=10, seed=0,
                  model="lgmds+dsns", scene: Scene | None = None, hook=None,
                  vision=None, pool=None, progress: BarFactory | None = None) -> dict:
    """Fig. 5: ``{(pattern, speed_cm_s): Course}`` over every pattern and speed.

    ``pool`` (a concurrent.futures executor) takes the grid in batches, one
    a speed (every pattern at it); a course depends only on its arguments,
    so the grid is the same either way. A ``hook`` records in this process,
    so with one the grid runs here. ``progress`` (runs.experiments.bars)
    counts the finished courses."""
    for p in patterns:
        check_pattern(p)
    for s in speeds:
        check_speed(s)
    courses = [(p, float(s)) for s in speeds for p in patterns]
    out = {}
    with bar_or_silent(progress)(len(courses), "course") as shown:
        if pool is None or hook is not None:
            for p, s in courses:
                out[(p, s)] = run_course(p, s, repeats, seed, model, scene, hook, vision)
                shown.update(1)
            return out
        import concurrent.futures as cf

        batches = [[c for c in courses if c[1] == float(s)] for s in speeds]
        jobs = {pool.submit(grid_batch, batch, repeats, seed, model, scene, vision): batch
                for batch in batches}
        for job in cf.as_completed(jobs):
            for key, course in zip(jobs[job], job.result()):
                out[key] = course
                shown.update(1)
    return {key: out[key] for key in courses}


def grid_batch(courses, repeats, seed, model, scene, vision) -> list[Course]:
    """A worker's share of :func:`openloop_grid`: these (pattern, speed) courses, in order."""
    return [run_course(p, s, repeats, seed, model, scene, None, vision) for p, s in courses]


def angular_sweep(angles_deg=ANGLES_DEG, speed_cm_s=DEFAULT_SPEED_CM_S, repeats=10, seed=0,
                  model="lgmds+dsns", scene: Scene | None = None, hook=None,
                  vision=None, progress: BarFactory | None = None) -> dict:
    """Fig. 6: ``{angle_deg: Course}``, straight approaches from each angle off the axis.

    Positive angles come from the observer's left (counter-clockwise of its heading).
    ``progress`` (runs.experiments.bars) counts the finished courses.
    """
    scene = scene or Scene()
    speed, repeats, seed = check_speed(speed_cm_s), check_repeats(repeats), check_seed(seed)
    params = vision_params(model, scene.fps, vision)
    for a in angles_deg:
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or not -90 < a < 90:
            raise ValueError(f"angles must be whole degrees in (-90, 90), got {a!r}")
    out = {}
    with bar_or_silent(progress)(len(angles_deg), "course") as shown:
        for a in angles_deg:
            out[int(a)] = _angular_course(scene, int(a), speed, repeats, seed, params, hook)
            shown.update(1)
    return out


# ---------------------------------------------------------------- files

_SPIKE_COLUMNS = tuple(f"spikes_{name}" for name in neural.NEURONS)


def write_rows(path, header, rows) -> None:
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(header)
        out.writerows(rows)


def write_course_csv(path, course: Course, repeat=0) -> None:
    """Per-frame potentials, spikes and switch outcome of one repeat's own course."""
    n = int(course.frames[repeat])
    header = ("frame", *neural.NEURONS, *_SPIKE_COLUMNS, "pattern", "collision",
              "stimulus_x_m", "stimulus_y_m", "gap_cm")
    rows = ([f, *(f"{v:.6f}" for v in course.potentials[repeat, f]),
             *course.spikes[repeat, f].tolist(), neural.Pattern(course.pattern[repeat, f]).name,
             int(course.collision[repeat, f]), *(f"{v:.5f}" for v in course.stimulus_xy[repeat, f]),
             f"{100 * course.gap_m[repeat, f]:.3f}"] for f in range(n))
    write_rows(path, header, rows)
