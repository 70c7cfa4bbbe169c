"""The whole closed loop: throughput, real-time factor, the per-frame split by part and
the loop's own Python ('glue') around its subsystems; a worker's peak memory."""

from __future__ import annotations

import contextlib
import time

from runs.bench.kernels import COUNTS
from runs.experiments.trial import Trial

__all__ = ['LOOP_PARTS', 'SPLIT_NAMES', 'bench_loop', 'format_loop', 'peak_memory_mb', 'subsystem_clock',
           'best_block', 'timed_frame']


LOOP_PARTS = Trial.PARTS


#: The split's names for Trial.PARTS, in the words of the per-frame split:
#: rendering, the neural vision system, behaviours and wheels, Chipmunk, events.
SPLIT_NAMES = {"render": "render", "see": "neural", "control": "control",
               "physics": "physics", "count": "events"}


def best_block(step, frames):
    """Seconds a ``step()``: the best of four blocks of ``frames / 4`` steps, the one
    least disturbed by the rest of the machine."""
    block = max(1, frames // 4)
    best = float("inf")
    for _ in range(4):
        t0 = time.perf_counter()
        for _ in range(block):
            step()
        best = min(best, (time.perf_counter() - t0) / block)
    return best


def timed_frame(trial, totals):
    """One closed-loop frame of a Trial or a Batch, its ``PARTS`` timed one by one."""
    clock = time.perf_counter
    last = clock()
    for part in trial.PARTS:
        getattr(trial, part)()
        now = clock()
        totals[part] += now - last
        last = now


#: The calls of a frame that hold its compiled work (numba kernels, Chipmunk), by
#: the part they serve and where the trial holds them: the renderer, the vision
#: system, the behaviours and the physics. Each is timed on this trial's own
#: objects, so that no library is patched.
SUBSYSTEMS = (
    ("render", ("scenes",), "render"),
    ("neural", ("vision",), "step_into"),
    ("control", ("ctrl",), "step"),
    ("physics", ("worlds",), "step"),
)


@contextlib.contextmanager
def subsystem_clock(trial, totals):
    """Accumulate, while active, the time ``trial`` spends inside each subsystem call."""
    clock = time.perf_counter
    wrapped = []

    def timed(name, function):
        def wrapper(*args, **kwargs):
            t0 = clock()
            try:
                return function(*args, **kwargs)
            finally:
                totals[name] = totals.get(name, 0.0) + clock() - t0
        return wrapper

    try:
        for name, path, attribute in SUBSYSTEMS:
            owner = trial
            for step in path:
                owner = getattr(owner, step)
            setattr(owner, attribute, timed(name, getattr(owner, attribute)))
            wrapped.append((owner, attribute))
        yield totals
    finally:
        for owner, attribute in wrapped:
            delattr(owner, attribute)  # the instance attribute goes; the method shows again


def bench_loop(counts=COUNTS, frames=600, speed_cm_s=10.0) -> list[dict]:
    """The whole closed loop per robot count: throughput, real-time factor, per-frame split.

    Three passes of ``frames`` frames: the loop as trials run it (best of four
    blocks) for the throughput; every part of a frame (Trial.PARTS) timed for
    the split; and the subsystem calls clocked (``subsystem_clock``), 'glue'
    being the frame minus those calls: the loop's own Python. The calls are timed
    on the trial's own objects; no module or class is patched.
    """
    from runs.experiments.batch import EVENT_LAG
    from runs.experiments.trial import Trial, TrialConfig

    rows = []
    for n in counts:
        config = TrialConfig(robots=n, speed_cm_s=speed_cm_s, seed=1, minutes=600.0)
        trial = Trial(config, event_lag=EVENT_LAG)  # as run_trial steps it, unobserved
        for _ in range(30):  # compile / load caches, leave the start-up transient
            trial.step()
        loop = best_block(trial.step, frames)
        block = max(1, frames // 4)
        totals = dict.fromkeys(LOOP_PARTS, 0.0)
        for _ in range(frames):
            timed_frame(trial, totals)
        split = {SPLIT_NAMES[part]: 1e6 * totals[part] / frames for part in LOOP_PARTS}
        best = None
        for _ in range(4):
            kernels = {}
            t0 = time.perf_counter()
            with subsystem_clock(trial, kernels):
                for _ in range(block):
                    trial.step()
            clocked = (time.perf_counter() - t0) / block
            if best is None or clocked < best[0]:
                best = (clocked, kernels)
        clocked, kernels = best
        kernel_us = {k: 1e6 * v / block for k, v in kernels.items()}
        # glue: the loop's Python outside the renderer, vision, behaviour and physics calls
        split["glue"] = max(0.0, 1e6 * clocked - sum(kernel_us.values()))
        rows.append({
            "n": n,
            "frame_us": 1e6 * loop,
            "robot_frames_per_s": n / loop,
            "real_time_factor": (1.0 / config.fps) / loop,
            "hour_seconds": 108_000 * loop,
            "split_us": split,
            "kernel_us": kernel_us,
            "glue_fraction": split["glue"] / (1e6 * clocked),
        })
    return rows


def peak_memory_mb(robots=7, minutes=1.0) -> float:
    """Peak resident memory of a fresh worker process running one trial."""
    import subprocess
    import sys

    code = ("import resource; from runs.experiments.trial import TrialConfig, run_trial; "
            f"run_trial(TrialConfig(robots={robots}, minutes={minutes}, seed=1)); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1]) / 1024.0


def format_loop(rows) -> str:
    parts = (*(SPLIT_NAMES[p] for p in LOOP_PARTS), "glue")
    lines = ["whole closed loop (one core); split in us per frame by part of the loop; "
             "glue: the loop's Python outside the renderer, vision, behaviour and physics calls",
             f"{'robots':>7} {'us/frame':>9} {'robot-frames/s':>15} {'x real time':>12} "
             f"{'1 h takes':>10} " + " ".join(f"{p:>8}" for p in parts) + f" {'glue %':>7}"]
    for row in rows:
        split = row["split_us"]
        lines.append(f"{row['n']:>7} {row['frame_us']:>9.0f} {row['robot_frames_per_s']:>15,.0f} "
                     f"{row['real_time_factor']:>12.1f} {row['hour_seconds']:>9.1f}s "
                     + " ".join(f"{split[p]:>8.1f}" for p in parts)
                     + f" {100 * row['glue_fraction']:>6.0f}%")
    return "\n".join(lines)
