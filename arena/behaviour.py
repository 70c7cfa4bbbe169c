"""The robots' motion control (Section II.C): wandering, tracking, avoiding.

Inputs each frame, per robot, as plain arrays (the vision system's outputs,
never its objects): the recognised ``pattern`` (codes in
:mod:`arena.behaviour_params`), the collision flag ``Col(t)`` (Eq. 11), the
turning response ``TR'`` (Eq. 12) and a ``stuck`` flag (usually
:meth:`arena.World.stuck`).

- WANDERING and TRACKING both drive with Eq. 13 (their only difference is
  the pattern that holds them): ``P_L = g_v v_i + g_w TR'``,
  ``P_R = g_v v_i - g_w TR'``, powers read as wheel speeds in cm/s and
  saturated at the top speed (:mod:`arena.drive`). A robot is TRACKING
  while its pattern is a translation, else WANDERING.
- AVOIDING starts when ``collision`` is true: a motion sequence turns the
  robot in place (wheels at -+ ``avoid_wheel_speed_cm_s``) through an angle
  drawn uniformly from (``avoid_min_turn_rad``, ``avoid_max_turn_rad``] =
  (pi, 1.25 pi], to the left or right with equal probability, then the robot
  wanders again. The last frame of a turn runs slower so the commanded
  rotation is exactly the drawn angle. Collisions (and the stuck flag) are
  ignored while avoiding, and collisions for ``collision_settle_s`` after.
- The tracking turn (``tracking``, our option; the paper has none): Eq. 13's
  steering turns the robot, and a turn's own optic flow fires the LGMDs
  over a textured wall. ``"literal"`` leaves Eq. 13 alone; ``"rate_limit"``
  clips its steering to a yaw rate of ``turn_limit_rad_s`` (a rate measured
  open-loop not to fire the neurons); ``"efference"`` (an efference copy)
  keeps the steering but ignores collisions while the robot's own tracking
  turn exceeds ``turn_limit_rad_s`` and for ``efference_hold_s`` after.
- The stuck reflex (our addition): a robot that pushes against something
  sees a static scene, its neurons cannot fire and it would push forever.
  When ``stuck`` is true (and no turn ended in the last
  ``reflex_refractory_s``) the robot starts the same turn, flagged in
  ``reflex_onset`` rather than ``avoid_onset``: it is not a vision
  avoidance and never counts as ALR, ATR or AP. A vision collision in the
  same frame wins.

Random numbers come from ``numpy.random.default_rng(seed)`` and are passed
to the kernel explicitly: each robot holds two uniforms (turn angle, turn
direction) for its next turn, redrawn (robots in index order) once used.
Same seed, same run. The per-frame work is one batched numba kernel,
:func:`behaviour_step`, over all robots.
"""

import numpy as np
from numba import njit

from .behaviour_params import (
    AVOIDING,
    IRRELEVANT,
    TRACKING,
    TRACKING_MODES,
    TRANSLATION_LEFT,
    TRANSLATION_RIGHT,
    WANDERING,
    BehaviourParams,
)
from .config import ArenaConfig
from .drive import CM_PER_M, eq13_wheels, wheels_to_twist

__all__ = ["Behaviour", "behaviour_step"]


