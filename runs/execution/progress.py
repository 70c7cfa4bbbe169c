"""Progress a user can see: bars on a terminal, plain lines otherwise, and one
word when the kernels are being compiled.
"""

from __future__ import annotations

import pathlib
import sys

__all__ = ["announce_compile", "bar", "kernels_cached", "trial_progress"]

_EVERY_FRAMES = 30  # one update a simulated second keeps the bar's cost nil


def bar(total, unit: str, desc: str | None = None):
    """A tqdm bar on stderr, shown only on a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc=desc, file=sys.stderr,
                disable=not sys.stderr.isatty())


def kernels_cached() -> bool:
    """Whether numba's cache holds compiled kernels of both compiled packages."""
    import neural
    import render

    try:
        from numba.core.config import CACHE_DIR
    except ImportError:
        CACHE_DIR = ""
    for package, entry in ((neural, "kernels.vision_step"), (render, "raycast.render_kernel")):
        places = [pathlib.Path(package.__file__).parent / "__pycache__"]
        if CACHE_DIR:
            places.append(pathlib.Path(CACHE_DIR))
        if not any(any(p.rglob(f"{entry}-*.nbi")) for p in places if p.is_dir()):
            return False
    return True


def announce_compile() -> None:
    """One line before the first run compiles the kernels (about a minute)."""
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
