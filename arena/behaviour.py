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
:func:`behaviour_step`, over all robots; its arguments are the NamedTuples
of :mod:`arena.behaviour_state`.
"""

import numba
import numpy as np
from numba import njit

from .behaviour_params import (
    AVOIDING,
    IRRELEVANT,
    TRACKING,
    TRANSLATION_LEFT,
    TRANSLATION_RIGHT,
    WANDERING,
    BehaviourParams,
)
from .behaviour_state import (
    avoid_turn_rate_rad_s,
    behaviour_coefficients,
    new_outputs,
    new_turn_state,
)
from .config import ArenaConfig
from .drive import eq13_wheels

__all__ = ["Behaviour", "DEPENDENCIES", "DEPENDENCY_DIGEST", "behaviour_step"]

#: The modules whose code or constants the disk cache of :func:`behaviour_step` holds:
#: numba keys that cache on this file alone (numba issue 1833), so this file
#: carries their digest, and an edit to one of them changes it too
#: (tests/test_kernel_caches.py fails until DEPENDENCY_DIGEST is set anew).
DEPENDENCIES = ("behaviour_params", "behaviour_state", "drive")
DEPENDENCY_DIGEST = "038a62df4c1c940e"


class Behaviour:
    """The controllers of ``n_robots`` robots (one state machine each).

    ``config`` supplies the frame rate, the wheel base and the top speed
    (default :class:`arena.ArenaConfig`; its ``n_robots`` is not used).
    After each :meth:`step`: ``state`` (n,) int, ``avoid_onset`` (n,) bool
    (a vision avoidance started this frame), ``reflex_onset`` (n,) bool (a
    stuck-reflex turn started this frame), ``turn_left`` (n,) bool
    (direction of the current or last turn) and ``turn_remaining_rad`` (n,)
    float (0 unless avoiding). ``coefficients`` holds the kernel's constants
    (:class:`arena.behaviour_state.BehaviourCoefficients`).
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
        # one generator a trial, over robots [start, stop): see of_trials
        self._rngs = [np.random.default_rng(seed)]
        self._group_starts = np.array([0, n], dtype=np.int64)
        self._turn_rate = avoid_turn_rate_rad_s(p, cfg)
        self.coefficients = behaviour_coefficients(p, cfg)
        self._turns = new_turn_state(self._rngs[0].random((n, 2)))
        self.state = np.zeros(n, dtype=np.int64)
        self.avoid_onset = np.zeros(n, dtype=bool)
        self.reflex_onset = np.zeros(n, dtype=bool)
        self._kernel = _machine_code(self.coefficients, self._turns, n)

    @classmethod
    def of_trials(cls, params, sizes, seeds, config=None):
        """The controllers of several trials stepped as one: trial k's
        ``sizes[k]`` robots follow trial k-1's, and draw from their own
        ``default_rng(seeds[k])`` exactly as ``Behaviour(params, sizes[k],
        seeds[k], config)`` would, so each trial runs the same with or
        without the others."""
        sizes, seeds = [int(s) for s in sizes], list(seeds)
        if not sizes or len(sizes) != len(seeds) or min(sizes) < 1:
            raise ValueError(f"sizes and seeds must be equally long and sizes >= 1, got "
                             f"{sizes!r} and {seeds!r}")
        self = cls(params, sum(sizes), seeds[0], config)
        self._rngs = [np.random.default_rng(seed) for seed in seeds]
        self._group_starts = np.cumsum([0, *sizes]).astype(np.int64)
        self._turns.next_turn_draws[:] = np.concatenate(
            [rng.random((size, 2)) for rng, size in zip(self._rngs, sizes)])
        return self

    @property
    def turn_rate_rad_s(self):
        """Angular speed of the avoidance turn."""
        return self._turn_rate

    @property
    def turn_left(self):
        return self._turns.turn_left

    @property
    def turn_remaining_rad(self):
        return self._turns.turn_remaining_rad

    def step(self, pattern, collision, turning, stuck):
        """One frame: -> (left, right) wheel speeds in m/s, (n,) each."""
        pattern, collision, turning, stuck = self._checked(pattern, collision, turning, stuck)
        out = new_outputs(self.n_robots)
        started = self._kernel(self.coefficients, self._turns, pattern, collision, turning, stuck,
                               out)
        if started == _BAD_PATTERN:
            raise ValueError(f"pattern must hold integer codes 0..4, got {pattern!r}")
        if started == _BAD_TURNING:
            raise ValueError(f"turning must be finite, got {turning!r}")
        if started:
            self._redraw(np.flatnonzero(out.avoid_onset | out.reflex_onset))
        self.state, self.avoid_onset, self.reflex_onset = (out.state, out.avoid_onset,
                                                           out.reflex_onset)
        return out.wheels[0], out.wheels[1]

    def _redraw(self, robots):
        """New draws for the robots that started a turn, each trial's from its generator."""
        draws = self._turns.next_turn_draws
        if len(self._rngs) == 1:
            draws[robots] = self._rngs[0].random((robots.size, 2))
            return
        groups = np.searchsorted(self._group_starts, robots, side="right") - 1
        for group in np.unique(groups).tolist():
            mine = robots[groups == group]
            draws[mine] = self._rngs[group].random((mine.size, 2))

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
        # exactly the types _machine_code compiled for
        return (
            np.ascontiguousarray(pattern, dtype=np.int64),
            np.ascontiguousarray(collision),
            np.ascontiguousarray(turning, dtype=np.float64),
            np.ascontiguousarray(stuck),
        )


