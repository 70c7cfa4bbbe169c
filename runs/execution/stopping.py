"""Stopping a run: Ctrl-C and SIGTERM end it within seconds, leaving no process;
so does a fault it cannot go on after (:class:`RunFailed`).

The parent turns SIGINT and SIGTERM into :class:`Interrupted` (a
KeyboardInterrupt, so code that already cleans up after Ctrl-C does so for
SIGTERM too) and ignores further signals while it cleans up, so a second
Ctrl-C cannot leave it blocked in a pool's shutdown. Workers ignore SIGINT
(the terminal sends it to the whole process group; the parent decides) and
end themselves when their parent is gone, however it died.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time

__all__ = ["FAILED", "Interrupted", "RunFailed", "death_of", "handle_signals", "stop_workers",
           "worker_init"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_POLL_S = 0.5

#: The exit status of a run that broke off (a worker died, a result could not be
#: written): apart from 2 (bad input) and 128 + a signal (interrupted).
FAILED = 3


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM; ``exit_code`` is 128 + the signal."""

    def __init__(self, signum: int, message: str = "interrupted"):
        super().__init__(message)
        self.signum = signum
        self.message = message

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def with_message(self, message: str) -> "Interrupted":
        return Interrupted(self.signum, message)


class RunFailed(Exception):
    """A run that cannot go on: its one-line message, exit status :data:`FAILED`."""

    exit_code = FAILED


def _raise(signum, frame):
    for sig in _SIGNALS:  # cleaning up is quick; a second signal must not cut it short
        signal.signal(sig, signal.SIG_IGN)
    raise Interrupted(signum)


@contextlib.contextmanager
def handle_signals():
    """SIGINT and SIGTERM raise Interrupted in the main thread while inside; after
    an interrupt both stay ignored (the caller is expected to exit)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {sig: signal.signal(sig, _raise) for sig in _SIGNALS}
    interrupted = False
    try:
        yield
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        # after an interrupt stay deaf: the process is on its way out, and a
        # signal during the interpreter's own exit would kill it by default
        if not interrupted:
            for sig, handler in old.items():
                signal.signal(sig, handler)


def _set_parent_death_signal() -> None:
    """Linux: the kernel kills this process when its parent dies (even by SIGKILL)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(Exception):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)


def _watch_parent(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(1)  # the parent is gone: nobody will read our result
        time.sleep(_POLL_S)


def worker_init(parent: int) -> None:
    """Initializer of every pool worker: ignore Ctrl-C, die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _set_parent_death_signal()
    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def stop_workers(pool, timeout_s: float = 1.0) -> list[int | None]:
    """Cancel what has not started and end the pool's processes now; -> their exit
    codes (None for one that would not end).

    ``concurrent.futures`` has no public way to stop a running worker before
    Python 3.14, so its process table is read directly."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    deadline = time.monotonic() + timeout_s
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                process.kill()
                process.join(0.5)
    return [process.exitcode for process in processes]


def death_of(exit_codes) -> str:
    """How a pool's worker died, from the exit codes of all its processes: the pool
    itself ends the others with SIGTERM once one is gone."""
    ended = -signal.SIGTERM
    died = [code for code in exit_codes if code not in (None, 0, ended)]
    code = died[0] if died else (ended if ended in exit_codes else None)
    if code is None:
        return "how is not known"
    if code > 0:
        return f"exit code {code}"
    try:
        return f"killed by signal {-code}, {signal.Signals(-code).name}"
    except ValueError:  # a number Python has no name for
        return f"killed by signal {-code}"
