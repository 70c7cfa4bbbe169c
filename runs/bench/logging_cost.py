"""The cost of watching a trial: ``--rerun`` at K = 1 and K = 10, and ``--video``.

Each figure is the wall time of one whole trial (the closing flush of the
recording or video included) as a ratio to the same trial unlogged, the
best of ``repeats`` runs (the figure least disturbed by other work on the
machine). Files go to a temporary folder and are deleted; their sizes are
reported.
"""

from __future__ import annotations

import pathlib
import tempfile
import time

from runs.experiments.trial import TrialConfig, run_trial

__all__ = ["bench_logging", "format_logging"]

#: (label, rerun K or None, video?) of each measured variant
VARIANTS = (("rerun K=1", 1, False), ("rerun K=10", 10, False), ("video", None, True))


def _observer(variant, path, config):
    _, every, video = variant
    if video:
        from runs.recording.trial_video import trial_observer as video_observer

        return video_observer(path / "trial.mp4", config)
    from runs.recording.rerun_observers import trial_observer

    return trial_observer(path / f"trial_k{every}.rrd", config, every=every)


def _timed(config, make_observer=None) -> float:
    observer = None if make_observer is None else make_observer()
    t0 = time.perf_counter()
    run_trial(config, observer=observer)
    if observer is not None:
        observer.close()
    return time.perf_counter() - t0


def bench_logging(minutes: float = 0.5, robots: int = 4, repeats: int = 3) -> dict:
    """Wall seconds of an unlogged trial and of each variant, their ratios and file sizes."""
    config = TrialConfig(robots=robots, minutes=minutes, speed_cm_s=10.0, seed=1)
    run_trial(TrialConfig(robots=robots, minutes=0.01))  # JIT cache load, first imports
    result = {"robots": robots, "minutes": minutes, "frames": config.frames, "variants": []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        base = min(_timed(config) for _ in range(repeats))
        result["unlogged_s"] = base
        for variant in VARIANTS:
            seconds = min(_timed(config, lambda: _observer(variant, folder, config))
                          for _ in range(repeats))
            size = sum(p.stat().st_size for p in folder.iterdir())
            for p in folder.iterdir():
                p.unlink()
            result["variants"].append({"name": variant[0], "seconds": seconds,
                                       "ratio": seconds / base, "file_mb": size / 1e6})
    return result


def format_logging(result) -> str:
    """A small table: variant, wall seconds, ratio to the unlogged trial, file size."""
    lines = [f"logging cost: {result['robots']} robots, {result['minutes']:g} simulated min "
             f"({result['frames']} frames); unlogged {result['unlogged_s']:.2f} s",
             f"  {'variant':12s} {'wall s':>8s} {'x unlogged':>11s} {'file MB':>8s}"]
    for row in result["variants"]:
        lines.append(f"  {row['name']:12s} {row['seconds']:8.2f} {row['ratio']:11.2f} "
                     f"{row['file_mb']:8.1f}")
    return "\n".join(lines)