class Behaviour:
    """The controllers of ``n_robots`` robots (one state machine each).

    ``config`` supplies the frame rate, the wheel base and the top speed
    (default :class:`arena.ArenaConfig`; its ``n_robots`` is not used).
    After each :meth:`step`: ``state`` (n,) int, ``avoid_onset`` (n,) bool
    (a vision avoidance started this frame), ``reflex_onset`` (n,) bool (a
    stuck-reflex turn started this frame), ``turn_left`` (n,) bool
    (direction of the current or last turn) and ``turn_remaining_rad`` (n,)
    float (0 unless avoiding).
    """

    def __init__(self, params=None, n_robots=4, seed=0, config=None):
        self.params = p = BehaviourParams() if params is None else params
        self.config = cfg = ArenaConfig() if config is None else config
        if not isinstance(p, BehaviourParams):
            raise ValueError(f"params must be BehaviourParams, got {type(p).__name__}")
        if not isinstance(cfg, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(cfg).__name__}")
        integer = isinstance(n_robots, (int, np.integer)) and not isinstance(n_robots, bool)
        if not (integer and n_robots >= 1):
            raise ValueError(f"n_robots must be an integer >= 1, got {n_robots!r}")
        n = self.n_robots = int(n_robots)
        self._rng = np.random.default_rng(seed)
        turn_wheel_m_s = float(p.avoid_wheel_speed_cm_s / CM_PER_M)
        self._turn_rate = wheels_to_twist(-turn_wheel_m_s, turn_wheel_m_s, cfg.max_speed_m_s,
                                          cfg.wheel_base_m)[1]  # rad/s, saturated wheels
        self._constants = _kernel_constants(p, cfg, self._turn_rate)
        self.state = np.zeros(n, dtype=np.int64)
        self.avoid_onset = np.zeros(n, dtype=bool)
        self.reflex_onset = np.zeros(n, dtype=bool)
        self.turn_left = np.zeros(n, dtype=bool)
        self.turn_remaining_rad = np.zeros(n)
        self._turn_sign = np.zeros(n)
        # non-avoiding frames since the last turn (the reflex waits for the refractory)
        self._free_frames = np.full(n, np.inf)
        # frames since the tracking turn last exceeded turn_limit_rad_s
        self._calm_frames = np.full(n, np.inf)
        # each robot's uniforms (angle, direction) for its next turn; redrawn when used
        self._draws = self._rng.random((n, 2))

    @property
    def turn_rate_rad_s(self):
        """Angular speed of the avoidance turn."""
        return self._turn_rate

    def step(self, pattern, collision, turning, stuck):
        """One frame: -> (left, right) wheel speeds in m/s, (n,) each."""
        pattern, collision, turning, stuck = self._checked(pattern, collision, turning, stuck)
        n = self.n_robots
        wheels = np.empty((2, n))
        state = np.empty(n, dtype=np.int64)
        onset = np.empty(n, dtype=bool)
        reflex = np.empty(n, dtype=bool)
        used = behaviour_step(
            pattern, collision, turning, stuck, self._draws,
            self.turn_remaining_rad, self._turn_sign, self._free_frames, self.turn_left,
            self._calm_frames, *self._constants, wheels, state, onset, reflex,
        )
        if used == _BAD_PATTERN:
            raise ValueError(f"pattern must hold integer codes 0..4, got {pattern!r}")
        if used == _BAD_TURNING:
            raise ValueError(f"turning must be finite, got {turning!r}")
        if used:
            robots = np.flatnonzero(onset | reflex)
            self._draws[robots] = self._rng.random((robots.size, 2))
        self.state, self.avoid_onset, self.reflex_onset = state, onset, reflex
        return wheels[0], wheels[1]

    def _checked(self, pattern, collision, turning, stuck):
        n = self.n_robots
        pattern, collision, stuck = np.asarray(pattern), np.asarray(collision), np.asarray(stuck)
        turning = np.asarray(turning)
        if not pattern.shape == collision.shape == turning.shape == stuck.shape == (n,):
            raise ValueError(
                f"pattern, collision, turning and stuck must have shape ({n},), got "
                f"{pattern.shape}, {collision.shape}, {turning.shape} and {stuck.shape}"
            )
        if collision.dtype != np.bool_ or stuck.dtype != np.bool_:
            raise ValueError(
                f"collision and stuck must be bool arrays, got {collision.dtype} and {stuck.dtype}"
            )
        if pattern.dtype.kind not in "iu":
            raise ValueError(f"pattern must hold integer codes 0..4, got {pattern!r}")
        if turning.dtype.kind not in "iuf":
            raise ValueError(f"turning must be a float array, got {turning.dtype}")
        # one dtype and layout per argument: one compiled kernel
        return (
            np.ascontiguousarray(pattern, dtype=np.int64),
            np.ascontiguousarray(collision),
            np.ascontiguousarray(turning, dtype=np.float64),
            np.ascontiguousarray(stuck),
        )


