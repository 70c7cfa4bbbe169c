"""The motion control's codes and constants: the vision system's pattern
codes, the behaviour states and :class:`BehaviourParams` (validated).

The behaviours themselves are in :mod:`arena.behaviour`.
"""

import math
from dataclasses import dataclass

from arena._fields import check_fields, choice, number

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

#: How the tracking turn of Eq. 13 is kept from firing the LGMDs (``arena.behaviour``).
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
    - ``tracking`` one of ``TRACKING_MODES`` (``arena.behaviour``), with
      ``turn_limit_rad_s`` (the yaw rate where it acts) and
      ``efference_hold_s`` 0.15 s (the spike window of N_t = 4 frames and
      one more: spikes a turn fired stay in the window that long).
    """

    speed_cm_s: float = number(6.0)
    gain_v: float = number(1.0)
    gain_w: float = number(10.0)
    avoid_wheel_speed_cm_s: float = number(10.0, 0, low_open=True)
    avoid_min_turn_rad: float = number(math.pi, 0, low_open=True)
    avoid_max_turn_rad: float = number(1.25 * math.pi)
    collision_settle_s: float = number(0.5, 0, low_open=True)
    reflex_refractory_s: float = number(1.0, 0, low_open=True)
    tracking: str = choice("literal", TRACKING_MODES)
    turn_limit_rad_s: float = number(0.2, 0)
    efference_hold_s: float = number(0.15, 0)

    def __post_init__(self):
        check_fields(self, "BehaviourParams.")
        if self.avoid_max_turn_rad < self.avoid_min_turn_rad:
            raise ValueError(
                f"BehaviourParams.avoid_max_turn_rad must be >= avoid_min_turn_rad "
                f"({self.avoid_min_turn_rad}), got {self.avoid_max_turn_rad!r}"
            )
