"""Where a result came from: the code, its dependencies and the kernels' target.

Every file that carries results records :func:`provenance`. It holds
nothing that varies between two identical runs on the same code (no time,
no host name), so identical runs still give byte-identical files.
"""

from __future__ import annotations

import functools
import importlib.metadata
import pathlib
import platform
import subprocess

__all__ = ["PACKAGES", "provenance"]

#: The dependencies whose versions a result records (distribution names).
PACKAGES = ("numpy", "numba", "llvmlite", "pymunk", "rerun-sdk")

_ROOT = pathlib.Path(__file__).resolve().parents[1]


def _version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True,
                              timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout


@functools.cache
def _checkout() -> dict | None:
    """The git commit of the checkout synvis runs from, or None outside one."""
    top = _git("rev-parse", "--show-toplevel")
    if top is None or pathlib.Path(top.strip()).resolve() != _ROOT:
        return None  # an installed copy, or a checkout of something else around it
    commit = (_git("rev-parse", "HEAD") or "").strip() or None
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if status is None else bool(status.strip())}


def provenance() -> dict:
    """synvis's version, the git checkout (commit, dirty), the Python and
    dependency versions, and the kernels' target (neural._target)."""
    from neural._target import kernel_target

    return {
        "synvis": _version("synvis"),
        "git": _checkout(),
        "python": platform.python_version(),
        "packages": {name: _version(name) for name in PACKAGES},
        "kernels": kernel_target(),
    }
