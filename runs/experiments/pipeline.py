"""Poses to views to the vision output: the parts every experiment renders and sees with.

Closed-loop trials (the frame loop of runs.experiments.batch) and their
replays make their robots' discs with :class:`Discs`; they, open-loop and
angular courses, the calibration's bank and the benchmark turn poses into
views with an :class:`Eye` and views into spikes with a :class:`Sight`, so
that a change to any reaches all of them at once.
"""

from __future__ import annotations

import numpy as np

import neural
import render

__all__ = ["Discs", "Eye", "Sight"]


class Discs:
    """The robots of one or more trials (``configs``, runs.experiments.TrialConfig) as
    the renderer's discs, trial after trial: x, y, radius and gray."""

    def __init__(self, configs):
        configs = list(configs)
        self._template = np.zeros((sum(c.robots for c in configs), 4))
        row = 0
        for c in configs:
            self._template[row:row + c.robots, 2] = c.arena_config().robot_radius_m
            self._template[row:row + c.robots, 3] = c.robot_gray
            row += c.robots

    def at(self, poses) -> np.ndarray:
        """(N, 4): the discs where ``poses`` (N, 3) put the robots; a new array each call,
        so that one kept by an observer stays that frame's."""
        discs = self._template.copy()
        discs[:, :2] = poses[:, :2]
        return discs


class Eye:
    """The camera, the walls and their shading: poses and discs in, uint8 views out."""

    def __init__(self, camera: render.Camera, walls, shading: render.Shading):
        self.camera = camera
        self.walls = np.ascontiguousarray(walls, dtype=np.float64)
        self.shading = shading

    def shared(self, poses, discs, own, noise_key: int) -> np.ndarray:
        """(n, H, W): every observer of one scene, in one call."""
        return render.render_views(self.camera, poses, discs, self.walls, own,
                                   noise_key=noise_key, shading=self.shading)

    def prepared(self, own, starts, texture_seeds) -> render.Scenes:
        """render.Scenes of K scenes, scene k's robots rows ``starts[k]:starts[k + 1]``
        of the poses and discs :meth:`render.Scenes.render` takes each frame, drawn
        with its own noise key and texture seed; ``own`` as render.render_scenes takes it."""
        return render.Scenes(self.camera, self.walls, own, starts, starts, shading=self.shading,
                             texture_seeds=texture_seeds)

    def alone(self, pose, discs, own, noise_key: int) -> np.ndarray:
        """(H, W): one observer in a scene of its own (an open-loop repeat sees
        only its own stimulus)."""
        return render.render_views(self.camera, pose[None], discs, self.walls, own,
                                   noise_key=noise_key, shading=self.shading)[0]


class Sight:
    """An :class:`Eye` and a vision system for ``n_views`` views, stepped together."""

    def __init__(self, eye: Eye, params: neural.VisionParams, n_views: int):
        self.eye = eye
        self.vision = neural.VisionSystem(params, n_views, eye.camera.height, eye.camera.width)
        self.views = np.zeros((n_views, eye.camera.height, eye.camera.width), np.uint8)

    def look_alone(self, index: int, pose, discs, own, noise_key: int) -> None:
        """Render view ``index`` from a scene of its own."""
        self.views[index] = self.eye.alone(pose, discs, own, noise_key)

    def see(self, record: int | None = None) -> neural.VisionOutput:
        """One step of the vision system on the present views."""
        return self.vision.step(self.views, record=record)
