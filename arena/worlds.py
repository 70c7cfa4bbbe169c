"""Several independent arenas stepped together, for trials run in lockstep.

Each :class:`arena.World` keeps its own pymunk space, seed and robots and
steps exactly as it would alone; what is shared is the bookkeeping around
the physics: one state array for every robot of every world (so poses and
flags are read in one call, not once a world) and one wheel conversion
for all of them.
"""

import numpy as np

from . import native
from .chipmunk import pending
from .drive import wheels_to_twists
from .world import World, _poses_of

__all__ = ["Worlds"]


class Worlds:
    """``worlds`` (a sequence of :class:`arena.World`) as one: robots of world k
    are rows ``starts[k]:starts[k + 1]`` of every array here.

    The worlds must share frame rate, top speed and wheel base (one wheel
    conversion serves them all); their other settings may differ.
    """

    def __init__(self, worlds):
        self.worlds = list(worlds)
        if not self.worlds or not all(isinstance(w, World) for w in self.worlds):
            raise ValueError("worlds must be a non-empty sequence of arena.World")
        first = self.worlds[0].config
        for world in self.worlds:
            cfg = world.config
            if _drive_of(cfg) != _drive_of(first):
                raise ValueError("worlds stepped together must share fps, max_speed_m_s and "
                                 "wheel_base_m")
        sizes = [w.n_robots for w in self.worlds]
        self.starts = np.cumsum([0, *sizes]).astype(np.int64)
        self.n_robots = int(self.starts[-1])
        self._stuck_after = np.concatenate([np.full(w.n_robots, w.config.stuck_after_frames)
                                            for w in self.worlds])
        # each world's contact clocks are its rows of one array, which stuck() reads at once
        self._contact_frames = np.concatenate([w._log.contact_frames for w in self.worlds])
        self._top, self._base = first.max_speed_m_s, first.wheel_base_m
        self._twist = np.zeros((2, self.n_robots))
        starts = self.starts.tolist()
        for k, world in enumerate(self.worlds):
            # each world drives from its rows of the one twist set_wheels computes
            world._twist = self._twist[:, starts[k]:starts[k + 1]]
            world._log.contact_frames = self._contact_frames[starts[k]:starts[k + 1]]
        self._native = native.Spaces([w._space for w in self.worlds],
                                     [h for w in self.worlds for h in w._body_c],
                                     [h for w in self.worlds for h in w._control_c], self.starts)
        # one call steps every space where they all take the same substeps
        substeps = {(w.config.substeps, w.config.steer_every, w.config.substep_dt_s)
                    for w in self.worlds}
        self._substeps = substeps.pop() if len(substeps) == 1 else None
        self._state = np.concatenate([w._state for w in self.worlds])
        self._previous = self._state.copy()

    def poses(self):
        """(N, 3) :meth:`arena.World.poses` of every world, stacked."""
        return _poses_of(self._state)

    def stuck(self):
        """(N,) :meth:`arena.World.stuck` of every world, stacked."""
        return self._contact_frames > self._stuck_after

    def set_wheels(self, left_m_s, right_m_s):
        """:meth:`arena.World.set_wheels` of every world from (N,) arrays."""
        n = self.n_robots
        left = np.ascontiguousarray(left_m_s, dtype=np.float64)
        right = np.ascontiguousarray(right_m_s, dtype=np.float64)
        if left.shape != (n,) or right.shape != (n,):
            raise ValueError(
                f"wheel speeds must have shape ({n},), got {left.shape} and {right.shape}")
        twist = self._twist
        if not wheels_to_twists(left, right, self._top, self._base, twist[0], twist[1]):
            raise ValueError("wheel speeds must be finite")

    def step(self):
        """:meth:`arena.World.step` of every world: in one compiled call where
        arena.native serves and no space has work of pymunk's own pending."""
        worlds = self.worlds
        self._previous = self._state
        if (self._substeps is None or not native.available()
                or any(pending(w._space) for w in worlds)):
            for world in worlds:
                world.step()
            self._state = np.concatenate([w._state for w in worlds])
            return
        for world in worlds:
            world._begin_frame()
        state = np.empty_like(self._previous)
        twist = self._twist
        native.step_spaces(self._native, twist[0], twist[1], *self._substeps, state)
        self._state = state
        starts = self.starts.tolist()
        for k, world in enumerate(worlds):
            world._end_frame(state[starts[k]:starts[k + 1]])


def _drive_of(cfg):
    return (cfg.fps, cfg.max_speed_m_s, cfg.wheel_base_m)
