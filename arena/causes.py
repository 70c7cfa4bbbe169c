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
"""

import math

import numpy as np

from .view import bearing, in_view, robots_in_view

__all__ = ["ALR", "ATR", "AP", "AN", "CWR", "CWP", "HWR", "HWP", "REFLEX", "COUNT_KEYS",
           "Approach", "classify_avoidance", "classify_contact", "success_rates", "wall_travel"]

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
    return Approach(robot, poses, velocities, walls, config).cause(rules)


class Approach:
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


