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
import contextlib
import math
import pathlib
import time
from dataclasses import dataclass

import numpy as np

import arena
import neural
import render
from runs.errors import UserError
from runs.execution.progress import announce_compile, bar
from runs.experiments.pipeline import Eye, Sight
from runs.experiments.trial import TrialConfig

__all__ = [
    "ANGLES_DEG",
    "GRID_SPEEDS_CM_S",
    "PATTERNS",
    "Course",
    "Scene",
    "angular_sweep",
    "openloop_grid",
    "register",
    "run_course",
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


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class Scene:
    """Geometry and look of the open-loop stage. A *gap* is shell to shell."""

    observer_x_m: float = 0.06
    """Observer centre, near the arena's left end and facing +x, so that about
    60 cm of the long axis lie in front of it."""
    observer_y_m: float = 0.275
    arena_width_m: float = 0.70
    arena_height_m: float = 0.55
    robot_radius_m: float = 0.02
    far_gap_m: float = 0.50
    """Looming starts, recession ends, this far ahead."""
    near_gap_m: float = 0.04
    """Looming and angular approaches stop, recession starts, at this gap: one
    body length, as a stimulus robot driven on a course stops short of the
    observer. Closer than ~3 cm the disc fills the view and even a 3 cm/s
    approach fires the LGMDs (30 spikes at a 1 cm gap), which the paper's
    very slow looming does not."""
    crossing_m: float = 0.175
    """Distance from the observer's centre to the path of a translation."""
    crossing_margin_m: float = 0.01
    """A translation starts and ends with its shell this far outside the field of view."""
    angular_gap_m: float = 0.45
    """Angular approaches start at this gap."""
    start_jitter_m: float = 0.01
    """Uniform +- jitter of each repeat's start (of its far end, for recession)."""
    crossing_jitter_m: float = 0.02
    """Uniform +- jitter of each repeat's crossing distance."""
    # the look of the closed-loop arena (runs.experiments.trial.TrialConfig's defaults)
    fps: float = TrialConfig.fps
    camera_noise: float = TrialConfig.camera_noise
    """Sensor noise, gray levels (standard deviation)."""
    texture: str = TrialConfig.texture
    texture_period_m: float = TrialConfig.texture_period_m
    wall_dark: float = TrialConfig.wall_dark
    wall_light: float = TrialConfig.wall_light
    robot_gray: float = TrialConfig.robot_gray

    def __post_init__(self):
        for name in ("robot_radius_m", "far_gap_m", "crossing_m", "angular_gap_m", "fps",
                     "texture_period_m", "arena_width_m", "arena_height_m"):
            if not _finite(getattr(self, name)) or getattr(self, name) <= 0:
                raise ValueError(f"{name} must be a number > 0, got {getattr(self, name)!r}")
        for name in ("near_gap_m", "crossing_margin_m", "start_jitter_m", "crossing_jitter_m",
                     "camera_noise"):
            if not _finite(getattr(self, name)) or getattr(self, name) < 0:
                raise ValueError(f"{name} must be a number >= 0, got {getattr(self, name)!r}")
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


def _check_speed(speed_cm_s) -> float:
    if not _finite(speed_cm_s) or not MIN_SPEED_CM_S <= speed_cm_s <= MAX_SPEED_CM_S:
        raise ValueError(f"speed must be in [{MIN_SPEED_CM_S:g}, {MAX_SPEED_CM_S:g}] cm/s, "
                         f"got {speed_cm_s!r}")
    return float(speed_cm_s)


def _check_repeats(repeats) -> int:
    if isinstance(repeats, bool) or not isinstance(repeats, (int, np.integer)) \
            or not 1 <= repeats <= MAX_REPEATS:
        raise ValueError(f"repeats must be an int in [1, {MAX_REPEATS}], got {repeats!r}")
    return int(repeats)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**31:
        raise ValueError(f"seed must be an int in [0, 2**31), got {seed!r}")
    return int(seed)


def _check_pattern(pattern) -> str:
    if pattern not in PATTERNS:
        raise ValueError(f"unknown pattern {pattern!r}; choose one of {', '.join(PATTERNS)}")
    return pattern


def _vision_params(model, fps, vision=None) -> neural.VisionParams:
    # names an unknown model or override
    return neural.with_overrides(neural.VisionParams(model=model, fps=fps), dict(vision or {}))


# ---------------------------------------------------------------- paths


def _unit_jitter(rng, repeats):
    """(R, 2) uniform draws in [-1, 1), one row a repeat, so repeat r's jitter
    does not depend on how many repeats are drawn."""
    return rng.uniform(-1.0, 1.0, (repeats, 2))


def _straight_paths(scene, pattern, repeats, rng):
    """(R, 2) starts and ends of the observer-frame paths (x ahead, y to the left)."""
    u = _unit_jitter(rng, repeats)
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


def _sample_path(starts, ends, speed_cm_s, fps):
    """(R, T, 2) positions at constant speed, resting at the end; (R,) own frame counts."""
    lengths = np.linalg.norm(ends - starts, axis=1)
    step = speed_cm_s / 100.0 / fps
    frames = np.ceil(lengths / step).astype(np.int64) + 1  # the last frame is at the end
    travelled = np.minimum(np.arange(frames.max())[None, :] * step, lengths[:, None])
    unit = (ends - starts) / np.maximum(lengths, 1e-12)[:, None]
    return starts[:, None, :] + travelled[:, :, None] * unit[:, None, :], frames


# ---------------------------------------------------------------- simulation


def _noise_keys(entropy, repeats) -> list[int]:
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
    keys = _noise_keys(entropy, repeats)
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
    pattern, speed = _check_pattern(pattern), _check_speed(speed_cm_s)
    repeats, seed = _check_repeats(repeats), _check_seed(seed)
    params = _vision_params(model, scene.fps, vision)
    entropy = (seed, _OPENLOOP, PATTERNS.index(pattern), _speed_key(speed))
    rng = np.random.default_rng(entropy)
    starts, ends = _straight_paths(scene, pattern, repeats, rng)
    local, frames = _sample_path(starts, ends, speed, scene.fps)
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
                                + scene.start_jitter_m * _unit_jitter(rng, repeats)[:, 0])
    near = np.full(repeats, float(scene.centre_distance(scene.near_gap_m)))
    zero = np.zeros(repeats)
    local, frames = _sample_path(np.stack([far, zero], 1), np.stack([near, zero], 1),
                                 speed, scene.fps)
    xy = local + scene.observer_xy  # world frame: along +x from the observer
    heading = -math.radians(angle_deg)
    return _simulate(scene, f"angular {angle_deg:+d}", speed, heading, xy, frames, params,
                     entropy, seed, hook)


