"""``--video FILE.mp4``: a trial as a video, the arena from above beside one robot's view.

One video frame per simulation frame (OpenCV, mp4v, at the trial's fps):
on the left ``render.topdown`` of the poses the views were rendered from,
robots filled with the colour of their behaviour state and labelled by
index, the chosen robot ringed; on the right the
chosen robot's 99 x 72 camera image scaled up, and under it a caption
(frame, time, state, pattern, the four potentials against their
thresholds). The canvas is padded to an even width and height (mp4v needs
both even).
"""

from __future__ import annotations

import math
import pathlib

import cv2
import numpy as np

import arena
import neural
import render
from runs.recording.observers import check_robot

__all__ = ["STATE_COLORS_RGB", "TrialVideo", "caption_of", "observer_for", "state_colors_bgr",
           "trial_observer"]

#: Behaviour state -> RGB, by ``arena.STATE_NAMES``: wandering green,
#: tracking blue, avoiding red (the Rerun recording uses the same colours).
STATE_COLORS_RGB = ((60, 170, 75), (0, 120, 215), (225, 40, 60))
_NO_STATE_RGB = (200, 120, 0)
_BACKGROUND = 255  # white
_TEXT = (20, 20, 20)
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_LINE_PX = 18
_GAP_PX = 10


def _even(value: int) -> int:
    return value + (value % 2)


def state_colors_bgr(states, n) -> np.ndarray:
    """(n, 3) BGR fill colours for topdown; one colour for all if ``states`` is None."""
    if states is None:
        return np.tile(np.array(_NO_STATE_RGB[::-1], np.float64), (n, 1))
    table = np.array([c[::-1] for c in STATE_COLORS_RGB], np.float64)
    return table[np.clip(np.asarray(states, np.int64), 0, len(table) - 1)]


def _label_robots(image, walls, discs, poses, chosen, scale_px_per_m):
    """Each observer's index beside it and a ring round the chosen one, in place."""
    ring = int(round(0.026 * scale_px_per_m))
    pixels = render.topdown_pixels(walls, discs, poses, np.asarray(poses)[:, :2], scale_px_per_m)
    for i, (col, row) in enumerate(pixels.tolist()):
        if i == chosen:
            cv2.circle(image, (col, row), ring, _TEXT, 2, cv2.LINE_AA)
        cv2.putText(image, str(i), (col + ring, row - ring), _FONT, 0.5, _TEXT, 1, cv2.LINE_AA)


