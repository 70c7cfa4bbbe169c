"""arena.Behaviour: Eq. 13, the avoidance turn, the stuck reflex."""

import math

import numpy as np
import pytest

import arena
from arena.behaviour import behaviour_step
from arena.behaviour_state import BehaviourOutputs, TurnState, new_outputs, new_turn_state

N = 4
IDLE = np.full(N, arena.IRRELEVANT)
NO = np.zeros(N, dtype=bool)
ZERO = np.zeros(N)


def _ctrl(speed=6.0, n=N, seed=0, **kw):
    return arena.Behaviour(arena.BehaviourParams(speed_cm_s=speed, **kw), n_robots=n, seed=seed)


def test_pattern_codes_mirror_the_vision_enum():
    codes = (arena.IRRELEVANT, arena.RECESSION, arena.LOOMING,
             arena.TRANSLATION_RIGHT, arena.TRANSLATION_LEFT)
    assert codes == (0, 1, 2, 3, 4)
    assert (arena.WANDERING, arena.TRACKING, arena.AVOIDING) == (0, 1, 2)


def test_wandering_drives_straight_at_the_initial_speed():
    for speed in (6.0, 10.0):
        ctrl = _ctrl(speed)
        patterns = np.array([arena.IRRELEVANT, arena.RECESSION, arena.LOOMING, arena.IRRELEVANT])
        left, right = ctrl.step(patterns, NO, ZERO, NO)
        np.testing.assert_allclose(left, speed / 100)
        np.testing.assert_allclose(right, speed / 100)
        assert (ctrl.state == arena.WANDERING).all()
        assert not ctrl.avoid_onset.any() and not ctrl.reflex_onset.any()


def test_translation_tracks_with_eq13():
    ctrl = _ctrl(6.0)
    right, left_, idle = arena.TRANSLATION_RIGHT, arena.TRANSLATION_LEFT, arena.IRRELEVANT
    patterns = np.array([right, left_, idle, right])
    turning = np.array([0.1, -0.2, 0.05, 5.0])
    left, right = ctrl.step(patterns, NO, turning, NO)
    # P_L = g_v v_i + g_w TR', P_R = g_v v_i - g_w TR' (cm/s), saturated at 35 cm/s
    np.testing.assert_allclose(left, [0.07, 0.04, 0.065, 0.35])
    np.testing.assert_allclose(right, [0.05, 0.08, 0.055, -0.35])
    tracking, wandering = arena.TRACKING, arena.WANDERING
    np.testing.assert_array_equal(ctrl.state, [tracking, tracking, wandering, tracking])


def test_eq13_wheels():
    # v_i = 6 cm/s, g_w = 10: TR' = 0, 1, -10 give powers (6, 6), (16, -4), (-94, 106) cm/s
    for steering, expected in ((0.0, (0.06, 0.06)), (0.1, (0.16, -0.04)), (-1.0, (-0.35, 0.35))):
        assert arena.eq13_wheels(0.06, steering, 0.35) == pytest.approx(expected)


