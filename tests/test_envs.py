"""The arena as PettingZoo / Gymnasium environments: their API checkers, seeding,
and the paper's controller as a policy."""

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

from runs.envs import ArenaEnv, ArenaParallelEnv, ArenaVectorEnv, PaperController  # noqa: E402
from runs.experiments.trial import TrialConfig  # noqa: E402

SHORT = TrialConfig(robots=3, minutes=0.05, speed_cm_s=10.0)


@pytest.mark.parametrize("observation", ["view", "neurons"])
def test_parallel_env_passes_the_pettingzoo_api_test(observation):
    parallel_api_test(ArenaParallelEnv(SHORT, observation=observation), num_cycles=40)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_single_robot_env_passes_the_gymnasium_checker():
    check_env(ArenaEnv(SHORT), skip_render_check=True)


def _rollout(env, seed, frames=40):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(7)
    seen = [np.stack([obs[a] for a in env.possible_agents])]
    for _ in range(frames):
        actions = {a: rng.uniform(-10, 30, 2).astype(np.float32) for a in env.agents}
        obs, rewards, _, _, _ = env.step(actions)
        seen.append(np.stack([obs[a] for a in env.possible_agents]))
    return np.stack(seen)


def test_same_seed_same_actions_same_observations():
    a = _rollout(ArenaParallelEnv(SHORT), seed=3)
    b = _rollout(ArenaParallelEnv(SHORT), seed=3)
    c = _rollout(ArenaParallelEnv(SHORT), seed=4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_the_papers_controller_drives_every_robot_and_contacts_cost_reward():
    env = ArenaParallelEnv(TrialConfig(robots=4, minutes=0.2, speed_cm_s=10.0),
                           render_mode="rgb_array")
    obs, _ = env.reset(seed=1)
    controller = PaperController(env.config, env.possible_agents)
    last = env.trial.world.poses()
    total, contacts, driven = 0.0, 0, np.zeros(4)
    while env.agents:
        obs, rewards, _, _, infos = env.step(controller(obs))
        total += sum(rewards.values())
        contacts += sum(1 for i in infos.values() for e in i["events"] if e[2] == "contact")
        now = env.trial.world.poses()
        driven += np.linalg.norm(now[:, :2] - last[:, :2], axis=1)
        last = now
    assert total == -contacts
    # 12 s at 10 cm/s is 1.2 m: everyone drove most of it (less the avoidance turns)
    assert (driven > 0.5).all(), driven
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_bad_options_are_clear():
    with pytest.raises(ValueError, match="observation"):
        ArenaParallelEnv(SHORT, observation="pixels")
    with pytest.raises(ValueError, match="render_mode"):
        ArenaEnv(SHORT, render_mode="human")


def test_the_vector_env_steps_each_copy_as_the_single_env_bit_for_bit():
    config = TrialConfig(robots=3, minutes=0.1, speed_cm_s=10.0)
    vector = ArenaVectorEnv(3, config)
    assert vector.observation_space.shape == (3, 72, 99)
    assert vector.action_space.shape == (3, 2)
    singles = [ArenaEnv(config) for _ in range(3)]
    obs, _ = vector.reset(seed=11)
    alone = [env.reset(seed=11 + k)[0] for k, env in enumerate(singles)]
    assert np.array_equal(obs, np.stack(alone))
    rng = np.random.default_rng(2)
    rewards = np.zeros(3)
    for _ in range(config.frames):
        actions = rng.uniform(0, 35, (3, 2)).astype(np.float32)
        obs, reward, terminated, truncated, infos = vector.step(actions)
        steps = [env.step(a) for env, a in zip(singles, actions)]
        assert np.array_equal(obs, np.stack([s[0] for s in steps]))
        assert reward.tolist() == [s[1] for s in steps]
        assert truncated.tolist() == [s[3] for s in steps]
        assert infos["events"] == [s[4]["events"] for s in steps]
        rewards += reward
    assert truncated.all() and not terminated.any()
    assert rewards.sum() < 0  # the copies crashed now and then, and paid for it
    obs, reward, _, truncated, _ = vector.step(np.zeros((3, 2)))  # next-step autoreset
    assert not truncated.any() and np.array_equal(obs, np.stack(
        [env.reset(seed=config.seed + k)[0] for k, env in enumerate(singles)]))
