"""``synvis demo``: the main job on an embedded default."""

from __future__ import annotations

import pathlib

from runs.experiments.arena_run import run_arena
from runs.experiments.trial import TrialConfig

__all__ = ["DEMO", "run_demo"]

#: A short 4-robot closed-loop trial of the paper's system.
DEMO = TrialConfig(model="lgmds+dsns", robots=4, speed_cm_s=10.0, minutes=2.0, seed=1)


def run_demo(out="out/demo", observer=None, layers_of=None, config=DEMO) -> dict:
    """Run ``config`` (DEMO, or DEMO under a profile) into ``out``; ``observer(trial)``
    is called after every frame (as in run_trial)."""
    out = pathlib.Path(out)
    summary = run_arena(config, out, observer=observer, layers_of=layers_of)
    counts = ", ".join(f"{k} {v}" for k, v in summary["counts"].items())

    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f}%"

    print(f"demo: {config.robots} Colias robots, {config.model}, {config.speed_cm_s:g} cm/s, "
          f"{config.minutes:g} simulated minutes ({summary['frames']} frames) "
          f"in {summary['wall_seconds']:.1f} s")
    print(f"counts: {counts}")
    print(f"SR1 = AP/(AP+CwP) = {pct(summary['sr1'])}, SR2 = ALR/(ALR+ATR+CwR) = {pct(summary['sr2'])}")
    print(f"wrote {out / 'summary.json'}, {out / 'events.csv'} and {out / 'frames.parquet'}")
    return summary
