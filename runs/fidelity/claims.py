"""The paper's open-loop claims (Section IV.A, Figs. 4-6) as checks on spike counts.

Each claim is a named check on the mean spikes a course (over repeats) of a
rendered bank (runs.fidelity.bank), with a margin in log-spike units
(positive when it holds) that tells an optimiser how far it is from holding:

- translation_<v>_<d>: crossings at v cm/s, d cm away, both ways: the DSN of
  that direction spikes (at least once a course), more than both LGMDs and
  more than the other DSN ("at all tested speeds", Fig. 5);
- looming_slow_silent: no LGMD spikes for 3 cm/s looming;
- looming_fastest_highest: both LGMDs fire for the fastest looming, at least
  as much as for any slower one;
- recession_lgmd2_quiet / recession_lgmd1_fires: in recession LGMD2 stays
  silent, LGMD1 fires (at 6 cm/s and faster);
- dsn_silent_in_depth: no DSN spikes for looming or recession;
- angular_large_to_dsns / angular_direct_to_lgmds (Fig. 6): approaches from
  30 degrees and more drive the DSN on their side more than the LGMDs; a
  direct one drives the LGMDs more than the DSNs;
- switch_*: the switch's outcome: crossings and large-angle approaches never
  confirm a collision (Eq. 11); looming at 10 cm/s and faster always does,
  in each of the three models (their LGMDs share every parameter, and Eq. 11
  counts LGMD2 alone in the LGMD2 model);
- still_silent: no neuron fires for a still scene;
- own_run_lgmds_silent / own_run_dsns_silent: neither the LGMDs nor the DSNs
  fire for the robot's own straight run past a textured wall;
- own_turn_lgmds_silent / own_turn_dsns_silent: the same for its own
  tracking turn at the fastest rate its tracking option allows. The LGMD
  half is the one that matters for avoidance (a false collision); the DSN
  half asks for no optomotor response to a whole-field turn;
- own_wall_approach_collision: the robot's own approach to a wall, head-on
  and at small angles of incidence, confirms a collision before contact in
  every repeat (Fig. 6 gives direct and small-angle approaches to the LGMDs;
  here the looming object is the wall and the robot moves).
"""

from __future__ import annotations

import math

import numpy as np

import neural

__all__ = ["BASELINE_COURSES", "claim_families", "claim_names", "evaluate", "run_bank",
           "tracking_limit"]

#: The courses the two models without DSNs run too (for switch_looming_collision).
BASELINE_COURSES = ("looming_10", "looming_15")

_LOG2 = math.log(2.0)
L1, L2, DR, DL = range(4)


def run_bank(bank, params: neural.VisionParams) -> dict:
    """{course name: (counts (R, 4) over its counted frames, collided (R,) bool)}.

    Courses of similar length run side by side in one vision system (padded
    with their last frame, which is never counted).
    """
    out = {}
    order = sorted(bank, key=lambda c: c.frames.shape[0])
    groups, group = [], []
    for course in order:
        if group and course.frames.shape[0] > 1.25 * group[0].frames.shape[0]:
            groups.append(group)
            group = []
        group.append(course)
    groups.append(group)
    for group in groups:
        t_max = max(c.frames.shape[0] for c in group)
        frames = np.concatenate([np.concatenate(
            [c.frames, np.repeat(c.frames[-1:], t_max - c.frames.shape[0], axis=0)])
            for c in group], axis=1)
        n = frames.shape[1]
        counted = np.concatenate([
            (np.arange(t_max)[:, None] >= c.count_from) & (np.arange(t_max)[:, None] < c.length)
            for c in group], axis=1)
        vision = neural.VisionSystem(params, n, frames.shape[2], frames.shape[3])
        counts = np.zeros((n, 4), np.int64)
        collided = np.zeros(n, bool)
        for t in range(t_max):
            o = vision.step(frames[t])
            counts += o.spikes * counted[t][:, None]
            collided |= o.collision & counted[t]
        start = 0
        for c in group:
            r = c.frames.shape[1]
            out[c.name] = (counts[start:start + r], collided[start:start + r])
            start += r
    return out


def _gt(a, b):
    """Margin of a > b in log-spikes (> 0 holds)."""
    return math.log1p(a) - math.log1p(b)


def _at_least_one(a):
    return math.log1p(a) - _LOG2  # >= 0 holds


def _below_one(a):
    return _LOG2 - math.log1p(a)  # > 0 holds


def _check(margins, strict=()):
    """(holds, margin): all margins >= 0, those named in ``strict`` > 0."""
    worst = min(margins.values())
    holds = all(m > 0 if k in strict else m >= 0 for k, m in margins.items())
    return holds, worst


def _never(shares):
    """No repeat confirmed a collision: margin 0.25 when it holds, else minus the worst share."""
    worst = max(shares)
    return (worst == 0, 0.25 if worst == 0 else -worst)


def _always(shares):
    worst = min(shares)
    return (worst == 1, 0.25 if worst == 1 else worst - 1.0)


def tracking_limit(results, spec, tracking: str) -> float:
    """The fastest own-turn rate of the ladder the tracking option lets a robot
    reach: 'literal' the top of the ladder (Eq. 13's own); 'rate_limit' the
    fastest rate at and below which every ladder rate keeps both LGMDs silent
    (a turn that cannot fire them; the slowest rate if none does)."""
    rates = list(spec.turn_rates_rad_s)
    if tracking != "rate_limit":
        return rates[-1]
    best = rates[0]
    for w in rates:
        if results[f"turn_{w:g}"][0].mean(axis=0)[:2].max() >= 1:
            break
        best = w
    return best


