"""The ``synvis`` command line."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from runs.errors import UserError

__all__ = ["main"]


def _cmd_video(args) -> int:
    from runs.video import run_video

    params = _vision_params(args.model)
    info = run_video(args.file, args.out, params, native=args.native)
    print(f"{info['frames']} frames ({info['size'][0]} x {info['size'][1]}), "
          f"spikes {info['spikes']}, confirmed collisions {info['collisions']}")
    print(f"wrote {info['csv']} and {info['png']}")
    return 0


def _vision_params(model):
    import neural

    try:
        return neural.VisionParams(model=model)
    except ValueError as error:
        raise UserError(str(error)) from None


def _cmd_bench(args) -> int:
    results = {}
    what = args.what
    if what in ("neural", "all"):
        from runs.bench import main_neural

        results.update(main_neural(seconds=args.seconds))
    if what in ("render", "all"):
        results["render"] = _bench_render(args.seconds)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results, indent=2))
        print(f"wrote {args.json}")
    return 0


def _bench_render(seconds):
    from runs.bench_render import bench_render, format_rows

    rows = bench_render(seconds=seconds)
    print(format_rows(rows), flush=True)
    return rows


def _cmd_demo(args) -> int:
    from runs.demo import run_demo

    run_demo(args.out)
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="synvis",
        description="Synthetic neural vision system (LGMD1, LGMD2, DSN-R, DSN-L) "
                    "for simulated Colias micro-robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="the main job on an embedded default")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    demo.set_defaults(run=_cmd_demo)

    video = sub.add_parser("video", help="run the neurons on a recorded video")
    video.add_argument("file", help="a video file OpenCV can read")
    video.add_argument("--out", required=True, help="output folder")
    video.add_argument("--native", action="store_true",
                       help="keep the video's size instead of resizing to 99 x 72")
    video.add_argument("--model", default="lgmds+dsns", help="model variant")
    video.set_defaults(run=_cmd_video)

    bench = sub.add_parser("bench", help="throughput of the kernels")
    bench.add_argument("what", nargs="?", default="all", choices=("all", "neural", "render"))
    bench.add_argument("--seconds", type=float, default=1.0, help="timing budget per figure")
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
