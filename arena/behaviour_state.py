"""The arguments of :func:`arena.behaviour.behaviour_step`, named: the scalar
constants (``BehaviourCoefficients``, built once from a ``BehaviourParams``
and an ``ArenaConfig``), what carries over between frames (``TurnState``)
and one frame's outputs (``BehaviourOutputs``).

They are NamedTuples, which numba takes as arguments: the tuples are
immutable, their arrays are what the kernel writes in place.
"""

from typing import NamedTuple

import numpy as np

from .behaviour_params import TRACKING_MODES
from .drive import CM_PER_M, wheels_to_twist

__all__ = ["BehaviourCoefficients", "BehaviourOutputs", "TurnState", "avoid_turn_rate_rad_s",
           "behaviour_coefficients", "new_outputs", "new_turn_state"]


class BehaviourCoefficients(NamedTuple):
    """Every scalar constant of a frame's step (see :func:`behaviour_coefficients`).

    Eq. 13's terms are wheel speeds in m/s (:mod:`arena.drive`), durations
    are in frames. All float64 but ``tracking_mode``, so that every
    ``Behaviour`` runs the same compiled kernel.
    """

    # Eq. 13 and the tracking turn
    forward_m_s: float  # g_v v_i: both wheels' speed when TR' = 0
    steering_gain_m_s: float  # g_w: the steering term per unit of TR'
    top_speed_m_s: float  # where the wheels saturate
    tracking_mode: int  # index into TRACKING_MODES
    steering_limit_m_s: float  # the steering term at a yaw rate of turn_limit_rad_s
    efference_hold_frames: float  # efference_hold_s
    # the avoidance (and reflex) turn
    min_turn_rad: float  # the turn angle is drawn from (min_turn_rad, max_turn_rad]
    max_turn_rad: float
    turn_rad_per_frame: float  # at the saturated turn wheel speed
    wheel_m_s_per_rad_frame: float  # wheel speed (opposite signs) turning 1 rad in a frame
    # the pauses after a turn
    collision_settle_frames: float  # collision_settle_s
    reflex_refractory_frames: float  # reflex_refractory_s


class TurnState(NamedTuple):
    """Each robot's state that carries over between frames, (n,) arrays but
    ``next_turn_draws``. The kernel writes all but ``next_turn_draws``,
    which ``Behaviour`` redraws for the robots that started a turn."""

    turn_remaining_rad: np.ndarray  # float64; > 0 exactly while avoiding
    turn_left: np.ndarray  # bool: the direction of the current or last turn
    # (n, 2) float64 uniforms in [0, 1) for the robot's next turn: angle, direction
    next_turn_draws: np.ndarray
    # float64: frames driven since the last turn ended (inf before the first);
    # the settle and the refractory pauses count these
    frames_since_turn: np.ndarray
    # float64: frames driven since Eq. 13's steering last exceeded
    # steering_limit_m_s (inf before); the efference copy's veto counts these
    frames_since_fast_steering: np.ndarray


class BehaviourOutputs(NamedTuple):
    """One frame's outputs, filled by the kernel; fresh arrays every frame, as
    callers keep them (``Behaviour.state`` of a frame in a record)."""

    wheels: np.ndarray  # (2, n) float64: left, right wheel speeds, m/s
    state: np.ndarray  # (n,) int64: WANDERING, TRACKING or AVOIDING
    avoid_onset: np.ndarray  # (n,) bool: a vision avoidance started this frame
    reflex_onset: np.ndarray  # (n,) bool: a stuck-reflex turn started this frame


def avoid_turn_rate_rad_s(params, config):
    """Angular speed of the avoidance turn: its wheels at -+
    ``avoid_wheel_speed_cm_s``, saturated at the top speed."""
    wheel_m_s = float(params.avoid_wheel_speed_cm_s / CM_PER_M)
    return wheels_to_twist(-wheel_m_s, wheel_m_s, config.max_speed_m_s, config.wheel_base_m)[1]


def behaviour_coefficients(params, config):
    """The :class:`BehaviourCoefficients` of a ``BehaviourParams`` and an ``ArenaConfig``."""
    p, cfg = params, config
    return BehaviourCoefficients(
        forward_m_s=float(p.gain_v * p.speed_cm_s / CM_PER_M),
        steering_gain_m_s=float(p.gain_w / CM_PER_M),
        top_speed_m_s=float(cfg.max_speed_m_s),
        tracking_mode=TRACKING_MODES.index(p.tracking),
        steering_limit_m_s=float(0.5 * p.turn_limit_rad_s * cfg.wheel_base_m),
        efference_hold_frames=float(p.efference_hold_s * cfg.fps),
        min_turn_rad=float(p.avoid_min_turn_rad),
        max_turn_rad=float(p.avoid_max_turn_rad),
        turn_rad_per_frame=float(avoid_turn_rate_rad_s(p, cfg) / cfg.fps),
        wheel_m_s_per_rad_frame=float(0.5 * cfg.wheel_base_m * cfg.fps),
        collision_settle_frames=float(p.collision_settle_s * cfg.fps),
        reflex_refractory_frames=float(p.reflex_refractory_s * cfg.fps),
    )


def new_turn_state(draws):
    """The state of ``len(draws)`` robots before their first frame: wandering,
    with no turn or fast steering in the past; ``draws`` (n, 2) as
    ``TurnState.next_turn_draws``."""
    n = draws.shape[0]
    return TurnState(
        turn_remaining_rad=np.zeros(n),
        turn_left=np.zeros(n, dtype=bool),
        next_turn_draws=np.ascontiguousarray(draws, dtype=np.float64),
        frames_since_turn=np.full(n, np.inf),
        frames_since_fast_steering=np.full(n, np.inf),
    )


def new_outputs(n):
    """Unfilled :class:`BehaviourOutputs` for ``n`` robots."""
    return BehaviourOutputs(np.empty((2, n)), np.empty(n, dtype=np.int64),
                            np.empty(n, dtype=bool), np.empty(n, dtype=bool))
