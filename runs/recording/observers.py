"""What a trial observer is: the protocol that Rerun logs and videos share.

``run_trial(config, observer=...)`` asks the observer, before each frame,
whose layer maps that frame should carry (``layers_for``), then hands it the
trial after the frame (``__call__``) to read what the frame produced: the
views, the vision output, the poses, the events. An observer never writes
into the trial. ``close()`` finishes its file.
"""

from __future__ import annotations

from typing import Protocol

__all__ = ["Observers", "TrialObserver", "check_every", "check_robot"]


class TrialObserver(Protocol):
    def layers_for(self, frame: int) -> int | None: ...

    def __call__(self, trial) -> None: ...

    def close(self): ...


class Observers:
    """Several observers as one: the first that wants layer maps chooses the robot."""

    def __init__(self, parts):
        self.parts = list(parts)

    def layers_for(self, frame: int) -> int | None:
        for part in self.parts:
            robot = part.layers_for(frame)
            if robot is not None:
                return robot
        return None

    def __call__(self, trial) -> None:
        for part in self.parts:
            part(trial)

    def close(self) -> None:
        for part in self.parts:
            part.close()


def check_robot(robot, config) -> int:
    """The robot an observer shows (``--rerun-robot``), checked against the trial."""
    if isinstance(robot, bool) or not isinstance(robot, int) or not 0 <= robot < config.robots:
        raise ValueError(f"the chosen robot (--rerun-robot) must be in [0, {config.robots}), "
                         f"got {robot!r}")
    return robot


def check_every(every) -> int:
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"--rerun-every must be an int >= 1, got {every!r}")
    return every
