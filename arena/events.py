"""The ground-truth events of a trial, counted per robot as it runs.

What counts as which event, and the success rates, are :mod:`arena.causes`.

Call :meth:`EventRecorder.update` exactly once per frame, right after
``World.step``, in the loop ``ctrl.step`` (on the vision of ``world.poses()``)
-> ``world.set_wheels`` -> ``world.step`` -> ``rec.update``. An avoidance
onset is then classified with ``world.previous_poses()`` and
``previous_velocities()``, the state the robot saw when it decided, and its
event carries that frame (``world.frame - 1``); a contact's event carries
its episode's ``start_frame``.
"""

from typing import NamedTuple

import numpy as np

from .causes import (
    ALR,
    AN,
    AP,
    ATR,
    COUNT_KEYS,
    CWP,
    CWR,
    HWP,
    HWR,
    REFLEX,
    Approach,
    classify_avoidance,
    classify_contact,
    success_rates,
    wall_travel,
)
from .config import ArenaConfig
from .rules import EventRules
from .view import robots_in_view

__all__ = [
    "ALR",
    "ATR",
    "AP",
    "AN",
    "CWR",
    "CWP",
    "HWR",
    "HWP",
    "REFLEX",
    "COUNT_KEYS",
    "EventRules",
    "Event",
    "Observed",
    "EventRecorder",
    "classify_avoidance",
    "classify_contact",
    "robots_in_view",
    "wall_travel",
    "success_rates",
]


class Observed(NamedTuple):
    """One frame's raw events (:meth:`EventRecorder.observe`): the robots whose
    avoidance or reflex turn started, the contact episodes begun since the
    last frame, and the world's poses (n, 3), velocities (n, 3) and walls
    of the frame before."""

    frame: int
    avoid: list
    reflex: list
    episodes: list
    poses_before: np.ndarray
    velocities_before: np.ndarray
    walls: np.ndarray


class Event(NamedTuple):
    """``event`` is "avoid", "reflex" or "contact"; ``cause`` one of
    ``COUNT_KEYS``; ``other`` the robot (ALR, ATR, CwR, HwR) or wall (AP,
    CwP, HwP) involved, -1 if none."""

    frame: int
    robot: int
    event: str
    cause: str
    other: int


