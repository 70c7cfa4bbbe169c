"""The trial commands of ``synvis``: demo, arena and table."""

from __future__ import annotations

import contextlib
import pathlib

from runs.cli.profiles import profile_argument, profile_of
from runs.errors import UserError

__all__ = ["register"]


def _cmd_demo(args) -> int:
    from runs.execution.progress import announce_compile
    from runs.execution.warmup import compile_kernels
    from runs.experiments import demo
    from runs.outputs import writable_dir
    from runs.cli.settings import trial_config

    profile = profile_of(args)
    fields = {**demo.DEMO.to_dict(), **profile["trial"], "vision": profile["vision"]}
    config = trial_config(**fields)
    _check_observer(args, config)
    writable_dir(args.out)
    announce_compile()
    compile_kernels(config)  # a cold first run: on two cores
    with _observed(args, config) as observer:
        demo.run_demo(args.out, observer=observer, layers_of=_layers_of(args), config=config)
    return 0


def _check_observer(args, config) -> None:
    """The values and paths of --rerun / --video, before --out is made."""
    if not (args.rerun or args.video):
        return
    from runs.outputs import writable_file
    from runs.recording.observers import check_every, check_robot

    try:
        check_robot(args.rerun_robot, config)
        check_every(args.rerun_every)
    except ValueError as error:
        raise UserError(str(error)) from None
    _rerun_window(args.rerun_window)
    if args.video:
        writable_file(args.video, "--video", (".mp4",))
    if args.rerun:
        writable_file(args.rerun, "--rerun", (".rrd",))


@contextlib.contextmanager
def _observed(args, config):
    """The trial observer of --rerun / --video (checked by _check_observer), closed at
    the end; None without them (then nothing is imported and the trial pays nothing)."""
    from runs.execution.progress import trial_progress

    parts = [part for part in (trial_progress(config),) if part is not None]
    try:
        if args.video:
            from runs.recording.trial_video import trial_observer as video_observer

            parts.append(video_observer(args.video, config, robot=args.rerun_robot))
        if args.rerun:
            from runs.recording.rerun_observers import trial_observer

            parts.append(trial_observer(args.rerun, config, robot=args.rerun_robot,
                                        every=args.rerun_every,
                                        window=_rerun_window(args.rerun_window)))
    except (ValueError, UserError) as error:
        for part in parts:
            part.close()
        raise UserError(str(error)) from None
    if not parts:
        yield None
        return
    from runs.recording.observers import Observers

    observer = Observers(parts)
    try:
        yield observer
    finally:
        observer.close()
    if args.rerun or args.video:
        print("wrote " + " and ".join(path for path in (args.rerun, args.video) if path))


def _rerun_window(text):
    """--rerun-window START:END (simulated seconds) as (start, end), or None."""
    if text is None:
        return None
    start, colon, end = text.partition(":")
    try:
        if not colon:
            raise ValueError
        return float(start or 0.0), float(end or "inf")
    except ValueError:
        raise UserError(f"--rerun-window must be START:END in simulated seconds (e.g. 60:90), "
                        f"got {text!r}") from None


def _layers_of(args):
    """The robot whose layer maps a Rerun recording shows, or None."""
    return args.rerun_robot if args.rerun else None


def _observer_arguments(parser) -> None:
    parser.add_argument("--rerun", metavar="FILE.rrd",
                        help="record the trial for the Rerun viewer (open with: rerun FILE.rrd)")
    parser.add_argument("--rerun-robot", dest="rerun_robot", type=int, default=0, metavar="I",
                        help="the robot whose layer maps (and video view) are shown (default 0)")
    parser.add_argument("--rerun-every", dest="rerun_every", type=int, default=1, metavar="K",
                        help="log images every K-th frame; scalars every frame (default 1)")
    parser.add_argument("--rerun-window", dest="rerun_window", metavar="START:END",
                        help="record only simulated seconds START to END (e.g. 60:90)")
    parser.add_argument("--video", metavar="FILE.mp4",
                        help="write the arena from above beside the robot's view (mp4v)")


TRIAL_OPTIONS = {  # CLI destination -> TrialConfig field
    "model": "model", "robots": "robots", "speed": "speed_cm_s", "minutes": "minutes",
    "seed": "seed", "texture": "texture",
}


