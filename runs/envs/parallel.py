"""The arena as a PettingZoo ``ParallelEnv``: one agent a robot.

Each step: the agents' wheel speeds (cm/s, clipped at the Colias top speed)
drive the robots through one frame of physics, the ground truth counts the
frame's events, and every robot's camera renders its next view. The reward
of a robot is, by default, minus one per contact episode it starts
(``collision_reward``); pass ``reward=`` (a function of the frame's events
and the agent's index) for another. ``observation="neurons"`` adds the
vision system's potentials and spike counts to each view.
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from runs.experiments.trial import Trial, TrialConfig

__all__ = ["ArenaParallelEnv", "OBSERVATIONS", "collision_reward", "seeded", "topdown_rgb"]

OBSERVATIONS = ("view", "neurons")


def seeded(config: TrialConfig, seed) -> TrialConfig:
    """``config`` with ``seed`` (unchanged when seed is None)."""
    return config if seed is None else TrialConfig.from_dict({**config.to_dict(),
                                                               "seed": int(seed)})


def topdown_rgb(trial):
    """The arena from above, RGB uint8, or None before the first reset."""
    if trial is None:
        return None
    import render

    bgr = render.topdown(trial.walls, trial.discs, trial.world.poses(), cam=trial.camera,
                         own=trial.own)
    return np.ascontiguousarray(bgr[..., ::-1])


def collision_reward(events, robot: int) -> float:
    """Minus one for each contact episode ``robot`` started this frame."""
    return -float(sum(1 for e in events if e.robot == robot and e.event == "contact"))


class ArenaParallelEnv(ParallelEnv):
    """``config`` sets the arena, robots, look and vision; its ``minutes`` the
    episode length (truncation). ``render_mode="rgb_array"`` gives the arena
    from above."""

    metadata = {"name": "synvis_arena_v0", "render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, config: TrialConfig | None = None, observation: str = "view",
                 reward=collision_reward, render_mode: str | None = None):
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, "
                             f"got {observation!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config or TrialConfig()
        self.observation = observation
        self.reward = reward
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self.config.robots)]
        self.agents = []
        self.trial = None
        self._top_cm_s = 100.0 * self.config.arena_config().max_speed_m_s

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        camera = self.config.camera()
        view = spaces.Box(0, 255, (camera.height, camera.width), np.uint8)
        if self.observation == "view":
            return view
        return spaces.Dict({
            "view": view,
            "potentials": spaces.Box(-1.0, 1.0, (4,), np.float64),
            "spikes": spaces.Box(0, 10_000, (4,), np.int64),
        })

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Box(-self._top_cm_s, self._top_cm_s, (2,), np.float32)

    def reset(self, seed=None, options=None):
        self.trial = Trial(seeded(self.config, seed))
        self.agents = list(self.possible_agents)
        self._frame = 0
        self._see()
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions):
        trial = self.trial
        wheels = np.zeros((2, self.config.robots))
        for i, agent in enumerate(self.possible_agents):
            action = np.asarray(actions.get(agent, (0.0, 0.0)), np.float64).reshape(2)
            wheels[:, i] = np.clip(action, -self._top_cm_s, self._top_cm_s) / 100.0
        trial.world.set_wheels(wheels[0], wheels[1])
        trial.physics()
        events = trial.count()
        self._frame += 1
        self._see()
        truncated = self._frame >= self.config.frames
        rewards = {a: self.reward(events, i) for i, a in enumerate(self.possible_agents)}
        observations = self._observations()
        infos = {a: {"events": [tuple(e) for e in events if e.robot == i]}
                 for i, a in enumerate(self.possible_agents)}
        terminations = {a: False for a in self.agents}
        truncations = {a: truncated for a in self.agents}
        if truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self):
        return topdown_rgb(self.trial) if self.render_mode == "rgb_array" else None

    def close(self):
        self.trial = None

    def _see(self):
        self.trial.render()
        if self.observation == "neurons":
            self.trial.see()

    def _observations(self) -> dict:
        views = self.trial.views
        if self.observation == "view":
            return {a: views[i].copy() for i, a in enumerate(self.possible_agents)}
        out = self.trial.out
        return {a: {"view": views[i].copy(), "potentials": out.potentials[i].copy(),
                    "spikes": out.spikes[i].astype(np.int64)}
                for i, a in enumerate(self.possible_agents)}