def _closed_loop_turn(seed):
    """A robot in open space gets one collision; -> per-frame (state, heading change, position)."""
    cfg = arena.ArenaConfig(n_robots=1)
    world = arena.World(cfg, poses=[[0.35, 0.275, 0.4]])
    ctrl = arena.Behaviour(arena.BehaviourParams(speed_cm_s=6.0), n_robots=1, seed=seed, config=cfg)
    idle, no = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=bool)
    log, last = [], world.poses()[0]
    for frame in range(60):
        collision = np.array([frame == 0])
        left, right = ctrl.step(idle, collision, np.zeros(1), no)
        world.set_wheels(left, right)
        world.step()
        now = world.poses()[0]
        turn = (now[2] - last[2] + math.pi) % (2 * math.pi) - math.pi
        log.append((int(ctrl.state[0]), turn, now[:2].copy(), bool(ctrl.avoid_onset[0])))
        last = now
    return log, ctrl


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_collision_turns_in_place_by_more_than_pi_then_wanders(seed):
    log, ctrl = _closed_loop_turn(seed)
    states = [s for s, *_ in log]
    assert log[0][3] and not any(onset for *_, onset in log[1:])
    n_avoid = states.index(arena.WANDERING)
    assert all(s == arena.AVOIDING for s in states[:n_avoid])
    assert all(s == arena.WANDERING for s in states[n_avoid:])
    rotation = sum(turn for _, turn, _, _ in log[:n_avoid])
    assert math.pi < abs(rotation) <= 1.25 * math.pi + 1e-3
    assert (rotation > 0) == bool(ctrl.turn_left[0])
    start, turned = np.array([0.35, 0.275]), log[n_avoid - 1][2]
    assert np.hypot(*(turned - start)) < 1e-3  # in place
    # then wanders straight at v_i
    moved = np.hypot(*(log[-1][2] - turned))
    assert moved == pytest.approx(0.06 * (60 - n_avoid) / 30, rel=0.05)
    assert abs(sum(turn for _, turn, _, _ in log[n_avoid + 1:])) < 1e-6


def _collide_all(ctrl):
    n = ctrl.n_robots
    no = np.zeros(n, dtype=bool)
    ctrl.step(np.zeros(n, dtype=np.int64), ~no, np.zeros(n), no)


def test_turn_direction_and_angle_come_from_the_seed():
    ctrl = _ctrl(n=200, seed=5)
    _collide_all(ctrl)
    angles, lefts = ctrl.turn_remaining_rad + ctrl.turn_rate_rad_s / 30, ctrl.turn_left.copy()
    assert (angles > math.pi).all() and (angles <= 1.25 * math.pi + 1e-12).all()
    assert 60 < lefts.sum() < 140  # both directions, about half each
    again = _ctrl(n=200, seed=5)
    _collide_all(again)
    assert np.array_equal(again.turn_remaining_rad, ctrl.turn_remaining_rad)
    assert np.array_equal(again.turn_left, lefts)
    other = _ctrl(n=200, seed=6)
    _collide_all(other)
    assert not np.array_equal(other.turn_remaining_rad, ctrl.turn_remaining_rad)


def test_collisions_are_ignored_while_avoiding_and_while_settling():
    ctrl = _ctrl()
    always = np.ones(N, dtype=bool)
    onsets, states = [], []
    for _ in range(90):
        ctrl.step(IDLE, always, ZERO, NO)
        onsets.append(ctrl.avoid_onset.copy())
        states.append(ctrl.state.copy())
    onsets, states = np.array(onsets)[:, 0], np.array(states)[:, 0]
    starts = np.flatnonzero(onsets)
    assert starts[0] == 0 and len(starts) >= 2
    turn = np.flatnonzero(states[: starts[1]] == arena.AVOIDING)
    assert turn[0] == 0 and np.all(np.diff(turn) == 1)  # one unbroken turn
    assert len(turn) >= math.pi / (ctrl.turn_rate_rad_s / 30)  # at least pi
    settle = starts[1] - (turn[-1] + 1)  # frames driving between the turns
    assert settle == round(ctrl.params.collision_settle_s * 30)
    assert np.all(states[turn[-1] + 1: starts[1]] == arena.WANDERING)


