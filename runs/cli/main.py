"""The ``synvis`` command line."""

from __future__ import annotations

import argparse
import pathlib
import sys

from runs.cli.profiles import profile_argument, profile_of
from runs.errors import UserError

__all__ = ["main"]


def _cmd_video(args) -> int:
    from runs.execution.progress import announce_compile, bar
    from runs.experiments.video import check_video, run_video
    from runs.outputs import writable_dir

    from runs.cli import checks

    params = _vision_params(args.model, profile_of(args)["vision"])
    if not pathlib.Path(args.file).is_file():
        raise UserError(f"video file not found: {args.file!r}")
    if args.fps is not None:
        checks.number("--fps", args.fps, 1, 1000)
    check_video(args.file)
    writable_dir(args.out)  # the last check: it makes the folder
    announce_compile()
    info = run_video(args.file, args.out, params, native=args.native, fps=args.fps,
                     progress=bar)
    print(f"{info['frames']} frames ({info['size'][0]} x {info['size'][1]}, "
          f"{info['fps']:g} fps from {info['fps_source']}), "
          f"spikes {info['spikes']}, confirmed collisions {info['collisions']}")
    print(f"wrote {info['csv']}, {info['json']} and {info['png']}")
    return 0


def _vision_params(model, overrides=None):
    import neural

    from runs.cli.checks import relabel

    try:
        return neural.with_overrides(neural.VisionParams(model=model), overrides or {})
    except ValueError as error:
        raise relabel(error, {"model": "--model"}) from None


class _Parser(argparse.ArgumentParser):
    """One line for a bad command line, as for every other bad input (the usage is
    one ``--help`` away); its subcommands' parsers are of this class too."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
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
    from runs.cli import fit_table as cli_fit_table
    from runs.cli import openloop
    from runs.cli import bench as cli_bench
    from runs.cli import reproduce as cli_reproduce
    from runs.cli import trials as cli_trials

    cli_trials.register(sub)
    openloop.register(sub)
    cli_fidelity.register(sub)
    cli_fit_table.register(sub)
    cli_bench.register(sub)
    cli_reproduce.register(sub)

    return parser


def main(argv=None) -> int:
    from runs.execution.stopping import Interrupted, RunFailed, handle_signals

    args = _parser().parse_args(argv)
    try:
        with handle_signals():
            return args.run(args)
    except UserError as error:
        print(f"synvis: error: {error}", file=sys.stderr)
        return 2
    except RunFailed as failure:  # a worker died, a result could not be written
        print(f"synvis: error: {failure}", file=sys.stderr)
        return failure.exit_code
    except Interrupted as stop:
        print(f"synvis: {stop.message}", file=sys.stderr)
        return stop.exit_code
    except KeyboardInterrupt:
        print("synvis: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