class EventRecorder:
    """Counts the events of one trial, per robot (see the module docstring).

    ``rules`` decide :attr:`events` and :meth:`counts`; ``alternatives``
    (name -> :class:`EventRules`) label the same events again, each under
    its own rules: ``causes[name]`` holds one (cause, other) per event of
    :attr:`events`, ``counts(name)`` their totals.
    """

    def __init__(self, config=None, rules=None, alternatives=None):
        self.config = ArenaConfig() if config is None else config
        self.rules = EventRules() if rules is None else rules
        if not isinstance(self.config, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(self.config).__name__}")
        self.alternatives = dict(alternatives or {})
        for rules in (self.rules, *self.alternatives.values()):
            if not isinstance(rules, EventRules):
                raise ValueError(f"rules must be EventRules, got {type(rules).__name__}")
        n = self.config.n_robots
        self._counts = {key: np.zeros(n, dtype=np.int64) for key in COUNT_KEYS}
        self._alt_counts = {name: {key: np.zeros(n, dtype=np.int64) for key in COUNT_KEYS}
                            for name in self.alternatives}
        self.events = []  # every event so far
        self.causes = {name: [] for name in self.alternatives}
        self._frame = None
        self._seen = 0

    def update(self, world, ctrl):
        """Record this frame's avoidance onsets and new contact episodes;
        -> the list of new :class:`Event`."""
        n = self.config.n_robots
        if world.n_robots != n or ctrl.n_robots != n:
            raise ValueError(
                f"world and ctrl must have {n} robots, got {world.n_robots} and {ctrl.n_robots}"
            )
        return self.update_from(world, ctrl.avoid_onset, ctrl.reflex_onset)

    def update_from(self, world, avoid_onset, reflex_onset):
        """:meth:`update` from the controller's (n,) onset flags of this frame
        (``Behaviour.avoid_onset`` and ``.reflex_onset``, or their rows of
        a controller that steps several trials); both None: no onset this frame."""
        observed = self.observe(world, avoid_onset, reflex_onset)
        return [] if observed is None else self.record(observed)

    def observe(self, world, avoid_onset, reflex_onset):
        """The first half of :meth:`update_from`: this frame's onsets and new
        contact episodes with the poses and velocities of the frame before,
        or None when there are none. :meth:`record` labels and counts them,
        then or later (a batch of trials labels its frames' events in bursts)."""
        frame = world.frame
        if self._frame is None:
            self._seen = sum(1 for e in world.contacts if e.start_frame < frame)
        elif frame != self._frame + 1:
            raise ValueError(
                f"EventRecorder.update must be called once per frame: last frame "
                f"{self._frame}, now {frame}"
            )
        self._frame = frame
        onsets = avoid_onset is not None and (avoid_onset.any() or reflex_onset.any())
        contacts = world.contacts
        if not onsets and len(contacts) <= self._seen:
            return None
        episodes = contacts[self._seen:]
        self._seen = len(contacts)
        return Observed(frame, np.flatnonzero(avoid_onset).tolist() if onsets else [],
                        np.flatnonzero(reflex_onset).tolist() if onsets else [], episodes,
                        world.previous_poses(), world.previous_velocities(), world.walls)

    def record(self, observed):
        """Label and count what :meth:`observe` saw; -> the list of new :class:`Event`."""
        new = []
        if observed.avoid or observed.reflex:
            self._avoidances(observed, max(observed.frame - 1, 0), new)
        if observed.episodes:
            self._contacts(observed, new)
        if new:
            self.events.extend(new)
        return new

    def _avoidances(self, observed, frame, new):
        for r in observed.reflex:
            self._add(new, Event(frame, r, "reflex", REFLEX, -1),
                      {name: (REFLEX, -1) for name in self.alternatives})
        # decided on the frame before the step that just ran
        poses, vel, cfg = observed.poses_before, observed.velocities_before, self.config
        for r in observed.avoid:
            approach = Approach(r, poses, vel, observed.walls, cfg)
            cause, other = approach.cause(self.rules)
            alt = {name: approach.cause(rules) for name, rules in self.alternatives.items()}
            self._add(new, Event(frame, r, "avoid", cause, other), alt)

    def _contacts(self, observed, new):
        before, walls = observed.poses_before, observed.walls
        for episode in observed.episodes:
            causes = classify_contact(episode, before, walls, self.config, self.rules)
            alt = {name: classify_contact(episode, before, walls, self.config, rules)
                   for name, rules in self.alternatives.items()}
            for k, (robot, cause, other) in enumerate(causes):
                self._add(new, Event(episode.start_frame, robot, "contact", cause, other),
                          {name: alt[name][k][1:] for name in alt})

    def _add(self, new, event, alt):
        self._counts[event.cause][event.robot] += 1
        for name, (cause, other) in alt.items():
            self._alt_counts[name][cause][event.robot] += 1
            self.causes[name].append((cause, other))
        new.append(event)

    def counts(self, name=None):
        """Totals over robots: ``{key: int}`` for every key of ``COUNT_KEYS``,
        under ``rules`` or under the alternative ``name``."""
        return {key: int(v.sum()) for key, v in self._counted(name).items()}

    def counts_per_robot(self, name=None):
        """``{key: (n,) int64 array}`` for every key of ``COUNT_KEYS``."""
        return {key: v.copy() for key, v in self._counted(name).items()}

    def _counted(self, name):
        if name is None:
            return self._counts
        if name not in self._alt_counts:
            raise ValueError(f"no alternative rules named {name!r}")
        return self._alt_counts[name]
