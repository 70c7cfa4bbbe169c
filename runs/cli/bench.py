"""``synvis bench``: the kernels alone, the whole loop alone and in lockstep, Table II."""

from __future__ import annotations

import pathlib

from runs.errors import UserError

__all__ = ["register"]

WHAT = ("all", "neural", "render", "loop", "batch", "table", "logging", "target", "compile")

#: Alternating rounds of "target" and "compile" unless --rounds says.
ROUNDS = {"target": 3, "compile": 1}


def _checked(args) -> None:
    from runs.cli import checks
    from runs.outputs import writable_file

    if args.plot and args.what != "all":
        raise UserError("--plot needs 'synvis bench all'")
    checks.positive_seconds("--seconds", args.seconds, 600.0)
    checks.integer("--frames", args.frames, 1, 1_000_000)
    checks.integer("--trials", args.trials, 1, 64)
    checks.integer("--table-seeds", args.table_seeds, 1, 100)
    checks.number("--table-minutes", args.table_minutes, 0.01, 24 * 60, " minutes")
    checks.integer("--workers", args.workers, 1, 1024)
    checks.integer("--rounds", args.rounds, 1, 20)
    if args.json:
        writable_file(args.json, "--json")
    if args.plot:
        writable_file(args.plot, "--plot", (".png",))


def _table(args, seeds=None) -> dict:
    from runs.bench.batch import bench_table

    seeds = args.table_seeds if seeds is None else seeds
    return bench_table(args.table_minutes, seeds, args.workers)


def _tables(args):
    """'all' times Table II at 1 seed, then at --table-seeds when that is more."""
    yield _table(args, 1)
    if args.table_seeds > 1:
        yield _table(args)


def _cmd_bench(args) -> int:
    from runs import bench
    from runs.bench import batch as bench_batch
    from runs.outputs import dumps_json
    from runs.execution.progress import announce_compile

    if args.trials is None:
        from runs.experiments.batch import BATCH_TRIALS

        args.trials = BATCH_TRIALS
    if args.rounds is None:
        args.rounds = ROUNDS.get(args.what, 1)
    _checked(args)
    what = args.what
    if what != "compile":  # that one compiles afresh in child processes, with caches of its own
        announce_compile()
    if what == "all":
        result = bench.bench_all(seconds=args.seconds, frames=args.frames, plot=args.plot,
                                 trials=args.trials, table=lambda: _tables(args))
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
    elif what == "batch":
        result = {"batch": bench_batch.bench_batch(trials=args.trials, frames=args.frames,
                                                   seconds=args.seconds)}
        print(bench_batch.format_batch(result["batch"]), flush=True)
    elif what == "table":
        result = {"table": _table(args)}
        print(bench_batch.format_table(result["table"]), flush=True)
    elif what == "target":
        from runs.bench.target import bench_target, format_target

        result = {"target": bench_target(rounds=args.rounds, seconds=args.seconds,
                                         frames=min(args.frames, 300), trials=args.trials,
                                         progress=lambda line: print(line, flush=True))}
        print(format_target(result["target"]), flush=True)
    elif what == "compile":
        from runs.bench.compile import bench_compile, format_compile

        result = {"compile": bench_compile(rounds=args.rounds,
                                           progress=lambda line: print(line, flush=True))}
        print(format_compile(result["compile"]), flush=True)
    else:
        result = {"loop": bench.bench_loop(bench.COUNTS, args.frames)}
        print(bench.format_loop(result["loop"]), flush=True)
    if args.json:
        from runs.provenance import provenance

        pathlib.Path(args.json).write_text(dumps_json({**result, "provenance": provenance()},
                                                      indent=2))
        print(f"wrote {args.json}")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def register(subparsers) -> None:
    bench = subparsers.add_parser("bench", help="throughput of the kernels, the loop and Table II")
    bench.add_argument("what", nargs="?", default="all", choices=WHAT,
                       help="all (default); batch: trials in lockstep; table: the whole "
                            "Table II on the local pool; target: the portable kernels against "
                            "kernels compiled for this host; compile: a cold first run's "
                            "compile of the demo's kernels, in child processes")
    bench.add_argument("--seconds", type=float, default=1.0, help="timing budget per figure")
    bench.add_argument("--frames", type=int, default=600,
                       help="closed-loop frames timed per robot count")
    bench.add_argument("--trials", type=int, default=None,
                       help="trials stepped in lockstep by 'batch' (default: as many as "
                            "runs.execution.parallel deals a batch at most, 12)")
    bench.add_argument("--table-minutes", type=float, default=60.0,
                       help="simulated minutes a trial of 'table' (default 60)")
    bench.add_argument("--table-seeds", type=int, default=1,
                       help="seeds a row of 'table' (default 1; the paper's table has 1); "
                            "'all' times 1 seed, then N")
    bench.add_argument("--workers", type=int, default=2,
                       help="local worker processes of 'table' (default 2)")
    bench.add_argument("--rounds", type=int, default=None,
                       help="alternating rounds of 'target' (default 3) and 'compile' (default 1)")
    bench.add_argument("--plot", help="write robot-frames/s against robots and image size (PNG)")
    bench.add_argument("--json", help="also write the figures as one JSON object")
    bench.set_defaults(run=_cmd_bench)