def claim_names(spec) -> list[str]:
    speeds, dists = spec.speeds_cm_s, spec.crossings_m
    return ([f"translation_{v:g}_{100 * d:g}cm" for v in speeds for d in dists]
            + ["looming_slow_silent", "looming_fastest_highest", "recession_lgmd2_quiet",
               "recession_lgmd1_fires", "dsn_silent_in_depth", "angular_large_to_dsns",
               "angular_direct_to_lgmds", "switch_translation_no_collision",
               "switch_angular_no_collision", "switch_looming_collision", "still_silent",
               "own_run_lgmds_silent", "own_run_dsns_silent", "own_turn_lgmds_silent",
               "own_turn_dsns_silent", "own_wall_approach_collision"])


def claim_families(names) -> dict:
    """{family: [checks]}: one family a claim of the paper (and of the own-motion
    list); the crossings' speed x distance checks are one claim, and so are the
    two angular, the three switch and each pair of own-motion checks."""
    families = {}
    for name in names:
        if name.startswith("translation_"):
            key = "translation"
        elif name.startswith(("angular_", "switch_")):
            key = name.split("_")[0]
        elif name.startswith(("own_run_", "own_turn_")):
            key = "_".join(name.split("_")[:2])
        else:
            key = name
        families.setdefault(key, []).append(name)
    return families


def evaluate(results, spec, tracking="literal", baselines=None) -> dict:
    """{claim: (holds, margin)} for the bank's results (:func:`run_bank`);
    ``baselines``: {model: results on BASELINE_COURSES} of the models without DSNs."""
    mean = {name: counts.mean(axis=0) for name, (counts, _) in results.items()}
    hit = {name: collided.mean() for name, (_, collided) in results.items()}
    speeds = spec.speeds_cm_s
    out = {}
    for v in speeds:
        for d in spec.crossings_m:
            m = {}
            for side, own, other in (("right", DR, DL), ("left", DL, DR)):
                c = mean[f"{side}_{v:g}_{100 * d:g}cm"]
                m[f"{side}>lgmd"] = _gt(c[own], max(c[L1], c[L2]))
                m[f"{side}>other"] = _gt(c[own], c[other])
                m[f"{side}>=1"] = _at_least_one(c[own])
            out[f"translation_{v:g}_{100 * d:g}cm"] = _check(m, strict=[k for k in m if ">" in k
                                                                        and "=" not in k])
    slow, fast = mean[f"looming_{speeds[0]:g}"], mean[f"looming_{speeds[-1]:g}"]
    out["looming_slow_silent"] = _check({"l": _below_one(max(slow[L1], slow[L2]))}, ["l"])
    m = {f"{n}>=1": _at_least_one(fast[j]) for n, j in (("l1", L1), ("l2", L2))}
    for v in speeds[:-1]:
        c = mean[f"looming_{v:g}"]
        m.update({f"l1@{v:g}": _gt(fast[L1], c[L1]), f"l2@{v:g}": _gt(fast[L2], c[L2])})
    out["looming_fastest_highest"] = _check(m)
    out["recession_lgmd2_quiet"] = _check(
        {f"{v:g}": _below_one(mean[f"recession_{v:g}"][L2]) for v in speeds}, [f"{v:g}" for v in speeds])
    out["recession_lgmd1_fires"] = _check(
        {f"{v:g}": _at_least_one(mean[f"recession_{v:g}"][L1]) for v in speeds if v >= 6})
    depth = {f"{k}_{v:g}": _below_one(mean[f"{k}_{v:g}"][DR] + mean[f"{k}_{v:g}"][DL])
             for k in ("looming", "recession") for v in speeds}
    out["dsn_silent_in_depth"] = _check(depth, list(depth))
    large = [a for a in spec.angles_deg if abs(a) >= 30]
    m = {}
    for a in large:
        c = mean[f"angular_{a:+d}"]
        own = DR if a > 0 else DL  # from the left, the image moves right (Fig. 6)
        m[f"{a}>lgmd"] = _gt(c[own], max(c[L1], c[L2]))
        m[f"{a}>=1"] = _at_least_one(c[own])
    out["angular_large_to_dsns"] = _check(m, [k for k in m if k.endswith("lgmd")])
    c = mean["angular_+0"]
    out["angular_direct_to_lgmds"] = _check({"lgmd>dsn": _gt(max(c[L1], c[L2]), c[DR] + c[DL]),
                                             "lgmd>=1": _at_least_one(max(c[L1], c[L2]))},
                                            ["lgmd>dsn"])
    crossings = [n for n in results if n.startswith(("right_", "left_"))]
    out["switch_translation_no_collision"] = _never([hit[n] for n in crossings])
    out["switch_angular_no_collision"] = _never([hit[f"angular_{a:+d}"] for a in large])
    fast = [f"looming_{v:g}" for v in speeds if v >= 10]
    shares = [hit[n] for n in fast]
    for other in (baselines or {}).values():
        shares += [other[n][1].mean() for n in fast if n in other]
    out["switch_looming_collision"] = _always(shares)
    out["still_silent"] = _check({"all": _below_one(mean["still"].max())}, ["all"])
    runs = [n for n in results if n.startswith("run_")]
    limit = tracking_limit(results, spec, tracking)
    for what, cols in (("lgmds", slice(0, 2)), ("dsns", slice(2, 4))):
        m = {n: _below_one(mean[n][cols].max()) for n in runs}
        out[f"own_run_{what}_silent"] = _check(m, list(m))
    for what, cols in (("lgmds", slice(0, 2)), ("dsns", slice(2, 4))):
        turn = {"t": _below_one(mean[f"turn_{limit:g}"][cols].max())}
        out[f"own_turn_{what}_silent"] = _check(turn, ["t"])
    out["own_wall_approach_collision"] = _always(
        [hit[n] for n in results if n.startswith("approach_")])
    return out
