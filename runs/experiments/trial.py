"""One closed-loop arena trial: render, see, decide, drive, step the physics.

A trial is fully described by a frozen :class:`TrialConfig`; the same config
gives the same result, bit for bit, wherever it runs (every random draw
comes from generators seeded by ``config.seed``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

import arena
import neural
import render
from runs.experiments.onsets import OnsetLog
from runs.experiments.pipeline import Eye, Sight

__all__ = ["TrialConfig", "TrialResult", "run_trial", "Trial"]

TEXTURES = tuple(render.TEXTURES)


def _fail(name, value, what):
    raise ValueError(f"{name} must be {what}, got {value!r}")


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class TrialConfig:
    """Everything that defines a closed-loop trial."""

    model: str = "lgmds+dsns"
    robots: int = 4
    speed_cm_s: float = 6.0
    minutes: float = 1.0
    seed: int = 0
    texture: str = "stripes"
    texture_period_m: float = 0.04
    wall_dark: float = 0.6
    """Gray levels of the wall texture: a mild contrast, so that a robot's
    own forward motion does not drive the LGMDs from afar (a high-contrast
    wall fires them at 25 cm)."""
    wall_light: float = 0.8
    robot_gray: float = render.ROBOT_GRAY
    camera_noise: float = 1.0
    """Sensor noise of every camera, gray levels (standard deviation)."""
    fps: float = 30.0
    steer_gain: float = 0.1
    """g_w of Eq. 13, cm/s of wheel speed per unit of TR'. The paper's 10 asks
    for up to 150 cm/s of wheel-speed difference (TR' reaches sigma_1 = 15),
    four times the top speed: every translation makes the robot spin on the
    spot and the spin's own optic flow fires the LGMDs. 0.1 turns at most
    about 0.9 rad/s (README, Modelling choices)."""
    tracking: str = "literal"
    """How the tracking turn is kept from firing the LGMDs by its own optic
    flow: 'literal' (Eq. 13 as it is), 'rate_limit' (its yaw rate clipped at
    ``turn_limit_rad_s``) or 'efference' (collisions ignored while it turns
    faster than that); see arena.behaviour."""
    turn_limit_rad_s: float = 0.2
    """The yaw rate where 'rate_limit' and 'efference' act, rad/s."""
    field_of_view_deg: float = 70.0
    """The camera's horizontal field of view (paper Section III: 70 degrees): what
    each robot sees (render.Camera) and what the ground truth calls "in view"
    (arena.ArenaConfig) are both this one value."""
    vision: tuple = field(default=())
    """Vision parameter overrides as (dotted name, value) pairs, e.g. (("lgmd1.k_sig", 0.4),)."""

    def __post_init__(self):
        if self.model not in neural.MODELS:
            _fail("model", self.model, f"one of {', '.join(neural.MODELS)}")
        if not isinstance(self.robots, int) or isinstance(self.robots, bool) or not 1 <= self.robots <= 64:
            _fail("robots", self.robots, "an int in [1, 64]")
        if not _number(self.speed_cm_s) or not 0 <= self.speed_cm_s <= 35:
            _fail("speed_cm_s", self.speed_cm_s, "a number in [0, 35] (cm/s)")
        if not _number(self.minutes) or not 0 < self.minutes <= 24 * 60:
            _fail("minutes", self.minutes, "a number in (0, 1440]")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or not 0 <= self.seed < 2**31:
            _fail("seed", self.seed, "an int in [0, 2**31)")
        if self.texture not in TEXTURES:
            _fail("texture", self.texture, f"one of {', '.join(TEXTURES)}")
        if not _number(self.texture_period_m) or self.texture_period_m <= 0:
            _fail("texture_period_m", self.texture_period_m, "a number > 0 (m)")
        for name in ("robot_gray", "wall_dark", "wall_light"):
            if not _number(getattr(self, name)) or not 0 <= getattr(self, name) <= 1:
                _fail(name, getattr(self, name), "a number in [0, 1]")
        if not _number(self.camera_noise) or not 0 <= self.camera_noise <= 50:
            _fail("camera_noise", self.camera_noise, "a number in [0, 50] (gray levels)")
        if not _number(self.steer_gain) or not 0 <= self.steer_gain <= 1000:
            _fail("steer_gain", self.steer_gain, "a number in [0, 1000]")
        if self.tracking not in arena.TRACKING_MODES:
            _fail("tracking", self.tracking, f"one of {', '.join(arena.TRACKING_MODES)}")
        if not _number(self.turn_limit_rad_s) or not 0 <= self.turn_limit_rad_s <= 100:
            _fail("turn_limit_rad_s", self.turn_limit_rad_s, "a number in [0, 100] (rad/s)")
        if not _number(self.fps) or not 1 <= self.fps <= 1000:
            _fail("fps", self.fps, "a number in [1, 1000]")
        if not _number(self.field_of_view_deg) or not 10 <= self.field_of_view_deg <= 170:
            _fail("field_of_view_deg", self.field_of_view_deg, "a number in [10, 170] (degrees)")
        object.__setattr__(self, "vision", tuple(tuple(p) for p in dict(self.vision).items()))
        self.vision_params()  # unknown or out-of-range overrides fail here, before any trial

    @property
    def frames(self) -> int:
        return max(1, round(self.minutes * 60.0 * self.fps))

    def camera(self) -> render.Camera:
        """Every robot's camera: the field of view and the sensor noise of the trial."""
        return render.Camera(fov_deg=self.field_of_view_deg, noise_std=self.camera_noise)

    def arena_config(self) -> arena.ArenaConfig:
        return arena.ArenaConfig(n_robots=self.robots, fps=self.fps,
                                 field_of_view_deg=self.field_of_view_deg)

    def vision_params(self) -> neural.VisionParams:
        base = neural.VisionParams(model=self.model, fps=self.fps)
        return neural.with_overrides(base, dict(self.vision))

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["vision"] = dict(self.vision)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TrialConfig":
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ValueError(f"unknown trial setting {sorted(unknown)[0]!r}")
        d = dict(d)
        if "vision" in d:
            d["vision"] = tuple(dict(d["vision"]).items())
        return cls(**d)

    @property
    def key(self) -> str:
        """A file-name-safe identity: readable head, hash of the whole config."""
        digest = hashlib.sha1(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:10]
        model = self.model.replace("+", "-")
        return f"{model}_r{self.robots}_v{self.speed_cm_s:g}_s{self.seed}_{digest}"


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
        behaviour = arena.BehaviourParams(speed_cm_s=c.speed_cm_s, gain_w=c.steer_gain,
                                          tracking=c.tracking,
                                          turn_limit_rad_s=c.turn_limit_rad_s)
        self.ctrl = arena.Behaviour(behaviour, n, seed=c.seed + 1, config=self.arena_config)
        names = arena.RULE_SET_NAMES
        self.recorder = arena.EventRecorder(
            self.arena_config, arena.rule_set(names[0]),
            alternatives={name: arena.rule_set(name) for name in names[1:]})
        self.camera = c.camera()
        shading = render.Shading(texture=c.texture, texture_period_m=c.texture_period_m,
                                 texture_seed=c.seed, wall_dark=c.wall_dark,
                                 wall_light=c.wall_light)
        self.sight = Sight(Eye(self.camera, self.world.walls, shading), c.vision_params(), n)
        self.vision = self.sight.vision
        self.walls = self.sight.eye.walls
        self.discs = np.zeros((n, 4))
        self.discs[:, 2] = self.arena_config.robot_radius_m
        self.discs[:, 3] = c.robot_gray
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
        self.discs[:, :2] = poses[:, :2]
        key = (self.config.seed << 32) | self.frame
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
        self.onsets.push(out, self.ctrl.state, left, right)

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
    return TrialResult(
        config=config,
        frames=frames,
        wall_seconds=wall,
        counts=trial.recorder.counts(),
        counts_per_robot=trial.recorder.counts_per_robot(),
        events=[tuple(e) for e in trial.recorder.events],
        records=rec,
        counts_by_rules={arena.RULE_SET_NAMES[0]: trial.recorder.counts(),
                         **{name: trial.recorder.counts(name) for name in trial.recorder.causes}},
        causes_by_rules={name: [cause for cause, _ in causes]
                         for name, causes in trial.recorder.causes.items()},
        explanations=trial.explanations,
    )
