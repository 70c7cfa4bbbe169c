"""The fidelity commands of ``synvis``: explain, calibrate, sensitivity."""

from __future__ import annotations

import pathlib
import sys

from runs.errors import UserError
from runs.execution.stopping import Interrupted

__all__ = ["register"]


def _check_runner(args) -> None:
    from runs.cli import checks

    checks.runner(args.workers, args.scheduler, prefix="--")


def _require(module: str, extra: str) -> None:
    """Fail before any work when an optional library is missing."""
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise UserError(f"this command needs {module}: pip install 'synvis[{extra}]'")


def _cmd_explain(args) -> int:
    import arena
    from runs.outputs import dumps_json, remove_stale
    from runs.fidelity import explain

    if args.rules not in arena.RULE_SET_NAMES:
        raise UserError(f"unknown rule set {args.rules!r}; choose one of "
                        f"{', '.join(arena.RULE_SET_NAMES)}")
    out = pathlib.Path(args.dir)
    summary, rows = explain.load_onsets(out, args.rules)
    _out_dir(out)  # explain writes its figure beside the trial's files
    if args.counterfactual and not 1 <= args.frames <= 900:
        raise UserError(f"--frames must be in [1, 900], got {args.frames}")
    fired = _replay(out, summary, rows, args.frames) if args.counterfactual else None
    stats = explain.summarise(rows, fired)
    title = (f"{summary['model']}, {summary['robots']} robots, {summary['speed_cm_s']:g} cm/s, "
             f"{summary['minutes']:g} min, seed {summary['seed']}: avoidance onsets by "
             f"{args.rules} class")
    print(explain.format_summary(stats, title))
    png = out / "explain.png"
    explain.plot_explain(rows, stats, png, title)
    (out / "explain.json").write_text(dumps_json(stats, indent=1))
    if fired is None:  # an older replay would read as this run's
        remove_stale(out, ("counterfactual.csv",))
    print(f"wrote {png} and {out / 'explain.json'}"
          + (f" and {out / 'counterfactual.csv'}" if fired is not None else ""))
    return 0


