"""The frame loop of arenas stepped together: wheel speeds in, a frame of
Chipmunk, poses and contact clocks out.

:class:`Lockstep` is that loop for any number of arenas: :class:`arena.World`
is the case of one, :class:`arena.Worlds` of several. Each arena keeps its
own pymunk space, robots and contact log and steps exactly as it would
alone; what is shared is the bookkeeping around the physics. Arena k's
robots are rows ``starts[k]:starts[k + 1]`` of one twist, one state and one
contact-clock array, so wheel speeds go in and poses and flags come out in
one call, and consecutive arenas taking the same substeps are stepped by
one compiled call (:mod:`arena.native`) where it serves, else from Python
(:mod:`arena.chipmunk`), with the same results.
"""

import itertools
import math
from typing import NamedTuple

import numpy as np

from . import chipmunk, native
from .drive import wheels_to_twists

__all__ = ["Arena", "Lockstep"]


class Arena(NamedTuple):
    """One arena's pymunk side: its ``config`` (arena.ArenaConfig), ``space``,
    the robots' pymunk ``bodies`` and ``controls``, ``robots`` (their
    :func:`arena.chipmunk.reach`) and the contact ``log``
    (arena.contacts.ContactLog) the space's callbacks feed."""

    config: object
    space: object
    bodies: list
    controls: list
    robots: chipmunk.Robots
    log: object


class _Run(NamedTuple):
    # consecutive arenas taking the same substeps: robot rows start:stop
    start: int
    stop: int
    arenas: tuple
    substeps: tuple  # (substeps, steer_every, substep_dt_s)
    compiled: object  # their native.Spaces; None where pymunk's handles are out of reach


