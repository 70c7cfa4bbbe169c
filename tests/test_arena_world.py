"""arena.World: kinematics, walls, contact episodes, determinism."""

import math

import numpy as np
import pytest

import arena

R = 0.02


def _world(poses, **cfg):
    cfg = arena.ArenaConfig(n_robots=len(poses), **cfg)
    return arena.World(cfg, poses=poses)


def _run(world, left, right, frames):
    shape = (world.n_robots,)
    world.set_wheels(np.broadcast_to(left, shape), np.broadcast_to(right, shape))
    for _ in range(frames):
        world.step()


def _unwrap_rotation(world, left, right, frames):
    """Integrated heading change of robot 0 over ``frames`` frames."""
    world.set_wheels(np.full(world.n_robots, left), np.full(world.n_robots, right))
    total, last = 0.0, world.poses()[0, 2]
    for _ in range(frames):
        world.step()
        now = world.poses()[0, 2]
        total += (now - last + math.pi) % (2 * math.pi) - math.pi
        last = now
    return total


@pytest.mark.parametrize("name, value", [
    ("width_m", -0.7), ("height_m", 0.0), ("n_robots", 0), ("n_robots", 2.5),
    ("robot_radius_m", 0.3), ("wheel_base_m", 0.05), ("max_speed_m_s", float("nan")),
    ("fps", 0), ("substeps", 0), ("field_of_view_deg", 400.0), ("elasticity", 1.5),
    ("friction", -1.0), ("contact_merge_frames", -1), ("stuck_after_s", 0.0),
])
def test_config_rejects_bad_values(name, value):
    with pytest.raises(ValueError, match=name):
        arena.ArenaConfig(**{name: value})


def test_config_defaults_follow_the_paper():
    cfg = arena.ArenaConfig()
    assert (cfg.width_m, cfg.height_m, cfg.n_robots) == (0.70, 0.55, 4)
    assert cfg.robot_diameter_m == pytest.approx(0.04)
    assert cfg.max_speed_cm_s == pytest.approx(35.0)
    assert cfg.frame_dt_s == pytest.approx(1 / 30)
    assert cfg.substep_dt_s == pytest.approx(1 / 30 / cfg.substeps)


def test_walls_are_the_arena_faces():
    world = arena.World(arena.ArenaConfig(), seed=0)
    expected = [[0, 0, 0.7, 0], [0.7, 0, 0.7, 0.55], [0.7, 0.55, 0, 0.55], [0, 0.55, 0, 0]]
    assert world.walls.shape == (4, 4)
    np.testing.assert_allclose(world.walls, expected)


@pytest.mark.parametrize("speed", [0.06, 0.10, 0.35])
def test_straight_drive_covers_v_t(speed):
    world = _world([[0.05, 0.275, 0.0]])
    frames = int(round(0.55 / speed * 30))  # about 55 cm of travel
    _run(world, speed, speed, frames)
    x, y, heading = world.poses()[0]
    expected = speed * frames / 30
    assert x - 0.05 == pytest.approx(expected, rel=0.02)
    assert abs(y - 0.275) < 1e-6 and abs(heading) < 1e-6
    np.testing.assert_allclose(world.velocities()[0], [speed, 0, 0], atol=1e-9)


def test_heading_sets_the_direction_of_travel():
    world = _world([[0.35, 0.275, 2.0]])
    _run(world, 0.1, 0.1, 30)
    dx, dy = world.poses()[0, :2] - [0.35, 0.275]
    assert math.atan2(dy, dx) == pytest.approx(2.0, abs=1e-6)
    assert math.hypot(dx, dy) == pytest.approx(0.1, rel=0.02)


def test_equal_and_opposite_wheels_spin_in_place():
    world = _world([[0.35, 0.275, 0.3]])
    rotation = _unwrap_rotation(world, -0.1, 0.1, 60)
    omega = 2 * 0.1 / world.config.wheel_base_m
    assert rotation == pytest.approx(omega * 2.0, rel=0.02)
    np.testing.assert_allclose(world.poses()[0, :2], [0.35, 0.275], atol=1e-6)
    clockwise = _unwrap_rotation(world, 0.1, -0.1, 30)
    assert clockwise == pytest.approx(-omega * 1.0, rel=0.02)


