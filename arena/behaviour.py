"""The robots' motion control (Section II.C): wandering, tracking, avoiding.

Inputs each frame, per robot, as plain arrays (the vision system's outputs,
never its objects): the recognised ``pattern`` (codes below), the collision
flag ``Col(t)`` (Eq. 11), the turning response ``TR'`` (Eq. 12) and a
``stuck`` flag (usually :meth:`arena.World.stuck`).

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

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .drive import CM_PER_M
from .world import ArenaConfig

__all__ = [
    "IRRELEVANT",
    "RECESSION",
    "LOOMING",
    "TRANSLATION_RIGHT",
    "TRANSLATION_LEFT",
    "PATTERN_NAMES",
    "WANDERING",
    "TRACKING",
    "AVOIDING",
    "STATE_NAMES",
    "TRACKING_MODES",
    "BehaviourParams",
    "Behaviour",
    "behaviour_step",
]

# Motion pattern codes, mirroring the vision system's recognition output.
IRRELEVANT = 0  # no neuron fires
RECESSION = 1  # LGMD1 alone fires
LOOMING = 2  # the LGMDs win the competition
TRANSLATION_RIGHT = 3  # DSN-R wins
TRANSLATION_LEFT = 4  # DSN-L wins
PATTERN_NAMES = ("irrelevant", "recession", "looming", "translation_right", "translation_left")

# Behaviour states.
WANDERING = 0
TRACKING = 1
AVOIDING = 2
STATE_NAMES = ("wandering", "tracking", "avoiding")

#: How the tracking turn of Eq. 13 is kept from firing the LGMDs (see above).
TRACKING_MODES = ("literal", "rate_limit", "efference")


@dataclass(frozen=True)
class BehaviourParams:
    """Motion control constants.

    - ``speed_cm_s`` the initial speed ``v_i`` (the arena tests use 6 and 10).
    - ``gain_v``, ``gain_w`` the gains ``g_v = 1``, ``g_w = 10`` of Eq. 13
      (Table I).
    - ``avoid_wheel_speed_cm_s`` 10 cm/s: the wheels' speed (opposite signs)
      during the avoidance turn; with the 3.5 cm wheel base that is
      5.7 rad/s, a turn of pi in 0.55 s (17 frames).
    - ``avoid_min_turn_rad``, ``avoid_max_turn_rad``: the turn angle range
      (pi, 1.25 pi], "a radian over pi" in the paper.
    - ``collision_settle_s`` 0.5 s: after a turn ends, collision flags are
      ignored this long. The vision system's spike window (N_t frames) and
      its adaptation still hold the spikes the robot's own fast rotation
      fired; without a pause every turn ends in a new "collision" and the
      robot spins on the spot.
    - ``reflex_refractory_s`` 1 s: after a turn ends the stuck reflex waits
      this long, so a robot still touching the obstacle it just turned away
      from drives off instead of turning again on the spot.
    - ``tracking`` one of ``TRACKING_MODES`` (module docstring), with
      ``turn_limit_rad_s`` (the yaw rate where it acts) and
      ``efference_hold_s`` 0.15 s (the spike window of N_t = 4 frames and
      one more: spikes a turn fired stay in the window that long).
    """

    speed_cm_s: float = 6.0
    gain_v: float = 1.0
    gain_w: float = 10.0
    avoid_wheel_speed_cm_s: float = 10.0
    avoid_min_turn_rad: float = math.pi
    avoid_max_turn_rad: float = 1.25 * math.pi
    collision_settle_s: float = 0.5
    reflex_refractory_s: float = 1.0
    tracking: str = "literal"
    turn_limit_rad_s: float = 0.2
    efference_hold_s: float = 0.15

    def __post_init__(self):
        if self.tracking not in TRACKING_MODES:
            raise ValueError(f"BehaviourParams.tracking must be one of "
                             f"{', '.join(TRACKING_MODES)}, got {self.tracking!r}")
        for name in ("turn_limit_rad_s", "efference_hold_s"):
            value = getattr(self, name)
            if not (_is_number(value) and math.isfinite(value) and value >= 0):
                raise ValueError(f"BehaviourParams.{name} must be a finite number >= 0, "
                                 f"got {value!r}")
        for name in ("speed_cm_s", "gain_v", "gain_w"):
            value = getattr(self, name)
            if not (_is_number(value) and math.isfinite(value)):
                raise ValueError(f"BehaviourParams.{name} must be a finite number, got {value!r}")
        for name in ("avoid_wheel_speed_cm_s", "avoid_min_turn_rad", "reflex_refractory_s",
                     "collision_settle_s"):
            value = getattr(self, name)
            if not (_is_number(value) and math.isfinite(value) and value > 0):
                raise ValueError(
                    f"BehaviourParams.{name} must be a finite number > 0, got {value!r}"
                )
        top = self.avoid_max_turn_rad
        if not (_is_number(top) and math.isfinite(top) and top >= self.avoid_min_turn_rad):
            raise ValueError(
                f"BehaviourParams.avoid_max_turn_rad must be >= avoid_min_turn_rad "
                f"({self.avoid_min_turn_rad}), got {top!r}"
            )


def _is_number(value):
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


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
        turn_wheel_m_s = min(p.avoid_wheel_speed_cm_s / CM_PER_M, cfg.max_speed_m_s)
        self._turn_rate = 2.0 * turn_wheel_m_s / cfg.wheel_base_m  # rad/s
        # Eq. 13 and the power map folded into one expression, the same as
        # drive.powers_to_wheel_speeds(drive.motor_powers(...)):
        # wheel (m/s) = clip(g_v v_i / 100 +- g_w / 100 * TR', +-top)
        self._constants = (
            p.gain_v * p.speed_cm_s / CM_PER_M,  # forward wheel speed, m/s
            p.gain_w / CM_PER_M,  # wheel speed per unit of TR', m/s
            cfg.max_speed_m_s,
            self._turn_rate / cfg.fps,  # turn per frame, rad
            p.reflex_refractory_s * cfg.fps,  # frames
            0.5 * cfg.wheel_base_m * cfg.fps,  # wheel m/s per rad a frame
            p.avoid_min_turn_rad,
            p.avoid_max_turn_rad,
            p.collision_settle_s * cfg.fps,  # frames
            TRACKING_MODES.index(p.tracking),
            0.5 * p.turn_limit_rad_s * cfg.wheel_base_m,  # steering (m/s) at the limit
            p.efference_hold_s * cfg.fps,  # frames
        )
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
            s = steer * turning[i]
            fast = abs(s) > steer_limit
            if tracking == _RATE_LIMIT and fast:
                s = steer_limit if s > 0 else -steer_limit
            calm_frames[i] = 0.0 if fast else calm_frames[i] + 1.0
            wheels[0, i] = min(max(forward + s, -top), top)
            wheels[1, i] = min(max(forward - s, -top), top)
            state[i] = TRACKING if pattern[i] >= TRANSLATION_RIGHT else WANDERING
            free_frames[i] += 1.0
        remaining[i] = rest
    return started
