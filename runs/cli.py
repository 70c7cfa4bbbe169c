"""The ``synvis`` command line."""

from __future__ import annotations

import argparse
import contextlib
import json
import pathlib
import sys

from runs.errors import UserError

__all__ = ["main"]


def _cmd_video(args) -> int:
    from runs.video import run_video

    params = _vision_params(args.model, profile_of(args)["vision"])
    info = run_video(args.file, args.out, params, native=args.native)
    print(f"{info['frames']} frames ({info['size'][0]} x {info['size'][1]}), "
          f"spikes {info['spikes']}, confirmed collisions {info['collisions']}")
    print(f"wrote {info['csv']} and {info['png']}")
    return 0


def _vision_params(model, overrides=None):
    import neural

    try:
        return neural.with_overrides(neural.VisionParams(model=model), overrides or {})
    except ValueError as error:
        raise UserError(str(error)) from None


def profile_of(args) -> dict:
    """The --profile's {"trial": ..., "vision": ...} (runs.profile), a user error if unknown."""
    from runs.profile import DEFAULT_PROFILE, load_profile

    try:
        return load_profile(getattr(args, "profile", None) or DEFAULT_PROFILE)
    except ValueError as error:
        raise UserError(str(error)) from None


def profile_argument(parser) -> None:
    from runs.profile import DEFAULT_PROFILE, PROFILES

    parser.add_argument("--profile", help=f"modelling profile: {', '.join(PROFILES)} "
                                          f"(default {DEFAULT_PROFILE}; README, Modelling choices)")


def _cmd_bench(args) -> int:
    from runs import bench

    what = args.what
    if args.plot and what != "all":
        raise UserError("--plot needs 'synvis bench all'")
    if what == "all":
        result = bench.bench_all(seconds=args.seconds, frames=args.frames, plot=args.plot)
        print(bench.format_all(result), flush=True)
    elif what == "neural":
        result = bench.main_neural(seconds=args.seconds)
    elif what == "logging":
        from runs.bench_logging import bench_logging, format_logging

        result = {"logging": bench_logging()}
        print(format_logging(result["logging"]), flush=True)
    elif what == "render":
        result = {"render": bench.bench_render_sizes(bench.COUNTS, bench.SIZES, args.seconds)}
        print(bench.format_render(result["render"]), flush=True)
    else:
        result = {"loop": bench.bench_loop(bench.COUNTS, args.frames)}
        print(bench.format_loop(result["loop"]), flush=True)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def _cmd_demo(args) -> int:
    from runs import demo
    from runs.settings import trial_config

    profile = profile_of(args)
    fields = {**demo.DEMO.to_dict(), **profile["trial"], "vision": profile["vision"]}
    config = trial_config(**fields)
    with _observed(args, config) as observer:
        demo.run_demo(args.out, observer=observer, layers_of=_layers_of(args), config=config)
    return 0


@contextlib.contextmanager
def _observed(args, config):
    """The trial observer of --rerun / --video, closed at the end; None without them
    (then nothing is imported and the trial pays nothing)."""
    parts = []
    try:
        if args.video:
            from runs.trial_video import trial_observer as video_observer

            parts.append(video_observer(args.video, config, robot=args.rerun_robot))
        if args.rerun:
            from runs.rerun_log import trial_observer

            parts.append(trial_observer(args.rerun, config, robot=args.rerun_robot,
                                        every=args.rerun_every))
    except ValueError as error:
        for part in parts:
            part.close()
        raise UserError(str(error)) from None
    if not parts:
        yield None
        return

    def observer(trial):
        for part in parts:
            part(trial)

    try:
        yield parts[0] if len(parts) == 1 else observer
    finally:
        for part in parts:
            part.close()
    print("wrote " + " and ".join(path for path in (args.rerun, args.video) if path))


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
    parser.add_argument("--video", metavar="FILE.mp4",
                        help="write the arena from above beside the robot's view (mp4v)")


TRIAL_OPTIONS = {  # CLI destination -> TrialConfig field
    "model": "model", "robots": "robots", "speed": "speed_cm_s", "minutes": "minutes",
    "seed": "seed", "texture": "texture",
}


