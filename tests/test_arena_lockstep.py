"""arena.Worlds and the arena.World it steps: one frame loop (arena.lockstep)."""

import numpy as np
import pytest

import arena

CONFIGS = (arena.ArenaConfig(n_robots=3), arena.ArenaConfig(n_robots=5, substeps=10,
                                                             steer_every=5),
           arena.ArenaConfig(n_robots=2, stuck_after_s=0.1))


def _wheels(rng, n):
    # mostly forward: into the walls and each other, and pushing on
    return rng.uniform(0.1, 0.35, n), rng.uniform(0.1, 0.35, n)


def _alone(frames):
    """Each world of CONFIGS stepped on its own, with the wheels _together gives it."""
    worlds = [arena.World(cfg, seed=k) for k, cfg in enumerate(CONFIGS)]
    rng = np.random.default_rng(3)
    for _ in range(frames):
        for world in worlds:
            world.set_wheels(*_wheels(rng, world.n_robots))
            world.step()
    return worlds


def test_a_joined_world_reads_and_drives_its_rows_of_the_worlds():
    alone = [arena.World(cfg, seed=k) for k, cfg in enumerate(CONFIGS)]
    worlds = arena.Worlds(arena.World(cfg, seed=k) for k, cfg in enumerate(CONFIGS))
    starts = worlds.starts.tolist()
    assert starts == [0, 3, 8, 10]
    rng = np.random.default_rng(3)
    stuck = np.zeros(worlds.n_robots, dtype=bool)
    for _ in range(150):
        for world, single in zip(worlds.worlds, alone):  # each drives its own rows
            wheels = _wheels(rng, world.n_robots)
            world.set_wheels(*wheels)
            single.set_wheels(*wheels)
            single.step()
        worlds.step()
        for k, (world, single) in enumerate(zip(worlds.worlds, alone)):
            rows = slice(starts[k], starts[k + 1])
            assert world.frame == single.frame == worlds.frame
            for read in ("poses", "previous_poses", "velocities", "previous_velocities",
                         "contact_time", "in_contact", "stuck"):
                np.testing.assert_array_equal(getattr(world, read)(), getattr(single, read)())
            np.testing.assert_array_equal(worlds.poses()[rows], single.poses())
            np.testing.assert_array_equal(worlds.stuck()[rows], single.stuck())
            assert world.contacts == single.contacts
        stuck |= worlds.stuck()
    assert worlds.frame == 150 and stuck.any()  # the comparison saw contacts


def test_worlds_joined_after_some_frames_go_on_as_alone():
    alone = _alone(120)
    before = _alone(60)
    worlds = arena.Worlds(before)
    rng = np.random.default_rng(3)
    for _ in range(60):  # the generator as _alone draws it: 60 frames in
        for world in before:
            _wheels(rng, world.n_robots)
    for _ in range(60):
        worlds.set_wheels(*np.concatenate([_wheels(rng, w.n_robots) for w in before], axis=1))
        worlds.step()
    for world, single in zip(before, alone):
        np.testing.assert_array_equal(world.poses(), single.poses())
        np.testing.assert_array_equal(world.previous_poses(), single.previous_poses())
        np.testing.assert_array_equal(world.contact_time(), single.contact_time())
        assert world.contacts == single.contacts and world.frame == 120
    assert any(w.contacts for w in alone)


def test_a_joined_world_is_stepped_only_by_its_worlds():
    first, second = (arena.World(cfg, seed=1) for cfg in CONFIGS[:2])
    worlds = arena.Worlds([first, second])
    with pytest.raises(RuntimeError, match="stepped by the arena.Worlds"):
        first.step()
    with pytest.raises(ValueError, match="one arena.Worlds only"):
        arena.Worlds([first])
    assert first.frame == 0 and worlds.frame == 0


def test_worlds_that_cannot_be_stepped_together_are_refused():
    world = arena.World(CONFIGS[0], seed=1)
    with pytest.raises(ValueError, match="one arena.Worlds only"):
        arena.Worlds([world, world])
    later = arena.World(CONFIGS[1], seed=1)
    later.step()
    with pytest.raises(ValueError, match="at one frame"):
        arena.Worlds([arena.World(CONFIGS[0], seed=1), later])
    faster = arena.ArenaConfig(n_robots=2, max_speed_m_s=0.2)
    with pytest.raises(ValueError, match="max_speed_m_s"):
        arena.Worlds([arena.World(CONFIGS[0], seed=1), arena.World(faster, seed=1)])
    with pytest.raises(ValueError, match="non-empty"):
        arena.Worlds([])


def test_worlds_set_wheels_checks_as_world_does():
    worlds = arena.Worlds(arena.World(cfg, seed=2) for cfg in CONFIGS)
    with pytest.raises(ValueError, match=r"shape \(10,\)"):
        worlds.set_wheels(np.zeros(3), np.zeros(3))
    left = np.zeros(10)
    left[4] = np.inf
    with pytest.raises(ValueError, match="finite"):
        worlds.set_wheels(left, np.zeros(10))
