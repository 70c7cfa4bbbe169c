"""Replays of the frames before each avoidance onset, with parts of the scene removed.

For an onset of robot i on frame f, the views of frames f - K + 1 .. f are
rendered again from the trial's own poses (frames.parquet) and camera noise,
and a fresh vision system (the trial's own parameters) runs over them, in
four scenes: as recorded, without the other robots, with plain walls (the
wall texture's mean gray, no stripes), and with both removed. Whether Eq. 11
still confirms a collision on frame f says what fired it: the other robots,
the wall texture under the robot's own motion, or neither.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import arena
from runs.experiments.pipeline import Discs, Eye, Sight
from runs.experiments.trial import TrialConfig

__all__ = ["REPLAY_FRAMES", "SCENES", "replay_config", "replay_onsets"]

#: Frames replayed before (and including) each onset: 1.5 s, many times the
#: adaptation's and the spike window's memory.
REPLAY_FRAMES = 45

#: The scenes of a replay, in the order of the columns of the result.
SCENES = ("recorded", "no_robots", "plain_walls", "neither")


def _eyes(config: TrialConfig):
    """The trial's eye, and the same with plain walls (the texture's mean gray)."""
    look = config.shading()
    mean = 0.5 * (config.wall_dark + config.wall_light)
    plain = dataclasses.replace(look, wall_dark=mean, wall_light=mean)
    stage = config.arena_config()
    walls = arena.arena_walls(stage.width_m, stage.height_m)
    camera = config.camera()
    return Eye(camera, walls, look), Eye(camera, walls, plain)


def _views(eyes, poses, discs, robot, key):
    """Robot ``robot``'s view of one frame in the four SCENES, (4, H, W).

    Every observer is rendered so that the robot keeps its own camera noise
    (which depends on its index among the observers); only its view is kept.
    """
    textured, plain = eyes
    n = poses.shape[0]
    own_all = np.arange(n, dtype=np.int64)
    own_alone = np.full(n, -1, np.int64)
    own_alone[robot] = 0
    alone = np.ascontiguousarray(discs[robot:robot + 1])
    return np.stack([eye.shared(poses, scene_discs, own, key)[robot]
                     for eye, scene_discs, own in ((textured, discs, own_all),
                                                   (textured, alone, own_alone),
                                                   (plain, discs, own_all),
                                                   (plain, alone, own_alone))])


def replay_onsets(config: TrialConfig, poses, onsets, frames_back=REPLAY_FRAMES,
                  progress=None) -> np.ndarray:
    """(len(onsets), 4) bool: Eq. 11 confirmed on the onset frame, in each of SCENES.

    ``poses`` (frames, n, 3) as recorded (frames.parquet); ``onsets`` a list of
    (frame, robot). An onset closer than ``frames_back`` to the start holds
    frame 0 still until its own frames begin. ``progress(k)`` is called after
    each replayed frame.
    """
    onsets = list(onsets)
    if not onsets:
        return np.zeros((0, len(SCENES)), bool)
    eyes = _eyes(config)
    robots = Discs([config])
    sight = Sight(eyes[0], config.vision_params(), len(onsets) * len(SCENES))
    fired = np.zeros((len(onsets), len(SCENES)), bool)
    for k in range(frames_back):
        for j, (f, robot) in enumerate(onsets):
            t = max(f - frames_back + 1 + k, 0)
            frame_poses = np.ascontiguousarray(poses[t], dtype=np.float64)
            sight.views[j * 4:(j + 1) * 4] = _views(eyes, frame_poses, robots.at(frame_poses),
                                                    robot, config.noise_key(t))
        out = sight.see()
        if k == frames_back - 1:
            fired[:] = out.collision.reshape(len(onsets), len(SCENES))
        if progress is not None:
            progress(k)
    return fired


def replay_config(summary: dict) -> TrialConfig:
    """The TrialConfig a summary.json was run with."""
    return TrialConfig.from_dict(summary["config"])
