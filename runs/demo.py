"""``synvis demo``: the main job on an embedded default."""

from __future__ import annotations

import pathlib

import numpy as np

from runs.synthetic import make_clip
from runs.video import run_video, write_gray_video

__all__ = ["run_demo"]


def run_demo(out="out/demo") -> dict:
    """Generate a clip of the four motion patterns, then run the neurons on it."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    clip = np.concatenate([make_clip(name, 20.0, noise=1.5, seed=k)
                           for k, name in enumerate(("looming", "recession", "right", "left"))])
    video = out / "stimulus.avi"
    write_gray_video(video, clip)
    info = run_video(video, out)
    print(f"demo: {info['frames']} frames of looming, recession, rightward and leftward motion")
    print(f"spikes per neuron: {info['spikes']}; confirmed collisions: {info['collisions']}")
    print(f"wrote {video}, {info['csv']} and {info['png']}")
    return info
