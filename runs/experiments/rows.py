"""The rows of a batch (runs.experiments.batch): the runs of them that one vision
or one controller call serves and those calls, which trials a frame's onsets
flag, and a world as the onset descriptions read it, frames after the fact."""

from __future__ import annotations

import itertools

import numpy as np

import neural

__all__ = ["Before", "Group", "behaviour_output", "groups", "onset_trials", "vision_output"]


class Group:
    """Consecutive rows ``start:stop`` of the batch that one call (``part``) serves."""

    def __init__(self, start, stop, part):
        self.start, self.stop, self.part = start, stop, part


def groups(keys, starts, make) -> list[Group]:
    """Runs of equal keys over consecutive trials -> [Group], ``make(trials)`` its part;
    trial k's rows are ``starts[k]:starts[k + 1]``."""
    out, k = [], 0
    for _, run in itertools.groupby(keys):
        size = len(list(run))
        out.append(Group(int(starts[k]), int(starts[k + size]), make(range(k, k + size))))
        k += size
    return out


def vision_output(groups, views, record=None) -> neural.VisionOutput:
    """Every row's vision output from its group's vision system (``part[0]``),
    gathered in one neural.VisionOutput; with the layer maps of row ``record``."""
    n = views.shape[0]
    if record is not None and not 0 <= record < n:
        raise ValueError(f"record must be a robot index in [0, {n}), got {record!r}")
    potentials, spikes = np.empty((n, 4)), np.empty((n, 4), np.int64)
    pattern, collision = np.empty(n, np.int64), np.empty(n, np.bool_)
    turning, layers = np.empty(n), None
    for group in groups:
        a, b, vision = group.start, group.stop, group.part[0]
        if record is not None and a <= record < b:
            out = vision.step(views[a:b], record=record - a)
            potentials[a:b], spikes[a:b], pattern[a:b], collision[a:b] = out[:4]
            layers = out.layers
        else:
            vision.step_into(views[a:b], potentials[a:b], spikes[a:b], pattern[a:b],
                             collision[a:b])
        turning[a:b] = vision.state.turning
    return neural.VisionOutput(potentials, spikes, pattern, collision, turning, layers)


def behaviour_output(groups, out, stuck):
    """Every row's behaviour from its group's controller (``part``) on the vision
    output ``out`` -> (left, right, state, avoid onset, reflex onset), (N,) each."""
    pattern, collision, turning = out.pattern, out.collision, out.turning
    if len(groups) == 1:
        ctrl = groups[0].part
        left, right = ctrl.step(pattern, collision, turning, stuck)
        return left, right, ctrl.state, ctrl.avoid_onset, ctrl.reflex_onset
    n = pattern.shape[0]
    left, right = np.empty(n), np.empty(n)
    state, avoid, reflex = np.empty(n, np.int64), np.empty(n, bool), np.empty(n, bool)
    for group in groups:
        a, b, ctrl = group.start, group.stop, group.part
        left[a:b], right[a:b] = ctrl.step(pattern[a:b], collision[a:b], turning[a:b],
                                          stuck[a:b])
        state[a:b], avoid[a:b], reflex[a:b] = ctrl.state, ctrl.avoid_onset, ctrl.reflex_onset
    return left, right, state, avoid, reflex


def onset_trials(avoid, reflex, starts) -> frozenset:
    """The trials with an avoidance or reflex onset among the (N,) flags (None: none);
    the others only look for new contacts."""
    if avoid is None:
        return _NONE
    either = avoid | reflex
    if not either.any():  # most frames: cheaper than looking for which
        return _NONE
    onset = either.nonzero()[0]
    return frozenset((np.searchsorted(starts, onset, side="right") - 1).tolist())


_NONE = frozenset()


class Before:
    """A world as OnsetLog.describe reads it, at an observed frame
    (arena.Observed: its poses and velocities of the frame before)."""

    def __init__(self, observed, config):
        self._observed, self.config = observed, config

    def previous_poses(self):
        return self._observed.poses_before

    def previous_velocities(self):
        return self._observed.velocities_before
