"""One closed-loop arena trial: render, see, decide, drive, step the physics.

A trial is fully described by a frozen :class:`TrialConfig`; the same config
gives the same result, bit for bit, wherever it runs (every random draw
comes from generators seeded by ``config.seed``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import arena
import neural
from runs.experiments.onsets import OnsetLog
from runs.experiments.pipeline import Eye, Sight
from runs.experiments.trial_config import TrialConfig

# TrialConfig lives in trial_config; named here because a trial is run from one
__all__ = ["Trial", "TrialConfig", "TrialResult", "new_recorder", "result_of", "run_trial"]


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


class Trial:
    """The composed closed loop; ``step()`` advances one frame.

    Exposes the parts (``world``, ``ctrl``, ``recorder``, ``vision``) and the
    last frame's ``views`` and ``out`` so that loggers can read them.
    """

    def __init__(self, config: TrialConfig):
        self.config = c = config
        n = c.robots
        self.arena_config = c.arena_config()
        self.world = arena.World(self.arena_config, seed=c.seed)
        self.ctrl = arena.Behaviour(c.behaviour_params(), n, seed=c.behaviour_seed,
                                    config=self.arena_config)
        self.recorder = new_recorder(self.arena_config)
        self.camera = c.camera()
        shading = c.shading()
        self.sight = Sight(Eye(self.camera, self.world.walls, shading), c.vision_params(), n)
        self.vision = self.sight.vision
        self.walls = self.sight.eye.walls
        self._bodies = np.zeros((n, 4))  # radius and gray; positions come each frame
        self._bodies[:, 2] = self.arena_config.robot_radius_m
        self._bodies[:, 3] = c.robot_gray
        self.discs = self._bodies.copy()
        self.own = np.arange(n, dtype=np.int64)
        self.onsets = OnsetLog(n, c.fps, self.vision.params.recognition.window_frames,
                               self.arena_config.wheel_base_m)
        self.explanations = []  # one per recorded event: a dict for avoidances, else None
        self.frame = 0
        self.record = None  # robot whose layer maps the coming frames' outputs carry
        self.views = None
        self.out = None
        self.events = []

    def render(self) -> np.ndarray:
        """Every robot's view from the present poses (one call)."""
        poses = self.world.poses()
        discs = self._bodies.copy()  # this frame's own: an observer may keep the last one
        discs[:, :2] = poses[:, :2]
        self.discs = discs
        key = self.config.noise_key(self.frame)
        self.views = self.sight.look_shared(poses, self.discs, self.own, key)
        return self.views

    def see(self) -> neural.VisionOutput:
        """The vision system on the views (one call); layer maps of ``self.record``."""
        self.out = self.sight.see(record=self.record)
        return self.out

    def control(self) -> None:
        """Behaviours to wheel speeds."""
        out = self.out
        left, right = self.ctrl.step(out.pattern, out.collision, out.turning, self.world.stuck())
        self.world.set_wheels(left, right)
        self.onsets.push(out.spikes, out.pattern, self.ctrl.state, left, right)

    def physics(self) -> None:
        self.world.step()

    def count(self) -> list:
        """Ground-truth events of this frame; closes the frame."""
        self.events = self.recorder.update(self.world, self.ctrl)
        for event in self.events:
            self.explanations.append(self.onsets.describe(event.robot, event.frame, self.world)
                                     if event.event == "avoid" else None)
        self.frame += 1
        return self.events

    #: The parts of a frame, in order (benchmarks time them one by one).
    PARTS = ("render", "see", "control", "physics", "count")

    def step(self) -> list:
        """One frame; returns the events it produced."""
        self.render()
        self.see()
        self.control()
        self.physics()
        return self.count()


def run_trial(config: TrialConfig, records: bool = False, observer=None,
              layers_of: int | None = None) -> TrialResult:
    """Run one trial to its end.

    ``observer(trial)`` is called after every frame (``trial.out``,
    ``trial.views``, ``trial.events`` hold that frame; it reads them and
    writes nothing back: runs.recording.observers). ``layers_of`` names a
    robot whose layer maps ``trial.out.layers`` carries on every frame,
    unless the observer's ``layers_for(frame)`` chooses frame by frame.
    """
    trial = Trial(config)
    trial.record = layers_of
    layers_for = getattr(observer, "layers_for", None)
    n, frames = config.robots, config.frames
    rec = None
    if records:
        rec = {
            "poses": np.zeros((frames, n, 3), np.float32),
            "potentials": np.zeros((frames, n, 4), np.float32),
            "spikes": np.zeros((frames, n, 4), np.int32),
            "pattern": np.zeros((frames, n), np.int8),
            "collision": np.zeros((frames, n), np.bool_),
            "state": np.zeros((frames, n), np.int8),
        }
    t0 = time.perf_counter()
    for f in range(frames):
        if layers_for is not None:
            trial.record = layers_for(f)
        if rec is not None:
            rec["poses"][f] = trial.world.poses()
        trial.step()
        if rec is not None:
            out = trial.out
            rec["potentials"][f] = out.potentials
            rec["spikes"][f] = out.spikes
            rec["pattern"][f] = out.pattern
            rec["collision"][f] = out.collision
            rec["state"][f] = trial.ctrl.state
        if observer is not None:
            observer(trial)
    wall = time.perf_counter() - t0
    return result_of(config, wall, trial.recorder, trial.explanations, rec)


def new_recorder(arena_config: arena.ArenaConfig) -> arena.EventRecorder:
    """A trial's event recorder: the first rule set decides, the others label again."""
    names = arena.RULE_SET_NAMES
    return arena.EventRecorder(arena_config, arena.rule_set(names[0]),
                               alternatives={name: arena.rule_set(name) for name in names[1:]})


def result_of(config: TrialConfig, wall_seconds: float, recorder: arena.EventRecorder,
              explanations: list, records: dict | None = None) -> TrialResult:
    """A finished trial's result from its recorder (alone or in a batch alike)."""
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