def openloop_grid(patterns=PATTERNS, speeds=GRID_SPEEDS_CM_S, repeats=10, seed=0,
                  model="lgmds+dsns", scene: Scene | None = None, hook=None,
                  vision=None) -> dict:
    """Fig. 5: ``{(pattern, speed_cm_s): Course}`` over every pattern and speed."""
    for p in patterns:
        _check_pattern(p)
    for s in speeds:
        _check_speed(s)
    courses = [(p, float(s)) for s in speeds for p in patterns]
    out = {}
    with bar(len(courses), "course") as shown:
        for p, s in courses:
            out[(p, s)] = run_course(p, s, repeats, seed, model, scene, hook, vision)
            shown.update(1)
    return out


def angular_sweep(angles_deg=ANGLES_DEG, speed_cm_s=DEFAULT_SPEED_CM_S, repeats=10, seed=0,
                  model="lgmds+dsns", scene: Scene | None = None, hook=None,
                  vision=None) -> dict:
    """Fig. 6: ``{angle_deg: Course}``, straight approaches from each angle off the axis.

    Positive angles come from the observer's left (counter-clockwise of its heading).
    """
    scene = scene or Scene()
    speed, repeats, seed = _check_speed(speed_cm_s), _check_repeats(repeats), _check_seed(seed)
    params = _vision_params(model, scene.fps, vision)
    for a in angles_deg:
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or not -90 < a < 90:
            raise ValueError(f"angles must be whole degrees in (-90, 90), got {a!r}")
    out = {}
    with bar(len(angles_deg), "course") as shown:
        for a in angles_deg:
            out[int(a)] = _angular_course(scene, int(a), speed, repeats, seed, params, hook)
            shown.update(1)
    return out


# ---------------------------------------------------------------- files

_SPIKE_COLUMNS = ("spikes_LGMD1", "spikes_LGMD2", "spikes_DSN-R", "spikes_DSN-L")


