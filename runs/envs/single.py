"""The arena as a Gymnasium ``Env`` for one learner: robot 0 takes the actions,
the other robots keep the paper's controller (vision, switch, Eq. 13).
Seeding as in runs.envs.parallel: the env's ``np_random`` is its stream of
episode seeds."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from runs.envs.parallel import (check_observation, collision_reward, next_seed,
                                observation_space, observe, seeded, topdown_rgb)
from runs.experiments.trial import Trial, TrialConfig

__all__ = ["ArenaEnv"]


class ArenaEnv(gymnasium.Env):
    """Observation: robot 0's 99 x 72 view (``observation="neurons"`` adds its
    four potentials and spike counts); action: its wheel speeds (cm/s);
    reward: ``reward(events, 0)``, by default minus one per contact episode."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, config: TrialConfig | None = None, observation: str = "view",
                 reward=collision_reward, render_mode: str | None = None):
        check_observation(observation)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config or TrialConfig()
        self.observation = observation
        self.reward = reward
        self.render_mode = render_mode
        top = 100.0 * self.config.arena_config().max_speed_m_s
        self.observation_space = observation_space(self.config, observation)
        self.action_space = spaces.Box(-top, top, (2,), np.float32)
        self._top_cm_s = top
        self.trial = None
        self._started = False  # np_random may exist before the first reset (Gymnasium's lazy one)

    def reset(self, *, seed=None, options=None):
        if seed is None and not self._started:
            seed = self.config.seed
        super().reset(seed=seed)
        self._started = True
        episode = next_seed(self.np_random) if seed is None else int(seed)
        self.trial = Trial(seeded(self.config, episode))
        self.trial.sense()
        return observe(self.trial, 0, self.observation), {}

    def step(self, action):
        if self.trial is None:
            raise RuntimeError("call reset() before step()")
        trial = self.trial
        mine = np.clip(np.asarray(action, np.float64).reshape(2), -self._top_cm_s, self._top_cm_s)
        trial.act(given=(0, mine[0] / 100.0, mine[1] / 100.0))  # robot 0's wheels are the action's
        trial.sense()
        events = trial.events
        truncated = trial.frame >= self.config.frames
        info = {"events": [tuple(e) for e in events if e.robot == 0]}
        return (observe(trial, 0, self.observation), self.reward(events, 0), False, truncated,
                info)

    def render(self):
        return topdown_rgb(self.trial) if self.render_mode == "rgb_array" else None
