"""arena.events: the ground-truth rules on constructed scenes, and counting."""

import math

import numpy as np
import pytest

import arena

CFG2 = arena.ArenaConfig(n_robots=2)
RULES = arena.EventRules()
WALLS = arena.arena_walls(0.70, 0.55)


def _velocities(poses, speeds):
    poses = np.asarray(poses, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    heading = poses[:, 2]
    return np.stack([speeds * np.cos(heading), speeds * np.sin(heading), 0 * speeds], axis=1)


def _classify(poses, speeds, robot=0):
    cfg = arena.ArenaConfig(n_robots=len(poses))
    poses = np.asarray(poses, dtype=float)
    return arena.classify_avoidance(robot, poses, _velocities(poses, speeds), WALLS, cfg, RULES)


def test_head_on_approach_is_alr():
    assert _classify([[0.25, 0.3, 0.0], [0.45, 0.3, math.pi]], [0.06, 0.06]) == ("ALR", 1)


def test_approach_at_an_angle_is_alr():
    # robot 1, 30 degrees to the right, heads for where robot 0 will be in 1 s
    side = 0.1 * math.tan(math.radians(30))
    assert _classify([[0.2, 0.3, 0.0], [0.3, 0.3 - side, math.pi / 2]], [0.1, side]) == ("ALR", 1)
    # the same approach from 45 degrees is outside the default field of view
    side = 0.1 * math.tan(math.radians(45))
    assert _classify([[0.2, 0.3, 0.0], [0.3, 0.3 - side, math.pi / 2]], [0.1, side]) == ("AN", -1)


def test_robot_crossing_well_ahead_is_atr():
    # robot 1 crosses 15 cm ahead, fast, and is gone long before robot 0 gets there
    assert _classify([[0.2, 0.3, 0.0], [0.35, 0.25, math.pi / 2]], [0.06, 0.3]) == ("ATR", 1)


def test_robot_moving_away_is_atr():
    assert _classify([[0.2, 0.3, 0.0], [0.3, 0.3, 0.0]], [0.06, 0.1]) == ("ATR", 1)


def test_wall_ahead_is_ap():
    assert _classify([[0.62, 0.3, 0.0], [0.2, 0.3, 0.0]], [0.06, 0.06]) == ("AP", 1)
    assert _classify([[0.3, 0.08, -math.pi / 2 - 0.3]], [0.06]) == ("AP", 0)


def test_looming_robot_beats_wall_ahead():
    poses = [[0.55, 0.3, 0.0], [0.65, 0.3, math.pi]]
    assert _classify(poses, [0.06, 0.06]) == ("ALR", 1)


def test_nothing_in_view_is_an():
    # robot 1 right behind and closing: out of view, so not the cause
    assert _classify([[0.35, 0.3, 0.0], [0.25, 0.3, 0.0]], [0.06, 0.2]) == ("AN", -1)
    # wall beside, not ahead
    assert _classify([[0.35, 0.03, 0.0]], [0.06]) == ("AN", -1)


def test_far_robot_is_not_a_cause():
    assert _classify([[0.05, 0.3, 0.0], [0.6, 0.3, 0.0]], [0.06, 0.0]) == ("AN", -1)


def test_wall_travel():
    travel = arena.wall_travel(np.array([0.3, 0.2, 0.0]), WALLS, 0.02)
    np.testing.assert_allclose(travel, [np.inf, 0.38, np.inf, np.inf])
    travel = arena.wall_travel(np.array([0.3, 0.2, -math.pi / 3]), WALLS, 0.02)
    assert travel[0] == pytest.approx(0.18 / math.sin(math.pi / 3))


def test_field_of_view():
    poses = np.array([[0.3, 0.3, 0.0], [0.4, 0.3 + 0.1 * math.tan(math.radians(34)), 0.0],
                      [0.4, 0.3 - 0.1 * math.tan(math.radians(50)), 0.0], [0.2, 0.3, 0.0]])
    seen, dist = arena.robots_in_view(0, poses, arena.ArenaConfig(n_robots=4))
    np.testing.assert_array_equal(seen, [False, True, False, False])
    assert dist[3] == pytest.approx(0.1)


def test_every_in_view_reads_the_configured_field_of_view():
    poses = np.array([[0.35, 0.03, 0.0], [0.45, 0.03 + 0.1 * math.tan(math.radians(34)), 0.0]])
    narrow, wide = (arena.ArenaConfig(n_robots=2, field_of_view_deg=f) for f in (40.0, 130.0))
    # robot 1's centre is 34 degrees left, its edge 9.5 degrees nearer
    assert not arena.robots_in_view(0, poses, narrow)[0][1]
    assert arena.robots_in_view(0, poses, wide)[0][1]
    still = np.zeros((2, 3))
    assert arena.nearest_in_view(0, poses, still, narrow).other == -1
    assert arena.nearest_in_view(0, poses, still, wide).other == 1
    centre = arena.EventRules(contact_view="centre")
    pair = arena.ContactEpisode(10, -1, 0, 1, -1)
    assert arena.classify_contact(pair, poses, WALLS, narrow, centre)[0] == (0, "HwR", 1)
    assert arena.classify_contact(pair, poses, WALLS, wide, centre)[0] == (0, "CwR", 1)
    # the bottom wall is 90 degrees right: seen within fov / 2 + the 30 degree margin
    wall = arena.ContactEpisode(10, -1, 0, -1, 0)
    assert arena.classify_contact(wall, poses, WALLS, narrow, RULES) == [(0, "HwP", 0)]
    assert arena.classify_contact(wall, poses, WALLS, wide, RULES) == [(0, "CwP", 0)]


def _drive(poses, wheels, frames, seed=0):
    """Drive fixed wheel speeds, recording events each frame; -> recorder, world."""
    cfg = arena.ArenaConfig(n_robots=len(poses))
    world = arena.World(cfg, poses=poses)
    ctrl = arena.Behaviour(n_robots=len(poses), seed=seed, config=cfg)  # never triggered
    rec = arena.EventRecorder(cfg)
    world.set_wheels(np.asarray(wheels, float), np.asarray(wheels, float))
    for _ in range(frames):
        world.step()
        rec.update(world, ctrl)
    return rec, world


def test_collision_seen_coming_is_cwr_and_a_rear_end_hit_is_not():
    # robot 0 drives into the back of robot 1, which stands facing away
    rec, world = _drive([[0.2, 0.3, 0.0], [0.35, 0.3, 0.0]], [0.1, 0.0], 90)
    assert len(world.contacts) == 1
    per_robot = rec.counts_per_robot()
    np.testing.assert_array_equal(per_robot["CwR"], [1, 0])
    np.testing.assert_array_equal(per_robot["HwR"], [0, 1])
    assert [(e.robot, e.event, e.cause, e.other) for e in rec.events] == [
        (0, "contact", "CwR", 1), (1, "contact", "HwR", 0)]
    assert rec.events[0].frame == world.contacts[0].start_frame


def test_head_on_collision_counts_for_both():
    rec, world = _drive([[0.25, 0.3, 0.0], [0.45, 0.3, math.pi]], [0.1, 0.1], 60)
    assert len(world.contacts) == 1
    np.testing.assert_array_equal(rec.counts_per_robot()["CwR"], [1, 1])
    assert rec.counts()["CwR"] == 2 and rec.counts()["HwR"] == 0


def test_side_hit_is_not_the_victims_failure():
    # robot 0 drives into robot 1's flank; robot 1 is pushed into the bottom wall
    rec, world = _drive([[0.35, 0.16, -math.pi / 2], [0.35, 0.06, 0.0]], [0.1, 0.0], 120)
    c = rec.counts_per_robot()
    np.testing.assert_array_equal(c["CwR"], [1, 0])
    np.testing.assert_array_equal(c["HwR"], [0, 1])
    np.testing.assert_array_equal(c["HwP"], [0, 1])
    np.testing.assert_array_equal(c["CwP"], [0, 0])


def test_wall_contact_seen_coming_is_cwp_and_counted_once():
    rec, world = _drive([[0.35, 0.12, -math.pi / 2 + 0.5]], [0.1], 150)  # pushes on for 4 s
    assert rec.counts()["CwP"] == 1 and len(world.contacts) == 1
    assert sum(rec.counts().values()) == 1


def test_recorded_avoidance_is_classified_at_onset():
    cfg = CFG2
    world = arena.World(cfg, poses=[[0.25, 0.3, 0.0], [0.45, 0.3, math.pi]])
    ctrl = arena.Behaviour(arena.BehaviourParams(speed_cm_s=6.0), n_robots=2, seed=0, config=cfg)
    rec = arena.EventRecorder(cfg)
    idle = np.zeros(2, dtype=np.int64)
    events = []
    for frame in range(40):
        collision = np.array([frame == 30, False])  # decided on the poses of frame 30
        left, right = ctrl.step(idle, collision, np.zeros(2), world.stuck())
        world.set_wheels(left, right)
        world.step()
        events += rec.update(world, ctrl)
    assert [tuple(e) for e in events] == [(30, 0, "avoid", "ALR", 1)]
    assert rec.counts()["ALR"] == 1


def test_update_must_follow_the_frames():
    world = arena.World(CFG2, seed=0)
    ctrl = arena.Behaviour(n_robots=2, config=CFG2)
    rec = arena.EventRecorder(CFG2)
    world.step()
    rec.update(world, ctrl)
    with pytest.raises(ValueError, match="once per frame"):
        rec.update(world, ctrl)
    with pytest.raises(ValueError, match="robots"):
        arena.EventRecorder(arena.ArenaConfig(n_robots=3)).update(world, ctrl)


def test_counts_cover_every_key():
    rec = arena.EventRecorder(CFG2)
    assert set(rec.counts()) == set(arena.COUNT_KEYS)
    assert set(rec.counts_per_robot()) == set(arena.COUNT_KEYS)
    assert {"CwR", "CwP", "ALR", "ATR", "AP", "AN", "HwR", "HwP", "reflex"} == set(arena.COUNT_KEYS)


def test_success_rates():
    counts = {"AP": 9, "CwP": 1, "ALR": 6, "ATR": 1, "CwR": 1}
    assert arena.success_rates(counts) == pytest.approx((0.9, 0.75))
    sr1, sr2 = arena.success_rates({"AP": 0, "CwP": 0, "ALR": 0, "ATR": 0, "CwR": 2})
    assert math.isnan(sr1) and sr2 == 0.0
    per_robot = {"AP": np.array([1, 0]), "CwP": np.array([1, 0]), "ALR": np.array([2, 1]),
                 "ATR": np.array([0, 1]), "CwR": np.array([2, 0])}
    sr1, sr2 = arena.success_rates(per_robot)
    np.testing.assert_allclose(sr1, [0.5, np.nan])
    np.testing.assert_allclose(sr2, [0.5, 0.5])


@pytest.mark.parametrize("name, value", [
    ("horizon_s", 0.0), ("contact_margin_m", -0.01), ("view_range_m", float("nan")),
    ("wall_ahead_m", -1.0), ("wall_view_margin_deg", 200.0),
])
def test_rules_reject_bad_values(name, value):
    with pytest.raises(ValueError, match=name):
        arena.EventRules(**{name: value})


def test_same_seed_same_events():
    def run(seed):
        cfg = arena.ArenaConfig(n_robots=4)
        world = arena.World(cfg, seed=seed)
        params = arena.BehaviourParams(speed_cm_s=10.0)
        ctrl = arena.Behaviour(params, n_robots=4, seed=seed, config=cfg)
        rec = arena.EventRecorder(cfg)
        rng = np.random.default_rng(seed)
        for _ in range(900):
            pattern = rng.integers(0, 5, size=4)
            collision = rng.random(4) < 0.02
            turning = rng.normal(0, 0.2, 4) * (pattern >= 3)
            left, right = ctrl.step(pattern, collision, turning, world.stuck())
            world.set_wheels(left, right)
            world.step()
            rec.update(world, ctrl)
        return rec.events, world.poses()
    events_a, poses_a = run(11)
    events_b, poses_b = run(11)
    assert events_a == events_b and np.array_equal(poses_a, poses_b) and len(events_a) > 5
    events_c, _ = run(12)
    assert events_c != events_a


def test_named_rule_sets():
    assert arena.RULE_SET_NAMES[0] == "strict" and arena.rule_set("strict") == arena.EventRules()
    video = arena.rule_set("video")
    assert video.contact_margin_m == 0.04 and video.contact_view == "centre"
    with pytest.raises(ValueError, match="unknown rule set 'nope'"):
        arena.rule_set("nope")
    with pytest.raises(ValueError, match="contact_view"):
        arena.EventRules(contact_view="half")


def test_near_miss_is_alr_only_under_the_video_rule():
    # robot 1 crosses 6 cm ahead of a still robot 0: a 2 cm gap at the closest
    poses = np.array([[0.2, 0.3, 0.0], [0.26, 0.27, math.pi / 2]])
    vel = _velocities(poses, [0.0, 0.1])
    video = arena.rule_set("video")
    assert arena.classify_avoidance(0, poses, vel, WALLS, CFG2, RULES) == ("ATR", 1)
    assert arena.classify_avoidance(0, poses, vel, WALLS, CFG2, video) == ("ALR", 1)


def test_contact_at_the_edge_of_the_view_is_cwr_only_under_the_strict_rule():
    # robot 1 touches robot 0 at 50 degrees off its heading: its edge is in view, its centre not
    a = math.radians(50)
    poses = np.array([[0.3, 0.3, 0.0], [0.3 + 0.04 * math.cos(a), 0.3 + 0.04 * math.sin(a), math.pi]])
    episode = arena.ContactEpisode(10, -1, 0, 1, -1)
    strict = arena.classify_contact(episode, poses, WALLS, CFG2, RULES)
    video = arena.classify_contact(episode, poses, WALLS, CFG2, arena.rule_set("video"))
    assert strict[0] == (0, "CwR", 1) and video[0] == (0, "HwR", 1)


def test_recorder_labels_every_event_under_each_rule_set():
    cfg = arena.ArenaConfig(n_robots=4)
    world = arena.World(cfg, seed=3)
    ctrl = arena.Behaviour(arena.BehaviourParams(speed_cm_s=10.0), n_robots=4, seed=4, config=cfg)
    rec = arena.EventRecorder(cfg, alternatives={"video": arena.rule_set("video")})
    rng = np.random.default_rng(5)
    for _ in range(1500):
        pattern = np.full(4, arena.LOOMING)
        ctrl.step(pattern, rng.random(4) < 0.03, np.zeros(4), world.stuck())
        world.set_wheels(*ctrl_wheels(ctrl, cfg))
        world.step()
        rec.update(world, ctrl)
    assert len(rec.causes["video"]) == len(rec.events) > 20
    for event, (cause, _) in zip(rec.events, rec.causes["video"]):
        assert (event.event == "contact") == (cause in ("CwR", "HwR", "CwP", "HwP"))
    strict, video = rec.counts(), rec.counts("video")
    assert sum(strict.values()) == sum(video.values())
    assert video["ALR"] >= strict["ALR"]  # a looser looming rule
    with pytest.raises(ValueError, match="no alternative rules named 'x'"):
        rec.counts("x")


def ctrl_wheels(ctrl, cfg):
    # the controller's last wheels, rebuilt from its state for this test's open loop
    forward = ctrl.params.speed_cm_s / 100.0
    turning = ctrl.state == arena.AVOIDING
    spin = np.where(ctrl.turn_left, 1.0, -1.0) * 0.1 * turning
    return np.where(turning, -spin, forward), np.where(turning, spin, forward)


def test_nearest_in_view_geometry():
    # robot 1 crosses 20 cm ahead from left to right at 10 cm/s; robot 0 still
    poses = np.array([[0.2, 0.3, 0.0], [0.4, 0.35, -math.pi / 2], [0.5, 0.3, 0.0]])
    vel = _velocities(poses, [0.0, 0.1, 0.0])
    n = arena.nearest_in_view(0, poses, vel, arena.ArenaConfig(n_robots=3))
    assert n.other == 1 and n.distance_m == pytest.approx(math.hypot(0.2, 0.05))
    assert n.bearing_rad == pytest.approx(math.atan2(0.05, 0.2))
    # d(bearing)/dt = (p x u) / |p|^2 = (0.2 * -0.1) / 0.0425
    assert n.bearing_rate_rad_s == pytest.approx(-0.02 / 0.0425)
    assert n.closest_gap_m == pytest.approx(0.2 - 0.04) and n.closest_time_s == pytest.approx(0.5)
    # the observer's own turn moves the bearing the other way
    vel[0, 2] = 0.3
    turning = arena.nearest_in_view(0, poses, vel, arena.ArenaConfig(n_robots=3))
    assert turning.bearing_rate_rad_s == pytest.approx(-0.02 / 0.0425 - 0.3)
    alone = arena.nearest_in_view(0, poses[:1], vel[:1], arena.ArenaConfig(n_robots=1))
    assert alone.other == -1 and math.isnan(alone.distance_m)
