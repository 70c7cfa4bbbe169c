"""What a finished closed-loop trial gives: its counts, events, explanations and
(optionally) per-frame records, alone or in a batch alike."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import arena
from runs.experiments.trial_config import TrialConfig

__all__ = ["Records", "TrialResult", "new_recorder", "result_of"]


@dataclass
class TrialResult:
    """Counts and (optionally) per-frame records of one trial."""

    config: TrialConfig
    frames: int
    wall_seconds: float
    counts: dict
    counts_per_robot: dict
    events: list
    records: dict | None = None
    counts_by_rules: dict = field(default_factory=dict)
    """{rule set: counts} under every named rule set (arena.RULE_SET_NAMES)."""
    causes_by_rules: dict = field(default_factory=dict)
    """{rule set: [cause of each event]} for the rule sets after the first."""
    explanations: list = field(default_factory=list)
    """One dict per event (runs.experiments.onsets.EXPLAIN_COLUMNS) for avoidances, else None."""

    @property
    def rates(self) -> tuple[float, float]:
        sr1, sr2 = arena.success_rates(self.counts)
        return float(sr1), float(sr2)

    def summary(self) -> dict:
        c = self.config
        sr1, sr2 = self.rates
        return {
            "model": c.model, "robots": c.robots, "speed_cm_s": c.speed_cm_s,
            "minutes": c.minutes, "seed": c.seed, "frames": self.frames,
            "wall_seconds": round(self.wall_seconds, 3),
            "counts": self.counts,
            "counts_per_robot": {k: [int(x) for x in v] for k, v in self.counts_per_robot.items()},
            "sr1": None if math.isnan(sr1) else sr1,
            "sr2": None if math.isnan(sr2) else sr2,
            "counts_by_rules": self.counts_by_rules,
            "sr_by_rules": {name: [_or_none(x) for x in arena.success_rates(counts)]
                            for name, counts in self.counts_by_rules.items()},
            "config": c.to_dict(),
        }


def _or_none(x):
    return None if math.isnan(x) else float(x)


def new_recorder(arena_config: arena.ArenaConfig) -> arena.EventRecorder:
    """A trial's event recorder: the first rule set decides, the others label again."""
    names = arena.RULE_SET_NAMES
    return arena.EventRecorder(arena_config, arena.rule_set(names[0]),
                               alternatives={name: arena.rule_set(name) for name in names[1:]})


def result_of(config: TrialConfig, wall_seconds: float, recorder: arena.EventRecorder,
              explanations: list, records: dict | None = None) -> TrialResult:
    """A finished trial's result from its recorder."""
    return TrialResult(
        config=config,
        frames=config.frames,
        wall_seconds=wall_seconds,
        counts=recorder.counts(),
        counts_per_robot=recorder.counts_per_robot(),
        events=[tuple(e) for e in recorder.events],
        records=records,
        counts_by_rules={arena.RULE_SET_NAMES[0]: recorder.counts(),
                         **{name: recorder.counts(name) for name in recorder.causes}},
        causes_by_rules={name: [cause for cause, _ in causes]
                         for name, causes in recorder.causes.items()},
        explanations=explanations,
    )


class Records:
    """Per-frame records of every robot of a batch (``TrialResult.records``, what
    frames.parquet holds): the poses each frame was rendered from, the vision
    output and the behaviour states it led to, in compact dtypes."""

    def __init__(self, frames: int, n_robots: int):
        n = n_robots
        self.arrays = {
            "poses": np.zeros((frames, n, 3), np.float32),
            "potentials": np.zeros((frames, n, 4), np.float32),
            "spikes": np.zeros((frames, n, 4), np.int32),
            "pattern": np.zeros((frames, n), np.int8),
            "collision": np.zeros((frames, n), np.bool_),
            "state": np.zeros((frames, n), np.int8),
        }

    def keep(self, frame: int, poses, out, state) -> None:
        """Frame ``frame``: ``poses`` (N, 3), ``out`` (neural.VisionOutput), ``state`` (N,)."""
        a = self.arrays
        a["poses"][frame] = poses
        a["potentials"][frame] = out.potentials
        a["spikes"][frame] = out.spikes
        a["pattern"][frame] = out.pattern
        a["collision"][frame] = out.collision
        a["state"][frame] = state

    def of(self, start: int, stop: int) -> dict:
        """The records of robots ``start:stop`` (one trial's), each array its own."""
        return {name: np.ascontiguousarray(array[:, start:stop])
                for name, array in self.arrays.items()}
