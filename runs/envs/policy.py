"""The paper's controller as a policy for :class:`runs.envs.ArenaParallelEnv`:
each robot's vision system, the switch and Eq. 13's behaviours (arena.Behaviour)."""

from __future__ import annotations

import numpy as np

import arena
import neural
from runs.experiments.trial import TrialConfig

__all__ = ["PaperController"]


class PaperController:
    """``actions = controller(observations)`` for the env's agents, in cm/s.

    It keeps its own vision state and behaviour state machines, seeded like
    a trial's; the stuck reflex needs the world, so it never fires here."""

    def __init__(self, config: TrialConfig, agents):
        self.agents = list(agents)
        n = len(self.agents)
        camera = config.camera()
        self.vision = neural.VisionSystem(config.vision_params(), n, camera.height, camera.width)
        self.behaviour = arena.Behaviour(config.behaviour_params(), n, seed=config.behaviour_seed,
                                         config=config.arena_config())
        self._still = np.zeros(n, bool)

    def __call__(self, observations) -> dict:
        views = np.stack([_view(observations[a]) for a in self.agents])
        out = self.vision.step(views)
        left, right = self.behaviour.step(out.pattern, out.collision, out.turning, self._still)
        return {a: np.array([100.0 * left[i], 100.0 * right[i]], np.float32)
                for i, a in enumerate(self.agents)}


def _view(observation):
    return observation["view"] if isinstance(observation, dict) else observation
