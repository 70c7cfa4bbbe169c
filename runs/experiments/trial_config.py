"""The configuration of a closed-loop trial: everything that defines it.

The same config gives the same trial, bit for bit, wherever it runs (every
random draw comes from generators seeded by ``seed``); ``key`` names its
result file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field

import arena
import neural
import render

__all__ = ["TEXTURES", "TrialConfig"]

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

    def shading(self) -> render.Shading:
        """How the arena looks; the random texture is seeded by the trial's seed."""
        return render.Shading(texture=self.texture, texture_period_m=self.texture_period_m,
                              texture_seed=self.seed, wall_dark=self.wall_dark,
                              wall_light=self.wall_light)

    def noise_key(self, frame: int) -> int:
        """The key of the sensor noise of ``frame``: distinct for every seed and frame."""
        return (self.seed << 32) | frame

    def behaviour_params(self) -> arena.BehaviourParams:
        return arena.BehaviourParams(speed_cm_s=self.speed_cm_s, gain_w=self.steer_gain,
                                     tracking=self.tracking,
                                     turn_limit_rad_s=self.turn_limit_rad_s)

    @property
    def behaviour_seed(self) -> int:
        """The behaviours' generator seed: not the world's, whose draws place the robots."""
        return self.seed + 1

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
