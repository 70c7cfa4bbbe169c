"""Ground truth for the paper's Table II, counted from the simulator's state.

The paper counted events per robot from a top-down video; we count them
from the exact poses and velocities, with these rules and thresholds.

Field of view
    Robot ``j`` is in robot ``i``'s view when any part of ``j``'s disc lies
    within ``i``'s horizontal field of view (``ArenaConfig.field_of_view_deg``,
    70 degrees, centred on the heading), seen from ``i``'s centre:
    ``|bearing| <= fov / 2 + asin(r / distance)``. Occlusion is ignored.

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
    CwR  robot-robot contact, the other robot in this robot's view;
    HwR  robot-robot contact, the other robot outside the view (hit from
         behind or the side: not this robot's failure);
    CwP  robot-wall contact, the wall's nearest point within the view
         widened by ``wall_view_margin_deg`` on each side (30 degrees, the
         angular radius of a touching robot, so walls and robots are seen
         alike);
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
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .world import ArenaConfig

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


@dataclass(frozen=True)
class EventRules:
    """Thresholds of the ground-truth rules (see the module docstring).

    - ``horizon_s`` 1.5 s: how far ahead a closest approach is predicted;
      at 6 cm/s each, two robots closing head-on are 'looming' from 22 cm.
    - ``contact_margin_m`` 5 mm added to the touching distance ``2 r``.
    - ``view_range_m`` 0.30 m: robots farther away (under 8 of the camera's
      99 columns wide) are not taken as an avoidance's cause.
    - ``wall_ahead_m`` 0.15 m: a wall is 'close ahead' when the robot would
      touch it after this much straight travel (2.5 s at 6 cm/s, 1.5 s at
      10 cm/s). The LGMDs fire for a wall 8-15 cm ahead; with 0.10 m a third
      of the wall avoidances in closed loop fell just beyond it and counted
      as having no cause.
    - ``wall_view_margin_deg`` 30 degrees (see CwP).
    """

    horizon_s: float = 1.5
    contact_margin_m: float = 0.005
    view_range_m: float = 0.30
    wall_ahead_m: float = 0.15
    wall_view_margin_deg: float = 30.0

    def __post_init__(self):
        for name in ("horizon_s", "view_range_m", "wall_ahead_m"):
            value = getattr(self, name)
            if not (_number(value) and value > 0):
                raise ValueError(f"EventRules.{name} must be a number > 0, got {value!r}")
        for name in ("contact_margin_m", "wall_view_margin_deg"):
            value = getattr(self, name)
            if not (_number(value) and math.isfinite(value) and value >= 0):
                raise ValueError(f"EventRules.{name} must be a finite number >= 0, got {value!r}")
        if self.wall_view_margin_deg >= 180:
            raise ValueError(
                f"EventRules.wall_view_margin_deg must be < 180, got {self.wall_view_margin_deg!r}"
            )


def _number(value):
    numeric = isinstance(value, (int, float, np.integer, np.floating))
    return numeric and not isinstance(value, bool) and not math.isnan(value)


class Event(NamedTuple):
    """``event`` is "avoid", "reflex" or "contact"; ``cause`` one of
    ``COUNT_KEYS``; ``other`` the robot (ALR, ATR, CwR, HwR) or wall (AP,
    CwP, HwP) involved, -1 if none."""

    frame: int
    robot: int
    event: str
    cause: str
    other: int


def _bearing(dx, dy, heading):
    """Angle of (dx, dy) relative to ``heading``, in [-pi, pi)."""
    return np.mod(np.arctan2(dy, dx) - heading + math.pi, 2 * math.pi) - math.pi


def robots_in_view(robot, poses, config):
    """(n,) bool: which robots are (partly) in ``robot``'s view; and the
    (n,) distances between centres. The robot itself is never in view."""
    x, y, heading = poses[robot]
    dx, dy = poses[:, 0] - x, poses[:, 1] - y
    dist = np.hypot(dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        half_width = np.arcsin(np.minimum(1.0, config.robot_radius_m / dist))
        seen = np.abs(_bearing(dx, dy, heading)) <= config.half_fov_rad + half_width
    seen[robot] = False
    return seen, dist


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
    seen, dist = robots_in_view(robot, poses, config)
    seen &= dist <= rules.view_range_m
    if seen.any():
        p = poses[:, :2] - poses[robot, :2]
        u = velocities[:, :2] - velocities[robot, :2]
        uu = np.einsum("ij,ij->i", u, u)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(uu > 0, -np.einsum("ij,ij->i", p, u) / uu, 0.0)
        t = np.clip(t, 0.0, rules.horizon_s)
        closest = np.hypot(p[:, 0] + u[:, 0] * t, p[:, 1] + u[:, 1] * t)
        looming = seen & (closest <= 2 * config.robot_radius_m + rules.contact_margin_m)
        if looming.any():
            soonest = np.where(looming, t, np.inf)
            return ALR, int(np.argmin(soonest))
    travel = wall_travel(poses[robot], walls, config.robot_radius_m)
    wall = int(np.argmin(travel))
    if travel[wall] <= rules.wall_ahead_m:
        return AP, wall
    if seen.any():
        return ATR, int(np.argmin(np.where(seen, dist, np.inf)))
    return AN, -1


def _wall_in_view(pose, wall, config, rules):
    x, y, heading = pose
    x0, y0, x1, y1 = wall
    ex, ey = x1 - x0, y1 - y0
    s = min(1.0, max(0.0, ((x - x0) * ex + (y - y0) * ey) / (ex * ex + ey * ey)))
    bearing = _bearing(x0 + s * ex - x, y0 + s * ey - y, heading)
    return abs(bearing) <= config.half_fov_rad + math.radians(rules.wall_view_margin_deg)


def classify_contact(episode, poses, walls, config, rules):
    """Causes of a contact episode from the poses of the frame before it:
    -> list of (robot, cause, other), one per robot involved."""
    if episode.wall >= 0:
        i, w = episode.robot, episode.wall
        seen = _wall_in_view(poses[i], walls[w], config, rules)
        return [(i, CWP if seen else HWP, w)]
    out = []
    for i, j in ((episode.robot, episode.other_robot), (episode.other_robot, episode.robot)):
        seen, _ = robots_in_view(i, poses, config)
        out.append((i, CWR if seen[j] else HWR, j))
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
    """Counts the events of one trial, per robot (see the module docstring)."""

    def __init__(self, config=None, rules=None):
        self.config = ArenaConfig() if config is None else config
        self.rules = EventRules() if rules is None else rules
        if not isinstance(self.config, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(self.config).__name__}")
        if not isinstance(self.rules, EventRules):
            raise ValueError(f"rules must be EventRules, got {type(self.rules).__name__}")
        n = self.config.n_robots
        self._counts = {key: np.zeros(n, dtype=np.int64) for key in COUNT_KEYS}
        self.events = []  # every event so far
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
        frame = world.frame
        if self._frame is None:
            self._seen = sum(1 for e in world.contacts if e.start_frame < frame)
        elif frame != self._frame + 1:
            raise ValueError(
                f"EventRecorder.update must be called once per frame: last frame "
                f"{self._frame}, now {frame}"
            )
        self._frame = frame
        new = []
        if (ctrl.avoid_onset | ctrl.reflex_onset).any():
            self._avoidances(world, ctrl, max(frame - 1, 0), new)
        contacts = world.contacts
        if len(contacts) > self._seen:
            self._contacts(world, contacts[self._seen :], new)
            self._seen = len(contacts)
        if new:
            self.events.extend(new)
        return new

    def _avoidances(self, world, ctrl, frame, new):
        for r in np.flatnonzero(ctrl.reflex_onset).tolist():
            self._add(new, Event(frame, r, "reflex", REFLEX, -1))
        onsets = np.flatnonzero(ctrl.avoid_onset).tolist()
        if onsets:
            # decided on the frame before the step that just ran
            poses, vel = world.previous_poses(), world.previous_velocities()
            cfg, rules = self.config, self.rules
            for r in onsets:
                cause, other = classify_avoidance(r, poses, vel, world.walls, cfg, rules)
                self._add(new, Event(frame, r, "avoid", cause, other))

    def _contacts(self, world, episodes, new):
        before, walls = world.previous_poses(), world.walls
        for episode in episodes:
            causes = classify_contact(episode, before, walls, self.config, self.rules)
            for robot, cause, other in causes:
                self._add(new, Event(episode.start_frame, robot, "contact", cause, other))

    def _add(self, new, event):
        self._counts[event.cause][event.robot] += 1
        new.append(event)

    def counts(self):
        """Totals over robots: ``{key: int}`` for every key of ``COUNT_KEYS``."""
        return {key: int(v.sum()) for key, v in self._counts.items()}

    def counts_per_robot(self):
        """``{key: (n,) int64 array}`` for every key of ``COUNT_KEYS``."""
        return {key: v.copy() for key, v in self._counts.items()}