def _write_rows(path, header, rows) -> None:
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
    _write_rows(path, header, rows)


def _count_rows(prefix, course):
    return ([*prefix, r, *course.counts[r].tolist()] for r in range(course.repeats))


def _summary(course) -> str:
    means = course.counts.mean(axis=0)
    return "  ".join(f"{name} {m:6.1f}" for name, m in zip(neural.NEURONS, means))


def _checked_args(args) -> Scene:
    """Check every value before any work or any file; returns the scene."""
    if getattr(args, "pattern", None) is not None:
        _check_pattern(args.pattern)
    if args.speed is not None:
        _check_speed(args.speed)
    _check_repeats(args.repeats)
    _check_seed(args.seed)
    _vision_params(args.model, Scene().fps, _profile_vision(args))
    if not _finite(args.stop_gap) or not 0 <= args.stop_gap < 40:
        raise ValueError(f"stop gap must be in [0, 40) cm, got {args.stop_gap!r}")
    from runs.execution.outputs import writable_dir, writable_file

    if args.rerun:
        writable_file(args.rerun, "--rerun", (".rrd",))
    writable_dir(args.out)
    return Scene(near_gap_m=args.stop_gap / 100.0)


def _profile_vision(args) -> dict:
    from runs.cli import profile_of

    return profile_of(args)["vision"]


def _run_single(args, scene, out) -> list:
    from runs.recording.plots import plot_potentials, plot_spike_boxes

    speed = DEFAULT_SPEED_CM_S if args.speed is None else args.speed
    with _recorder(args, scene) as hook:
        course = run_course(args.pattern, speed, args.repeats, args.seed, args.model, scene, hook,
                            _profile_vision(args))
    n = int(course.frames[0])
    write_course_csv(out / "course.csv", course)
    plot_potentials(out / "course.png", course.potentials[0, :n], course.spikes[0, :n],
                    course.params, title=f"{args.pattern}, {speed:g} cm/s, {args.model} "
                                         f"(repeat 0, seed {args.seed})")
    _write_rows(out / "spikes.csv", ("repeat", *neural.NEURONS), _count_rows((), course))
    plot_spike_boxes(out / "spikes.png", course.counts,
                     title=f"{args.pattern}, {speed:g} cm/s: spikes a course "
                           f"({course.repeats} repeats)")
    print(f"{args.pattern} at {speed:g} cm/s, mean spikes a course: {_summary(course)}")
    return ["course.csv", "course.png", "spikes.csv", "spikes.png"]


def _run_all(args, scene, out) -> list:
    from runs.recording.plots import plot_potential_grid, plot_spike_grid

    with _recorder(args, scene) as hook:
        grid = openloop_grid(PATTERNS, GRID_SPEEDS_CM_S, args.repeats, args.seed, args.model,
                             scene, hook, _profile_vision(args))
    rows = (row for (p, s), c in grid.items() for row in _count_rows((p, f"{s:g}"), c))
    _write_rows(out / "spikes.csv", ("pattern", "speed_cm_s", "repeat", *neural.NEURONS), rows)
    plot_spike_grid(out / "fig5.png", {k: c.counts for k, c in grid.items()},
                    PATTERNS, GRID_SPEEDS_CM_S, title=f"{args.model}, {args.repeats} repeats")
    fastest = GRID_SPEEDS_CM_S[-1]
    courses = [grid[(p, fastest)] for p in PATTERNS]
    plot_potential_grid(out / "fig4.png", [(f"{c.label}, {fastest:g} cm/s",
                                            c.potentials[0, :c.frames[0]],
                                            c.spikes[0, :c.frames[0]]) for c in courses],
                        courses[0].params)
    for (p, s), c in grid.items():
        print(f"{p:>9} {s:4g} cm/s: {_summary(c)}")
    return ["spikes.csv", "fig5.png", "fig4.png"]


def _cmd_openloop(args) -> int:
    t0 = time.perf_counter()
    out = pathlib.Path(args.out)
    try:
        if args.all == (args.pattern is not None):
            raise ValueError("give either --pattern P or --all")
        if args.all and args.speed is not None:
            raise ValueError(f"--speed {args.speed:g} does not go with --all, which runs "
                             f"{', '.join(f'{s:g}' for s in GRID_SPEEDS_CM_S)} cm/s")
        scene = _checked_args(args)
    except ValueError as error:
        raise UserError(str(error)) from None
    announce_compile()
    names = _run_all(args, scene, out) if args.all else _run_single(args, scene, out)
    print(f"wrote {', '.join(str(out / n) for n in names)} "
          f"in {time.perf_counter() - t0:.1f} s")
    return 0


