"""The arena: pymunk world of Colias robots, their behaviours, and the
ground-truth events of the paper's arena tests (Table II).

Never imports ``neural``, ``render``, ``runs`` or ``rerun``: the vision
system's outputs come in as plain arrays (pattern codes mirror its enum).

A closed-loop frame, as ``runs`` composes it::

    pattern, collision, turning = ...   # vision on world.poses()
    left, right = ctrl.step(pattern, collision, turning, world.stuck())
    world.set_wheels(left, right)
    world.step()
    events = rec.update(world, ctrl)
"""

from ._target import configure as _configure

_configure()  # the kernels' CPU target, before any kernel module is imported

from .behaviour import Behaviour
from .behaviour_params import (
    AVOIDING,
    IRRELEVANT,
    LOOMING,
    PATTERN_NAMES,
    RECESSION,
    STATE_NAMES,
    TRACKING,
    TRACKING_MODES,
    TRANSLATION_LEFT,
    TRANSLATION_RIGHT,
    WANDERING,
    BehaviourParams,
)
from .config import ArenaConfig
from .contacts import ContactEpisode
from .drive import eq13_wheels, wheels_to_twist
from .events import (
    COUNT_KEYS,
    Event,
    EventRecorder,
    classify_avoidance,
    classify_contact,
    robots_in_view,
    success_rates,
    wall_travel,
)
from .neighbours import nearest_in_view
from .placement import arena_walls
from .rules import CONTACT_VIEWS, RULE_SET_NAMES, EventRules, rule_set
from .world import World
from .worlds import Worlds

__all__ = [
    "ArenaConfig",
    "ContactEpisode",
    "World",
    "Worlds",
    "arena_walls",
    "eq13_wheels",
    "wheels_to_twist",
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
    "COUNT_KEYS",
    "Event",
    "CONTACT_VIEWS",
    "RULE_SET_NAMES",
    "EventRules",
    "rule_set",
    "EventRecorder",
    "nearest_in_view",
    "classify_avoidance",
    "classify_contact",
    "robots_in_view",
    "wall_travel",
    "success_rates",
]
