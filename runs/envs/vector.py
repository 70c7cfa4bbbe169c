"""K copies of :class:`runs.envs.ArenaEnv` as one Gymnasium ``VectorEnv``,
stepped in lockstep by the batched runner (runs.experiments.batch): one
render call and one vision call a step for every robot of every copy.

Copy k is the arena of ``config`` with seed ``seed + k`` (``reset(seed=seed)``;
the first ``reset()`` without a seed takes the config's) and then the next
episodes of its own stream (runs.envs.parallel): its robot 0 takes
``actions[k]`` (wheel speeds, cm/s), its other robots keep the paper's
controller. Copy k's observations, rewards and events are bit for bit those
of ``ArenaEnv(config)`` reset with seed ``seed + k``, then reset without a
seed for each next episode, and given the same actions (tests/test_envs.py).
All copies end together (``config.minutes``); the next ``step`` then starts
each copy's next episode (Gymnasium's next-step autoreset), as ``reset()`` does.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from runs.envs.parallel import collision_reward, next_seed, seeded, stream
from runs.experiments.batch import Batch
from runs.experiments.trial import TrialConfig

__all__ = ["ArenaVectorEnv"]


class ArenaVectorEnv(VectorEnv):
    """``num_envs`` single-learner arenas; observations (num_envs, 72, 99) uint8."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_fps": 30}

    def __init__(self, num_envs: int, config: TrialConfig | None = None,
                 reward=collision_reward):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        self.num_envs = num_envs
        self.config = config or TrialConfig()
        self.reward = reward
        camera = self.config.camera()
        top = 100.0 * self.config.arena_config().max_speed_m_s
        self.single_observation_space = spaces.Box(0, 255, (camera.height, camera.width),
                                                   np.uint8)
        self.single_action_space = spaces.Box(-top, top, (2,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._top_cm_s = top
        self.batch = None
        self._streams = None  # copy k's generator of episode seeds
        self._ended = False

    def reset(self, *, seed=None, options=None):
        if seed is None and self._streams is None:
            seed = self.config.seed
        super().reset(seed=seed)
        if seed is None:
            seeds = [next_seed(s) for s in self._streams]
        else:
            seeds = [int(seed) + k for k in range(self.num_envs)]
            self._streams = [stream(s) for s in seeds]
        configs = [seeded(self.config, s) for s in seeds]
        self.batch = Batch(configs, event_lag=0)  # rewards need each frame's events at once
        assert self.batch.order == list(range(self.num_envs))  # equal keys keep their order
        self._ended = False
        self.batch.sense()
        return self._observations(), {}

    def step(self, actions):
        if self.batch is None:
            raise RuntimeError("call reset() before step()")
        if self._ended:  # next-step autoreset: this step only starts new episodes
            observations, infos = self.reset()
            zeros = np.zeros(self.num_envs, bool)
            return observations, np.zeros(self.num_envs), zeros, zeros.copy(), infos
        batch = self.batch
        actions = np.asarray(actions, np.float64).reshape(self.num_envs, 2)
        mine = np.clip(actions, -self._top_cm_s, self._top_cm_s) / 100.0
        # the batch orders copies by their parameters, which all share: copy k is trial k,
        # and its robot 0 (the learner) the first of its rows
        batch.act(given=(batch.worlds.starts[:-1], mine[:, 0], mine[:, 1]))
        batch.sense()
        events = batch.frame_events
        truncated = np.full(self.num_envs, batch.frame >= self.config.frames)
        self._ended = bool(truncated[0])
        rewards = np.array([self.reward(e, 0) for e in events])
        infos = {"events": [[tuple(x) for x in e if x.robot == 0] for e in events]}
        return (self._observations(), rewards, np.zeros(self.num_envs, bool), truncated, infos)

    def close_extras(self, **kwargs):
        self.batch = None

    def _observations(self):
        return np.ascontiguousarray(self.batch.views[self.batch.worlds.starts[:-1]])