class TrialVideo:
    """An mp4 writer of composed frames; the canvas size is fixed by the first frame.

    >>> video = TrialVideo("out/trial.mp4", fps=30.0, robot=0)
    >>> video.write(walls, discs, poses, views, states=ctrl.state, own=own)
    >>> video.close()
    """

    def __init__(self, path, fps: float = 30.0, robot: int = 0, *, camera=None,
                 view_scale: int = 4, scale_px_per_m: float = 1000.0, caption_lines: int = 7):
        self.path = pathlib.Path(path)
        if self.path.suffix.lower() != ".mp4":
            raise ValueError(f"video must be a .mp4 file, got {str(path)!r}")
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a number > 0, got {fps!r}")
        if isinstance(robot, bool) or not isinstance(robot, (int, np.integer)) or robot < 0:
            raise ValueError(f"robot must be an int >= 0, got {robot!r}")
        if isinstance(view_scale, bool) or not isinstance(view_scale, int) \
                or not 1 <= view_scale <= 16:
            raise ValueError(f"view_scale must be an int in [1, 16], got {view_scale!r}")
        self.fps = float(fps)
        self.robot = int(robot)
        self.camera = render.Camera() if camera is None else camera
        self.view_scale = view_scale
        self.scale_px_per_m = scale_px_per_m
        self.caption_lines = caption_lines
        self.frames = 0
        self._writer = None
        self._size = None  # (width, height)

    def compose(self, walls, discs, poses, views, states=None, own=None, caption=()) -> np.ndarray:
        """One BGR frame: topdown on the left, the robot's view and caption on the right."""
        poses = np.asarray(poses, np.float64)
        n = poses.shape[0]
        if not 0 <= self.robot < n:
            raise ValueError(f"robot must be in [0, {n}), got {self.robot}")
        top = render.topdown(walls, discs, poses, colors=state_colors_bgr(states, n),
                             cam=self.camera, own=own, scale_px_per_m=self.scale_px_per_m)
        _label_robots(top, walls, discs, poses, self.robot, self.scale_px_per_m)
        view = np.asarray(views)[self.robot]
        big = cv2.resize(view, None, fx=self.view_scale, fy=self.view_scale,
                         interpolation=cv2.INTER_NEAREST)
        big = cv2.cvtColor(big, cv2.COLOR_GRAY2BGR)
        if self._size is None:
            width = top.shape[1] + 2 * _GAP_PX + big.shape[1]
            height = max(top.shape[0], big.shape[0] + _GAP_PX + _LINE_PX * (self.caption_lines + 1))
            self._size = (_even(width), _even(height))
        width, height = self._size
        canvas = np.empty((height, width, 3), np.uint8)
        canvas.fill(_BACKGROUND)  # a scalar fill: filling with a BGR tuple costs ~100x more
        h, w = min(top.shape[0], height), min(top.shape[1], width)
        canvas[:h, :w] = top[:h, :w]
        x0 = top.shape[1] + _GAP_PX
        canvas[:big.shape[0], x0:x0 + big.shape[1]] = big[:, : max(0, width - x0)]
        y = big.shape[0] + _GAP_PX
        for line in list(caption)[: self.caption_lines]:
            y += _LINE_PX
            cv2.putText(canvas, str(line), (x0, y), _FONT, 0.5, _TEXT, 1, cv2.LINE_AA)
        return canvas

    def write(self, walls, discs, poses, views, states=None, own=None, caption=()) -> None:
        """Compose and append one frame."""
        frame = self.compose(walls, discs, poses, views, states, own, caption)
        if self._writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fourcc = cv2.VideoWriter_fourcc(*"mp4v")
            self._writer = cv2.VideoWriter(str(self.path), fourcc, self.fps, self._size)
            if not self._writer.isOpened():
                self._writer = None
                raise ValueError(f"cannot write video {str(self.path)!r}")
        self._writer.write(frame)
        self.frames += 1

    def close(self) -> int:
        """Finish the file; returns the number of frames written."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        return self.frames

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def caption_of(trial, robot) -> list[str]:
    """The caption lines of one frame of a ``runs.experiments.trial.Trial``."""
    f = trial.frame - 1
    out = trial.out
    state = int(trial.ctrl.state[robot])
    pattern = int(out.pattern[robot])
    lines = [f"frame {f}  t = {f / trial.config.fps:.2f} s",
             f"robot {robot}: {arena.STATE_NAMES[state]}",
             f"pattern: {arena.PATTERN_NAMES[pattern]}"]
    thresholds = trial.vision.params.spike_thresholds
    for k, name in enumerate(neural.NEURONS):
        spike = " spike" if out.spikes[robot, k] else ""
        lines.append(f"{name:6s} {out.potentials[robot, k]:.3f} / {thresholds[k]:.2f}{spike}")
    return lines


class _VideoObserver:
    """``run_trial``'s observer writing a :class:`TrialVideo`; ``close()`` finishes it."""

    def __init__(self, video: TrialVideo):
        self.video = video

    def layers_for(self, frame: int) -> None:
        return None  # the video shows no layer maps

    def __call__(self, trial) -> None:
        # the views were rendered from the poses before this frame's physics step
        poses = trial.world.previous_poses()
        self.video.write(trial.walls, trial.discs, poses, trial.views, states=trial.ctrl.state,
                         own=trial.own, caption=caption_of(trial, self.video.robot))

    def close(self) -> int:
        return self.video.close()


def observer_for(video: TrialVideo) -> _VideoObserver:
    """An observer for ``run_trial(..., observer=...)`` writing every frame to ``video``."""
    return _VideoObserver(video)


def trial_observer(path, config, robot: int = 0) -> _VideoObserver:
    """The ``--video`` observer of a trial of ``config`` (checks the robot index first)."""
    check_robot(robot, config)
    camera = config.camera()
    return observer_for(TrialVideo(path, fps=config.fps, robot=robot, camera=camera))