class Lockstep:
    """Robots of one or more :class:`Arena` stepped frame by frame together.

    A subclass starts with :meth:`_begin` (new arenas) or :meth:`_join`
    (other Locksteps, which then read and drive their rows of this one's
    arrays, and are stepped by it)."""

    # state ---------------------------------------------------------------
    @property
    def frame(self) -> int:
        """The state is that after ``frame`` calls of :meth:`step`."""
        return int(self._clock[0])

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

    def stuck(self):
        """(n,) bool: touching for longer than the arena's ``config.stuck_after_s``."""
        return self._contact_frames > self._stuck_after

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
        twist = self._twist
        if not wheels_to_twists(left, right, self._top, self._base, twist[0], twist[1]):
            raise ValueError(f"wheel speeds must be finite, got {left!r} and {right!r}")

    def step(self):
        """Advance one frame (each arena's ``config.substeps`` physics steps)."""
        if self._owner is not None:
            raise RuntimeError("this world is stepped by the arena.Worlds it joined: "
                               "call that one's step()")
        frame = self.frame + 1
        for arena in self._arenas:
            arena.log.frame = frame  # the contact callbacks of the coming substeps belong to it
        self._previous[...] = self._state  # in place: a joined Lockstep holds views of both
        for run in self._runs:
            self._step_run(run)
        self._clock[0] = frame
        for arena in self._arenas:
            arena.log.end_frame(frame)

    def _step_run(self, run):
        """Step ``run``'s spaces a frame and read their robots into the state."""
        a, b = run.start, run.stop
        speeds, omegas, state = self._twist[0, a:b], self._twist[1, a:b], self._state[a:b]
        # the compiled call needs every space free of pymunk's own work (the first frame)
        if (run.compiled is not None and native.available()
                and not any(chipmunk.pending(arena.space) for arena in run.arenas)):
            native.step_spaces(run.compiled, speeds, omegas, *run.substeps, state)
            return
        first = 0
        for arena in run.arenas:
            rows = slice(first, first + len(arena.bodies))
            chipmunk.run_substeps(arena.space, arena.robots, speeds[rows].tolist(),
                                  omegas[rows].tolist(), *run.substeps)
            chipmunk.read_state(arena.robots, state[rows])
            first = rows.stop

    # construction ----------------------------------------------------------
    def _begin(self, arenas):
        """Start on new ``arenas``: frame 0, the robots as placed, no wheels yet."""
        state = np.empty((sum(len(arena.bodies) for arena in arenas), 6))
        self._setup(arenas, np.zeros((2, len(state))), state)
        first = 0
        for arena in arenas:
            stop = first + len(arena.bodies)
            chipmunk.read_state(arena.robots, state[first:stop])
            first = stop
        self._previous[...] = state
        self._clock = np.zeros(1, dtype=np.int64)

    def _join(self, members):
        """Step ``members`` (Locksteps at one frame, stepped by no other) as
        one: their arenas in order, their rows in order. Each member then
        reads and drives its rows of this one's arrays; :meth:`step` is this
        one's."""
        members = list(members)
        taken = any(m._owner is not None for m in members)
        if taken or len({id(m) for m in members}) < len(members):
            raise ValueError("a world is stepped by one arena.Worlds only")
        frames = {m.frame for m in members}
        if len(frames) > 1:
            raise ValueError(f"worlds stepped together must be at one frame, got {sorted(frames)}")
        self._setup([a for m in members for a in m._arenas],
                    np.concatenate([m._twist for m in members], axis=1),
                    np.concatenate([m._state for m in members]))
        self._previous[...] = np.concatenate([m._previous for m in members])
        self._clock = np.array([frames.pop()], dtype=np.int64)
        first = 0
        for member in members:
            rows = slice(first, first + member.n_robots)
            member._twist = self._twist[:, rows]
            member._state, member._previous = self._state[rows], self._previous[rows]
            member._contact_frames = self._contact_frames[rows]
            member._clock, member._owner = self._clock, self
            first = rows.stop

    def _setup(self, arenas, twist, state):
        """The arrays of ``arenas`` (their robots' twist (2, n) and state (n, 6))."""
        drives = {_drive_of(arena.config) for arena in arenas}
        if len(drives) > 1:
            raise ValueError("worlds stepped together must share fps, max_speed_m_s and "
                             "wheel_base_m")
        _, self._top, self._base = drives.pop()
        self._arenas = list(arenas)
        sizes = [len(arena.bodies) for arena in self._arenas]
        self._starts = np.cumsum([0, *sizes]).astype(np.int64)
        self.n_robots = int(self._starts[-1])
        self._twist, self._state, self._previous = twist, state, np.empty_like(state)
        self._stuck_after = np.concatenate([np.full(len(arena.bodies),
                                                    arena.config.stuck_after_frames)
                                            for arena in self._arenas])
        # each arena's contact clocks are its rows of one array, which stuck() reads at once
        self._contact_frames = np.concatenate([arena.log.contact_frames
                                               for arena in self._arenas])
        for arena, first, stop in zip(self._arenas, self._starts[:-1], self._starts[1:]):
            arena.log.contact_frames = self._contact_frames[first:stop]
        self._runs = _runs(self._arenas, self._starts.tolist())
        self._owner = None


def _runs(arenas, starts):
    """The :class:`_Run` of ``arenas`` (robots ``starts[k]:starts[k + 1]``)."""
    runs, k = [], 0
    for substeps, group in itertools.groupby(arenas, key=lambda a: _substeps_of(a.config)):
        group = tuple(group)
        first, stop = starts[k], starts[k + len(group)]
        compiled = None
        if all(arena.robots.lib is not None for arena in group):
            compiled = native.spaces_of(
                [arena.space for arena in group],
                [h for arena in group for h in arena.robots.bodies],
                [h for arena in group for h in arena.robots.controls],
                [start - first for start in starts[k:k + len(group) + 1]])
        runs.append(_Run(first, stop, group, substeps, compiled))
        k += len(group)
    return runs


def _drive_of(cfg):
    # what one wheel conversion and one frame clock need alike of every arena
    return (cfg.fps, cfg.max_speed_m_s, cfg.wheel_base_m)


def _substeps_of(cfg):
    return (cfg.substeps, cfg.steer_every, cfg.substep_dt_s)


def _poses_of(state):
    poses = state[:, 0:3].copy()
    poses[:, 2] = np.mod(poses[:, 2] + math.pi, 2 * math.pi) - math.pi
    return poses
