"""The arena as reinforcement-learning environments (``pip install -e '.[env]'``):
a PettingZoo ParallelEnv (one agent a robot), a Gymnasium Env for one learner
among robots with the paper's controller, K of those as one VectorEnv over the
batched runner, and that controller as a policy.
Nothing here is imported by the other commands."""

from runs.envs.parallel import OBSERVATIONS, ArenaParallelEnv, collision_reward
from runs.envs.policy import PaperController
from runs.envs.single import ArenaEnv
from runs.envs.vector import ArenaVectorEnv

__all__ = ["OBSERVATIONS", "ArenaEnv", "ArenaParallelEnv", "ArenaVectorEnv", "PaperController",
           "collision_reward"]
