"""Many trials: a local process pool or a Dask cluster, resumable.

The same trial function runs on either executor; a trial's result depends
only on its config, so the results are identical wherever it ran. Workers
get batches: trials that can share a render call (runs.experiments.batch)
run in lockstep, up to BATCH_TRIALS (12) a batch, as few batches as make a multiple of
the workers, each an equal share of the robot-frames (plan_batches); the
workers report their frames as they go (runs.execution.relay). Each finished
trial is written atomically to ``OUT/trials/<key>.json`` the moment its
batch arrives, and ``resume`` skips trials whose file is there, so an
interrupted experiment loses only the batches still running.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import os
import pathlib
import sys

from runs.errors import UserError
from runs.execution.outputs import write_json_atomic
from runs.execution.progress import announce_compile
from runs.execution.progress import bar as progress_bar
from runs.execution.relay import batch_progress, reporter
from runs.execution.stopping import Interrupted, stop_workers, worker_init
from runs.experiments.batch import BATCH_TRIALS, batch_key, run_batch
from runs.experiments.trial import TrialConfig, run_trial

__all__ = ["BATCH_TRIALS", "check_scheduler", "executor", "plan_batches", "read_trial",
           "run_many", "run_one", "run_trials", "trial_path", "write_json_atomic"]

def _summary_of(result) -> dict:
    summary = result.summary()
    summary["events"] = [list(e) for e in result.events]
    return summary


def run_one(config: dict) -> dict:
    """One trial alone: a config dict in, a summary dict out."""
    return _summary_of(run_trial(TrialConfig.from_dict(config)))


def run_many(configs: list[dict], report=None, index: int = 0) -> list[dict]:
    """The unit of work sent to a worker: a batch of config dicts (sharing
    runs.experiments.batch.batch_key) run in lockstep -> their summaries, in
    order. ``report``: a queue for (index, frames stepped) every few simulated
    seconds (runs.execution.relay)."""
    batch = [TrialConfig.from_dict(c) for c in configs]
    return [_summary_of(r) for r in run_batch(batch, progress=reporter(report, index))]


#: What the DSNs' Reichardt correlators add to a robot-frame (of the whole loop,
#: measured with synvis bench): batches of equal robot-frames then end together.
DSN_SHARE = 0.13


def plan_batches(configs, workers: int, largest: int = BATCH_TRIALS) -> list[list[TrialConfig]]:
    """Batches of ``configs`` for ``workers`` workers, the costliest first.

    Trials that can share a batch (batch_key) go into as many batches as it
    takes to hold ``largest`` trials at most, rounded up to a multiple of the
    workers: so large that Python's share of a frame is spread over many
    robots, and so many that the workers finish together. With three batches
    a worker or more (the pool then evens out the workers' loads by itself)
    the trials are dealt in the order of their vision and behaviour
    parameters into consecutive batches of an equal share of the cost, so
    that a batch holds few runs of equal parameters (one vision call and one
    controller call serve each); with fewer, costliest first to the batch
    with the least cost so far, so that the batches are equal."""
    trials = [_Trial(config) for config in configs]
    by_key: dict[tuple, list[_Trial]] = {}
    for trial in trials:
        by_key.setdefault(batch_key(trial.config), []).append(trial)
    batches = []
    for group in by_key.values():
        count = max(-(-len(group) // largest), workers)
        count = min(len(group), -(-count // workers) * workers)
        deal = _in_order if count >= 3 * workers else _balanced
        batches += deal(group, count, largest)
    batches.sort(key=lambda b: -sum(t.cost for t in b))
    return [[t.config for t in batch] for batch in batches]


class _Trial:
    """A config with what the planner reads of it, computed once."""

    def __init__(self, config: TrialConfig):
        self.config = config
        self.vision, self.behaviour = config.vision_params(), config.behaviour_params()
        self.params = repr((self.vision, self.behaviour))
        # robot-frames, weighted by what the vision system computes
        self.cost = config.robots * config.frames * (1.0 + DSN_SHARE * self.vision.uses_dsns)


def _in_order(group, count, largest):
    total = sum(t.cost for t in group)
    bins: list[list[_Trial]] = [[]]
    done = 0.0
    for trial in sorted(group, key=lambda t: (t.params, -t.cost)):
        # a new batch when this one holds its share, or holds ``largest``
        if bins[-1] and (len(bins[-1]) >= largest
                         or done + trial.cost / 2 > total * len(bins) / count):
            bins.append([])
        bins[-1].append(trial)
        done += trial.cost
    return bins


def _balanced(group, count, largest):
    bins: list[list[_Trial]] = [[] for _ in range(count)]
    load = [0.0] * count
    for trial in sorted(group, key=lambda t: (-t.cost, t.params)):
        # between equal loads, the batch with fewer trials of this speed, then of this
        # model: what the cost leaves out (a faster robot meets more events) is spread
        def rank(b):
            return (len(bins[b]) >= largest, round(load[b], 6),
                    sum(t.behaviour == trial.behaviour for t in bins[b]),
                    sum(t.vision == trial.vision for t in bins[b]))

        k = min(range(count), key=rank)
        bins[k].append(trial)
        load[k] += trial.cost
    return bins


def trial_path(out_dir, config: TrialConfig) -> pathlib.Path:
    return pathlib.Path(out_dir) / "trials" / f"{config.key}.json"


def read_trial(path: pathlib.Path) -> dict | None:
    """A finished trial's summary, or None (with a warning naming the file) when
    the file is empty or damaged: the trial is then computed again."""
    try:
        summary = json.loads(path.read_text())
        if isinstance(summary, dict) and "counts" in summary:
            return summary
        reason = "not a trial summary"
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        reason = str(error) or type(error).__name__
    print(f"synvis: warning: {path}: unreadable trial file ({reason}); running that trial "
          f"again", file=sys.stderr, flush=True)
    return None


def check_scheduler(scheduler: str) -> None:
    """A one-line error for an address Dask cannot parse, before any work."""
    bad = UserError(f"--scheduler must be an address like tcp://host:8786, got {scheduler!r}")
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise bad
    scheme, rest = scheduler.split("://", 1)
    if scheme == "inproc":  # a cluster inside this process (tests, notebooks)
        return
    host, _, port = rest.rpartition(":")
    if scheme not in ("tcp", "tls", "ws", "wss", "ucx") or not host or not port.isdigit() \
            or not 0 < int(port) < 65536:
        raise bad


@contextlib.contextmanager
def _dask_executor(scheduler: str):
    try:
        from distributed import Client
    except ImportError:
        raise UserError("--scheduler needs dask distributed: "
                        "python -m pip install -e '.[distributed]'") from None
    check_scheduler(scheduler)
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise UserError(f"cannot reach the Dask scheduler {scheduler!r}: {error}") from None
    pool = client.get_executor()
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False)  # cancels every future still on the cluster
        raise
    finally:
        client.close()


@contextlib.contextmanager
def executor(workers: int | None = None, scheduler: str | None = None):
    """A concurrent.futures executor: Dask's when ``scheduler`` is an address.

    On any exception (Ctrl-C included) the local workers are stopped at once
    rather than left to finish trials nobody will read."""
    if scheduler:
        with _dask_executor(scheduler) as pool:
            yield pool
        return
    if workers is None:
        workers = os.cpu_count() or 1
    if not isinstance(workers, int) or isinstance(workers, bool) or not 1 <= workers <= 1024:
        raise UserError(f"--workers must be an int in [1, 1024], got {workers!r}")
    pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                                  initargs=(os.getpid(),))
    try:
        yield pool
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown(wait=True)


def _line(summary) -> str:
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    return (f"{summary['model']}, {summary['robots']} robots, {summary['speed_cm_s']:g} cm/s, "
            f"seed {summary['seed']}: SR1 {pct(summary['sr1'])}, SR2 {pct(summary['sr2'])} "
            f"({summary['wall_seconds']:.0f} s)")


def _worker_count(workers, scheduler) -> int:
    """The local pool's size; a cluster's is not known here: this machine's cores."""
    if workers is not None and not scheduler:
        return workers
    return os.cpu_count() or 1


def run_trials(configs, out_dir, workers=None, scheduler=None, resume=False) -> list[dict]:
    """Run every config (skipping finished ones when ``resume``); summaries in config order."""
    configs = list(configs)
    results: dict[str, dict] = {}
    todo = []
    for config in {c.key: c for c in configs}.values():  # a repeated config runs once
        path = trial_path(out_dir, config)
        summary = read_trial(path) if resume and path.is_file() else None
        if summary is None:
            todo.append(config)
        else:
            results[config.key] = summary
    with progress_bar(len(configs), "trial") as bar:
        bar.update(len(configs) - len(todo))  # duplicates count as done
        if todo:
            announce_compile()
            # longest first, so that no worker is left with a long batch at the end
            batches = plan_batches(todo, _worker_count(workers, scheduler))
            with executor(workers, scheduler) as pool, \
                    batch_progress(bar, batches, local=not scheduler) as progress:
                futures = {pool.submit(run_many, [c.to_dict() for c in batch], progress.queue,
                                       k): k for k, batch in enumerate(batches)}
                try:
                    for future in cf.as_completed(futures):
                        k = futures[future]
                        for config, summary in zip(batches[k], future.result()):
                            write_json_atomic(trial_path(out_dir, config), summary)
                            results[config.key] = summary
                            if bar.disable:
                                print(f"[{len(results)}/{len(configs)}] {_line(summary)}",
                                      file=sys.stderr, flush=True)
                        progress.finished(k)
                except Interrupted as stop:
                    raise stop.with_message(
                        f"interrupted after {len(results)} of {len(configs)} trials; "
                        f"run again with --resume") from None
    return [results[c.key] for c in configs]