def _cmd_angular(args) -> int:
    from runs.recording.plots import plot_angular

    t0 = time.perf_counter()
    out = pathlib.Path(args.out)
    try:
        scene = _checked_args(args)
    except ValueError as error:
        raise UserError(str(error)) from None
    announce_compile()
    with _recorder(args, scene) as hook:
        sweep = angular_sweep(ANGLES_DEG, args.speed, args.repeats, args.seed, args.model,
                              scene, hook, _profile_vision(args))
    out.mkdir(parents=True, exist_ok=True)
    rows = (row for a, c in sweep.items() for row in _count_rows((a,), c))
    _write_rows(out / "angular.csv", ("angle_deg", "repeat", *neural.NEURONS), rows)
    angles = list(sweep)
    plot_angular(out / "angular.png", angles, np.stack([sweep[a].counts for a in angles]),
                 title=f"angular approach, {args.speed:g} cm/s, {args.model}, "
                       f"{args.repeats} repeats (+ = from the left)")
    for a, c in sweep.items():
        print(f"{a:+4d} deg: {_summary(c)}")
    print(f"wrote {out / 'angular.csv'} and {out / 'angular.png'} "
          f"in {time.perf_counter() - t0:.1f} s")
    return 0


def _common(parser) -> None:
    parser.add_argument("--repeats", type=int, default=10, help="repeats a course (default: 10)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the path jitter and the camera noise (default: 0)")
    parser.add_argument("--model", default="lgmds+dsns",
                        help="model variant: lgmds+dsns (default), lgmd1+lgmd2, lgmd2")
    parser.add_argument("--stop-gap", type=float, default=100 * Scene.near_gap_m,
                        help="gap between the shells where approaches stop and recessions "
                             "start, cm (default: %(default)g)")
    parser.add_argument("--out", required=True, help="output folder")
    from runs.cli import profile_argument

    profile_argument(parser)
    parser.add_argument("--rerun", metavar="FILE.rrd",
                        help="record repeat 0 of every course for the Rerun viewer")
    parser.add_argument("--rerun-every", dest="rerun_every", type=int, default=1, metavar="K",
                        help="log images every K-th frame; scalars every frame (default 1)")


@contextlib.contextmanager
def _recorder(args, scene):
    """The --rerun hook (repeat 0 of each course), or None; closed at the end."""
    if not args.rerun:
        yield None
        return
    from runs.recording.rerun_log import course_recorder

    walls = np.ascontiguousarray(arena.arena_walls(scene.arena_width_m, scene.arena_height_m))
    config = {k: v for k, v in vars(args).items() if k != "run"}
    try:
        hook = course_recorder(args.rerun, walls, config,
                               _vision_params(args.model, scene.fps, _profile_vision(args)),
                               every=args.rerun_every)
    except ValueError as error:
        raise UserError(str(error)) from None
    try:
        yield hook
    finally:
        hook.close()
        print(f"wrote {args.rerun}")


def register(subparsers) -> None:
    """Add ``openloop`` and ``angular`` to the ``synvis`` subcommands."""
    op = subparsers.add_parser("openloop", help="open-loop robot tests (paper Figs. 4-5)")
    op.add_argument("--pattern", help=f"stimulus path: {', '.join(PATTERNS)}")
    op.add_argument("--speed", type=float, default=None,
                    help=f"stimulus speed, cm/s (default: {DEFAULT_SPEED_CM_S:g})")
    op.add_argument("--all", action="store_true",
                    help="every pattern at " + ", ".join(f"{s:g}" for s in GRID_SPEEDS_CM_S)
                         + " cm/s (Fig. 5 grid, Fig. 4 at the fastest)")
    _common(op)
    op.set_defaults(run=_cmd_openloop)

    an = subparsers.add_parser("angular", help="angular approaches, -60 to +60 degrees (Fig. 6)")
    an.add_argument("--speed", type=float, default=DEFAULT_SPEED_CM_S,
                    help=f"stimulus speed, cm/s (default: {DEFAULT_SPEED_CM_S:g})")
    _common(an)
    an.set_defaults(run=_cmd_angular)
