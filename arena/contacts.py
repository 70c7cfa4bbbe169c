"""Contact episodes of the robots, from pymunk's collision callbacks.

Contacts come from pymunk ``begin`` / ``separate`` callbacks, per substep,
and are grouped into episodes: one per pair that starts touching, closed
when the pair has stayed apart for ``contact_merge_frames`` frames (a
shorter gap, such as a robot grazing along a wall, continues the episode).
Frame ``f`` is the state after ``f`` calls of :meth:`arena.World.step`; an
episode's ``start_frame`` is the first frame whose step had the pair
touching and its ``end_frame`` the first frame whose step ended apart
(``-1`` while it is still open).
"""

from typing import NamedTuple

import numpy as np

__all__ = ["ContactEpisode", "ContactLog"]


class ContactEpisode(NamedTuple):
    """One contact: robot ``robot`` with robot ``other_robot`` (``robot <
    other_robot``, ``wall == -1``) or with wall ``wall`` (``other_robot ==
    -1``); frames as in the module docstring."""

    start_frame: int
    end_frame: int
    robot: int
    other_robot: int
    wall: int


class ContactLog:
    """Contact bookkeeping fed by the pymunk callbacks, and each robot's
    contact clock (frames touching without a frame's break).

    Holds no reference to the space, so the space's handlers do not form a
    cycle with the world and the ``separate`` calls pymunk makes while
    freeing the space stay harmless.
    """

    def __init__(self, n_robots, robot_of, wall_of, merge_frames):
        self.robot_of = robot_of  # id(shape) -> robot index
        self.wall_of = wall_of  # id(shape) -> wall index
        self.merge_frames = merge_frames
        self.episodes = []
        self.open = {}  # (robot, other_robot, wall) -> index into episodes
        self.pending = {}  # open key -> frame it separated
        self.touch_count = np.zeros(n_robots, dtype=np.int64)
        self.touched = np.zeros(n_robots, dtype=bool)
        self.touch_total = 0
        self.touched_any = False
        self.frame = 1  # the frame the running step produces
        self.contact_frames = np.zeros(n_robots, dtype=np.int64)
        self._clock_running = False

    def _key(self, arbiter):
        a, b = arbiter.shapes
        i = self.robot_of[id(a)]
        j = self.robot_of.get(id(b))
        if j is None:
            return (i, -1, self.wall_of[id(b)]), (i,)
        return (min(i, j), max(i, j), -1), (i, j)

    def begin(self, arbiter, space, data):
        key, robots = self._key(arbiter)
        for r in robots:
            self.touch_count[r] += 1
            self.touched[r] = True
        self.touch_total += 1
        self.touched_any = True
        if self.pending.pop(key, None) is None and key not in self.open:
            self.open[key] = len(self.episodes)
            self.episodes.append(ContactEpisode(self.frame, -1, *key))

    def separate(self, arbiter, space, data):
        key, robots = self._key(arbiter)
        for r in robots:
            self.touch_count[r] -= 1
        self.touch_total -= 1
        if key in self.open:
            self.pending[key] = self.frame

    def end_frame(self, frame):
        """After the step that produced ``frame``: tick the contact clocks
        and close the episodes that have stayed apart for the merge gap."""
        self._tick_clock()
        if self.pending:
            self._close_due(frame)

    def _tick_clock(self):
        frames = self.contact_frames
        if self.touch_total or self.touched_any:
            # a touch that began and ended within the step still counts
            hit = self.touch_count > 0
            hit |= self.touched
            frames += 1
            frames *= hit
            self.touched[:] = False
            self.touched_any = False
            self._clock_running = True
        elif self._clock_running:
            frames[:] = 0
            self._clock_running = False

    def _close_due(self, frame):
        due = [k for k, f in self.pending.items() if frame - f >= self.merge_frames]
        for key in due:
            index = self.open.pop(key)
            end = self.pending.pop(key)
            self.episodes[index] = self.episodes[index]._replace(end_frame=end)