def _settings(args, allowed_extra=(), grid_hints=None) -> tuple[dict, dict, dict]:
    """Merge defaults < TOML file < explicit flags; returns (trial fields, command options,
    labels): labels name each setting as the user gave it, {key: flag or file key}.
    ``grid_hints``: {key: what to write instead} of the file keys a grid command refuses."""
    from runs.cli.settings import load_toml

    file, labels = {}, {}
    if args.config:
        allowed = set(TRIAL_OPTIONS.values()) | set(TRIAL_OPTIONS) | set(allowed_extra)
        file = load_toml(args.config, allowed)
        for key, hint in (grid_hints or {}).items():
            if key in file:
                raise UserError(f"{args.config}: {key!r} is a setting of one trial; "
                                f"a table runs a grid: write {hint}")
    profile = profile_of(args)
    trial = {**profile["trial"], **file.get("trial", {})}
    options = {}
    for key, value in file.items():
        if key in ("trial", "vision"):
            continue
        if key in TRIAL_OPTIONS.values():
            trial[key] = value
        elif key in TRIAL_OPTIONS:
            trial[TRIAL_OPTIONS[key]] = value
            labels[TRIAL_OPTIONS[key]] = key
        else:
            options[key] = value
    for dest, field in TRIAL_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is not None:
            trial[field] = value
            labels[field] = f"--{dest}"
    for dest in allowed_extra:
        value = getattr(args, dest, None)
        if value is not None:
            options[dest] = value
            labels[dest] = "--" + dest.replace("_", "-")
    vision = {**profile["vision"], **file.get("vision", {})}
    if vision:
        trial["vision"] = vision
    return trial, options, labels


def _cmd_arena(args) -> int:
    from runs.execution.progress import announce_compile
    from runs.execution.warmup import compile_kernels
    from runs.experiments.arena_run import run_arena
    from runs.outputs import writable_dir
    from runs.cli.settings import trial_config

    fields, _, labels = _settings(args)
    config = trial_config(labels, **fields)
    _check_observer(args, config)
    writable_dir(args.out)
    announce_compile()
    compile_kernels(config)
    with _observed(args, config) as observer:
        summary = run_arena(config, args.out, frames=not args.no_frames, observer=observer,
                            layers_of=_layers_of(args))
    _print_summary(summary)
    print(f"wrote {args.out}/summary.json and {args.out}/events.csv"
          + ("" if args.no_frames else f" and {args.out}/frames.parquet"))
    return 0


def _print_summary(summary) -> None:
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f}%"

    counts = ", ".join(f"{k} {v}" for k, v in summary["counts"].items())
    print(f"{summary['model']}, {summary['robots']} robots at {summary['speed_cm_s']:g} cm/s, "
          f"{summary['minutes']:g} min ({summary['frames']} frames) in "
          f"{summary['wall_seconds']:.1f} s")
    print(f"counts: {counts}")
    print(f"SR1 = AP/(AP+CwP) = {pct(summary['sr1'])}, "
          f"SR2 = ALR/(ALR+ATR+CwR) = {pct(summary['sr2'])}")


def _table_grid(fields, options, labels) -> dict:
    """The table's grid and runner settings, every value checked before any trial
    and named as the user gave it (``labels``, from _settings)."""
    from runs.cli import checks
    from runs.experiments.trial import TrialConfig
    from runs.fidelity.table import MODELS, ROBOTS, SPEEDS

    def label(key):
        return labels.get(key, key)

    seeds = checks.integer(label("seeds"), options.get("seeds", 1), 1, 100_000)
    last_seed = checks.field_range(TrialConfig, "seed")[1]
    grid = {
        "seeds": seeds,
        "first_seed": checks.field(label("first_seed"), options.get("first_seed", 1),
                                   TrialConfig, "seed", high=last_seed - (seeds - 1)),
        "models": checks.names(label("models"), options.get("models", list(MODELS)), MODELS),
        "robots": checks.listed(label("robot_counts"),
                                options.get("robot_counts", list(ROBOTS)), TrialConfig, "robots"),
        "speeds": checks.listed(label("speeds"), options.get("speeds", list(SPEEDS)),
                                TrialConfig, "speed_cm_s"),
        "workers": options.get("workers"),
        "scheduler": options.get("scheduler"),
        "minutes": fields.get("minutes", 1.0),  # TrialConfig's default
    }
    try:
        checks.runner(grid["workers"], grid["scheduler"])
    except UserError as error:  # the scheduler's check names the flag
        raise checks.relabel(error, {"workers": label("workers"),
                                     "--scheduler": label("scheduler")}) from None
    return grid