def test_stuck_reflex_turns_and_is_not_a_vision_avoidance():
    cfg = arena.ArenaConfig(n_robots=1)
    world = arena.World(cfg, poses=[[0.35, 0.08, -math.pi / 2 + 0.2]])
    ctrl = arena.Behaviour(arena.BehaviourParams(speed_cm_s=6.0), n_robots=1, seed=0, config=cfg)
    rec = arena.EventRecorder(cfg)
    idle, no = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=bool)
    reflex_frames, touching = [], []
    for frame in range(240):
        left, right = ctrl.step(idle, no, np.zeros(1), world.stuck())
        world.set_wheels(left, right)
        world.step()
        rec.update(world, ctrl)
        assert not ctrl.avoid_onset.any()
        if ctrl.reflex_onset[0]:
            reflex_frames.append(frame)
        touching.append(bool(world.in_contact()[0]))
    contact = world.contacts[0]
    assert len(reflex_frames) == 1
    # fires once the robot has pushed for more than stuck_after_s
    assert reflex_frames[0] - contact.start_frame == pytest.approx(cfg.stuck_after_s * 30, abs=2)
    assert not touching[-1] and contact.end_frame > 0  # it drove off
    counts = rec.counts()
    assert counts["reflex"] == 1
    assert counts["ALR"] == counts["ATR"] == counts["AP"] == counts["AN"] == 0
    assert counts["CwP"] == 1


def test_reflex_waits_after_a_turn():
    ctrl = _ctrl(n=1, reflex_refractory_s=1.0)
    idle, yes, no = np.zeros(1, dtype=np.int64), np.ones(1, dtype=bool), np.zeros(1, dtype=bool)
    onsets = []
    for _ in range(120):
        ctrl.step(idle, no, np.zeros(1), yes)
        onsets.append(bool(ctrl.reflex_onset[0]))
    frames = np.flatnonzero(onsets)
    assert frames[0] == 0 and len(frames) >= 2
    turn_frames = math.ceil(math.pi / (ctrl.turn_rate_rad_s / 30))
    assert np.diff(frames).min() >= turn_frames + 30


def test_vision_collision_wins_over_the_reflex():
    ctrl = _ctrl(n=1)
    yes = np.ones(1, dtype=bool)
    ctrl.step(np.zeros(1, dtype=np.int64), yes, np.zeros(1), yes)
    assert ctrl.avoid_onset[0] and not ctrl.reflex_onset[0]


@pytest.mark.parametrize("args, match", [
    ((np.zeros(3, dtype=np.int64), NO, ZERO, NO), "shape"),
    ((np.full(N, 5), NO, ZERO, NO), "pattern"),
    ((np.full(N, -1), NO, ZERO, NO), "pattern"),
    ((np.zeros(N), NO, ZERO, NO), "pattern"),
    ((IDLE, np.zeros(N), ZERO, NO), "bool"),
    ((IDLE, NO, np.array([0, np.nan, 0, 0]), NO), "turning"),
    ((IDLE, NO, ZERO, np.zeros(N, dtype=np.int64)), "bool"),
])
def test_step_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        _ctrl().step(*args)


@pytest.mark.parametrize("name, value", [
    ("speed_cm_s", float("inf")), ("gain_w", "10"), ("avoid_wheel_speed_cm_s", 0.0),
    ("avoid_min_turn_rad", -1.0), ("avoid_max_turn_rad", 3.0), ("reflex_refractory_s", 0.0),
])
def test_params_reject_bad_values(name, value):
    with pytest.raises(ValueError, match=name):
        arena.BehaviourParams(**{name: value})


def test_wandering_wheels_are_eq13_in_cm_s():
    rng = np.random.default_rng(0)
    ctrl = _ctrl(10.0, n=50)
    turning = rng.normal(0, 2.0, 50)
    left, right = ctrl.step(np.zeros(50, dtype=np.int64), np.zeros(50, dtype=bool), turning,
                            np.zeros(50, dtype=bool))
    # the paper's powers, read as cm/s and saturated at 35 cm/s
    p_left, p_right = 1.0 * 10.0 + 10.0 * turning, 1.0 * 10.0 - 10.0 * turning
    np.testing.assert_allclose(left, np.clip(p_left, -35, 35) / 100, rtol=1e-12)
    np.testing.assert_allclose(right, np.clip(p_right, -35, 35) / 100, rtol=1e-12)
    # bit for bit the compiled Eq. 13 the kernel calls
    expected = [arena.eq13_wheels(0.1, 0.1 * t, 0.35) for t in turning]
    np.testing.assert_array_equal(np.column_stack([left, right]), expected)