def _machine_code(coefficients, turns, n):
    """:func:`behaviour_step` compiled for the argument types ``Behaviour.step``
    passes (``_checked``'s). Calling it skips numba's dispatcher, which types
    a NamedTuple argument field by field at every call: some 2 us, more than
    the kernel's work for a few robots. An array of another dtype or ndim
    still fails to unbox, with a TypeError."""
    example = (coefficients, turns, np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool),
               np.zeros(n), np.zeros(n, dtype=bool), new_outputs(n))
    compiled = behaviour_step.compile(tuple(numba.typeof(a) for a in example))
    # numba returns the entry point but does not promise it: fall back to the dispatcher
    return compiled if callable(compiled) else behaviour_step


_BAD_PATTERN = -1
_BAD_TURNING = -2
_RATE_LIMIT = 1  # TRACKING_MODES.index
_EFFERENCE = 2


@njit(cache=True)
def behaviour_step(coefficients, turns, pattern, collision, turning, stuck, out):
    """One frame of all robots' state machines (see the module docstring).

    ``coefficients`` a BehaviourCoefficients; ``turns`` a TurnState, advanced
    in place; the frame's inputs ``pattern`` (n,) int64, ``collision`` bool,
    ``turning`` float64, ``stuck`` bool; ``out`` a BehaviourOutputs, filled
    (all in :mod:`arena.behaviour_state`). Returns the number of turns
    started (each used its row of ``turns.next_turn_draws``), or a negative
    code for bad input, found before anything changes.
    """
    c = coefficients
    n = pattern.shape[0]
    # numba does not check bounds: arrays that do not fit would be read past their ends
    fits = (collision.shape[0] == n and turning.shape[0] == n and stuck.shape[0] == n
            and turns.turn_remaining_rad.shape[0] == n and turns.turn_left.shape[0] == n
            and turns.next_turn_draws.shape == (n, 2) and turns.frames_since_turn.shape[0] == n
            and turns.frames_since_fast_steering.shape[0] == n
            and out.wheels.shape == (2, n) and out.state.shape[0] == n
            and out.avoid_onset.shape[0] == n and out.reflex_onset.shape[0] == n)
    if not fits:
        raise ValueError("behaviour_step: the shapes of its arguments disagree")
    for i in range(n):
        if pattern[i] < IRRELEVANT or pattern[i] > TRANSLATION_LEFT:
            return _BAD_PATTERN
        if not np.isfinite(turning[i]):
            return _BAD_TURNING
    draws, since_turn, since_fast = (turns.next_turn_draws, turns.frames_since_turn,
                                     turns.frames_since_fast_steering)
    onset, reflex = out.avoid_onset, out.reflex_onset
    started = 0
    for i in range(n):
        rest = turns.turn_remaining_rad[i]
        onset[i] = False
        reflex[i] = False
        # the efference copy vetoes collisions during and just after a fast own turn
        vetoed = c.tracking_mode == _EFFERENCE and since_fast[i] < c.efference_hold_frames
        if rest <= 0.0:
            if collision[i] and since_turn[i] >= c.collision_settle_frames and not vetoed:
                onset[i] = True
            elif stuck[i] and since_turn[i] >= c.reflex_refractory_frames:
                reflex[i] = True
            if onset[i] or reflex[i]:
                # max - span * [0, 1) lies in (min, max]
                rest = c.max_turn_rad - (c.max_turn_rad - c.min_turn_rad) * draws[i, 0]
                turns.turn_left[i] = draws[i, 1] < 0.5
                started += 1
        if rest > 0.0:
            rot = min(rest, c.turn_rad_per_frame)  # the last frame turns the remainder
            rest -= rot
            # CCW (right wheel forward) when turning left
            spin = c.wheel_m_s_per_rad_frame if turns.turn_left[i] else -c.wheel_m_s_per_rad_frame
            out.wheels[0, i] = -rot * spin
            out.wheels[1, i] = rot * spin
            out.state[i] = AVOIDING
            since_turn[i] = 0.0
        else:
            s = c.steering_gain_m_s * turning[i]  # Eq. 13's steering term g_w TR', m/s
            fast = abs(s) > c.steering_limit_m_s
            if c.tracking_mode == _RATE_LIMIT and fast:
                s = c.steering_limit_m_s if s > 0 else -c.steering_limit_m_s
            since_fast[i] = 0.0 if fast else since_fast[i] + 1.0
            out.wheels[0, i], out.wheels[1, i] = eq13_wheels(c.forward_m_s, s, c.top_speed_m_s)
            out.state[i] = TRACKING if pattern[i] >= TRANSLATION_RIGHT else WANDERING
            since_turn[i] += 1.0
        turns.turn_remaining_rad[i] = rest
    return started
