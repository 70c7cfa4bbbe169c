"""Refactors change no result: digests of trials, open-loop courses, a table and a
video run, recorded before the architecture refactor (issue 13), must not move.

A digest that changes on purpose (a model change) is re-recorded with
``python tests/test_digest.py`` and the reason goes in the commit message.
"""

import hashlib
import json
import sys

import numpy as np
import pytest

from runs.experiments.openloop import Scene, angular_sweep, openloop_grid
from runs.fidelity.profile import load_profile
from runs.experiments.trial import TrialConfig, run_trial

#: {LLVM host CPU: digests}. numba compiles for the host CPU, and fastmath's
#: contraction and reassociation may round differently on another vector unit.
EXPECTED = {
    "rocketlake": {
        "trial_literal": "7f625df9e6bea6fc",
        "trial_calibrated": "f6b8e3441df8c8b3",
        "trial_efference_7": "6781781ef3618a18",
        "openloop": "5593ebe25724e129",
        "angular": "944d8cdeb2588f8a",
        "video": "56bc9d47a1ed4dbf",
    },
}


def host_cpu() -> str:
    import llvmlite.binding

    return llvmlite.binding.get_host_cpu_name()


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
        "trial_literal": _trial(TrialConfig(minutes=0.2, robots=4, speed_cm_s=10.0, seed=3)),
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


def test_results_are_unchanged():
    cpu = host_cpu()
    if cpu not in EXPECTED:
        pytest.skip(f"no digests recorded for the CPU {cpu!r}: python tests/test_digest.py")
    assert digests() == EXPECTED[cpu]


if __name__ == "__main__":
    json.dump({host_cpu(): digests()}, sys.stdout, indent=4)
    print()
