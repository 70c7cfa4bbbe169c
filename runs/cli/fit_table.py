"""``synvis fit-table``: the closed-loop search for Table II (a fit, labelled as one),
and ``--confirm``, its chosen points held out."""

from __future__ import annotations

import pathlib
import sys
import time

from runs.cli import checks
from runs.errors import UserError

__all__ = ["register"]

#: Flags of the search and of --confirm, each refused by the other (argparse dest: flag).
_SEARCH = {"trials": "--trials", "seed": "--seed", "rungs": "--rungs", "eta": "--eta",
           "round": "--round", "train_seeds": "--train-seeds", "storage": "--storage"}
_CONFIRM = {"minutes": "--minutes", "seeds": "--seeds", "repeats": "--repeats",
            "points": "--points"}


def _require_optuna() -> None:
    import importlib.util

    if importlib.util.find_spec("optuna") is None:
        raise UserError("this command needs optuna: pip install 'synvis[calibrate]'")


def _refuse(args, flags, what) -> None:
    for dest, flag in flags.items():
        if getattr(args, dest) is not None:
            raise UserError(f"{flag} is a setting of {what}")


def _schedule(args):
    from runs.fidelity import fit_table_space as space
    from runs.fidelity.fit_table import Schedule

    default = Schedule()
    minutes = checks.numbers("--rungs", args.rungs or list(default.minutes), 0, 1440, " min")
    if 0 in minutes or list(minutes) != sorted(minutes):
        raise UserError(f"--rungs must be increasing numbers of minutes above 0, "
                        f"got {' '.join(f'{m:g}' for m in minutes)}")
    rungs = len(space.TRAINING_SEEDS) // space.RUNG_SEEDS
    if len(minutes) > rungs:
        raise UserError(f"--rungs takes at most {rungs} rungs, got {len(minutes)}")
    return Schedule(
        minutes=minutes,
        seeds=checks.integer("--train-seeds", _given(args.train_seeds, default.seeds), 1,
                             space.RUNG_SEEDS),
        eta=checks.integer("--eta", _given(args.eta, default.eta), 2, 100),
        round=checks.integer("--round", _given(args.round, default.round), 1, 10_000))


def _given(value, default):
    return default if value is None else value


def _storage(args, out: pathlib.Path) -> str:
    return args.storage or f"sqlite:///{out.resolve() / 'study.db'}"


def _check_study(url: str, name: str, schedule) -> None:
    """The storage opens, and a study already in it was started with this schedule."""
    import optuna

    from runs.fidelity.fit_table import storage

    try:
        names = [s.study_name for s in optuna.get_all_study_summaries(storage(url))]
    except Exception as error:  # SQLAlchemy's errors: a bad URL, an unwritable file
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise UserError(f"--storage {url!r} cannot be opened: {reason}") from None
    if name in names:
        held = optuna.load_study(study_name=name, storage=storage(url)).user_attrs
        if held.get("schedule") not in (None, schedule.as_attrs()):
            s = held["schedule"]
            raise UserError(
                f"study {name!r} in {url} was started with --rungs "
                f"{' '.join(f'{m:g}' for m in s['minutes'])} --train-seeds {s['seeds']} "
                f"--eta {s['eta']} --round {s['round']}: give the same, or another --study")


def _cmd_fit_table(args) -> int:
    from runs.outputs import writable_dir

    _require_optuna()
    checks.runner(args.workers, args.scheduler, prefix="--")
    if args.confirm:
        _refuse(args, _SEARCH, "the search, not of --confirm")
        return _confirm(args)
    _refuse(args, _CONFIRM, "--confirm")
    trials = checks.integer("--trials", _given(args.trials, 256), 0, 100_000)
    seed = checks.integer("--seed", _given(args.seed, 0), 0, 2**31 - 1)
    if not args.study:
        raise UserError("--study must be a name, got ''")
    schedule = _schedule(args)
    out = pathlib.Path(args.out)
    if out.exists() and not out.is_dir():
        writable_dir(out)  # the one-line error for a file given as the folder
    url = _storage(args, out)
    if args.storage:
        _check_study(url, args.study, schedule)
    elif (out / "study.db").is_file():
        _check_study(url, args.study, schedule)
    writable_dir(out)
    return _search(args, out, url, trials, seed, schedule)


