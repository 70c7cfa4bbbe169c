"""Ground truth for the paper's Table II, counted from the simulator's state.

The paper counted events per robot from a top-down video; we count them
from the exact poses and velocities, with these rules and thresholds.

"In view" is :func:`arena.view.in_view`: the field of view of
``ArenaConfig.field_of_view_deg``, centred on the heading.

Avoidances (classified at their onset frame, one cause each, in this order)
    ALR  a robot in view, no farther than ``view_range_m``, whose predicted
         closest approach is a contact: both robots keep their current
         velocities for up to ``horizon_s`` and their centres come within
         ``2 r + contact_margin_m``;
    AP   else the robot would touch a wall after travelling at most
         ``wall_ahead_m`` straight along its heading (the wall is ahead, in
         the middle of the view);
    ATR  else a robot is in view within ``view_range_m``: a translating
         (non-colliding) robot triggered the avoidance;
    AN   else nothing explains it (not in the paper's formulas).
    Stuck-reflex turns (``Behaviour.reflex_onset``) are not vision
    avoidances: they are counted as ``reflex`` and nothing else.

Contacts (one per contact episode and robot involved, from the poses of
the frame before the episode started)
    CwR  robot-robot contact, the other robot in this robot's view (any part
         of it, or its centre, as ``EventRules.contact_view`` says);
    HwR  robot-robot contact, the other robot outside the view (hit from
         behind or the side: not this robot's failure);
    CwP  robot-wall contact, the wall's nearest point within the view
         widened by ``wall_view_margin_deg`` on each side (see
         ``EventRules``);
    HwP  robot-wall contact otherwise (pushed or swept into the wall).

Success rates (Table II): ``SR1 = AP / (AP + CwP)``,
``SR2 = ALR / (ALR + ATR + CwR)``; NaN when the denominator is 0.

Call :meth:`EventRecorder.update` exactly once per frame, right after
``World.step``, in the loop ``ctrl.step`` (on the vision of ``world.poses()``)
-> ``world.set_wheels`` -> ``world.step`` -> ``rec.update``. An avoidance
onset is then classified with ``world.previous_poses()`` and
``previous_velocities()``, the state the robot saw when it decided, and its
event carries that frame (``world.frame - 1``); a contact's event carries
its episode's ``start_frame``.
"""

import math
from typing import NamedTuple

import numpy as np

from .config import ArenaConfig
from .rules import EventRules
from .view import bearing, in_view, robots_in_view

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

ALR = "ALR"  # avoided a looming robot
ATR = "ATR"  # avoided a translating robot
AP = "AP"  # avoided a periphery (wall)
AN = "AN"  # avoided nothing identifiable
CWR = "CwR"  # collided with a robot it could see
CWP = "CwP"  # collided with a periphery it could see
HWR = "HwR"  # hit by a robot from outside its view
HWP = "HwP"  # pushed or swept into a wall outside its view
REFLEX = "reflex"  # stuck-reflex turn
COUNT_KEYS = (CWR, CWP, ALR, ATR, AP, AN, HWR, HWP, REFLEX)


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


def wall_travel(pose, walls, radius):
    """Straight travel along the heading before a disc at ``pose`` touches
    each wall face (inf for walls it is not heading towards); walls run
    counter-clockwise. -> (4,) float64."""
    x, y, heading = pose
    x0, y0, x1, y1 = walls.T
    length = np.hypot(x1 - x0, y1 - y0)
    nx, ny = (y1 - y0) / length, -(x1 - x0) / length  # outward normals
    gap = (x0 - x) * nx + (y0 - y) * ny - radius
    closing = math.cos(heading) * nx + math.sin(heading) * ny
    with np.errstate(divide="ignore"):
        return np.where(closing > 1e-12, np.maximum(gap, 0.0) / closing, np.inf)


def classify_avoidance(robot, poses, velocities, walls, config, rules):
    """Cause of a vision avoidance of ``robot`` at these poses (n, 3) and
    velocities (n, 3): -> (cause, other)."""
    return _Approach(robot, poses, velocities, walls, config).cause(rules)