def _settings(args, allowed_extra=()) -> tuple[dict, dict]:
    """Merge defaults < TOML file < explicit flags; returns (trial fields, command options)."""
    from runs.settings import load_toml

    file = {}
    if args.config:
        allowed = set(TRIAL_OPTIONS.values()) | set(TRIAL_OPTIONS) | set(allowed_extra)
        file = load_toml(args.config, allowed)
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
        else:
            options[key] = value
    for dest, field in TRIAL_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is not None:
            trial[field] = value
    for dest in allowed_extra:
        value = getattr(args, dest, None)
        if value is not None:
            options[dest] = value
    vision = {**profile["vision"], **file.get("vision", {})}
    if vision:
        trial["vision"] = vision
    return trial, options


def _cmd_arena(args) -> int:
    from runs.arena_run import run_arena
    from runs.settings import trial_config

    fields, _ = _settings(args)
    config = trial_config(**fields)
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


def _cmd_table(args) -> int:
    import dataclasses
    import time

    from runs.settings import trial_config
    from runs.table import MODELS, ROBOTS, SPEEDS, run_table

    fields, options = _settings(args, ("seeds", "first_seed", "workers", "scheduler", "models",
                                       "robot_counts", "speeds"))
    base = trial_config(**{k: v for k, v in fields.items()
                           if k not in ("model", "robots", "speed_cm_s", "seed")})
    minutes = fields.get("minutes", base.minutes)
    seeds = options.get("seeds", 1)
    models = tuple(options.get("models", MODELS))
    for model in models:
        trial_config(**{**dataclasses.asdict(base), "vision": dict(base.vision), "model": model})
    if not isinstance(seeds, int) or seeds < 1:
        raise UserError(f"seeds must be an int >= 1, got {seeds!r}")
    first_seed = options.get("first_seed", 1)
    if not isinstance(first_seed, int) or not 0 <= first_seed < 2**31 - seeds:
        raise UserError(f"first_seed must be an int >= 0, got {first_seed!r}")
    t0 = time.perf_counter()
    rows, files = run_table(args.out, minutes=minutes, seeds=seeds, first_seed=first_seed,
                            workers=options.get("workers"), scheduler=options.get("scheduler"),
                            resume=args.resume, base=base, models=models,
                            robots=tuple(options.get("robot_counts", ROBOTS)),
                            speeds=tuple(options.get("speeds", SPEEDS)))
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


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="synvis",
        description="Synthetic neural vision system (LGMD1, LGMD2, DSN-R, DSN-L) "
                    "for simulated Colias micro-robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="the main job on an embedded default")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    profile_argument(demo)
    _observer_arguments(demo)
    demo.set_defaults(run=_cmd_demo)

    video = sub.add_parser("video", help="run the neurons on a recorded video")
    video.add_argument("file", help="a video file OpenCV can read")
    video.add_argument("--out", required=True, help="output folder")
    video.add_argument("--native", action="store_true",
                       help="keep the video's size instead of resizing to 99 x 72")
    video.add_argument("--model", default="lgmds+dsns", help="model variant")
    profile_argument(video)
    video.set_defaults(run=_cmd_video)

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

    from runs import cli_fidelity, openloop

    openloop.register(sub)
    cli_fidelity.register(sub)

    bench = sub.add_parser("bench", help="throughput of the kernels")
    bench.add_argument("what", nargs="?", default="all",
                       choices=("all", "neural", "render", "loop", "logging"))
    bench.add_argument("--seconds", type=float, default=1.0, help="timing budget per figure")
    bench.add_argument("--frames", type=int, default=600,
                       help="closed-loop frames timed per robot count")
    bench.add_argument("--plot", help="write robot-frames/s against robots and image size (PNG)")
    bench.add_argument("--json", help="also write the figures as one JSON object")
    bench.set_defaults(run=_cmd_bench)
    return parser


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except UserError as error:
        print(f"synvis: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("synvis: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