def test_wheel_speeds_saturate():
    world = _world([[0.05, 0.275, 0.0]])
    _run(world, 5.0, 5.0, 30)
    assert world.poses()[0, 0] - 0.05 == pytest.approx(0.35, rel=0.02)


def test_set_wheels_rejects_bad_input():
    world = arena.World(arena.ArenaConfig(), seed=0)
    with pytest.raises(ValueError, match="shape"):
        world.set_wheels(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="finite"):
        world.set_wheels(np.array([0, 0, np.nan, 0]), np.zeros(4))


def test_poses_are_checked():
    cfg = arena.ArenaConfig(n_robots=2)
    with pytest.raises(ValueError, match="overlap"):
        arena.World(cfg, poses=[[0.3, 0.3, 0], [0.33, 0.3, 0]])
    with pytest.raises(ValueError, match="inside"):
        arena.World(cfg, poses=[[0.01, 0.3, 0], [0.4, 0.3, 0]])
    with pytest.raises(ValueError, match="shape"):
        arena.World(cfg, poses=[[0.3, 0.3, 0]])


def test_random_placement_is_inside_and_apart():
    cfg = arena.ArenaConfig(n_robots=7)
    for seed in range(20):
        poses = arena.World(cfg, seed=seed).poses()
        x, y = poses[:, 0], poses[:, 1]
        assert (x >= R).all() and (x <= 0.7 - R).all() and (y >= R).all() and (y <= 0.55 - R).all()
        d = np.hypot(x[:, None] - x, y[:, None] - y) + np.eye(7)
        assert d.min() >= 2 * R
        assert (poses[:, 2] >= -math.pi).all() and (poses[:, 2] < math.pi).all()


def test_ten_minutes_at_top_speed_stays_inside_without_overlap():
    """7 robots at 35 cm/s for 18,000 frames, spinning at random now and then."""
    cfg = arena.ArenaConfig(n_robots=7)
    world = arena.World(cfg, seed=3)
    rng = np.random.default_rng(3)
    top, n = cfg.max_speed_m_s, cfg.n_robots
    spin_left = np.zeros(n, dtype=np.int64)
    spin_dir = np.ones(n)
    worst_wall, worst_overlap = 0.0, 0.0
    iu = np.triu_indices(n, 1)
    for frame in range(18_000):
        start = (spin_left == 0) & (rng.random(n) < 1 / 20)
        spin_left[start] = rng.integers(3, 12, size=int(start.sum()))
        spin_dir[start] = rng.choice([-1.0, 1.0], size=int(start.sum()))
        spinning = spin_left > 0
        left = np.where(spinning, -top * spin_dir, top)
        right = np.where(spinning, top * spin_dir, top)
        spin_left[spinning] -= 1
        world.set_wheels(left, right)
        world.step()
        p = world.poses()
        x, y = p[:, 0], p[:, 1]
        outside = max((R - x).max(), (x - (0.7 - R)).max(), (R - y).max(), (y - (0.55 - R)).max())
        d = np.hypot(x[:, None] - x, y[:, None] - y)[iu]
        worst_wall = max(worst_wall, outside)
        worst_overlap = max(worst_overlap, 2 * R - d.min())
    assert worst_wall < 3e-3, f"a robot went {worst_wall * 1e3:.2f} mm into a wall"
    assert worst_overlap < 3e-3, f"robots overlapped by {worst_overlap * 1e3:.2f} mm"
    assert len(world.contacts) > 100  # they did crash into things