def test_turn_rate_is_the_twist_of_the_saturated_turn_wheels():
    ctrl = _ctrl()
    assert ctrl.turn_rate_rad_s == 2 * 0.1 / 0.035
    assert ctrl.turn_rate_rad_s == arena.wheels_to_twist(-0.1, 0.1, 0.35, 0.035)[1]
    fast = _ctrl(avoid_wheel_speed_cm_s=50.0)  # beyond the 35 cm/s top speed
    assert fast.turn_rate_rad_s == pytest.approx(2 * 0.35 / 0.035)


def _reference_step(c, turns, pattern, collision, turning, stuck):
    """Slow, obvious NumPy version of ``arena.behaviour.behaviour_step``; -> (the new
    TurnState, the BehaviourOutputs, the number of turns started), new arrays."""
    mode = arena.TRACKING_MODES[c.tracking_mode]
    since_turn, since_fast = turns.frames_since_turn, turns.frames_since_fast_steering
    vetoed = (mode == "efference") & (since_fast < c.efference_hold_frames)
    free = turns.turn_remaining_rad <= 0.0
    onset = free & collision & (since_turn >= c.collision_settle_frames) & ~vetoed
    reflex = free & ~onset & stuck & (since_turn >= c.reflex_refractory_frames)
    start = onset | reflex
    draws = turns.next_turn_draws
    drawn = c.max_turn_rad - (c.max_turn_rad - c.min_turn_rad) * draws[:, 0]
    remaining = np.where(start, drawn, turns.turn_remaining_rad)
    turn_left = np.where(start, draws[:, 1] < 0.5, turns.turn_left)
    spin = np.where(turn_left, c.wheel_m_s_per_rad_frame, -c.wheel_m_s_per_rad_frame)
    avoiding = remaining > 0.0
    rot = np.where(avoiding, np.minimum(remaining, c.turn_rad_per_frame), 0.0)
    s = c.steering_gain_m_s * turning
    fast = np.abs(s) > c.steering_limit_m_s
    if mode == "rate_limit":
        s = np.clip(s, -c.steering_limit_m_s, c.steering_limit_m_s)
    since_fast = np.where(avoiding, since_fast, np.where(fast, 0.0, since_fast + 1.0))
    top = c.top_speed_m_s
    left = np.where(avoiding, -rot * spin, np.clip(c.forward_m_s + s, -top, top))
    right = np.where(avoiding, rot * spin, np.clip(c.forward_m_s - s, -top, top))
    tracking = pattern >= arena.TRANSLATION_RIGHT
    state = np.where(avoiding, arena.AVOIDING, np.where(tracking, arena.TRACKING, arena.WANDERING))
    since_turn = np.where(avoiding, 0.0, since_turn + 1.0)
    new_turns = TurnState(remaining - rot, turn_left, draws.copy(), since_turn, since_fast)
    out = BehaviourOutputs(np.stack([left, right]), state, onset, reflex)
    return new_turns, out, int(start.sum())


@pytest.mark.parametrize("tracking", arena.TRACKING_MODES)
def test_kernel_matches_the_numpy_reference(tracking):
    n, rng = 6, np.random.default_rng(1)
    ctrl = _ctrl(10.0, n=n, gain_w=0.1, tracking=tracking, turn_limit_rad_s=0.3)
    turns = new_turn_state(np.zeros((n, 2)))
    starts = 0
    for _ in range(600):
        pattern = rng.integers(0, 5, n)
        collision, stuck = rng.random(n) < 0.05, rng.random(n) < 0.1
        turning = rng.normal(0, 6.0, n)
        turns.next_turn_draws[:] = rng.random((n, 2))
        expected_turns, expected_out, expected_started = _reference_step(
            ctrl.coefficients, turns, pattern, collision, turning, stuck)
        out = new_outputs(n)
        started = behaviour_step(ctrl.coefficients, turns, pattern, collision, turning, stuck, out)
        for got, expected in zip(turns + out, expected_turns + expected_out):
            np.testing.assert_array_equal(got, expected)
        assert started == expected_started
        starts += started
    assert starts > 50


