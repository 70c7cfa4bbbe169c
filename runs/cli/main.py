"""The ``synvis`` command line."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from runs.errors import UserError

__all__ = ["main"]


def _cmd_video(args) -> int:
    from runs.execution.outputs import writable_dir
    from runs.experiments.video import run_video

    params = _vision_params(args.model, profile_of(args)["vision"])
    if not pathlib.Path(args.file).is_file():
        raise UserError(f"video file not found: {args.file!r}")
    writable_dir(args.out)
    if args.fps is not None:
        from runs.cli import checks

        checks.number("--fps", args.fps, 1, 1000)
    info = run_video(args.file, args.out, params, native=args.native, fps=args.fps)
    print(f"{info['frames']} frames ({info['size'][0]} x {info['size'][1]}, "
          f"{info['fps']:g} fps from {info['fps_source']}), "
          f"spikes {info['spikes']}, confirmed collisions {info['collisions']}")
    print(f"wrote {info['csv']}, {info['json']} and {info['png']}")
    return 0


def _vision_params(model, overrides=None):
    import neural

    try:
        return neural.with_overrides(neural.VisionParams(model=model), overrides or {})
    except ValueError as error:
        raise UserError(str(error)) from None


def profile_of(args) -> dict:
    """The --profile's {"trial": ..., "vision": ...} (runs.profile), a user error if unknown."""
    from runs.fidelity.profile import DEFAULT_PROFILE, load_profile

    try:
        return load_profile(getattr(args, "profile", None) or DEFAULT_PROFILE)
    except ValueError as error:
        raise UserError(str(error)) from None


def profile_argument(parser) -> None:
    from runs.fidelity.profile import DEFAULT_PROFILE, PROFILES

    parser.add_argument("--profile", help=f"modelling profile: {', '.join(PROFILES)} "
                                          f"(default {DEFAULT_PROFILE}; README, Modelling choices)")


def _cmd_bench(args) -> int:
    from runs import bench

    from runs.cli import checks
    from runs.execution.outputs import writable_file
    from runs.execution.progress import announce_compile

    what = args.what
    if args.plot and what != "all":
        raise UserError("--plot needs 'synvis bench all'")
    checks.positive_seconds("--seconds", args.seconds, 600.0)
    checks.integer("--frames", args.frames, 1, 1_000_000)
    if args.json:
        writable_file(args.json, "--json")
    if args.plot:
        writable_file(args.plot, "--plot", (".png",))
    announce_compile()
    if what == "all":
        result = bench.bench_all(seconds=args.seconds, frames=args.frames, plot=args.plot)
        print(bench.format_all(result), flush=True)
    elif what == "neural":
        result = bench.main_neural(seconds=args.seconds)
    elif what == "logging":
        from runs.bench.logging_cost import bench_logging, format_logging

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


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="synvis",
        description="Synthetic neural vision system (LGMD1, LGMD2, DSN-R, DSN-L) "
                    "for simulated Colias micro-robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    video = sub.add_parser("video", help="run the neurons on a recorded video")
    video.add_argument("file", help="a video file OpenCV can read")
    video.add_argument("--out", required=True, help="output folder")
    video.add_argument("--native", action="store_true",
                       help="keep the video's size instead of resizing to 99 x 72")
    video.add_argument("--model", default="lgmds+dsns", help="model variant")
    video.add_argument("--fps", type=float,
                       help="the frame rate the time constants use (default: the file's own)")
    profile_argument(video)
    video.set_defaults(run=_cmd_video)

    from runs.cli import fidelity as cli_fidelity
    from runs.cli import openloop
    from runs.cli import trials as cli_trials

    cli_trials.register(sub)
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
    from runs.execution.stopping import Interrupted, handle_signals

    args = _parser().parse_args(argv)
    try:
        with handle_signals():
            return args.run(args)
    except UserError as error:
        print(f"synvis: error: {error}", file=sys.stderr)
        return 2
    except Interrupted as stop:
        print(f"synvis: {stop.message}", file=sys.stderr)
        return stop.exit_code
    except KeyboardInterrupt:
        print("synvis: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
