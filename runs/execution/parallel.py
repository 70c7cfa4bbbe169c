"""Many trials: a local process pool or a Dask cluster, resumable.

The same trial function runs on either executor; a trial's result depends
only on its config, so the results are identical wherever it ran. Workers
get batches: trials that can share a render call (runs.experiments.batch)
run in lockstep, up to BATCH_TRIALS (12) a batch, as few batches as make a multiple of
the workers, each an equal share of the robot-frames (plan_batches); the
workers report their frames as they go (runs.execution.relay). Each finished
trial is written atomically to ``OUT/trials/<key>.json`` the moment its
batch arrives, and ``resume`` skips trials whose file is there and holds
their config, so an interrupted experiment (or one a dead worker or an
unwritable file broke off) loses only the batches still running.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import os
import pathlib
import sys

from concurrent.futures.process import BrokenProcessPool

from runs.errors import UserError
from runs.execution.cluster import check_scheduler, dask_executor
from runs.execution.progress import announce_compile
from runs.execution.progress import bar as progress_bar
from runs.execution.relay import batch_progress, reporter
from runs.execution.stopping import Interrupted, RunFailed, death_of, stop_workers, worker_init
from runs.execution.warmup import compile_kernels
from runs.experiments.batch import BATCH_TRIALS, batch_key, run_batch
from runs.experiments.trial import TrialConfig, run_trial
from runs.outputs import write_json_atomic

__all__ = ["BATCH_TRIALS", "check_scheduler", "executor", "plan_batches", "read_trial",
           "run_many", "run_one", "run_trials", "trial_path"]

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


def read_trial(path: pathlib.Path, config: TrialConfig | None = None) -> dict | None:
    """A finished trial's summary, or None (with a warning naming the file) when
    the file is empty or damaged, or holds another trial's result than
    ``config``'s: the trial is then computed again."""
    try:
        summary = json.loads(path.read_text())
        if not isinstance(summary, dict) or "counts" not in summary:
            problem = "unreadable trial file (not a trial summary)"
        elif config is not None and (other := _foreign(summary.get("config"), config)):
            problem = other
        else:
            return summary
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        problem = f"unreadable trial file ({str(error) or type(error).__name__})"
    print(f"synvis: warning: {path}: {problem}; running that trial again", file=sys.stderr,
          flush=True)
    return None


def _foreign(stored, config: TrialConfig) -> str:
    """What is wrong with a trial file's config for ``config``
    ("holds another trial's result (seed 3, not 1)"); '' when it is config's."""
    if not isinstance(stored, dict):
        return "holds no trial config"
    wanted = json.loads(json.dumps(config.to_dict()))  # as a file gives it back
    differ = []
    for name in sorted(wanted.keys() | stored.keys()):
        held, want = stored.get(name), wanted.get(name)
        if held != want:
            differ.append(f"{name} {_shown(held)}, not {_shown(want)}")
    return f"holds another trial's result ({'; '.join(differ)})" if differ else ""


def _shown(value) -> str:
    return value if isinstance(value, str) else json.dumps(value)


@contextlib.contextmanager
def executor(workers: int | None = None, scheduler: str | None = None, jobs: int | None = None):
    """A concurrent.futures executor: Dask's when ``scheduler`` is an address.

    A local pool starts no more processes than ``jobs`` (the work it will get,
    when known) and says once that those beyond the cores share them. On any
    exception (Ctrl-C included) the local workers are stopped at once rather
    than left to finish trials nobody will read; a worker that died ends the
    run as a RunFailed saying how it died."""
    if scheduler:
        with dask_executor(scheduler) as pool:
            yield pool
        return
    pool = cf.ProcessPoolExecutor(max_workers=_pool_size(workers, jobs), initializer=worker_init,
                                  initargs=(os.getpid(),))
    try:
        yield pool
    except BrokenProcessPool:
        raise RunFailed(f"a worker process died ({death_of(stop_workers(pool))})") from None
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown(wait=True)


def _checked_workers(workers) -> int:
    """The local pool's size asked for (every core by default)."""
    if workers is None:
        return os.cpu_count() or 1
    if not isinstance(workers, int) or isinstance(workers, bool) or not 1 <= workers <= 1024:
        raise UserError(f"--workers must be an int in [1, 1024], got {workers!r}")
    return workers


