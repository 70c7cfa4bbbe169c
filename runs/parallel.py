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
import tempfile

from runs.errors import UserError
from runs.trial import TrialConfig, run_trial

__all__ = ["executor", "run_one", "run_trials", "trial_path", "write_json_atomic"]


def write_json_atomic(path, data) -> None:
    """Write JSON so that a reader sees either the old file or the whole new one."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            json.dump(data, handle, indent=1, sort_keys=True)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def run_one(config: dict) -> dict:
    """The unit of work sent to a worker: a config dict in, a summary dict out."""
    result = run_trial(TrialConfig.from_dict(config))
    summary = result.summary()
    summary["events"] = [list(e) for e in result.events]
    return summary


def trial_path(out_dir, config: TrialConfig) -> pathlib.Path:
    return pathlib.Path(out_dir) / "trials" / f"{config.key}.json"


@contextlib.contextmanager
def executor(workers: int | None = None, scheduler: str | None = None):
    """A concurrent.futures executor: Dask's when ``scheduler`` is an address."""
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise UserError("--scheduler needs dask distributed: "
                            "python -m pip install -e '.[distributed]'") from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise UserError(f"cannot reach the Dask scheduler {scheduler!r}: {error}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise UserError(f"--workers must be >= 1, got {workers}")
    with cf.ProcessPoolExecutor(max_workers=workers) as pool:
        yield pool


def _progress(total):
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", disable=not sys.stderr.isatty(), file=sys.stderr)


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
        if resume and path.is_file():
            results[config.key] = json.loads(path.read_text())
        else:
            todo.append(config)
    with _progress(len(configs)) as bar:
        bar.update(len(configs) - len(todo))  # duplicates count as done
        if todo:
            with executor(workers, scheduler) as pool:
                # longest first, so that no worker is left with a long trial at the end
                order = sorted(todo, key=lambda c: -c.robots * c.frames)
                futures = {pool.submit(run_one, c.to_dict()): c for c in order}
                for future in cf.as_completed(futures):
                    config = futures[future]
                    summary = future.result()
                    write_json_atomic(trial_path(out_dir, config), summary)
                    results[config.key] = summary
                    bar.update(1)
                    if bar.disable:
                        print(f"[{len(results)}/{len(configs)}] {_line(summary)}",
                              file=sys.stderr, flush=True)
    return [results[c.key] for c in configs]
