"""Poses to views to the vision output: the one render-then-see of every experiment.

Closed-loop trials, open-loop and angular courses, the calibration's bank
and the benchmark all turn poses into views with an :class:`Eye` and views
into spikes with a :class:`Sight`, so that a change to either reaches all of
them at once.
"""

from __future__ import annotations

import numpy as np

import neural
import render

__all__ = ["Eye", "Sight"]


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

    def look_shared(self, poses, discs, own, noise_key: int) -> np.ndarray:
        """Render every view from one scene; they become the views :meth:`see` reads."""
        self.views = self.eye.shared(poses, discs, own, noise_key)
        return self.views

    def look_alone(self, index: int, pose, discs, own, noise_key: int) -> None:
        """Render view ``index`` from a scene of its own."""
        self.views[index] = self.eye.alone(pose, discs, own, noise_key)

    def see(self, record: int | None = None) -> neural.VisionOutput:
        """One step of the vision system on the present views."""
        return self.vision.step(self.views, record=record)
