"""``synvis openloop`` and ``synvis angular``: the open-loop tests on the command line."""

from __future__ import annotations

import contextlib
import pathlib
import time

import numpy as np

import arena
import neural
from runs.errors import UserError
from runs.execution.progress import announce_compile, bar
from runs.experiments.openloop import (ANGLES_DEG, DEFAULT_SPEED_CM_S, GRID_SPEEDS_CM_S,
                                       PATTERNS, angular_sweep, check_pattern, check_repeats,
                                       check_seed, check_speed, openloop_grid, run_course,
                                       vision_params, write_course_csv, write_rows)
from runs.experiments.stage import Scene, is_finite_number

__all__ = ["register"]


def _count_rows(prefix, course):
    return ([*prefix, r, *course.counts[r].tolist()] for r in range(course.repeats))


def _summary(course) -> str:
    means = course.counts.mean(axis=0)
    return "  ".join(f"{name} {m:6.1f}" for name, m in zip(neural.NEURONS, means))


#: The flag of each value the open-loop checks name by its key.
_FLAGS = {"speed": "--speed", "repeats": "--repeats", "seed": "--seed", "model": "--model"}


def _checked_args(args) -> Scene:
    """Check every value before any work or any file; returns the scene. A bad value
    is a UserError naming its flag."""
    from runs.cli.checks import relabel

    try:
        if getattr(args, "pattern", None) is not None:
            try:
                check_pattern(args.pattern)
            except ValueError as error:
                raise ValueError(f"--pattern: {error}") from None
        if args.speed is not None:
            check_speed(args.speed)
        check_repeats(args.repeats)
        check_seed(args.seed)
        vision_params(args.model, Scene().fps, _profile_vision(args))
        _check_stop_gap(args.stop_gap)
        if args.rerun:
            from runs.recording.observers import check_every

            check_every(args.rerun_every)
    except ValueError as error:
        raise relabel(error, _FLAGS) from None
    from runs.outputs import writable_dir, writable_file

    if args.rerun:
        writable_file(args.rerun, "--rerun", (".rrd",))
    writable_dir(args.out)
    return Scene(near_gap_m=args.stop_gap / 100.0)


def _check_stop_gap(gap_cm) -> None:
    """--stop-gap, in cm, within the range the stage takes for its near gap: from the
    field's own low bound to below the gaps where the courses start."""
    from runs.experiments.fields import field_meta

    stage = Scene()
    low = 100 * field_meta(Scene, "near_gap_m")["range"][0]
    high = 100 * min(stage.far_gap_m, stage.angular_gap_m)
    if not is_finite_number(gap_cm) or not low <= gap_cm < high:
        raise ValueError(f"--stop-gap must be in [{low:g}, {high:g}) cm, got {gap_cm!r}")


def _profile_vision(args) -> dict:
    from runs.cli.profiles import profile_of

    return profile_of(args)["vision"]


#: What openloop writes with --pattern and with --all: each removes the other's.
_SINGLE_FILES = ("course.csv", "course.png", "spikes.csv", "spikes.png")
_GRID_FILES = ("spikes.csv", "fig5.png", "fig4.png")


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
    write_rows(out / "spikes.csv", ("repeat", *neural.NEURONS), _count_rows((), course))
    plot_spike_boxes(out / "spikes.png", course.counts,
                     title=f"{args.pattern}, {speed:g} cm/s: spikes a course "
                           f"({course.repeats} repeats)")
    print(f"{args.pattern} at {speed:g} cm/s, mean spikes a course: {_summary(course)}")
    return list(_SINGLE_FILES)


def _run_all(args, scene, out) -> list:
    from runs.recording.plots import plot_potential_grid, plot_spike_grid

    with _recorder(args, scene) as hook, _pool(args, hook) as pool:
        grid = openloop_grid(PATTERNS, GRID_SPEEDS_CM_S, args.repeats, args.seed, args.model,
                             scene, hook, _profile_vision(args), pool, progress=bar)
    rows = (row for (p, s), c in grid.items() for row in _count_rows((p, f"{s:g}"), c))
    write_rows(out / "spikes.csv", ("pattern", "speed_cm_s", "repeat", *neural.NEURONS), rows)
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
    return list(_GRID_FILES)


def _cmd_openloop(args) -> int:
    t0 = time.perf_counter()
    out = pathlib.Path(args.out)
    try:
        if args.all == (args.pattern is not None):
            raise ValueError("give either --pattern P or --all")
        if args.all and args.speed is not None:
            raise ValueError(f"--speed {args.speed:g} does not go with --all, which runs "
                             f"{', '.join(f'{s:g}' for s in GRID_SPEEDS_CM_S)} cm/s")
        if args.all:
            from runs.cli import checks

            checks.runner(args.workers, args.scheduler, "--")
        elif args.workers is not None or args.scheduler:
            raise ValueError("--workers and --scheduler go with --all")
        scene = _checked_args(args)
    except ValueError as error:
        raise UserError(str(error)) from None
    announce_compile()
    names = _run_all(args, scene, out) if args.all else _run_single(args, scene, out)
    from runs.outputs import remove_stale

    remove_stale(out, [n for n in (*_SINGLE_FILES, *_GRID_FILES) if n not in names])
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
                              scene, hook, _profile_vision(args), progress=bar)
    out.mkdir(parents=True, exist_ok=True)
    rows = (row for a, c in sweep.items() for row in _count_rows((a,), c))
    write_rows(out / "angular.csv", ("angle_deg", "repeat", *neural.NEURONS), rows)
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
    from runs.cli.profiles import profile_argument

    profile_argument(parser)
    parser.add_argument("--rerun", metavar="FILE.rrd",
                        help="record repeat 0 of every course for the Rerun viewer")
    parser.add_argument("--rerun-every", dest="rerun_every", type=int, default=1, metavar="K",
                        help="log images every K-th frame; scalars every frame (default 1)")


@contextlib.contextmanager
def _pool(args, hook):
    """The workers of --all (none when --rerun records in this process)."""
    if hook is not None:
        yield None
        return
    from runs.execution.parallel import executor

    with executor(args.workers, args.scheduler, jobs=len(GRID_SPEEDS_CM_S)) as pool:
        yield pool


@contextlib.contextmanager
def _recorder(args, scene):
    """The --rerun hook (repeat 0 of each course), or None; closed at the end."""
    if not args.rerun:
        yield None
        return
    from runs.recording.rerun_observers import course_recorder

    walls = np.ascontiguousarray(arena.arena_walls(scene.arena_width_m, scene.arena_height_m))
    config = {k: v for k, v in vars(args).items() if k != "run"}
    try:
        hook = course_recorder(args.rerun, walls, config,
                               vision_params(args.model, scene.fps, _profile_vision(args)),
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
    op.add_argument("--workers", type=int,
                    help="with --all: local worker processes, a speed each (default: every core)")
    op.add_argument("--scheduler", help="with --all: a Dask scheduler address (tcp://host:port)")
    _common(op)
    op.set_defaults(run=_cmd_openloop)

    an = subparsers.add_parser("angular", help="angular approaches, -60 to +60 degrees (Fig. 6)")
    an.add_argument("--speed", type=float, default=DEFAULT_SPEED_CM_S,
                    help=f"stimulus speed, cm/s (default: {DEFAULT_SPEED_CM_S:g})")
    _common(an)
    an.set_defaults(run=_cmd_angular)
