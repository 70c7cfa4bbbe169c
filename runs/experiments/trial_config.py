"""The configuration of a closed-loop trial: everything that defines it.

The same config gives the same trial, bit for bit, wherever it runs (every
random draw comes from generators seeded by ``seed``); ``key`` names its
result file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field

import arena
import neural
import render
from runs.experiments.fields import check_fields, choice, integer, number, plain

__all__ = ["TEXTURES", "TrialConfig"]

TEXTURES = tuple(render.TEXTURES)


@dataclass(frozen=True)
class TrialConfig:
    """Everything that defines a closed-loop trial."""

    model: str = choice("lgmds+dsns", neural.MODELS)
    robots: int = integer(4, 1, 64)
    speed_cm_s: float = number(6.0, 0, 35, unit="cm/s")
    minutes: float = number(1.0, 0, 24 * 60, low_open=True)
    seed: int = integer(0, 0, 2**31 - 1)
    texture: str = choice("stripes", TEXTURES)
    texture_period_m: float = number(0.04, 0, low_open=True, unit="m")
    wall_dark: float = number(0.6, 0, 1)
    """Gray levels of the wall texture: a mild contrast, so that a robot's
    own forward motion does not drive the LGMDs from afar (a high-contrast
    wall fires them at 25 cm)."""
    wall_light: float = number(0.8, 0, 1)
    robot_gray: float = number(render.ROBOT_GRAY, 0, 1)
    camera_noise: float = number(1.0, 0, 50, unit="gray levels")
    """Sensor noise of every camera, gray levels (standard deviation)."""
    fps: float = number(30.0, 1, 1000)
    steer_gain: float = number(0.1, 0, 1000)
    """g_w of Eq. 13, cm/s of wheel speed per unit of TR'. The paper's 10 asks
    for up to 150 cm/s of wheel-speed difference (TR' reaches sigma_1 = 15),
    four times the top speed: every translation makes the robot spin on the
    spot and the spin's own optic flow fires the LGMDs. 0.1 turns at most
    about 0.9 rad/s (README, Modelling choices)."""
    tracking: str = choice("literal", arena.TRACKING_MODES)
    """How the tracking turn is kept from firing the LGMDs by its own optic
    flow: 'literal' (Eq. 13 as it is), 'rate_limit' (its yaw rate clipped at
    ``turn_limit_rad_s``) or 'efference' (collisions ignored while it turns
    faster than that); see arena.behaviour."""
    turn_limit_rad_s: float = number(0.2, 0, 100, unit="rad/s")
    """The yaw rate where 'rate_limit' and 'efference' act, rad/s."""
    field_of_view_deg: float = number(70.0, 10, 170, unit="degrees")
    """The camera's horizontal field of view (paper Section III: 70 degrees): what
    each robot sees (render.Camera) and what the ground truth calls "in view"
    (arena.ArenaConfig) are both this one value."""
    vision: tuple = field(default=())
    """Vision parameter overrides as (dotted name, value) pairs, e.g. (("lgmd1.k_sig", 0.4),)."""

    def __post_init__(self):
        check_fields(self)
        object.__setattr__(self, "vision", tuple((name, plain(value))
                                                for name, value in dict(self.vision).items()))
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
