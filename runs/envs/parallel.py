"""The arena as a PettingZoo ``ParallelEnv``: one agent a robot.

Each step: the agents' wheel speeds (cm/s, clipped at the Colias top speed)
drive the robots through one frame of physics, the ground truth counts the
frame's events, and every robot's camera renders its next view. The reward
of a robot is, by default, minus one per contact episode it starts
(``collision_reward``); pass ``reward=`` (a function of the frame's events
and the agent's index) for another. ``observation="neurons"`` adds the
vision system's potentials and spike counts to each view. ``step`` takes an
action for every live agent and for no other.

Seeding (here and in the other envs): an episode is the trial of the config
with the episode's seed. ``reset(seed=s)`` plays seed ``s`` and restarts the
env's stream of episodes at ``s``; the first ``reset()`` without a seed does
so with the config's seed; a later ``reset()`` plays the stream's next seed,
drawn from a generator seeded by the stream's start (``stream``), so that a
new episode differs from the last and the same calls give the same episodes.
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from runs.experiments.trial import Trial, TrialConfig

__all__ = ["ArenaParallelEnv", "OBSERVATIONS", "SEEDS", "check_observation", "collision_reward",
           "next_seed", "observation_space", "observe", "seeded", "stream", "topdown_rgb"]

OBSERVATIONS = ("view", "neurons")

#: Episode seeds are trial seeds: ints in [0, 2**31) (TrialConfig).
SEEDS = 2**31


def seeded(config: TrialConfig, seed: int) -> TrialConfig:
    """``config`` with ``seed``."""
    return TrialConfig.from_dict({**config.to_dict(), "seed": int(seed)})


def stream(seed: int) -> np.random.Generator:
    """The generator of the episode seeds that follow an episode of ``seed``:
    Gymnasium's ``np_random`` for that seed, so that every env draws alike."""
    return seeding.np_random(int(seed))[0]


def next_seed(generator: np.random.Generator) -> int:
    """The next episode's seed from an env's ``stream``."""
    return int(generator.integers(SEEDS))


def check_observation(observation: str) -> None:
    if observation not in OBSERVATIONS:
        raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, "
                         f"got {observation!r}")


def observation_space(config: TrialConfig, observation: str) -> spaces.Space:
    """A robot's observation: its view, and with "neurons" its vision system's
    four potentials and spike counts."""
    camera = config.camera()
    view = spaces.Box(0, 255, (camera.height, camera.width), np.uint8)
    if observation == "view":
        return view
    return spaces.Dict({
        "view": view,
        "potentials": spaces.Box(-1.0, 1.0, (4,), np.float64),
        "spikes": spaces.Box(0, 10_000, (4,), np.int64),
    })


def observe(trial, robot: int, observation: str):
    """Robot ``robot``'s observation of ``trial`` (copies, not views of its buffers)."""
    view = trial.views[robot].copy()
    if observation == "view":
        return view
    out = trial.out
    return {"view": view, "potentials": out.potentials[robot].copy(),
            "spikes": out.spikes[robot].astype(np.int64)}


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
        check_observation(observation)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config or TrialConfig()
        self.observation = observation
        self.reward = reward
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self.config.robots)]
        self.agents = []
        self.trial = None
        self._stream = None
        self._top_cm_s = 100.0 * self.config.arena_config().max_speed_m_s

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return observation_space(self.config, self.observation)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Box(-self._top_cm_s, self._top_cm_s, (2,), np.float32)

    def reset(self, seed=None, options=None):
        if seed is None and self._stream is None:
            seed = self.config.seed
        if seed is not None:
            self._stream = stream(seed)
        episode = next_seed(self._stream) if seed is None else int(seed)
        # the agents drive every robot: no paper's controller, and no vision unless observed
        self.trial = Trial(seeded(self.config, episode), controller=False,
                           vision=self.observation == "neurons")
        self.agents = list(self.possible_agents)
        self.trial.sense()
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions):
        if self.trial is None:
            raise RuntimeError("call reset() before step()")
        self._check_agents(actions)
        trial = self.trial
        wheels = np.zeros((2, self.config.robots))
        for i, agent in enumerate(self.possible_agents):
            if agent in actions:
                action = np.asarray(actions[agent], np.float64).reshape(2)
                wheels[:, i] = np.clip(action, -self._top_cm_s, self._top_cm_s) / 100.0
        trial.act(given=(slice(None), wheels[0], wheels[1]))
        trial.sense()
        events = trial.events
        truncated = trial.frame >= self.config.frames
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

    def _check_agents(self, actions):
        """A dropped or defaulted action would teach a learner the wrong robot's outcome."""
        unknown = [str(a) for a in actions if a not in self.possible_agents]
        ended = [str(a) for a in actions if a in self.possible_agents and a not in self.agents]
        missing = [a for a in self.agents if a not in actions]
        if unknown:
            raise ValueError(f"actions for unknown agents: {', '.join(unknown)} "
                             f"(the agents are {', '.join(self.possible_agents)})")
        if ended:
            raise ValueError(f"actions for agents whose episode has ended: {', '.join(ended)}")
        if missing:
            raise ValueError(f"no action for live agents: {', '.join(missing)}")

    def _observations(self) -> dict:
        return {a: observe(self.trial, i, self.observation)
                for i, a in enumerate(self.possible_agents)}
