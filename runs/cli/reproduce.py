"""``synvis reproduce``: every part of the paper's evaluation, one report."""

from __future__ import annotations

import os
import pathlib

from runs.errors import UserError

__all__ = ["register"]


def _study(path) -> str | None:
    """The fit-table study folder of --study, checked to hold chosen points."""
    if path is None:
        return None
    from runs.fidelity.fit_table_confirm import load_points

    if not pathlib.Path(path).is_dir():
        raise UserError(f"--study {path!r}: no such folder (a synvis fit-table --out folder)")
    try:
        load_points(path)
    except ValueError as error:
        raise UserError(f"--study {path!r}: {error}") from None
    return str(path)


def _require(module: str, extra: str) -> None:
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise UserError(f"--budget paper needs {module}: pip install 'synvis[{extra}]'")


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.0f} minutes" if seconds < 5400 else f"{seconds / 3600:.1f} hours"


def _cmd_reproduce(args) -> int:
    import time

    from runs.cli import checks
    from runs.execution.progress import announce_compile
    from runs.outputs import writable_dir
    from runs.reproduce.budgets import BUDGETS, estimate_seconds
    from runs.reproduce.parts import Context
    from runs.reproduce.run import reproduce

    if args.budget not in BUDGETS:
        raise UserError(f"--budget: unknown budget {args.budget!r}; choose from "
                        f"{', '.join(BUDGETS)}")
    budget = BUDGETS[args.budget]
    checks.runner(args.workers, args.scheduler, "--")
    study = _study(args.study)
    if budget.sensitivity_trajectories:
        _require("SALib", "sensitivity")
    out = writable_dir(args.out)  # the last check: it makes the folder
    ctx = Context(out=out, budget=budget, workers=args.workers, scheduler=args.scheduler,
                  resume=args.resume, study=study)
    workers = args.workers or os.cpu_count() or 1
    points = 0
    if study and budget.confirm_minutes:
        from runs.fidelity.fit_table_confirm import load_points

        points = len(load_points(study))
    print(f"{budget.line()}")
    print(f"estimate: about {_minutes(estimate_seconds(budget, workers, points))} on "
          f"{workers} idle {'core' if workers == 1 else 'cores'} (shared ones take longer)"
          f"{', less the parts kept' if args.resume else ''}", flush=True)
    announce_compile()
    t0 = time.perf_counter()
    files = reproduce(ctx)
    print(f"done in {time.perf_counter() - t0:.0f} s; wrote {files['md']}, {files['html']}, "
          f"{files['figures']}/ and {files['timing']}")
    return 0


def register(sub) -> None:
    """Add reproduce to the synvis subcommands."""
    rep = sub.add_parser("reproduce", help="every part of the paper's evaluation, one report "
                                           "(report.md, report.html)")
    rep.add_argument("--out", required=True, help="output folder")
    rep.add_argument("--budget", default="quick",
                     help="quick (default: short trials, one seed, a few minutes on 2 cores) "
                          "or paper (the README's full budgets)")
    rep.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    rep.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    rep.add_argument("--resume", action="store_true",
                     help="keep the finished parts and trials in --out")
    rep.add_argument("--study", help="a synvis fit-table --out folder: its chosen points are "
                                     "confirmed (paper budget only)")
    rep.set_defaults(run=_cmd_reproduce)
