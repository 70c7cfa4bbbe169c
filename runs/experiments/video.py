"""The vision system on a recorded video: ``synvis video FILE --out DIR``."""

from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import os
import pathlib
import sys

import numpy as np

import neural
from runs.errors import UserError
from runs.experiments.bars import BarFactory, bar_or_silent
from runs.outputs import dumps_json
from runs.recording.plots import plot_potentials

__all__ = ["VideoSource", "check_video", "open_video", "read_gray_video", "run_video",
           "write_gray_video", "write_neuron_csv"]

COLUMNS = ("frame", "time_s", *neural.NEURONS, *(f"spikes_{n}" for n in neural.NEURONS),
           "pattern", "collision")


def _cv2():
    """OpenCV with FFmpeg's own log lines silenced (a damaged file gets one warning of ours)."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
    os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")
    import cv2

    return cv2


class VideoSource:
    """A video's gray frames, one at a time (memory flat in the video's length)."""

    def __init__(self, path, size=(99, 72), native=False):
        cv2 = _cv2()
        self.path = pathlib.Path(path)
        if not self.path.is_file():
            raise UserError(f"video file not found: {str(self.path)!r}")
        self._capture = cv2.VideoCapture(str(self.path))
        if not self._capture.isOpened():
            raise UserError(f"cannot read any frame from video {str(self.path)!r}")
        fps = self._capture.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if math.isfinite(fps) and fps > 0 else None
        count = self._capture.get(cv2.CAP_PROP_FRAME_COUNT)
        self.announced = int(count) if math.isfinite(count) and count > 0 else None
        self.size, self.native = size, native
        self.read = 0

    def __iter__(self):
        cv2 = _cv2()
        while True:
            ok, frame = self._capture.read()
            if not ok:
                return
            gray = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame
            if not self.native:
                gray = cv2.resize(gray, self.size, interpolation=cv2.INTER_AREA)
            self.read += 1
            yield np.ascontiguousarray(gray)

    def close(self) -> None:
        self._capture.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open_video(path, size=(99, 72), native=False) -> VideoSource:
    return VideoSource(path, size, native)


def check_video(path) -> None:
    """A one-line error, before any output, for a file that is no video: no frame
    can be read, or only one (OpenCV opens a still image, a PNG or a JPEG, as a
    sequence of one frame, at a made-up 25 fps)."""
    with open_video(path) as source:
        frames = sum(1 for _ in itertools.islice(source, 2))
    if frames == 0:
        raise UserError(f"cannot read any frame from video {str(path)!r}")
    if frames == 1:
        raise UserError(f"{str(path)!r} is not a video: 1 frame")


def read_gray_video(path, size=(99, 72), native=False) -> np.ndarray:
    """All frames of a video as (frames, H, W) uint8 gray; size is (width, height)."""
    with open_video(path, size, native) as source:
        frames = list(source)
    if not frames:
        raise UserError(f"cannot read any frame from video {str(path)!r}")
    return np.ascontiguousarray(np.stack(frames))


def write_gray_video(path, frames, fps=30.0) -> None:
    """Write (frames, H, W) uint8 (an array or any iterable of frames) as a lossless
    FFV1 .avi (or mp4v .mp4), padded to an even width."""
    cv2 = _cv2()
    path = pathlib.Path(path)
    frames = iter(frames)
    first = next(frames)
    fourcc = "mp4v" if path.suffix.lower() == ".mp4" else "FFV1"
    h, w = first.shape
    pad_w = w + (w % 2)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (pad_w, h), False)
    if not writer.isOpened():
        raise UserError(f"cannot write video {str(path)!r}")
    try:
        for frame in itertools.chain([first], frames):
            if pad_w != w:
                frame = np.pad(frame, ((0, 0), (0, pad_w - w)), mode="edge")
            writer.write(np.ascontiguousarray(frame))
    finally:
        writer.release()


def write_neuron_csv(path, potentials, spikes, patterns, collisions, fps=30.0) -> None:
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(COLUMNS)
        for t in range(len(potentials)):
            out.writerow([t, f"{t / fps:.6f}", *(f"{v:.6f}" for v in potentials[t]), *spikes[t],
                          neural.Pattern(patterns[t]).name, int(collisions[t])])


def _frame_rate(source: VideoSource, fps: float | None) -> tuple[float, str]:
    """The rate the time constants use: --fps, else the file's own, else 30."""
    if fps is not None:
        return float(fps), "--fps"
    if source.fps is not None:
        return source.fps, "file"
    return 30.0, "default (the file gives none)"


def run_video(path, out_dir, params: neural.VisionParams | None = None, native=False,
              fps: float | None = None, progress: BarFactory | None = None) -> dict:
    """Run one vision system over a video, frame by frame; write neurons.csv,
    neurons.json (the frame rate and its source, the frame counts) and neurons.png.
    ``progress`` (runs.experiments.bars) counts the frames read."""
    check_video(path)
    params = params or neural.VisionParams()
    out_dir = pathlib.Path(out_dir)
    with open_video(path, native=native) as source:
        rate, rate_source = _frame_rate(source, fps)
        params = dataclasses.replace(params, fps=rate)
        vision, outs = None, []
        shown_bar = bar_or_silent(progress)(source.announced, "frame",
                                            desc=pathlib.Path(path).name)
        with shown_bar as shown:
            for frame in source:
                if vision is None:
                    vision = neural.VisionSystem(params, n_robots=1, height=frame.shape[0],
                                                 width=frame.shape[1])
                o = vision.step(frame[None])
                outs.append((o.potentials[0].copy(), o.spikes[0].copy(), int(o.pattern[0]),
                             bool(o.collision[0])))
                shown.update(1)
        announced = source.announced
    if not outs:
        raise UserError(f"cannot read any frame from video {str(path)!r}")
    if announced is not None and announced != len(outs):
        print(f"synvis: warning: {path}: read {len(outs)} of the {announced} frames the file "
              f"announces (damaged or cut short?)", file=sys.stderr)
    potentials = np.array([o[0] for o in outs])
    spikes = np.array([o[1] for o in outs])
    patterns = np.array([o[2] for o in outs])
    collisions = np.array([o[3] for o in outs])
    h, w = vision.height, vision.width
    out_dir.mkdir(parents=True, exist_ok=True)
    write_neuron_csv(out_dir / "neurons.csv", potentials, spikes, patterns, collisions, rate)
    info = {"source": str(path), "frames": len(outs), "announced_frames": announced,
            "fps": rate, "fps_source": rate_source, "size": [w, h], "model": params.model}
    (out_dir / "neurons.json").write_text(dumps_json(info, indent=1))
    plot_potentials(out_dir / "neurons.png", potentials, spikes, params,
                    title=f"{pathlib.Path(path).name} ({w} x {h}, {rate:g} fps, {params.model})",
                    fps=rate)
    return {
        **info,
        "spikes": dict(zip(neural.NEURONS, spikes.sum(axis=0).tolist())),
        "collisions": int(collisions.sum()),
        "csv": str(out_dir / "neurons.csv"),
        "json": str(out_dir / "neurons.json"),
        "png": str(out_dir / "neurons.png"),
    }