def _replay(out, summary, rows, frames_back):
    import csv

    from runs.experiments.counterfactual import SCENES, replay_config, replay_onsets

    path = out / "frames.parquet"
    if not path.is_file():
        raise UserError(f"{str(path)!r} not found: --counterfactual needs the per-frame poses "
                        f"(run 'synvis arena' without --no-frames)")
    from runs.fidelity.explain import load_poses

    poses = load_poses(out, summary["robots"])
    onsets = [(int(r["frame"]), int(r["robot"])) for r in rows]
    from runs.execution.progress import announce_compile, bar

    announce_compile()
    with bar(frames_back, "frame", desc=f"replaying {len(onsets)} onsets") as shown:
        fired = replay_onsets(replay_config(summary), poses, onsets, frames_back,
                              progress=lambda k: shown.update(1))
    with open(out / "counterfactual.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(("frame", "robot", "class", *SCENES))
        for (frame, robot), row, flags in zip(onsets, rows, fired):
            writer.writerow((frame, robot, row["class"], *(int(f) for f in flags)))
    return fired


def _cmd_calibrate(args) -> int:
    import time

    from runs.fidelity import calibrate
    from runs.fidelity import calibrate_report
    from runs.fidelity.bank import BankSpec
    from runs.fidelity.claims import claim_families, claim_names
    from runs.execution.parallel import executor
    from runs.outputs import write_json_atomic
    from runs.cli import checks

    _require("optuna", "calibrate")
    _check_runner(args)
    if not 1 <= args.trials <= 100_000:
        raise UserError(f"--trials must be in [1, 100000], got {args.trials}")
    from runs.experiments.trial import TrialConfig

    checks.field("--seed", args.seed, TrialConfig, "seed")  # one range for every seed
    try:
        spec = BankSpec(repeats=args.repeats, seed=args.seed)
    except ValueError as error:
        raise checks.relabel(error, {"repeats": "--repeats", "seed": "--seed"}) from None
    names = claim_names(spec)
    without = checks.names("--without", args.without, names) if args.without else ()
    out = _out_dir(args.out)
    from runs.execution.progress import announce_compile

    announce_compile()
    t0 = time.perf_counter()

    def progress(k):
        bar.update(k - bar.n)
        if bar.disable and k % calibrate.ROUND == 0:
            print(f"[{k}/{args.trials}] candidates evaluated", file=sys.stderr, flush=True)

    stopped = None
    from runs.execution.progress import bar as candidates_bar

    with candidates_bar(args.trials, "candidate") as bar:
        try:
            jobs = -(-min(calibrate.ROUND, args.trials) // calibrate.JOB)  # a round's jobs
            with executor(args.workers, args.scheduler, jobs=jobs) as pool:
                records = calibrate.search(args.trials, args.seed, spec, pool, progress=progress,
                                           without=without)
        except Interrupted as stop:
            stopped, records = stop, getattr(stop, "records", [])
    if not records:
        raise stopped or UserError("no candidate was evaluated")
    write_json_atomic(out / "candidates.json", records)
    files = calibrate_report.write_outputs(out, records, names, args.seed, without)
    chosen = calibrate.best(records)
    literal = records[0]["claims_by_tracking"]["literal"]
    families = len(claim_families(names))
    print(f"{len(records)} candidates in {time.perf_counter() - t0:.0f} s: of {families} "
          f"open-loop claims the literal profile meets {calibrate.family_score(literal):.2f}, "
          f"the best candidate {calibrate.family_score(chosen['claims']):.2f} "
          f"({sum(literal[n][0] for n in names)} and "
          f"{sum(chosen['claims'][n][0] for n in names)} of {len(names)} checks)")
    print("wrote " + ", ".join(files.values()))
    if stopped is not None:
        print(f"synvis: {stopped.message}; the report covers those", file=sys.stderr)
        return stopped.exit_code
    return 0


def _cmd_sensitivity(args) -> int:
    import time

    from runs.fidelity import sensitivity_report
    from runs.cli.profiles import profile_of
    from runs.cli.settings import trial_config
    from runs.fidelity.table import MODELS
    from runs.cli import checks

    _require("SALib", "sensitivity")
    _check_runner(args)
    models = checks.names("--models", args.models, MODELS) if args.models else MODELS
    if not 2 <= args.trajectories <= 1000:
        raise UserError(f"--trajectories must be in [2, 1000], got {args.trajectories}")
    profile = profile_of(args)
    labels = {"robots": "--robots", "speed_cm_s": "--speed", "minutes": "--minutes",
              "seed": "--seed"}
    base = trial_config(labels, **{**profile["trial"], "robots": args.robots,
                                   "speed_cm_s": args.speed, "minutes": args.minutes,
                                   "seed": args.seed, "vision": profile["vision"]})
    out = _out_dir(args.out)
    t0 = time.perf_counter()
    results = sensitivity_report.run_screening(out, models, args.trajectories, args.seed, base,
                                               args.workers, args.scheduler, args.resume)
    files = sensitivity_report.write_outputs(out, results, args.seed)
    trials = sum(len(s) for _, s in results.values())
    print(pathlib.Path(files["md"]).read_text())
    print(f"{trials} trials in {time.perf_counter() - t0:.0f} s; wrote " + ", ".join(files.values()))
    return 0


def _out_dir(path) -> pathlib.Path:
    from runs.outputs import writable_dir

    return writable_dir(path)


def register(sub) -> None:
    """Add explain (and the other fidelity commands) to the synvis subcommands."""
    from runs.experiments.counterfactual import REPLAY_FRAMES

    ex = sub.add_parser("explain", help="what triggered each class of avoidance in a trial")
    ex.add_argument("dir", help="a 'synvis arena --out' folder")
    ex.add_argument("--rules", default="strict", help="the labelling rule set (strict, video)")
    ex.add_argument("--counterfactual", action="store_true",
                    help="replay the frames before each onset without the other robots and "
                         "with plain walls (needs frames.parquet)")
    ex.add_argument("--frames", type=int, default=REPLAY_FRAMES,
                    help=f"frames replayed before each onset (default {REPLAY_FRAMES})")
    ex.set_defaults(run=_cmd_explain)

    cal = sub.add_parser("calibrate", help="search Table 1's ranges for the open-loop claims")
    cal.add_argument("--out", required=True, help="output folder")
    cal.add_argument("--trials", type=int, default=1024,
                     help="candidates to evaluate (default 1024, about 15 min on 2 cores)")
    cal.add_argument("--seed", type=int, default=0, help="sampler and bank seed (default 0)")
    cal.add_argument("--repeats", type=int, default=3,
                     help="repeats of each open-loop course (default 3)")
    cal.add_argument("--without", nargs="+", metavar="CHECK",
                     help="checks the objective leaves out (still reported), e.g. "
                          "own_run_dsns_silent")
    cal.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    cal.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    cal.set_defaults(run=_cmd_calibrate)

    from runs.cli.profiles import profile_argument

    sen = sub.add_parser("sensitivity", help="Morris screening of SR1 and SR2 (SALib)")
    sen.add_argument("--out", required=True, help="output folder")
    sen.add_argument("--trajectories", type=int, default=8,
                     help="Morris trajectories per model (default 8: 360 trials in all)")
    sen.add_argument("--minutes", type=float, default=10.0,
                     help="simulated minutes per trial (default 10)")
    sen.add_argument("--robots", type=int, default=4, help="robots per trial (default 4)")
    sen.add_argument("--speed", type=float, default=10.0, help="speed in cm/s (default 10)")
    sen.add_argument("--seed", type=int, default=1,
                     help="the seed of every trial and of the design (default 1)")
    sen.add_argument("--models", nargs="+", help="model variants (default: all three)")
    sen.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    sen.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:port)")
    sen.add_argument("--resume", action="store_true", help="skip trials already in --out")
    profile_argument(sen)
    sen.set_defaults(run=_cmd_sensitivity)