def test_wall_contact_is_one_episode():
    world = _world([[0.35, 0.10, -math.pi / 2]])
    _run(world, 0.1, 0.1, 90)  # hits the bottom wall after about 0.8 s, keeps pushing
    assert len(world.contacts) == 1
    episode = world.contacts[0]
    assert (episode.robot, episode.other_robot, episode.wall, episode.end_frame) == (0, -1, 0, -1)
    assert episode.start_frame == pytest.approx((0.10 - R) / 0.1 * 30, abs=1.5)
    assert world.in_contact()[0]
    assert world.contact_time()[0] == pytest.approx((90 - episode.start_frame + 1) / 30)
    assert world.stuck()[0]
    assert world.poses()[0, 1] == pytest.approx(R, abs=2e-4)  # pushes, does not sink
    _run(world, -0.1, -0.1, 30)  # back off
    assert len(world.contacts) == 1
    end = world.contacts[0].end_frame
    assert 90 < end <= 92
    assert not world.in_contact()[0] and world.contact_time()[0] == 0 and not world.stuck()[0]


def test_robot_contact_is_one_episode_per_pair():
    world = _world([[0.25, 0.3, 0.0], [0.45, 0.3, math.pi], [0.35, 0.1, 0.0]])
    world.set_wheels(np.array([0.1, 0.1, 0.0]), np.array([0.1, 0.1, 0.0]))
    for _ in range(60):
        world.step()
    episodes = [(e.robot, e.other_robot, e.wall, e.end_frame) for e in world.contacts]
    assert episodes == [(0, 1, -1, -1)]
    np.testing.assert_array_equal(world.in_contact(), [True, True, False])
    gap = np.hypot(*(world.poses()[0, :2] - world.poses()[1, :2]))
    assert gap == pytest.approx(2 * R, abs=3e-4)


def test_previous_poses_are_one_frame_behind():
    world = _world([[0.2, 0.3, 0.0]])
    world.set_wheels(np.array([0.1]), np.array([0.1]))
    world.step()
    before = world.poses()
    world.step()
    np.testing.assert_array_equal(world.previous_poses(), before)
    assert world.frame == 2 and world.time_s == pytest.approx(2 / 30)


