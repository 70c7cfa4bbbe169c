"""Progress a user can see: bars on a terminal, plain lines otherwise, and one
word when the kernels are being compiled.
"""

from __future__ import annotations

import pickle
import sys

__all__ = ["announce_compile", "bar", "kernels_cached", "trial_progress"]

_EVERY_FRAMES = 30  # one update a simulated second keeps the bar's cost nil


def bar(total, unit: str, desc: str | None = None):
    """A tqdm bar on stderr, shown only on a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc=desc, file=sys.stderr,
                disable=not sys.stderr.isatty())


def _cached(dispatcher) -> bool:
    """Whether numba would load ``dispatcher``'s machine code from its disk cache:
    its index, where numba looks (``NUMBA_CACHE_DIR`` alone when set), holds code
    for this very source."""
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):
        return False  # numba's private cache API, or an index it cannot read: cold


def kernels_cached() -> bool:
    """Whether numba's cache holds compiled kernels of both compiled packages."""
    from neural.kernels import vision_step
    from render.raycast import render_kernel

    return _cached(vision_step) and _cached(render_kernel)


def announce_compile() -> None:
    """One line before the first run compiles the kernels (half a minute on two cores)."""
    if not kernels_cached():
        print("compiling kernels (first run only)", file=sys.stderr, flush=True)


class _TrialProgress:
    """A trial observer advancing a bar over the simulated seconds."""

    def __init__(self, config):
        self._bar = bar(round(config.frames / config.fps, 1), "s",
                        desc=f"{config.model}, {config.robots} robots")
        self._fps = config.fps

    def layers_for(self, frame: int) -> None:
        return None

    def __call__(self, trial) -> None:
        if trial.frame % _EVERY_FRAMES == 0:
            self._bar.update(_EVERY_FRAMES / self._fps)

    def close(self) -> None:
        self._bar.close()


def trial_progress(config):
    """The observer of ``run_trial`` that shows a bar; None when stderr is no terminal."""
    return _TrialProgress(config) if sys.stderr.isatty() else None
