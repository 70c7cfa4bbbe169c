"""A cold first run compiles its kernels on two cores: the renderer's in a child
process while this one compiles the vision system's and the arena's.

numba compiles one kernel at a time in a process, and the renderer's kernels
cost as much to compile as the vision system's and the arena's together, so
on two cores the first run waits about half as long. The child writes the
renderer's machine code to numba's disk cache and this process loads it from
there, as every later run does: a process that loaded a kernel runs the same
machine code as one that compiled it (tests/test_digest.py), so the results
do not change. The three packages share no kernel, so neither process
compiles anything the other has to load.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

__all__ = ["child_environment", "compile_kernels", "compile_render", "compile_vision_and_arena"]

# the child process: the renderer's kernels for the config on stdin
_CHILD = ("import json, sys; from runs.execution.warmup import _render_child; "
          "_render_child(json.load(sys.stdin))")


def compile_render(config) -> None:
    """Compile (or load) the renderer's kernels for a trial of ``config``: one
    frame rendered as the trial renders it, so with the same argument types."""
    from runs.experiments.trial import Trial

    Trial(config).rehearse_render()


def compile_vision_and_arena(config) -> None:
    """Compile (or load) the vision system's and the arena's kernels for a trial
    of ``config``, rendering nothing: blank views of the renderer's type and shape."""
    from runs.experiments.trial import Trial

    Trial(config).rehearse_rest()


def _render_child(fields: dict) -> None:
    from runs.experiments.trial_config import TrialConfig

    compile_render(TrialConfig.from_dict(fields))


def child_environment() -> dict:
    """This environment, for a child process importing ``runs`` from where this one
    did (installed or run from a checkout)."""
    root = str(pathlib.Path(__file__).resolve().parents[2])
    path = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": root if not path else root + os.pathsep + path}


def compile_kernels(config, parallel: bool = True) -> None:
    """Have every kernel a trial of ``config`` calls compiled before it starts:
    nothing to do when numba's cache holds them; otherwise the renderer's in a
    child process (``parallel``; else here, first) while this process compiles
    the rest. Should the child fail, the trial compiles what it left."""
    from runs.execution.progress import kernels_cached

    if kernels_cached():
        return
    if not parallel:
        compile_render(config)
        compile_vision_and_arena(config)
        return
    child = subprocess.Popen([sys.executable, "-c", _CHILD], stdin=subprocess.PIPE,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             env=child_environment(), text=True)
    try:
        child.stdin.write(json.dumps(config.to_dict()))
        child.stdin.close()
        compile_vision_and_arena(config)
        child.wait()
    finally:
        if child.poll() is None:  # interrupted: the cache takes no half-written file
            child.kill()
            child.wait()