def _trajectory(seed, frames=600):
    cfg = arena.ArenaConfig(n_robots=5)
    world = arena.World(cfg, seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for frame in range(frames):
        if frame % 20 == 0:
            left, right = rng.uniform(-0.1, 0.35, size=(2, cfg.n_robots))
            world.set_wheels(left, right)
        world.step()
        out.append(np.hstack([world.poses(), world.velocities()]))
    return np.array(out), list(world.contacts)


def test_same_seed_same_run_bit_for_bit():
    a, contacts_a = _trajectory(7)
    b, contacts_b = _trajectory(7)
    assert np.array_equal(a, b) and contacts_a == contacts_b
    assert len(contacts_a) > 0
    c, contacts_c = _trajectory(8)
    assert not np.array_equal(a[0], c[0]) and not np.array_equal(a, c)


def test_direct_body_access_agrees_with_the_pymunk_properties():
    # World reads and drives bodies through Chipmunk's C API on pymunk's own
    # handles; a pymunk release that changed them would fail here
    world = arena.World(arena.ArenaConfig(n_robots=3), seed=4)
    world.set_wheels(np.array([0.05, -0.03, 0.1]), np.array([0.08, 0.03, 0.1]))
    for _ in range(20):
        world.step()
    poses, velocities = world.poses(), world.velocities()
    for i, body in enumerate(world._bodies):
        assert tuple(body.position) == tuple(poses[i, :2])
        assert math.remainder(body.angle - poses[i, 2], 2 * math.pi) == pytest.approx(0, abs=1e-12)
        assert (*body.velocity, body.angular_velocity) == tuple(velocities[i])
    omega = (0.08 - 0.05) / world.config.wheel_base_m
    assert world._controls[0].angular_velocity == pytest.approx(omega)
    assert abs(world._controls[0].velocity) == pytest.approx(0.065)


def test_wheels_to_twist_saturates_then_averages():
    speed, omega = arena.wheels_to_twist(0.5, -0.1, 0.35, 0.035)
    assert (speed, omega) == (0.5 * (0.35 + -0.1), (-0.1 - 0.35) / 0.035)
    assert arena.wheels_to_twist(0.1, 0.1, 0.35, 0.035) == (0.1, 0.0)


def test_set_wheels_drives_the_controls_with_the_compiled_twist():
    cfg = arena.ArenaConfig(n_robots=3)
    world = arena.World(cfg, seed=4)
    left, right = np.array([0.05, -0.5, 0.2]), np.array([0.08, 0.03, 0.9])
    world.set_wheels(left, right)
    world.step()
    for i, control in enumerate(world._controls):
        speed, omega = arena.wheels_to_twist(left[i], right[i], cfg.max_speed_m_s, cfg.wheel_base_m)
        assert control.angular_velocity == omega
        assert abs(control.velocity) == pytest.approx(abs(speed), rel=1e-12)


# --- the substep count: the fewest that keep the guarantees (ArenaConfig.substeps) ---

_SCRIPTED_SCENES = {
    "head-on pair": [[0.20, 0.275, 0.0], [0.50, 0.275, math.pi]],
    "into a wall square on": [[0.35, 0.20, -math.pi / 2]],
    "into a wall at 30 degrees": [[0.35, 0.20, -math.pi / 6]],
    "crossing pair": [[0.25, 0.15, math.pi / 4], [0.45, 0.15, 3 * math.pi / 4]],
    "into a corner": [[0.60, 0.45, math.pi / 4]],
}


def _episodes(poses, speed, **physics):
    cfg = arena.ArenaConfig(n_robots=len(poses), **physics)
    world = arena.World(cfg, seed=0, poses=np.array(poses))
    n = len(poses)
    for _ in range(240):
        world.set_wheels(np.full(n, speed), np.full(n, speed))
        world.step()
    return [tuple(e) for e in world.contacts]


@pytest.mark.parametrize("speed", [0.10, 0.35])
@pytest.mark.parametrize("scene", sorted(_SCRIPTED_SCENES))
def test_the_default_substeps_give_the_contact_episodes_of_ten(scene, speed):
    poses = _SCRIPTED_SCENES[scene]
    reference = _episodes(poses, speed, substeps=10, steer_every=5)
    assert reference  # every scene ends in a contact
    assert _episodes(poses, speed) == reference


def test_head_on_at_top_speed_overlaps_less_than_3_mm_and_never_passes_through():
    """The worst case of one substep's travel: two robots closing at 2 x 35 cm/s."""
    cfg = arena.ArenaConfig(n_robots=2)
    top = cfg.max_speed_m_s
    worst = 0.0
    for gap in np.linspace(0.10, 0.11, 12):  # every phase of the substep grid
        world = _world([[0.35 - gap / 2 - R, 0.275, 0.0], [0.35 + gap / 2 + R, 0.275, math.pi]])
        for _ in range(25):
            world.set_wheels(np.full(2, top), np.full(2, top))
            world.step()
            p = world.poses()
            assert p[0, 0] < p[1, 0]  # never through each other
            worst = max(worst, 2 * R - math.hypot(*(p[0, :2] - p[1, :2])))
    assert 1e-3 < worst < 3e-3, f"robots overlapped by {worst * 1e3:.2f} mm"


def test_stepping_chipmunk_compiled_or_directly_is_pymunks_space_step_bit_for_bit(monkeypatch):
    """arena.native steps Chipmunk from compiled code, arena.chipmunk from Python
    without pymunk's Space.step wrapper when it has nothing to do: all three
    give the same poses and contacts."""
    import arena.chipmunk as chipmunk
    import arena.native as native

    def run(world):
        rng = np.random.default_rng(4)
        out = []
        for _ in range(300):
            world.set_wheels(rng.uniform(-0.35, 0.35, 7), rng.uniform(-0.35, 0.35, 7))
            world.step()
            out.append(world.poses())
        return np.array(out), [tuple(e) for e in world.contacts]

    assert native.available()  # the platforms the project runs on
    compiled = run(arena.World(arena.ArenaConfig(n_robots=7), seed=2))
    monkeypatch.setattr(native, "available", lambda: False)
    direct = run(arena.World(arena.ArenaConfig(n_robots=7), seed=2))
    monkeypatch.setattr(chipmunk, "pending", lambda space: True)
    wrapped = run(arena.World(arena.ArenaConfig(n_robots=7), seed=2))
    for other in (direct, wrapped):
        np.testing.assert_array_equal(compiled[0], other[0])
        assert compiled[1] == other[1] and compiled[1]
