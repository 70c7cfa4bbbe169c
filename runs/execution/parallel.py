"""Many trials: a local process pool or a Dask cluster, resumable.

The same trial function runs on either executor; a trial's result depends
only on its config, so the results are identical wherever it ran. Each
finished trial is written atomically to ``OUT/trials/<key>.json`` the
moment it arrives, and ``resume`` skips trials whose file is there, so an
interrupted experiment loses nothing.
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
from runs.execution.stopping import Interrupted, stop_workers, worker_init
from runs.experiments.trial import TrialConfig, run_trial

__all__ = ["check_scheduler", "executor", "read_trial", "run_one", "run_trials", "trial_path",
           "write_json_atomic"]


def run_one(config: dict) -> dict:
    """The unit of work sent to a worker: a config dict in, a summary dict out."""
    result = run_trial(TrialConfig.from_dict(config))
    summary = result.summary()
    summary["events"] = [list(e) for e in result.events]
    return summary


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
            with executor(workers, scheduler) as pool:
                # longest first, so that no worker is left with a long trial at the end
                order = sorted(todo, key=lambda c: -c.robots * c.frames)
                futures = {pool.submit(run_one, c.to_dict()): c for c in order}
                try:
                    for future in cf.as_completed(futures):
                        config = futures[future]
                        summary = future.result()
                        write_json_atomic(trial_path(out_dir, config), summary)
                        results[config.key] = summary
                        bar.update(1)
                        if bar.disable:
                            print(f"[{len(results)}/{len(configs)}] {_line(summary)}",
                                  file=sys.stderr, flush=True)
                except Interrupted as stop:
                    raise stop.with_message(
                        f"interrupted after {len(results)} of {len(configs)} trials; "
                        f"run again with --resume") from None
    return [results[c.key] for c in configs]
