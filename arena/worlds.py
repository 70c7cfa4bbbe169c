"""Several independent arenas stepped together, for trials run in lockstep.

Each :class:`arena.World` keeps its own pymunk space, seed and robots and
steps exactly as it would alone; the frame loop around the physics
(:mod:`arena.lockstep`) serves them all at once: one state array for every
robot of every world (so poses and flags are read in one call, not once a
world), one wheel conversion, one compiled call for the spaces.
"""

from .lockstep import Lockstep
from .world import World

__all__ = ["Worlds"]


class Worlds(Lockstep):
    """``worlds`` (a sequence of :class:`arena.World`) as one: robots of world k
    are rows ``starts[k]:starts[k + 1]`` of every array here (:meth:`poses`,
    :meth:`stuck`, :meth:`set_wheels` take and give all of them).

    The worlds must share frame rate, top speed and wheel base (one wheel
    conversion serves them all) and be at one frame; their other settings
    may differ. From here on this steps them (see :class:`arena.World`).
    """

    def __init__(self, worlds):
        self.worlds = list(worlds)
        if not self.worlds or not all(isinstance(w, World) for w in self.worlds):
            raise ValueError("worlds must be a non-empty sequence of arena.World")
        self._join(self.worlds)

    @property
    def starts(self):
        """(len(worlds) + 1,) int64: world k's robots are rows ``starts[k]:starts[k + 1]``."""
        return self._starts
