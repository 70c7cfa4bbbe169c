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
@pytest.mark.parametrize("observation", ["view", "neurons"])
def test_single_robot_env_passes_the_gymnasium_checker(observation):
    check_env(ArenaEnv(SHORT, observation=observation), skip_render_check=True)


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
    for env, action in ((ArenaParallelEnv(SHORT), {}), (ArenaEnv(SHORT), np.zeros(2))):
        with pytest.raises(RuntimeError, match="reset"):
            env.step(action)


def test_the_vector_env_steps_each_copy_as_the_single_env_bit_for_bit():
    config = TrialConfig(robots=3, minutes=0.1, speed_cm_s=10.0)
    vector = ArenaVectorEnv(3, config)
    assert vector.observation_space.shape == (3, 72, 99)
    assert vector.action_space.shape == (3, 2)
    singles = [ArenaEnv(config) for _ in range(3)]
    obs, _ = vector.reset(seed=11)
    start = obs.copy()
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
    assert not truncated.any() and not reward.any()
    # each copy's next episode is the single env's next one: reset() without a seed
    assert np.array_equal(obs, np.stack([env.reset()[0] for env in singles]))
    assert all(not np.array_equal(obs[k], start[k]) for k in range(3))  # new episodes
    for _ in range(30):
        actions = rng.uniform(0, 35, (3, 2)).astype(np.float32)
        obs, reward, _, _, infos = vector.step(actions)
        steps = [env.step(a) for env, a in zip(singles, actions)]
        assert np.array_equal(obs, np.stack([s[0] for s in steps]))
        assert reward.tolist() == [s[1] for s in steps]
        assert infos["events"] == [s[4]["events"] for s in steps]


SEED3 = TrialConfig(robots=3, minutes=0.05, speed_cm_s=10.0, seed=3)


def _episode(env, seed, frames=8):
    """The observations of an episode begun by ``env.reset(seed=seed)`` under fixed actions."""
    obs, _ = env.reset(seed=seed)
    seen = [obs]
    for _ in range(frames):
        if isinstance(env, ArenaParallelEnv):
            obs = env.step({a: np.array([12.0, 8.0], np.float32) for a in env.agents})[0]
        elif isinstance(env, ArenaVectorEnv):
            obs = env.step(np.full((env.num_envs, 2), [12.0, 8.0], np.float32))[0]
        else:
            obs = env.step(np.array([12.0, 8.0], np.float32))[0]
        seen.append(obs)
    if isinstance(env, ArenaParallelEnv):
        return np.stack([np.stack([o[a] for a in env.possible_agents]) for o in seen])
    return np.stack(seen)


ENVS = {"single": lambda: ArenaEnv(SEED3), "parallel": lambda: ArenaParallelEnv(SEED3),
        "vector": lambda: ArenaVectorEnv(2, SEED3)}


@pytest.mark.parametrize("kind", sorted(ENVS))
def test_reset_without_a_seed_plays_the_next_episode_of_the_envs_stream(kind):
    make = ENVS[kind]
    env = make()
    same = [_episode(env, 3), _episode(env, 3)]
    assert np.array_equal(*same)
    env = make()
    first, second = _episode(env, 3), _episode(env, None)
    assert not np.array_equal(first, second)
    assert not np.array_equal(second, _episode(env, None))  # and the one after is new too
    env = make()  # the same calls, the same episodes, every time
    assert np.array_equal(first, _episode(env, 3)) and np.array_equal(second, _episode(env, None))
    # the first reset without a seed is the config's seed, then its stream
    env = make()
    assert np.array_equal(first, _episode(env, None)) and np.array_equal(second,
                                                                         _episode(env, None))


def test_the_vector_envs_copies_each_have_their_own_stream():
    vector, singles = ArenaVectorEnv(2, SEED3), [ArenaEnv(SEED3) for _ in range(2)]
    vector.reset(seed=5)
    for k, env in enumerate(singles):
        env.reset(seed=5 + k)
    obs, _ = vector.reset()
    alone = [env.reset()[0] for env in singles]
    assert np.array_equal(obs, np.stack(alone)) and not np.array_equal(*alone)


def test_the_parallel_env_rejects_an_action_dict_with_the_wrong_agents():
    env = ArenaParallelEnv(SHORT)
    env.reset(seed=1)
    go = np.array([10.0, 10.0], np.float32)
    with pytest.raises(ValueError, match="unknown agents: robot_9, pilot"):
        env.step({"robot_0": go, "robot_1": go, "robot_2": go, "robot_9": go, "pilot": go})
    with pytest.raises(ValueError, match="no action for live agents: robot_0, robot_2"):
        env.step({"robot_1": go})
    env.step({a: go for a in env.agents})  # the right agents still step
    env.agents = ["robot_0", "robot_1"]  # as after robot_2's episode ended
    with pytest.raises(ValueError, match="episode has ended: robot_2"):
        env.step({a: go for a in env.possible_agents})


def test_the_single_env_observes_the_neurons_like_the_parallel_env():
    env, plain = ArenaEnv(SHORT, observation="neurons"), ArenaEnv(SHORT)
    obs, _ = env.reset(seed=2)
    assert obs in env.observation_space and set(obs) == {"view", "potentials", "spikes"}
    assert env.observation_space == ArenaParallelEnv(SHORT, observation="neurons") \
        .observation_space("robot_0")
    parallel = ArenaParallelEnv(SHORT, observation="neurons").reset(seed=2)[0]["robot_0"]
    for name in obs:  # the same values at the start, before the robots are driven apart
        assert np.array_equal(obs[name], parallel[name])
    assert np.array_equal(obs["view"], plain.reset(seed=2)[0])
    for _ in range(40):
        action = np.array([30.0, 30.0], np.float32)
        obs, *_ = env.step(action)
        assert np.array_equal(obs["view"], plain.step(action)[0])  # the same episode
        assert np.array_equal(obs["potentials"], env.trial.out.potentials[0])
        assert np.array_equal(obs["spikes"], env.trial.out.spikes[0])
    with pytest.raises(ValueError, match="observation"):
        ArenaEnv(SHORT, observation="pixels")
