"""The vision system on a recorded video: ``synvis video FILE --out DIR``."""

from __future__ import annotations

import csv
import pathlib

import numpy as np

import neural
from runs.errors import UserError
from runs.plots import plot_potentials

__all__ = ["read_gray_video", "run_video", "write_gray_video", "write_neuron_csv"]

COLUMNS = ("frame", "LGMD1", "LGMD2", "DSN-R", "DSN-L",
           "spikes_LGMD1", "spikes_LGMD2", "spikes_DSN-R", "spikes_DSN-L",
           "pattern", "collision")


def read_gray_video(path, size=(99, 72), native=False) -> np.ndarray:
    """All frames of a video as (frames, H, W) uint8 gray; size is (width, height)."""
    import cv2

    path = pathlib.Path(path)
    if not path.is_file():
        raise UserError(f"video file not found: {str(path)!r}")
    capture = cv2.VideoCapture(str(path))
    frames = []
    try:
        while True:
            ok, frame = capture.read()
            if not ok:
                break
            gray = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame
            if not native:
                gray = cv2.resize(gray, size, interpolation=cv2.INTER_AREA)
            frames.append(gray)
    finally:
        capture.release()
    if not frames:
        raise UserError(f"cannot read any frame from video {str(path)!r}")
    return np.ascontiguousarray(np.stack(frames))


def write_gray_video(path, frames: np.ndarray, fps=30.0) -> None:
    """Write (frames, H, W) uint8 as a lossless FFV1 .avi (or mp4v .mp4), padded to even width."""
    import cv2

    path = pathlib.Path(path)
    fourcc = "mp4v" if path.suffix.lower() == ".mp4" else "FFV1"
    h, w = frames.shape[1:]
    pad_w = w + (w % 2)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (pad_w, h), False)
    if not writer.isOpened():
        raise UserError(f"cannot write video {str(path)!r}")
    try:
        for frame in frames:
            if pad_w != w:
                frame = np.pad(frame, ((0, 0), (0, pad_w - w)), mode="edge")
            writer.write(np.ascontiguousarray(frame))
    finally:
        writer.release()


def write_neuron_csv(path, potentials, spikes, patterns, collisions) -> None:
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(COLUMNS)
        for t in range(len(potentials)):
            out.writerow([t, *(f"{v:.6f}" for v in potentials[t]), *spikes[t],
                          neural.Pattern(patterns[t]).name, int(collisions[t])])


def run_video(path, out_dir, params: neural.VisionParams | None = None, native=False) -> dict:
    """Run one vision system over a video; write neurons.csv and neurons.png."""
    params = params or neural.VisionParams()
    frames = read_gray_video(path, native=native)
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    h, w = frames.shape[1:]
    vision = neural.VisionSystem(params, n_robots=1, height=h, width=w)
    outs = [vision.step(frame[None]) for frame in frames]
    potentials = np.array([o.potentials[0] for o in outs])
    spikes = np.array([o.spikes[0] for o in outs])
    patterns = np.array([o.pattern[0] for o in outs])
    collisions = np.array([o.collision[0] for o in outs])
    write_neuron_csv(out_dir / "neurons.csv", potentials, spikes, patterns, collisions)
    plot_potentials(out_dir / "neurons.png", potentials, spikes, params,
                    title=f"{pathlib.Path(path).name} ({w} x {h}, {params.model})")
    return {
        "frames": len(frames),
        "size": [w, h],
        "spikes": dict(zip(neural.NEURONS, spikes.sum(axis=0).tolist())),
        "collisions": int(collisions.sum()),
        "csv": str(out_dir / "neurons.csv"),
        "png": str(out_dir / "neurons.png"),
    }
