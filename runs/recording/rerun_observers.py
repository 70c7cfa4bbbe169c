"""Observers of Rerun recordings: a closed-loop trial's and the open-loop courses'."""

from __future__ import annotations

import numpy as np

from runs.recording.observers import check_every, check_robot
from runs.recording.rerun_log import TrialLogger, check_window

__all__ = ["CourseRecorder", "course_recorder", "observer_for", "trial_observer"]


class _TrialObserver:
    """``run_trial``'s observer feeding a :class:`TrialLogger`; ``close()`` closes it."""

    def __init__(self, logger: TrialLogger):
        self.logger = logger
        self._thresholds = None

    def layers_for(self, frame: int) -> int | None:
        # the vision system copies the maps only on the frames that log images
        return self.logger.robot if self.logger.wants_images(frame) else None

    def __call__(self, trial) -> None:
        log, f = self.logger, trial.frame - 1
        if self._thresholds is None:
            log.log_static(trial.walls, trial.config.to_dict())
            self._thresholds = np.array(trial.vision.params.spike_thresholds)
        out = trial.out
        layers = out.layers if log.wants_images(f) else None
        # the views were rendered from the poses before this frame's physics step
        log.log_frame(f, f / trial.config.fps, trial.world.previous_poses(), trial.discs,
                      trial.views, out.potentials, out.spikes, out.pattern,
                      states=trial.ctrl.state, thresholds=self._thresholds,
                      events=trial.events, layers=layers, own=trial.own)

    def close(self) -> None:
        self.logger.close()


def observer_for(logger: TrialLogger) -> _TrialObserver:
    """An observer for ``run_trial(..., observer=...)`` logging every frame to ``logger``."""
    return _TrialObserver(logger)


def trial_observer(path, config, robot: int = 0, every: int = 1,
                   window: tuple[float, float] | None = None) -> _TrialObserver:
    """The ``--rerun`` observer of a trial of ``config`` (checks robot, K and window first).

    ``window`` (start, end), simulated seconds, records only that slice of
    the trial (``--rerun-window START:END``); the static entities always.

    The observer tells the trial (``layers_for``) on which frames the chosen
    robot's layer maps are wanted: those that log images.
    """
    check_robot(robot, config)
    check_every(every)
    window = check_window("--rerun-window", window)
    logger = TrialLogger(path, robot=robot, every=every, fps=config.fps,
                         camera=config.camera(), window=window)
    return observer_for(logger)


class CourseRecorder:
    """Repeat 0 of open-loop courses, one after another on the ``frame`` timeline.

    The hook of ``runs.experiments.openloop`` (``hook=``): the observer is robot 0 and the
    stimulus robot an extra disc; each course's start is an ``events`` line.
    """

    def __init__(self, logger: TrialLogger, walls, config: dict, thresholds):
        self.logger = logger
        self.offset = 0
        self._thresholds = np.asarray(thresholds, np.float64)
        self._pending = True
        logger.log_static(walls, config)

    def wants_layers(self, f: int) -> bool:
        return self.logger.wants_images(self.offset + f)

    def frame(self, f, pose, discs, views, out) -> None:
        frame = self.offset + f
        if self._pending:
            self._pending = False
            self._start = frame
        self.logger.log_frame(frame, frame / self.logger.fps, pose, discs, views[:1],
                              out.potentials[:1], out.spikes[:1], out.pattern[:1],
                              thresholds=self._thresholds,
                              layers=out.layers, own=np.zeros(1, np.int64))

    def end(self, label: str, frames: int) -> None:
        self.logger.log_text(self.offset, f"course: {label} ({frames} frames)")
        self.offset += frames
        self._pending = True

    def close(self) -> None:
        self.logger.close()


def course_recorder(path, walls, config: dict, params, every: int = 1) -> CourseRecorder:
    """The ``--rerun`` hook of ``synvis openloop`` / ``angular``."""
    check_every(every)
    logger = TrialLogger(path, robot=0, every=every, fps=params.fps)
    return CourseRecorder(logger, walls, config, params.spike_thresholds)
