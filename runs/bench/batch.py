"""Trials in lockstep (runs.experiments.batch): what a simulated hour of one
trial costs on one core, the split by part, and the ratio of the whole loop
to the vision kernel alone on the same views in the same run; and the whole
Table II on the local pool, timed as ``synvis table`` runs it."""

from __future__ import annotations

import tempfile
import time

from runs.experiments.batch import BATCH_TRIALS

__all__ = ["BATCH_COUNTS", "BATCH_TRIALS", "bench_batch", "bench_table", "format_batch",
           "format_table"]

#: The arena's robot counts of Table II.
BATCH_COUNTS = (4, 7)


def _kernel_alone(batch, seconds):
    """Robot-frames/s of the vision system alone on the batch's last views,
    from a copy of its state (the batch is left as it was)."""
    import neural
    from runs.bench.kernels import best_rate

    group = batch.vision_groups[0]
    vision = group.part[0]
    alone = neural.VisionSystem(vision.params, vision.n_robots, vision.height, vision.width)
    alone.state = vision.state.copy()
    views = batch.views[group.start:group.stop].copy()
    return best_rate(lambda: alone.step(views), vision.n_robots, seconds)


def bench_batch(counts=BATCH_COUNTS, trials=BATCH_TRIALS, frames=600, speed_cm_s=10.0,
                seconds=1.0) -> list[dict]:
    """Per robot count: ``trials`` trials (seeds 1..trials) stepped as one batch."""
    from runs.bench.loop import best_block, timed_frame
    from runs.experiments.batch import Batch
    from runs.experiments.trial import TrialConfig

    rows = []
    for n in counts:
        configs = [TrialConfig(robots=n, speed_cm_s=speed_cm_s, seed=seed, minutes=600.0)
                   for seed in range(1, trials + 1)]
        batch = Batch(configs)
        for _ in range(30):  # compile / load caches, leave the start-up transient
            batch.step()
        frame = best_block(batch.step, frames)
        totals = dict.fromkeys(batch.PARTS, 0.0)
        for _ in range(frames):
            timed_frame(batch, totals)
        kernel = _kernel_alone(batch, seconds)
        robots = n * trials
        loop_rate = robots / frame
        frames_an_hour = 3600.0 * configs[0].fps
        rows.append({
            "n": n, "trials": trials,
            "trial_frame_us": 1e6 * frame / trials,
            "hour_seconds": frames_an_hour * frame / trials,
            "robot_frames_per_s": loop_rate,
            "kernel_robot_frames_per_s": kernel,
            "loop_to_kernel": loop_rate / kernel,
            "split_us": {part: 1e6 * totals[part] / frames / trials for part in batch.PARTS},
        })
    return rows


def format_batch(rows) -> str:
    from runs.bench.loop import SPLIT_NAMES

    parts = tuple(rows[0]["split_us"]) if rows else ()
    lines = ["trials in lockstep (one core): a trial's share of each frame, us; the ratio of the "
             "whole loop's robot-frames/s to the vision kernel's alone on the same views",
             f"{'robots':>7} {'trials':>7} {'us/frame':>9} {'1 h takes':>10} "
             f"{'robot-frames/s':>15} {'kernel alone':>13} {'loop/kernel':>12} "
             + " ".join(f"{SPLIT_NAMES[p]:>8}" for p in parts)]
    for row in rows:
        lines.append(
            f"{row['n']:>7} {row['trials']:>7} {row['trial_frame_us']:>9.0f} "
            f"{row['hour_seconds']:>9.1f}s {row['robot_frames_per_s']:>15,.0f} "
            f"{row['kernel_robot_frames_per_s']:>13,.0f} {row['loop_to_kernel']:>12.2f} "
            + " ".join(f"{row['split_us'][p]:>8.1f}" for p in parts))
    return "\n".join(lines)


def bench_table(minutes=60.0, seeds=1, workers=2) -> dict:
    """The whole Table II (every model x robots x speed x seed) as ``synvis
    table`` runs it, into a scratch folder: its wall time."""
    from runs.fidelity.table import run_table, table_configs

    configs = table_configs(minutes, seeds)
    with tempfile.TemporaryDirectory(prefix="synvis-bench-") as out:
        t0 = time.perf_counter()
        run_table(out, minutes=minutes, seeds=seeds, workers=workers)
        wall = time.perf_counter() - t0
    return {"minutes": minutes, "seeds": seeds, "workers": workers, "trials": len(configs),
            "trial_hours": sum(c.minutes for c in configs) / 60.0, "wall_seconds": wall}


def format_table(row) -> str:
    return (f"Table II at {row['minutes']:g} minutes, {row['seeds']} seed(s): {row['trials']} "
            f"trials, {row['trial_hours']:g} trial-hours in {row['wall_seconds']:.0f} s "
            f"({row['wall_seconds'] / 60:.1f} min) on {row['workers']} workers")