def _kernel_constants(p, cfg, turn_rate):
    """:func:`behaviour_step`'s constants, from ``forward`` to ``hold_frames``;
    Eq. 13's terms in m/s (:mod:`arena.drive`)."""
    return (
        p.gain_v * p.speed_cm_s / CM_PER_M,  # forward wheel speed, m/s
        p.gain_w / CM_PER_M,  # wheel speed per unit of TR', m/s
        cfg.max_speed_m_s,
        turn_rate / cfg.fps,  # turn per frame, rad
        p.reflex_refractory_s * cfg.fps,  # frames
        0.5 * cfg.wheel_base_m * cfg.fps,  # wheel m/s per rad a frame
        p.avoid_min_turn_rad,
        p.avoid_max_turn_rad,
        p.collision_settle_s * cfg.fps,  # frames
        TRACKING_MODES.index(p.tracking),
        0.5 * p.turn_limit_rad_s * cfg.wheel_base_m,  # steering (m/s) at the limit
        p.efference_hold_s * cfg.fps,  # frames
    )


_BAD_PATTERN = -1
_BAD_TURNING = -2
_RATE_LIMIT = 1  # TRACKING_MODES.index
_EFFERENCE = 2


@njit(cache=True)
def behaviour_step(
    pattern, collision, turning, stuck, draws,
    remaining, turn_sign, free_frames, turn_left, calm_frames,
    forward, steer, top, turn_per_frame, refractory_frames, half_base_fps, min_turn, max_turn,
    settle_frames, tracking, steer_limit, hold_frames, wheels, state, onset, reflex,
):
    """One frame of all robots' state machines (see the module docstring).

    Updates ``remaining``, ``turn_sign``, ``free_frames``, ``turn_left`` and
    ``calm_frames`` in place and fills ``wheels`` (2, n) (left, right m/s), ``state``,
    ``onset`` and ``reflex``. Returns the number of turns started (each
    used its row of ``draws``), or a negative code for bad input, found
    before anything changes.
    """
    n = pattern.shape[0]
    for i in range(n):
        if pattern[i] < IRRELEVANT or pattern[i] > TRANSLATION_LEFT:
            return _BAD_PATTERN
        if not np.isfinite(turning[i]):
            return _BAD_TURNING
    started = 0
    for i in range(n):
        rest = remaining[i]
        onset[i] = False
        reflex[i] = False
        # the efference copy vetoes collisions during and just after a fast own turn
        vetoed = tracking == _EFFERENCE and calm_frames[i] < hold_frames
        if rest <= 0.0:
            if collision[i] and free_frames[i] >= settle_frames and not vetoed:
                onset[i] = True
            elif stuck[i] and free_frames[i] >= refractory_frames:
                reflex[i] = True
            if onset[i] or reflex[i]:
                # max - span * [0, 1) lies in (min, max]
                rest = max_turn - (max_turn - min_turn) * draws[i, 0]
                turn_left[i] = draws[i, 1] < 0.5
                # CCW (right wheel forward) when turning left
                turn_sign[i] = half_base_fps if turn_left[i] else -half_base_fps
                started += 1
        if rest > 0.0:
            rot = min(rest, turn_per_frame)  # the last frame turns the remainder
            rest -= rot
            wheels[0, i] = -rot * turn_sign[i]
            wheels[1, i] = rot * turn_sign[i]
            state[i] = AVOIDING
            free_frames[i] = 0.0
        else:
            s = steer * turning[i]  # Eq. 13's steering term g_w TR', m/s
            fast = abs(s) > steer_limit
            if tracking == _RATE_LIMIT and fast:
                s = steer_limit if s > 0 else -steer_limit
            calm_frames[i] = 0.0 if fast else calm_frames[i] + 1.0
            wheels[0, i], wheels[1, i] = eq13_wheels(forward, s, top)
            state[i] = TRACKING if pattern[i] >= TRANSLATION_RIGHT else WANDERING
            free_frames[i] += 1.0
        remaining[i] = rest
    return started
