"""The walled arena and its Colias robots, stepped frame by frame.

Units are metres, seconds and radians; walls and headings as in
:mod:`arena.placement`, the pymunk model of the robots in
:mod:`arena.space`, contact episodes in :mod:`arena.contacts`, the frame
loop (wheels, physics, state) in :mod:`arena.lockstep`.
"""

import numpy as np

from .chipmunk import reach
from .config import ArenaConfig
from .contacts import ContactLog
from .lockstep import Arena, Lockstep
from .placement import arena_walls, checked_poses, random_poses
from .space import build_space, watch_contacts

__all__ = ["World"]


class World(Lockstep):
    """The pymunk arena with ``config.n_robots`` Colias robots.

    ``poses`` (optional, (n, 3) x, y, heading) places the robots; otherwise
    they get random non-overlapping poses from ``numpy.random.default_rng(seed)``.

    A World that joins an :class:`arena.Worlds` is stepped by it: its state
    and contact clocks are then its rows of the Worlds' arrays, its
    :meth:`set_wheels` drives those rows, and :meth:`step` is the Worlds'.
    """

    def __init__(self, config=None, seed=0, poses=None):
        self.config = cfg = ArenaConfig() if config is None else config
        if not isinstance(cfg, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(cfg).__name__}")
        if poses is None:
            poses = random_poses(cfg, np.random.default_rng(seed))
        else:
            poses = checked_poses(cfg, poses)
        self.walls = arena_walls(cfg.width_m, cfg.height_m)
        self.walls.flags.writeable = False
        space, self._bodies, self._controls, robot_of, wall_of = build_space(
            cfg, self.walls, poses)
        self._log = log = ContactLog(cfg.n_robots, robot_of, wall_of, cfg.contact_merge_frames)
        watch_contacts(space, log.begin, log.separate)
        self._begin([Arena(cfg, space, self._bodies, self._controls,
                           reach(self._bodies, self._controls), log)])

    @property
    def time_s(self):
        return self.frame / self.config.fps

    # contacts -------------------------------------------------------------
    @property
    def contacts(self):
        """All contact episodes so far, in order of start (a live list: read,
        do not modify)."""
        return self._log.episodes

    def in_contact(self):
        """(n,) bool: the robot touches a robot or a wall now."""
        return self._log.touch_count > 0

    def contact_time(self):
        """(n,) float64 seconds each robot has touched something without a
        frame's break (0 when free)."""
        return self._contact_frames / self.config.fps
