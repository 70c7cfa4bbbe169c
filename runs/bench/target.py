"""What the portable kernels cost against kernels compiled for this host.

numba fixes its target once a process, so each measurement runs in a child
process of its own (``SYNVIS_KERNELS=portable`` or ``native``, neural._target),
the two alternating, and each figure is the best of its rounds: the
vision kernel alone at 4 and 48 robots, and trials in lockstep (the
batched loop of ``synvis table``) at 4 robots.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

__all__ = ["MODES", "bench_target", "format_target"]

MODES = ("portable", "native")

_CHILD = "from runs.bench.target import _measure; _measure({seconds!r}, {frames!r}, {trials!r})"


def _measure(seconds: float, frames: int, trials: int) -> None:
    """In the child: the figures of this process's kernels, as JSON on stdout."""
    from neural._target import kernel_target
    from runs.bench.batch import bench_batch
    from runs.bench.kernels import bench_neural

    neural_rows = bench_neural(counts=(4, 48), seconds=seconds, reference=False)["neural"]
    batch = bench_batch(counts=(4,), trials=trials, frames=frames, seconds=seconds)[0]
    print(json.dumps({
        "target": kernel_target(),
        "kernel_4": neural_rows[0]["robot_frames_per_s"],
        "kernel_48": neural_rows[1]["robot_frames_per_s"],
        "hour_seconds_4": batch["hour_seconds"],
    }))


def _child(mode: str, seconds: float, frames: int, trials: int) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU_")}
    env["SYNVIS_KERNELS"] = mode
    code = _CHILD.format(seconds=seconds, frames=frames, trials=trials)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def bench_target(rounds: int = 3, seconds: float = 1.0, frames: int = 300,
                 trials: int = 12, progress=None) -> dict:
    """Each mode's best figures over ``rounds`` alternating rounds (after one
    untimed round each, which compiles or loads its kernels), and the ratios
    portable / native (above 1: portable is faster)."""
    for mode in MODES:
        _child(mode, 0.05, 10, 1)
    best: dict[str, dict] = {}
    for k in range(rounds):
        for mode in MODES:
            got = _child(mode, seconds, frames, trials)
            if progress is not None:
                progress(f"round {k + 1} of {rounds}, {mode}: {got['kernel_4']:,.0f} "
                         f"robot-frames/s at 4 robots")
            old = best.get(mode)
            best[mode] = got if old is None else {
                "target": got["target"],
                "kernel_4": max(old["kernel_4"], got["kernel_4"]),
                "kernel_48": max(old["kernel_48"], got["kernel_48"]),
                "hour_seconds_4": min(old["hour_seconds_4"], got["hour_seconds_4"]),
            }
    portable, native = best["portable"], best["native"]
    return {
        "rounds": rounds, **best,
        "kernel_4_ratio": portable["kernel_4"] / native["kernel_4"],
        "kernel_48_ratio": portable["kernel_48"] / native["kernel_48"],
        "hour_4_ratio": native["hour_seconds_4"] / portable["hour_seconds_4"],
    }


def format_target(result) -> str:
    lines = [f"portable against native kernels (best of {result['rounds']} alternating rounds, "
             f"one child process each)",
             f"{'kernels':>9} {'cpu':>10} {'vision, 4 robots':>17} {'vision, 48':>11} "
             f"{'1 h of 4 robots':>16}"]
    for mode in MODES:
        row = result[mode]
        lines.append(f"{mode:>9} {row['target']['cpu']:>10} {row['kernel_4']:>17,.0f} "
                     f"{row['kernel_48']:>11,.0f} {row['hour_seconds_4']:>15.1f}s")
    lines.append(f"{'portable / native':>20}: vision {result['kernel_4_ratio']:.3f} (4 robots), "
                 f"{result['kernel_48_ratio']:.3f} (48); trials in lockstep "
                 f"{result['hour_4_ratio']:.3f} (speed, above 1 is faster)")
    return "\n".join(lines)
