"""Refactors change no result: digests of trials, open-loop courses, a table and a
video run must not move.

The kernels are compiled for one portable target per architecture
(neural/_target.py), so the digests are those of the architecture, on every
machine of it. A digest that changes on purpose (a model change) is
re-recorded with ``python tests/test_digest.py`` and the reason goes in the
commit message.
"""

import concurrent.futures as cf
import hashlib
import json
import multiprocessing
import os
import subprocess
import sys

import numpy as np
import pytest

from neural._target import kernel_target
from runs.experiments.openloop import Scene, angular_sweep, openloop_grid
from runs.fidelity.profile import load_profile
from runs.experiments.trial import TrialConfig, run_trial

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: {architecture: digests} of the portable kernels (neural._target.PORTABLE).
EXPECTED = {
    "x86_64": {
        "trial_literal": "b5c50d0ecab7b7a1",
        "trial_calibrated": "cf17c417d7acea4a",
        "trial_efference_7": "6781781ef3618a18",
        "openloop": "fc778b31f2dd21b1",
        "angular": "52c28fbf7b641789",
        "video": "56bc9d47a1ed4dbf",
    },
}


def _hash(*parts) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(str(part.dtype).encode() + str(part.shape).encode())
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(json.dumps(part, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def _trial(config) -> str:
    result = run_trial(config, records=True)
    summary = result.summary()
    summary.pop("wall_seconds")
    summary.pop("config")  # the input, not a result: a new config field must not move it
    records = [result.records[k] for k in sorted(result.records)]
    return _hash(summary, [list(e) for e in result.events], result.explanations, *records)


def _course(course) -> list:
    return [course.frames, course.potentials, course.spikes, course.pattern, course.collision,
            course.stimulus_xy]


def digests() -> dict:
    calibrated = load_profile("calibrated")
    out = {
        "trial_literal": _trial(LITERAL),
        "trial_calibrated": _trial(TrialConfig(minutes=0.2, robots=4, speed_cm_s=10.0, seed=4,
                                               **calibrated["trial"],
                                               vision=tuple(calibrated["vision"].items()))),
        "trial_efference_7": _trial(TrialConfig(
            minutes=0.1, robots=7, speed_cm_s=6.0, seed=5, model="lgmd1+lgmd2",
            tracking="efference", texture="checkers",
            vision=(("recognition.comparison", "normalised"),))),
    }
    grid = openloop_grid(repeats=2, seed=1, scene=Scene())
    out["openloop"] = _hash(*[a for key in sorted(grid) for a in _course(grid[key])])
    sweep = angular_sweep((-30, 0, 45), repeats=1, seed=2)
    out["angular"] = _hash(*[a for key in sorted(sweep) for a in _course(sweep[key])])
    out["video"] = _video()
    return out


def _video() -> str:
    import tempfile

    from runs.experiments.synthetic import make_clip
    from runs.experiments.video import run_video, write_gray_video

    with tempfile.TemporaryDirectory() as folder:
        clip = np.concatenate([make_clip("looming", 20.0), make_clip("left", 20.0)])
        write_gray_video(f"{folder}/c.avi", clip, fps=25.0)
        run_video(f"{folder}/c.avi", f"{folder}/out")
        return _hash(open(f"{folder}/out/neurons.csv").read())


def _expected() -> dict:
    target = kernel_target()
    if target["mode"] != "portable":
        pytest.skip(f"kernels compiled for the host ({target['cpu']}): their results are "
                    f"host-specific; unset SYNVIS_KERNELS to check the recorded digests")
    if target["architecture"] not in EXPECTED:
        pytest.skip(f"no digests recorded for {target['architecture']!r}: "
                    f"python tests/test_digest.py prints them")
    return EXPECTED[target["architecture"]]


def test_results_are_unchanged():
    assert digests() == _expected()


_LITERAL = "import tests.test_digest as d; print(d._trial(d.LITERAL))"
LITERAL = TrialConfig(minutes=0.2, robots=4, speed_cm_s=10.0, seed=3)


def test_a_cold_cache_a_warm_cache_and_a_pool_worker_agree(tmp_path):
    # the first run after an install compiles the kernels in-process, every
    # later run loads them from the disk cache, and a pool worker may do
    # either: each must give the recorded bits
    expected = _expected()["trial_literal"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    cold, warm = (subprocess.run([sys.executable, "-c", _LITERAL], env=env, cwd=ROOT,
                                 capture_output=True, text=True, check=True).stdout.strip()
                  for _ in range(2))
    with cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        worker = pool.submit(_trial, LITERAL).result()
    assert (cold, warm, worker) == (expected,) * 3


if __name__ == "__main__":
    json.dump({kernel_target()["architecture"]: digests()}, sys.stdout, indent=4)
    print()
