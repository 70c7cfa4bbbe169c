"""The arena as a Gymnasium ``Env`` for one learner: robot 0 takes the actions,
the other robots keep the paper's controller (vision, switch, Eq. 13)."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from runs.envs.parallel import collision_reward, seeded, topdown_rgb
from runs.experiments.trial import Trial, TrialConfig

__all__ = ["ArenaEnv"]


class ArenaEnv(gymnasium.Env):
    """Observation: robot 0's 99 x 72 view; action: its wheel speeds (cm/s);
    reward: ``reward(events, 0)``, by default minus one per contact episode."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, config: TrialConfig | None = None, reward=collision_reward,
                 render_mode: str | None = None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config or TrialConfig()
        self.reward = reward
        self.render_mode = render_mode
        camera = self.config.camera()
        top = 100.0 * self.config.arena_config().max_speed_m_s
        self.observation_space = spaces.Box(0, 255, (camera.height, camera.width), np.uint8)
        self.action_space = spaces.Box(-top, top, (2,), np.float32)
        self._top_cm_s = top
        self.trial = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.trial = Trial(seeded(self.config, seed))
        self._frame = 0
        self._see()
        return self.trial.views[0].copy(), {}

    def step(self, action):
        trial = self.trial
        out = trial.out
        left, right = trial.ctrl.step(out.pattern, out.collision, out.turning, trial.world.stuck())
        left, right = left.copy(), right.copy()
        mine = np.clip(np.asarray(action, np.float64).reshape(2), -self._top_cm_s, self._top_cm_s)
        left[0], right[0] = mine / 100.0
        trial.world.set_wheels(left, right)
        trial.physics()
        events = trial.count()
        self._frame += 1
        self._see()
        truncated = self._frame >= self.config.frames
        info = {"events": [tuple(e) for e in events if e.robot == 0]}
        return (trial.views[0].copy(), self.reward(events, 0), False, truncated, info)

    def render(self):
        return topdown_rgb(self.trial) if self.render_mode == "rgb_array" else None

    def _see(self):
        self.trial.render()
        self.trial.see()