def _pool_size(workers, jobs) -> int:
    cores = os.cpu_count() or 1
    workers = _checked_workers(workers)
    size = workers if jobs is None else max(1, min(workers, jobs))
    if size > cores:
        print(f"synvis: warning: --workers {workers}: {size} worker processes on {cores} "
              f"{'core' if cores == 1 else 'cores'}; the extra {size - cores} share the cores",
              file=sys.stderr, flush=True)
    return size


def _line(summary) -> str:
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    return (f"{summary['model']}, {summary['robots']} robots, {summary['speed_cm_s']:g} cm/s, "
            f"seed {summary['seed']}: SR1 {pct(summary['sr1'])}, SR2 {pct(summary['sr2'])} "
            f"({summary['wall_seconds']:.0f} s)")


def _worker_count(workers, scheduler, trials: int) -> int:
    """The workers to plan for: the local pool's size (no more than the trials), a
    cluster's not known here: this machine's cores. The plan only spreads the work:
    a trial's result does not depend on its batch."""
    if workers is not None and not scheduler:
        return max(1, min(_checked_workers(workers), trials))
    return os.cpu_count() or 1


def run_trials(configs, out_dir, workers=None, scheduler=None, resume=False) -> list[dict]:
    """Run every config (skipping finished ones when ``resume``); summaries in config order.

    Stopped (Interrupted) or broken off (RunFailed: a worker died, a trial could
    not be written), it says how many trials are kept in ``out_dir``."""
    configs = list(configs)
    results, todo = _finished(configs, out_dir, resume)
    with progress_bar(len(configs), "trial") as bar:
        bar.update(len(configs) - len(todo))  # duplicates count as done
        try:
            if todo:
                _run(todo, out_dir, workers, scheduler, bar, results, len(configs))
        except Interrupted as stop:
            raise stop.with_message(f"interrupted after {len(results)} of {len(configs)} "
                                    f"trials; run again with --resume") from None
        except RunFailed as failure:
            raise RunFailed(f"{failure}; {len(results)} of {len(configs)} trials are kept; "
                            f"run again with --resume") from None
    return [results[c.key] for c in configs]


def _finished(configs, out_dir, resume) -> tuple[dict[str, dict], list[TrialConfig]]:
    """The summaries already on disk (with ``resume``) by key, and the configs to run."""
    results, todo = {}, []
    for config in {c.key: c for c in configs}.values():  # a repeated config runs once
        path = trial_path(out_dir, config)
        summary = read_trial(path, config) if resume and path.is_file() else None
        if summary is None:
            todo.append(config)
        else:
            results[config.key] = summary
    return results, todo


def _run(todo, out_dir, workers, scheduler, bar, results, total) -> None:
    announce_compile()
    if not scheduler:  # the local workers load what this process compiled, on two cores
        compile_kernels(todo[0])
    # longest first, so that no worker is left with a long batch at the end
    batches = plan_batches(todo, _worker_count(workers, scheduler, len(todo)))
    # the pool stops before the relay's manager: a worker that took its next batch
    # with the manager gone would die printing a traceback
    with batch_progress(bar, batches, local=not scheduler) as progress, \
            executor(workers, scheduler, jobs=len(batches)) as pool:
        futures = {pool.submit(run_many, [c.to_dict() for c in batch], progress.queue, k): k
                   for k, batch in enumerate(batches)}
        for future in cf.as_completed(futures):
            k = futures[future]
            for config, summary in zip(batches[k], future.result()):
                _keep(out_dir, config, summary)
                results[config.key] = summary
                if bar.disable:
                    print(f"[{len(results)}/{total}] {_line(summary)}", file=sys.stderr,
                          flush=True)
            progress.finished(k)


def _keep(out_dir, config, summary) -> None:
    """Write a finished trial; a file that cannot be written ends the run (RunFailed)."""
    path = trial_path(out_dir, config)
    try:
        write_json_atomic(path, summary)
    except OSError as error:
        reason = error.strerror or type(error).__name__
        if error.filename and pathlib.Path(error.filename) in path.parents:
            reason += f" at {str(error.filename)!r}"  # the folder, not the file
        raise RunFailed(f"cannot write {str(path)!r}: {reason}") from None