def test_kernel_rejects_arguments_that_do_not_fit():
    ctrl = _ctrl()
    with pytest.raises(ValueError, match="shapes"):
        behaviour_step(ctrl.coefficients, new_turn_state(np.zeros((N, 2))), IDLE, NO, ZERO, NO,
                       new_outputs(N - 1))


def test_coefficients_are_the_params_in_m_s_and_frames():
    ctrl = _ctrl(10, n=1, gain_w=0.1, tracking="efference", turn_limit_rad_s=0.3,
                 collision_settle_s=1, avoid_max_turn_rad=4)  # ints as floats: one kernel
    c = ctrl.coefficients
    assert c.forward_m_s == pytest.approx(0.1) and c.steering_gain_m_s == pytest.approx(0.001)
    assert c.top_speed_m_s == 0.35
    assert c.tracking_mode == arena.TRACKING_MODES.index("efference")
    assert c.steering_limit_m_s == pytest.approx(0.3 * 0.035 / 2)  # yaw rate * base / 2
    assert c.efference_hold_frames == pytest.approx(4.5)
    assert (c.min_turn_rad, c.max_turn_rad) == (math.pi, 4.0)
    assert c.turn_rad_per_frame == ctrl.turn_rate_rad_s / 30
    assert c.wheel_m_s_per_rad_frame * c.turn_rad_per_frame == pytest.approx(0.1)
    assert (c.collision_settle_frames, c.reflex_refractory_frames) == (30.0, 30.0)
    types = {name: type(value) for name, value in c._asdict().items()}
    assert types.pop("tracking_mode") is int and set(types.values()) == {float}


def test_rate_limit_caps_the_tracking_turn_and_efference_vetoes_collisions():
    base = 0.035
    full = _ctrl(10.0, n=1, gain_w=0.1)
    capped = _ctrl(10.0, n=1, gain_w=0.1, tracking="rate_limit", turn_limit_rad_s=0.2)
    right = np.array([arena.TRANSLATION_RIGHT])
    for ctrl, rate in ((full, 2 * 0.1 * 12.0 / 100 / base), (capped, 0.2)):
        left_w, right_w = ctrl.step(right, np.array([False]), np.array([12.0]), np.array([False]))
        assert (left_w - right_w)[0] / base == pytest.approx(rate)
    eff = _ctrl(10.0, n=1, gain_w=0.1, tracking="efference", turn_limit_rad_s=0.2)
    eff.step(right, np.array([False]), np.array([12.0]), np.array([False]))  # a fast turn
    eff.step(IDLE[:1], np.array([True]), np.array([0.0]), np.array([False]))
    assert not eff.avoid_onset[0]  # vetoed: the turn's own flow
    for _ in range(5):
        eff.step(IDLE[:1], np.array([False]), np.array([0.0]), np.array([False]))
    eff.step(IDLE[:1], np.array([True]), np.array([0.0]), np.array([False]))
    assert eff.avoid_onset[0]  # calm again: the collision counts


def test_bad_input_changes_nothing():
    ctrl = _ctrl()
    ctrl.step(IDLE, np.array([True, False, False, False]), ZERO, NO)
    before = ctrl.turn_remaining_rad.copy()
    with pytest.raises(ValueError, match="pattern"):
        ctrl.step(np.array([0, 0, 9, 0]), NO, ZERO, NO)
    with pytest.raises(ValueError, match="turning"):
        ctrl.step(IDLE, NO, np.array([0, 0, np.inf, 0]), NO)
    np.testing.assert_array_equal(ctrl.turn_remaining_rad, before)