class _Approach:
    """What :func:`classify_avoidance` reads of the poses, whatever the rules:
    computed once for every rule set an onset is labelled under."""

    def __init__(self, robot, poses, velocities, walls, config):
        self.robot, self.poses, self.walls, self.config = robot, poses, walls, config
        self.in_view, self.dist = robots_in_view(robot, poses, config)
        self._travel = None
        if self.in_view.any():
            p = poses[:, :2] - poses[robot, :2]
            u = velocities[:, :2] - velocities[robot, :2]
            uu = np.einsum("ij,ij->i", u, u)
            with np.errstate(divide="ignore", invalid="ignore"):
                self.t = np.where(uu > 0, -np.einsum("ij,ij->i", p, u) / uu, 0.0)
            self.p, self.u = p, u

    def travel(self):
        if self._travel is None:
            self._travel = wall_travel(self.poses[self.robot], self.walls,
                                       self.config.robot_radius_m)
        return self._travel

    def cause(self, rules):
        config = self.config
        seen = self.in_view & (self.dist <= rules.view_range_m)
        if seen.any():
            p, u = self.p, self.u
            t = np.clip(self.t, 0.0, rules.horizon_s)
            closest = np.hypot(p[:, 0] + u[:, 0] * t, p[:, 1] + u[:, 1] * t)
            looming = seen & (closest <= 2 * config.robot_radius_m + rules.contact_margin_m)
            if looming.any():
                soonest = np.where(looming, t, np.inf)
                return ALR, int(np.argmin(soonest))
        travel = self.travel()
        wall = int(np.argmin(travel))
        if travel[wall] <= rules.wall_ahead_m:
            return AP, wall
        if seen.any():
            return ATR, int(np.argmin(np.where(seen, self.dist, np.inf)))
        return AN, -1


def _wall_in_view(pose, wall, config, rules):
    x, y, heading = pose
    x0, y0, x1, y1 = wall
    ex, ey = x1 - x0, y1 - y0
    s = min(1.0, max(0.0, ((x - x0) * ex + (y - y0) * ey) / (ex * ex + ey * ey)))
    b = bearing(x0 + s * ex - x, y0 + s * ey - y, heading)
    return in_view(b, config, math.radians(rules.wall_view_margin_deg))


def classify_contact(episode, poses, walls, config, rules):
    """Causes of a contact episode from the poses of the frame before it:
    -> list of (robot, cause, other), one per robot involved."""
    if episode.wall >= 0:
        i, w = episode.robot, episode.wall
        seen = _wall_in_view(poses[i], walls[w], config, rules)
        return [(i, CWP if seen else HWP, w)]
    out = []
    for i, j in ((episode.robot, episode.other_robot), (episode.other_robot, episode.robot)):
        if rules.contact_view == "centre":
            x, y, heading = poses[i]
            seen_j = in_view(bearing(poses[j, 0] - x, poses[j, 1] - y, heading), config)
        else:
            seen_j = robots_in_view(i, poses, config)[0][j]
        out.append((i, CWR if seen_j else HWR, j))
    return out


def success_rates(counts):
    """``(SR1, SR2)`` from a counts mapping (totals or per-robot arrays):
    ``AP / (AP + CwP)`` and ``ALR / (ALR + ATR + CwR)``, NaN when 0 / 0."""
    ap, cwp = np.asarray(counts[AP], float), np.asarray(counts[CWP], float)
    alr, atr, cwr = (np.asarray(counts[k], float) for k in (ALR, ATR, CWR))
    sr1, sr2 = _ratio(ap, ap + cwp), _ratio(alr, alr + atr + cwr)
    return (float(sr1), float(sr2)) if sr1.ndim == 0 else (sr1, sr2)


def _ratio(num, den):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / den, np.nan)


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
            approach = _Approach(r, poses, vel, observed.walls, cfg)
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
