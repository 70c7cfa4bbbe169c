"""What came before each avoidance onset: the evidence ``synvis explain`` reads.

A trial keeps the last second of every robot's spikes, switch patterns,
behaviour states and commanded yaw rates in a ring; at each avoidance onset
it writes down what the switch saw (the four spike counts of its window),
what it had recognised in the windows before, whether the robot was
tracking or turning (and how fast) in the second before, and where the
nearest robot in view was and was going.
"""

from __future__ import annotations

import math

import numpy as np

import arena
import neural

__all__ = ["EXPLAIN_COLUMNS", "OnsetLog", "PREVIOUS_WINDOWS"]

#: How many earlier switch windows an onset reports.
PREVIOUS_WINDOWS = 3

#: The columns an avoidance onset adds to events.csv (blank for other events).
EXPLAIN_COLUMNS = (
    *(f"window_{name}" for name in neural.NEURONS),
    *(f"pattern_prev{k}" for k in range(1, PREVIOUS_WINDOWS + 1)),
    "tracking_frames_1s", "avoiding_frames_1s", "max_turn_rate_1s",
    "near_robot", "near_distance_m", "near_bearing_deg", "near_bearing_rate_deg_s",
    "near_closest_gap_m",
)


class OnsetLog:
    """A one-second ring of per-frame records, and the onset descriptions."""

    def __init__(self, n_robots: int, fps: float, window_frames: int, wheel_base_m: float,
                 lag: int = 0):
        # a second of frames, and room for describe() to come up to ``lag`` frames late
        self.span = max(int(round(fps)), PREVIOUS_WINDOWS * window_frames + 1)
        self.depth = self.span + max(int(lag), 0)
        self.window = window_frames
        self.base = wheel_base_m
        d = self.depth
        self.spikes = np.zeros((d, n_robots, 4), np.int64)
        self.pattern = np.zeros((d, n_robots), np.int64)
        self.state = np.zeros((d, n_robots), np.int64)
        self.yaw = np.zeros((d, n_robots))
        self.frames = 0

    def push(self, spikes, pattern, state, left, right) -> None:
        """One frame's spikes (n, 4) and switch patterns (n,) (neural.VisionOutput),
        behaviour states and wheel speeds (m/s)."""
        k = self.frames % self.depth
        self.spikes[k] = spikes
        self.pattern[k] = pattern
        self.state[k] = state
        self.yaw[k] = (np.asarray(right) - np.asarray(left)) / self.base
        self.frames += 1

    def _rows(self, frame, count):
        """Ring rows of the ``count`` frames before ``frame``, oldest first (fewer at the start)."""
        first = max(frame - count, 0, self.frames - self.depth)
        return [f % self.depth for f in range(first, frame)]

    def describe(self, robot: int, frame: int, world, slot: int | None = None) -> dict:
        """The columns of EXPLAIN_COLUMNS for an onset of ``robot`` (of ``world``)
        decided on ``frame``; ``slot``: the robot's column in this log when the
        log holds the robots of several trials (default ``robot``). ``world``
        needs previous_poses(), previous_velocities() and config: an
        arena.World stepped to ``frame + 1``, or what stands for it then
        (runs.experiments.batch). Up to ``lag`` frames late it says the same."""
        column = robot if slot is None else slot
        window = self._rows(frame + 1, self.window)
        row = {f"window_{name}": int(self.spikes[window, column, j].sum())
               for j, name in enumerate(neural.NEURONS)}
        for k in range(1, PREVIOUS_WINDOWS + 1):
            back = frame - k * self.window
            known = back >= max(0, self.frames - self.depth)
            row[f"pattern_prev{k}"] = (arena.PATTERN_NAMES[self.pattern[back % self.depth, column]]
                                       if known else "")
        before = self._rows(frame, self.span - 1)
        states = self.state[before, column]
        free = states != arena.AVOIDING
        row["tracking_frames_1s"] = int((states == arena.TRACKING).sum())
        row["avoiding_frames_1s"] = int((~free).sum())
        turns = np.abs(self.yaw[before, column][free])
        row["max_turn_rate_1s"] = round(float(turns.max()), 4) if turns.size else 0.0
        near = arena.nearest_in_view(robot, world.previous_poses(), world.previous_velocities(),
                                     world.config)
        row["near_robot"] = near.other
        row["near_distance_m"] = _rounded(near.distance_m, 4)
        row["near_bearing_deg"] = _rounded(math.degrees(near.bearing_rad), 2)
        row["near_bearing_rate_deg_s"] = _rounded(math.degrees(near.bearing_rate_rad_s), 2)
        row["near_closest_gap_m"] = _rounded(near.closest_gap_m, 4)
        return row


def _rounded(value, digits):
    return "" if math.isnan(value) else round(value, digits)