def _search(args, out, url, trials, seed, schedule) -> int:
    from runs.execution.progress import announce_compile, bar
    from runs.execution.stopping import Interrupted, RunFailed
    from runs.fidelity import fit_table, fit_table_report

    study = fit_table.open_study(url, args.study, seed, schedule)
    fit_table.reclaim(study)
    announce_compile()
    t0, stopped, added = time.perf_counter(), None, []
    with bar(trials, "candidate") as shown:
        def told(c):
            added.append(c["number"])
            shown.update(1)
            if shown.disable:
                print(f"[{len(added)}/{trials}] {_line(c)}", file=sys.stderr, flush=True)

        try:
            fit_table.search(study, trials, schedule, out,
                             {"workers": args.workers, "scheduler": args.scheduler}, told)
        except (Interrupted, RunFailed) as stop:
            stopped = stop
    wall = time.perf_counter() - t0
    fit_table.record_run(study, len(added), wall, args.workers, args.scheduler)
    files = fit_table_report.write_outputs(out, study, url)
    rate = f" ({3600 * len(added) / wall:.0f} an hour)" if added else ""
    print(f"{len(added)} candidates added in {wall:.0f} s{rate}; the study holds "
          f"{len(fit_table_report.records(study))}: see {files['report']}")
    print("wrote " + ", ".join(files.values()))
    if stopped is not None:  # as main prints them, after the files
        line = stopped.message if isinstance(stopped, Interrupted) else f"error: {stopped}"
        print(f"synvis: {line}", file=sys.stderr)
        return stopped.exit_code
    return 0


def _line(c) -> str:
    if c["metrics"] is None:
        return f"candidate #{c['number']}: infeasible, blind in the open-loop looming check"
    parts = ", ".join(f"{r} margin {m['margin']:+.1f} pp, RMSE {m['rmse']:.1f} pp"
                      for r, m in c["metrics"].items())
    bad = [k for k, v in c["constraints"].items() if v > 0]
    return (f"candidate #{c['number']} (rung {c['rung']}, {c['minutes']:g} min): {parts}"
            + (f"; infeasible ({', '.join(bad)})" if bad else ""))


def _confirm(args) -> int:
    from runs.execution.progress import announce_compile
    from runs.fidelity import fit_table_confirm
    from runs.outputs import writable_dir

    minutes = checks.number("--minutes", _given(args.minutes, 60.0), 1e-3, 1440, " min")
    seeds = checks.integer("--seeds", _given(args.seeds, 5), 1, 100)
    repeats = checks.integer("--repeats", _given(args.repeats, 3), 1, 50)
    if args.points is not None:
        checks.names("--points", args.points, args.points)  # no point twice
    try:
        points = fit_table_confirm.load_points(args.out, args.points)
    except ValueError as error:
        raise UserError(f"--points: {error}" if args.points else str(error)) from None
    writable_dir(pathlib.Path(args.out) / "confirm")
    announce_compile()
    t0 = time.perf_counter()
    files = fit_table_confirm.confirm(args.out, points, minutes, seeds, repeats,
                                      {"workers": args.workers, "scheduler": args.scheduler})
    print(pathlib.Path(files["report"]).read_text())
    print(f"{len(points)} points in {time.perf_counter() - t0:.0f} s; wrote "
          + ", ".join(files.values()))
    return 0


def register(sub) -> None:
    """Add fit-table to the synvis subcommands."""
    fit = sub.add_parser("fit-table", help="search the whole space for Table II's rates "
                                           "(a fit to Table II; --confirm holds it out)")
    fit.add_argument("--out", required=True, help="output folder (the study, trials, report)")
    fit.add_argument("--trials", type=int, help="candidates to add (default 256)")
    fit.add_argument("--seed", type=int, help="the sampler's seed (default 0)")
    fit.add_argument("--storage", help="an Optuna RDB URL (default sqlite:///OUT/study.db)")
    fit.add_argument("--study", default="fit-table", help="the study's name (default fit-table)")
    fit.add_argument("--rungs", type=float, nargs="+", metavar="MIN",
                     help="simulated minutes a trial at each rung (default 2 6 20)")
    fit.add_argument("--train-seeds", dest="train_seeds", type=int,
                     help="training seeds a rung (default 1)")
    fit.add_argument("--eta", type=int, help="1/eta of a rung goes on to the next (default 3)")
    fit.add_argument("--round", type=int, help="candidates asked together (default 24)")
    fit.add_argument("--confirm", action="store_true",
                     help="run the chosen points as a full Table II on the confirmation seeds")
    fit.add_argument("--minutes", type=float, help="--confirm: minutes a trial (default 60)")
    fit.add_argument("--seeds", type=int,
                     help="--confirm: confirmation seeds, from 2001 (default 5)")
    fit.add_argument("--repeats", type=int,
                     help="--confirm: repeats of each open-loop course (default 3)")
    fit.add_argument("--points", nargs="+",
                     help="--confirm: the points (default: every chosen one; also literal, "
                          "calibrated)")
    fit.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    fit.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    fit.set_defaults(run=_cmd_fit_table)