def _cmd_table(args) -> int:
    import time

    from runs.cli.checks import TABLE_HINTS, relabel
    from runs.outputs import writable_dir
    from runs.cli.settings import trial_config
    from runs.fidelity.table import run_table, table_configs

    fields, options, labels = _settings(args, ("seeds", "first_seed", "workers", "scheduler",
                                               "models", "robot_counts", "speeds"), TABLE_HINTS)
    base = trial_config(labels, **{k: v for k, v in fields.items()
                                   if k not in ("model", "robots", "speed_cm_s", "seed")})
    grid = _table_grid(fields, options, labels)
    try:  # every trial of the grid is a valid config before the first one starts
        table_configs(grid["minutes"], grid["seeds"], models=grid["models"],
                      robots=grid["robots"], speeds=grid["speeds"], base=base,
                      first_seed=grid["first_seed"])
    except ValueError as error:
        raise relabel(error, labels) from None
    writable_dir(args.out)
    t0 = time.perf_counter()
    rows, files = run_table(args.out, minutes=grid["minutes"], seeds=grid["seeds"],
                            first_seed=grid["first_seed"], workers=grid["workers"],
                            scheduler=grid["scheduler"], resume=args.resume, base=base,
                            models=grid["models"], robots=grid["robots"], speeds=grid["speeds"])
    print(pathlib.Path(files["md"]).read_text())
    print(f"{len(rows)} rows in {time.perf_counter() - t0:.1f} s; "
          f"wrote {files['md']}, {files['csv']}, {files['rules_csv']} and {files['png']}")
    return 0


def _trial_arguments(parser, minutes_default_help):
    parser.add_argument("--model", help="lgmds+dsns (default), lgmd1+lgmd2 or lgmd2")
    parser.add_argument("--robots", type=int, help="number of robots (default 4)")
    parser.add_argument("--speed", type=float, help="initial speed v_i in cm/s (default 6)")
    parser.add_argument("--minutes", type=float, help=minutes_default_help)
    parser.add_argument("--seed", type=int, help="random seed (default 0)")
    parser.add_argument("--texture", help="wall texture: stripes (default), checkers, random")
    parser.add_argument("--config", help="a TOML file with the same settings")
    profile_argument(parser)


def register(sub) -> None:
    """Add demo, arena and table to the synvis subcommands."""
    demo = sub.add_parser("demo", help="the main job on an embedded default")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    profile_argument(demo)
    _observer_arguments(demo)
    demo.set_defaults(run=_cmd_demo)

    arena_cmd = sub.add_parser("arena", help="one closed-loop arena trial")
    _trial_arguments(arena_cmd, "simulated minutes (default 1)")
    arena_cmd.add_argument("--out", required=True, help="output folder")
    arena_cmd.add_argument("--no-frames", action="store_true",
                           help="skip the per-frame records (frames.parquet)")
    _observer_arguments(arena_cmd)
    arena_cmd.set_defaults(run=_cmd_arena)

    table = sub.add_parser("table", help="the paper's Table II over many trials")
    table.add_argument("--minutes", type=float, help="simulated minutes per trial (default 1)")
    table.add_argument("--seeds", type=int, help="seeds per setting (default 1); rates pool them")
    table.add_argument("--first-seed", dest="first_seed", type=int,
                       help="the first seed (default 1): seeds first .. first + seeds - 1")
    table.add_argument("--out", required=True, help="output folder")
    table.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    table.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    table.add_argument("--resume", action="store_true", help="skip trials already in --out")
    table.add_argument("--models", nargs="+", help="model variants (default: all three)")
    table.add_argument("--robot-counts", dest="robot_counts", type=int, nargs="+",
                       help="robot counts (default: 4 7)")
    table.add_argument("--speeds", type=float, nargs="+", help="speeds in cm/s (default: 6 10)")
    table.add_argument("--config", help="a TOML file with the same settings")
    profile_argument(table)
    table.set_defaults(run=_cmd_table, texture=None)
