"""Progress from inside running batches: the local workers report the frames
their batch has stepped, and the parent's bar moves by the trials' fractions.

A batch of a few hour-long trials takes minutes, and with one or two
batches a worker the bar would otherwise stand still until the end. The
reports go through a ``multiprocessing`` manager's queue, which the
workers get as an argument (it pickles as a proxy); a Dask cluster gets
no queue, and its bar moves as batches finish.
"""

from __future__ import annotations

import contextlib
import multiprocessing.managers
import os
import sys
import threading

from runs.execution.stopping import worker_init

__all__ = ["BatchProgress", "batch_progress", "reporter"]

# the share of all trial-frames between the plain lines printed off a terminal
_LINE_STEP = 0.1


class BatchProgress:
    """Credits ``bar`` (in trials) for the batches ``batches`` as they run and
    finish; ``queue`` is what a local worker reports to (None for a cluster)."""

    def __init__(self, bar, batches, queue=None):
        self.bar, self.queue = bar, queue
        self._frames = [batch[0].frames for batch in batches]
        self._sizes = [len(batch) for batch in batches]
        self._credited = [0.0] * len(batches)
        self._total = float(sum(self._sizes) or 1)
        self._lock = threading.Lock()
        self._next_line = _LINE_STEP

    def frames_done(self, k: int, frames: int) -> None:
        """Batch k has stepped ``frames`` frames of each of its trials."""
        self._credit(k, self._sizes[k] * min(frames / max(self._frames[k], 1), 1.0))

    def finished(self, k: int) -> None:
        """Batch k's trials are written."""
        self._credit(k, float(self._sizes[k]))

    def _credit(self, k, trials):
        with self._lock:
            delta = trials - self._credited[k]
            if delta <= 0:
                return
            self._credited[k] = trials
            self.bar.update(delta)
            done = sum(self._credited) / self._total
            if self.bar.disable and done + 1e-9 >= self._next_line and done < 1.0:
                print(f"synvis: {100 * done:.0f} % of the trial-frames to run done",
                      file=sys.stderr, flush=True)
            while self._next_line <= done + 1e-9:
                self._next_line += _LINE_STEP

    def _drain(self):
        while True:
            message = self.queue.get()
            if message is None:
                return
            self.frames_done(*message)


@contextlib.contextmanager
def batch_progress(bar, batches, local: bool):
    """A :class:`BatchProgress` for ``batches``; with ``local`` a manager
    process carries the workers' reports to a thread that credits the bar.

    Enter it before the pool its queue goes to, so that the pool is stopped
    first: a worker that takes a batch after the manager is gone dies printing
    a traceback (the queue's proxy cannot connect)."""
    if not local:
        yield BatchProgress(bar, batches)
        return
    # started as the pool's workers are: it ignores Ctrl-C and dies with this process
    manager = multiprocessing.managers.SyncManager()
    manager.start(worker_init, (os.getpid(),))
    try:
        progress = BatchProgress(bar, batches, manager.Queue())
        drain = threading.Thread(target=progress._drain, daemon=True)
        drain.start()
        try:
            yield progress
        finally:
            with contextlib.suppress(Exception):
                progress.queue.put(None)
            drain.join(timeout=1.0)
    finally:
        manager.shutdown()


def reporter(queue, k: int):
    """The worker's side: ``progress(frames)`` for runs.experiments.batch.run_batch
    (None without a queue). A report that cannot be sent is dropped: progress
    never stops a batch."""
    if queue is None:
        return None

    def progress(frames):
        with contextlib.suppress(Exception):
            queue.put((k, frames))

    return progress
