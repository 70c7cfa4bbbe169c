"""The walled arena and its Colias robots, stepped frame by frame.

Units are metres, seconds and radians; walls and headings as in
:mod:`arena.placement`, the pymunk model of the robots in
:mod:`arena.space`, contact episodes in :mod:`arena.contacts`.
"""

import math

import numpy as np

from . import native
from .chipmunk import handles, pending, read_state, run_substeps
from .config import ArenaConfig
from .contacts import ContactLog
from .drive import wheels_to_twists
from .placement import arena_walls, checked_poses, random_poses
from .space import build_space, watch_contacts

__all__ = ["World"]


class World:
    """The pymunk arena with ``config.n_robots`` Colias robots.

    ``poses`` (optional, (n, 3) x, y, heading) places the robots; otherwise
    they get random non-overlapping poses from ``numpy.random.default_rng(seed)``.
    """

    def __init__(self, config=None, seed=0, poses=None):
        self.config = cfg = ArenaConfig() if config is None else config
        if not isinstance(cfg, ArenaConfig):
            raise ValueError(f"config must be an ArenaConfig, got {type(cfg).__name__}")
        n = self.n_robots = cfg.n_robots
        if poses is None:
            poses = random_poses(cfg, np.random.default_rng(seed))
        else:
            poses = checked_poses(cfg, poses)
        self.walls = arena_walls(cfg.width_m, cfg.height_m)
        self.walls.flags.writeable = False
        self.frame = 0
        self._space, self._bodies, self._controls, robot_of, wall_of = build_space(
            cfg, self.walls, poses)
        self._body_c = handles(self._bodies)
        self._control_c = handles(self._controls)
        self._native = native.Spaces([self._space], self._body_c, self._control_c, [0, n])
        self._substeps = (cfg.substeps, cfg.steer_every, cfg.substep_dt_s)
        self._log = log = ContactLog(n, robot_of, wall_of, cfg.contact_merge_frames)
        watch_contacts(self._space, log.begin, log.separate)
        self._twist = np.zeros((2, n))  # set_wheels' output: speed, omega
        self._state = np.empty((n, 6))
        read_state(self._body_c, self._state)
        self._previous = self._state.copy()

    # state ----------------------------------------------------------------
    def poses(self):
        """(n, 3) float64 ``x, y, heading``; heading wrapped to [-pi, pi)."""
        return _poses_of(self._state)

    def previous_poses(self):
        """:meth:`poses` of the frame before (at frame 0, of frame 0)."""
        return _poses_of(self._previous)

    def velocities(self):
        """(n, 3) float64 ``vx, vy`` (m/s) and ``omega`` (rad/s, CCW)."""
        return self._state[:, 3:6].copy()

    def previous_velocities(self):
        """:meth:`velocities` of the frame before (at frame 0, of frame 0)."""
        return self._previous[:, 3:6].copy()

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
        return self._log.contact_frames / self.config.fps

    def stuck(self):
        """(n,) bool: touching for longer than ``config.stuck_after_s``."""
        return self._log.contact_frames > self.config.stuck_after_frames

    # driving ---------------------------------------------------------------
    def set_wheels(self, left_m_s, right_m_s):
        """Command the wheel speeds (m/s, (n,) each), saturated to the
        maximum speed; they hold until the next call."""
        n = self.n_robots
        left = np.ascontiguousarray(left_m_s, dtype=np.float64)
        right = np.ascontiguousarray(right_m_s, dtype=np.float64)
        if left.shape != (n,) or right.shape != (n,):
            raise ValueError(
                f"wheel speeds must have shape ({n},), got {left.shape} and {right.shape}"
            )
        cfg, twist = self.config, self._twist
        if not wheels_to_twists(left, right, cfg.max_speed_m_s, cfg.wheel_base_m,
                                twist[0], twist[1]):
            raise ValueError(f"wheel speeds must be finite, got {left!r} and {right!r}")

    def step(self):
        """Advance one frame (``config.substeps`` physics steps)."""
        self._begin_frame()
        state = self._previous
        if native.available() and not pending(self._space):
            native.step_spaces(self._native, self._twist[0], self._twist[1], *self._substeps,
                               state)
        else:
            speeds, omegas = self._twist[0].tolist(), self._twist[1].tolist()
            run_substeps(self._space, list(zip(self._body_c, self._control_c, speeds, omegas)),
                         *self._substeps)
            read_state(self._body_c, state)
        self._end_frame(state)

    def _begin_frame(self):
        # the contact callbacks of the coming substeps belong to the next frame
        self._log.frame = self.frame + 1

    def _end_frame(self, state):
        """The substeps are done and ``state`` (n, 6) holds the bodies now."""
        self._previous, self._state = self._state, state
        self.frame += 1
        self._log.end_frame(self.frame)


def _poses_of(state):
    poses = state[:, 0:3].copy()
    poses[:, 2] = np.mod(poses[:, 2] + math.pi, 2 * math.pi) - math.pi
    return poses
