"""``--rerun FILE.rrd``: a trial recorded for the Rerun viewer (rerun-sdk 0.41).

One ``rr.RecordingStream`` per trial, saved to a file, on the timelines
``frame`` (sequence) and ``sim_time`` (duration). Entity paths:

==================================  ===========================================
``config``                          TextDocument (static): the trial config and a legend
``arena/walls``                     LineStrips2D (static)
``arena/robots``                    Points2D: observers as discs coloured by behaviour
                                    state, labelled by robot index
``arena/discs``                     Points2D: bodies no observer owns (open-loop stimuli)
``arena/headings``                  Arrows2D
``arena/wedges``                    LineStrips2D: each camera's field of view
``robot/<i>/camera``                EncodedImage, PNG of the 8-bit gray view, lossless
                                    (every K-th frame)
``robot/<i>/neurons/<N>``           Scalars: membrane potential of neuron N
``robot/<i>/neurons/<N>/threshold`` Scalars: its spiking threshold
``robot/<i>/spikes/<N>``            Scalars: spike count, on frames with spikes only
``robot/<i>/pattern``               Scalars: ``neural.Pattern`` code
``robot/<i>/state``                 Scalars: behaviour state (``arena.STATE_NAMES``)
``robot/<r>/layers/<L>``            EncodedImage, PNG of the chosen robot's map quantised
                                    to 8 bits (every K-th frame): on, off, s_lgmd1,
                                    s_lgmd2, dsn
``robot/<r>/layers/<L>/scale``      Scalars: its value per gray level, on the same frames
``robot/<r>/layers/<L>/offset``     Scalars: its value at gray 0, so value = offset + scale * g
``events``                          TextLog: avoidances with their cause, contacts, reflexes
==================================  ===========================================

Layer maps are quantised per frame (``runs.recording.rerun_images``): a map without
negative values from 0 (black) to its maximum (255); ``dsn``, or any map with
negative values, symmetrically, 0 at 128 and max|value| 127 levels from it.

``window=(start, end)`` (``--rerun-window``, simulated seconds) records only
the frames with ``start <= frame / fps < end`` (images still on frames 0, K,
2K, ...); the static entities are always recorded.

The viewer's 2D y axis points down, so the arena is logged with y negated
(metres): north stays up, as in ``render.topdown``.

Rows are buffered and sent with ``send_columns`` every ``chunk_frames``
frames: one Python ``log`` call per entity and frame would cost several
times the trial itself.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import rerun as rr

import neural
import render
from runs.recording import rerun_images
from runs.recording.rerun_columns import ColumnSender, flip
from runs.recording.rerun_layout import blueprint, config_markdown, describe_event

# blueprint and describe_event live in rerun_layout; named here for the loggers' users
__all__ = ["TrialLogger", "blueprint", "check_window", "describe_event"]

NEURON_COLORS_RGB = ((230, 80, 20), (200, 30, 160), (20, 140, 200), (40, 170, 90))
_THRESHOLD_RGB = (130, 130, 130)
_DISC_RGB = (150, 150, 150)
_BODY_RADIUS_M = 0.02  # an observer without a disc of its own


def _check_index(name, value, low=0):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
    return int(value)


def check_window(name, window):
    """``window`` as (start, end) floats, or None; ``name`` is what the message calls it."""
    if window is None:
        return None
    try:  # a bool or a string is left out, so that it fails the unpacking
        start, end = (float(v) for v in window if not isinstance(v, (bool, str)))
    except (TypeError, ValueError):
        start = end = math.nan
    if not (math.isfinite(start) and not math.isnan(end) and 0 <= start < end):  # END may be inf
        raise ValueError(f"{name} must be START:END in simulated seconds with "
                         f"0 <= START < END, got {window!r}")
    return start, end


class TrialLogger(ColumnSender):
    """Writes one trial to ``path`` (.rrd); ``close()`` finishes the file.

    Call :meth:`log_static` once, then :meth:`log_frame` for every frame in
    order. Scalars are logged every frame, images every ``every``-th
    frame (frames ``0, K, 2K, ...``); with a ``window`` (start, end) of
    simulated seconds, only the frames with ``start <= frame / fps < end``.
    """

    def __init__(self, path, robot: int = 0, every: int = 1, *, fps: float = 30.0,
                 camera: render.Camera | None = None, names=neural.NEURONS,
                 application_id: str = "synvis", recording_id: str | None = None,
                 chunk_frames: int = 256, window: tuple[float, float] | None = None):
        self.path = pathlib.Path(path)
        if self.path.suffix.lower() != ".rrd":
            raise ValueError(f"rerun recording must be a .rrd file, got {str(path)!r}")
        self.robot = _check_index("robot", robot)
        self.every = _check_index("every", every, 1)
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a number > 0, got {fps!r}")
        self.fps = float(fps)
        self.window = check_window("window", window)
        self.camera = render.Camera() if camera is None else camera
        self.names = tuple(names)
        self.chunk_frames = _check_index("chunk_frames", chunk_frames, 1)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(application_id, recording_id=recording_id)
        self.rec.set_log_time_enabled(False)  # wall-clock stamps would only make files differ
        self.rec.save(self.path, default_blueprint=blueprint(self.robot, self.names))
        self._n = None
        self._rows = self._empty_rows()
        self._images = {}  # entity -> ([frames], [times], [PNG bytes])
        self._scales = {}  # entity -> ([frames], [times], [values]): layer scales and offsets
        self._events = ([], [], [], [])  # frames, times, texts, levels
        self._thresholds = []  # (frame, time, values) where the thresholds change
        self._last_thresholds = None  # (frame, time, values) of the last frame
        self._closed = False

    # -- public API -----------------------------------------------------------------------
    def in_window(self, frame: int) -> bool:
        """Whether ``frame`` is recorded at all."""
        if self.window is None:
            return True
        start, end = self.window
        return start <= frame / self.fps < end

    def wants_images(self, frame: int) -> bool:
        """Whether ``frame`` logs images (cameras and layers)."""
        return frame % self.every == 0 and self.in_window(frame)

    def log_static(self, walls, config: dict) -> None:
        """The walls (k, 4) ``x0, y0, x1, y1`` (m) and the config (a JSON-able dict)."""
        walls = np.asarray(walls, np.float64).reshape(-1, 4)
        strips = flip(walls.reshape(-1, 2, 2))
        self.rec.log("arena/walls", rr.LineStrips2D(strips, colors=(40, 40, 40), radii=0.003,
                                                     draw_order=20.0), static=True)
        self.rec.log("config", rr.TextDocument(config_markdown(dict(config)),
                                               media_type=rr.MediaType.MARKDOWN), static=True)

    def log_frame(self, frame, sim_time_s, poses, discs, views, potentials, spikes, pattern,
                  states=None, thresholds=None, events=(), layers=None, own=None) -> None:
        """One frame.

        ``poses`` (n, 3) are the observers' poses the ``views`` (n, H, W)
        uint8 were rendered from; ``discs`` (m, 4) every body at that time,
        observer ``i`` owning disc ``own[i]`` (default ``i``, -1 none);
        ``potentials`` / ``spikes`` (n, 4) in the order of ``neural.NEURONS``;
        ``pattern`` (n,) ``neural.Pattern`` codes; ``states`` (n,) behaviour
        states or None; ``thresholds`` (4,) or None; ``events`` ``arena.Event``
        tuples (logged at their own frame); ``layers`` the chosen robot's maps
        (dict of (H, W) arrays) or None.
        """
        if self._closed:
            raise ValueError("log_frame after close")
        poses = np.asarray(poses, np.float64)
        n = poses.shape[0]
        if self._n is None:
            self._start(n, discs, own, with_states=states is not None)
        elif n != self._n:
            raise ValueError(f"poses must have {self._n} rows, as on the first frame, got {n}")
        if not self.in_window(frame):
            return
        rows = self._rows
        rows["frame"].append(int(frame))
        rows["time"].append(float(sim_time_s))
        rows["poses"].append(poses.copy())
        rows["discs"].append(np.asarray(discs, np.float64)[:, :3].copy())
        rows["potentials"].append(np.asarray(potentials, np.float64).copy())
        rows["spikes"].append(np.asarray(spikes, np.int64).copy())
        rows["pattern"].append(np.asarray(pattern, np.int64).copy())
        rows["states"].append(None if states is None else np.asarray(states, np.int64).copy())
        if thresholds is not None:
            self._add_thresholds(frame, sim_time_s, thresholds)
        for event in events:
            self._add_event(event)
        if self.wants_images(frame):
            views = np.asarray(views)
            for i in range(n):
                self._add_image(f"robot/{i}/camera", frame, sim_time_s, views[i])
            for name, plane in (layers or {}).items():
                self._add_layer(f"robot/{self.robot}/layers/{name}", frame, sim_time_s, plane,
                                name in rerun_images.SIGNED_LAYERS)
        if len(rows["frame"]) >= self.chunk_frames:
            self._flush()

    def close(self) -> None:
        """Send what is buffered and finish the file (idempotent)."""
        if self._closed:
            return
        last = self._last_thresholds
        if last is not None and (not self._thresholds or self._thresholds[-1][0] != last[0]):
            self._thresholds.append(last)  # a flat line needs its end point
        self._flush()
        self.rec.flush()
        self.rec.disconnect()
        self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- buffering ------------------------------------------------------------------------
    @staticmethod
    def _empty_rows() -> dict:
        keys = ("frame", "time", "poses", "discs", "potentials", "spikes", "pattern", "states")
        return {key: [] for key in keys}

    def _start(self, n, discs, own, with_states):
        if not 0 <= self.robot < n:
            raise ValueError(f"robot must be in [0, {n}), got {self.robot}")
        self._n = n
        discs = np.asarray(discs, np.float64)
        own = np.arange(n) if own is None else np.asarray(own, np.int64)
        own = np.where(own < len(discs), own, -1)
        self._own = own
        self._others = np.setdiff1d(np.arange(len(discs)), own[own >= 0])
        self._radii = np.full(n, _BODY_RADIUS_M)
        self._radii[own >= 0] = discs[own[own >= 0], 2]
        rec = self.rec
        labels = [str(i) for i in range(n)]
        rec.log("arena/robots", rr.Points2D.from_fields(
            radii=self._radii, labels=labels, show_labels=True, draw_order=40.0), static=True)
        if self._others.size:
            rec.log("arena/discs", rr.Points2D.from_fields(colors=_DISC_RGB, draw_order=30.0),
                    static=True)
        rec.log("arena/headings", rr.Arrows2D.from_fields(colors=(30, 30, 30), radii=0.002,
                                                          draw_order=50.0), static=True)
        rec.log("arena/wedges", rr.LineStrips2D.from_fields(radii=0.001, draw_order=10.0),
                static=True)
        for i in range(n):
            for k, name in enumerate(self.names):
                path = f"robot/{i}/neurons/{name}"
                rec.log(path, rr.SeriesLines(colors=NEURON_COLORS_RGB[k], names=name),
                        static=True)
                rec.log(f"{path}/threshold",
                        rr.SeriesLines(colors=_THRESHOLD_RGB, names=f"{name} threshold",
                                       widths=1.0), static=True)
                rec.log(f"robot/{i}/spikes/{name}",
                        rr.SeriesPoints(colors=NEURON_COLORS_RGB[k], names=f"{name} spikes",
                                        marker_sizes=3.0), static=True)
            rec.log(f"robot/{i}/pattern", rr.SeriesLines(colors=(90, 90, 90), names="pattern"),
                    static=True)
            if with_states:
                rec.log(f"robot/{i}/state", rr.SeriesLines(colors=(0, 0, 0), names="state"),
                        static=True)

    def _add_image(self, entity, frame, t, image):
        # PNG: lossless, and noise-free maps shrink several times over
        if entity not in self._images:
            self.rec.log(entity, rr.EncodedImage.from_fields(media_type=rerun_images.MEDIA_TYPE),
                         static=True)
            self._images[entity] = ([], [], [])
        _append(self._images[entity], frame, t, rerun_images.encode_png(image))

    def _add_layer(self, entity, frame, t, plane, signed):
        codes, scale, offset = rerun_images.quantise(plane, signed)
        self._add_image(entity, frame, t, codes)
        for key, value in (("scale", scale), ("offset", offset)):
            _append(self._scales.setdefault(f"{entity}/{key}", ([], [], [])), frame, t, value)

    def _add_thresholds(self, frame, t, thresholds):
        # a constant threshold needs only its first and last points (see close)
        values = np.asarray(thresholds, np.float64)
        if self._last_thresholds is None or not np.array_equal(values, self._last_thresholds[2]):
            self._thresholds.append((int(frame), float(t), values))
        self._last_thresholds = (int(frame), float(t), values)

    def _add_event(self, event):
        self.log_text(int(event[0]), *describe_event(tuple(event)))

    def log_text(self, frame: int, text: str, level: str = "INFO") -> None:
        """A line of the ``events`` log at ``frame`` (dropped outside the window)."""
        if not self.in_window(frame):
            return
        frames, times, texts, levels = self._events
        frames.append(int(frame))
        times.append(frame / self.fps)
        texts.append(text)
        levels.append(level)


def _append(columns, frame, t, value):
    frames, times, values = columns
    frames.append(int(frame))
    times.append(float(t))
    values.append(value)
