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

import json
import math
import pathlib

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

import arena
import neural
import render
from runs.recording import rerun_images
from runs.recording.trial_video import STATE_COLORS_RGB

__all__ = ["TrialLogger", "blueprint", "describe_event", "observer_for", "trial_observer"]

NEURON_COLORS_RGB = ((230, 80, 20), (200, 30, 160), (20, 140, 200), (40, 170, 90))
_THRESHOLD_RGB = (130, 130, 130)
_NO_STATE_RGB = (200, 120, 0)
_DISC_RGB = (150, 150, 150)
_WEDGE_M = 0.12
_WEDGE_POINTS = 9
_BODY_RADIUS_M = 0.02  # an observer without a disc of its own

_CAUSES = {
    arena.events.ALR: "avoids robot {other}, a looming robot",
    arena.events.ATR: "avoids robot {other}, a translating robot",
    arena.events.AP: "avoids wall {other}, the periphery ahead",
    arena.events.AN: "avoids nothing identifiable",
    arena.events.CWR: "collides with robot {other}, in its view",
    arena.events.CWP: "collides with wall {other}, in its view",
    arena.events.HWR: "is hit by robot {other} from outside its view",
    arena.events.HWP: "is pushed into wall {other} outside its view",
    arena.events.REFLEX: "is stuck: reflex turn",
}
_LEVELS = {"avoid": "INFO", "contact": "WARN", "reflex": "DEBUG"}


def describe_event(event) -> tuple[str, str]:
    """(text, level) of an ``arena.Event`` (frame, robot, event, cause, other)."""
    frame, robot, kind, cause, other = event
    what = _CAUSES.get(cause, f"{kind}").format(other=other)
    return f"frame {frame}: robot {robot} {what} ({kind} {cause})", _LEVELS.get(kind, "INFO")


def blueprint(robot: int = 0, names=neural.NEURONS) -> rrb.Blueprint:
    """Arena, the chosen robot's camera and its four potentials side by side."""
    r = f"robot/{robot}"
    potentials = [rrb.TimeSeriesView(origin=f"{r}/neurons/{name}", name=f"{name} (robot {robot})")
                  for name in names]
    layers = [rrb.Spatial2DView(origin=f"{r}/layers/{layer}", name=layer)
              for layer in neural.kernels.LAYER_NAMES]
    more = rrb.Tabs(
        rrb.Grid(*layers, name=f"layers (robot {robot})"),
        rrb.TimeSeriesView(origin=r, contents=[f"{r}/spikes/**", f"{r}/pattern", f"{r}/state"],
                           name=f"spikes, pattern, state (robot {robot})"),
        rrb.TextLogView(origin="events", name="events"),
        rrb.TextDocumentView(origin="config", name="config"),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial2DView(origin="arena", name="arena"),
                         rrb.Spatial2DView(origin=f"{r}/camera", name=f"robot {robot} camera"),
                         row_shares=[3, 2]),
            rrb.Vertical(*potentials),
            more,
            column_shares=[3, 3, 2],
        ),
        rrb.TimePanel(timeline="frame"),
        collapse_panels=False,
    )


def _config_markdown(config: dict) -> str:
    states = ", ".join(f"{name} {rgb}" for name, rgb in zip(arena.STATE_NAMES, STATE_COLORS_RGB))
    patterns = ", ".join(f"{k} {name}" for k, name in enumerate(arena.PATTERN_NAMES))
    return "\n".join([
        "# synvis trial", "",
        "```json", json.dumps(config, indent=1, sort_keys=True, default=str), "```", "",
        f"- robot colour = behaviour state (RGB): {states}",
        "- `robot/<i>/state` codes: "
        + ", ".join(f"{k} {name}" for k, name in enumerate(arena.STATE_NAMES)),
        f"- `robot/<i>/pattern` codes: {patterns}",
        "- the arena is drawn with y negated (metres), so that +y is up",
    ])


def _check_index(name, value, low=0):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
    return int(value)


def _check_window(name, window):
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


class TrialLogger:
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
        self.window = _check_window("window", window)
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
        strips = _flip(walls.reshape(-1, 2, 2))
        self.rec.log("arena/walls", rr.LineStrips2D(strips, colors=(40, 40, 40), radii=0.003,
                                                     draw_order=20.0), static=True)
        self.rec.log("config", rr.TextDocument(_config_markdown(dict(config)),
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

    # -- sending --------------------------------------------------------------------------
    def _send(self, entity, frames, times, columns):
        index = [rr.TimeColumn("frame", sequence=np.asarray(frames, np.int64)),
                 rr.TimeColumn("sim_time", duration=np.asarray(times, np.float64))]
        self.rec.send_columns(entity, indexes=index, columns=columns)

    def _flush(self):
        rows = self._rows
        if rows["frame"]:
            self._send_rows(rows)
        for entity, (frames, times, blobs) in self._images.items():
            if frames:
                self._send(entity, frames, times, rr.EncodedImage.columns(blob=blobs))
        for entity, (frames, times, values) in self._scales.items():
            if frames:
                self._send(entity, frames, times, rr.Scalars.columns(scalars=values))
        for buffer in (*self._images.values(), *self._scales.values()):
            for column in buffer:
                column.clear()
        self._send_thresholds()
        frames, times, texts, levels = self._events
        if frames:
            self._send("events", frames, times, rr.TextLog.columns(text=texts, level=levels))
            for column in self._events:
                column.clear()
        self._rows = self._empty_rows()

    def _send_rows(self, rows):
        frames, times = rows["frame"], rows["time"]
        count = len(frames)
        potentials = np.stack(rows["potentials"])  # (T, n, 4)
        spikes = np.stack(rows["spikes"])
        pattern = np.stack(rows["pattern"])
        frame_arr, time_arr = np.asarray(frames), np.asarray(times)
        for i in range(self._n):
            base = f"robot/{i}"
            for k, name in enumerate(self.names):
                self._send(f"{base}/neurons/{name}", frames, times,
                           rr.Scalars.columns(scalars=potentials[:, i, k]))
                fired = np.flatnonzero(spikes[:, i, k])
                if fired.size:
                    self._send(f"{base}/spikes/{name}", frame_arr[fired], time_arr[fired],
                               rr.Scalars.columns(scalars=spikes[fired, i, k].astype(np.float64)))
            self._send(f"{base}/pattern", frames, times,
                       rr.Scalars.columns(scalars=pattern[:, i].astype(np.float64)))
        has_states = [s is not None for s in rows["states"]]
        states = None
        if all(has_states):
            states = np.stack(rows["states"])
            for i in range(self._n):
                self._send(f"robot/{i}/state", frames, times,
                           rr.Scalars.columns(scalars=states[:, i].astype(np.float64)))
        self._send_arena(rows, states, count)

    def _send_thresholds(self):
        if not self._thresholds:
            return
        frames, times, values = zip(*self._thresholds)
        values = np.stack(values)
        for i in range(self._n):
            for k, name in enumerate(self.names):
                self._send(f"robot/{i}/neurons/{name}/threshold", frames, times,
                           rr.Scalars.columns(scalars=values[:, k]))
        self._thresholds = []

    def _send_arena(self, rows, states, count):
        n, frames, times = self._n, rows["frame"], rows["time"]
        poses = np.stack(rows["poses"])  # (T, n, 3)
        xy = _flip(poses[..., :2])
        heading = -poses[..., 2]  # y negated: angles turn the other way
        if states is None:
            colors = np.tile(np.array(_NO_STATE_RGB, np.uint8), (count * n, 1))
        else:
            table = np.array(STATE_COLORS_RGB, np.uint8)
            colors = table[np.clip(states, 0, len(table) - 1)].reshape(-1, 3)
        lengths = [n] * count
        self._send("arena/robots", frames, times, rr.Points2D.columns(
            positions=xy.reshape(-1, 2), colors=colors).partition(lengths))
        radius = np.broadcast_to(1.5 * self._radii, (count, n))
        unit = np.stack([np.cos(heading), np.sin(heading)], -1)
        self._send("arena/headings", frames, times, rr.Arrows2D.columns(
            origins=xy.reshape(-1, 2), vectors=(unit * radius[..., None]).reshape(-1, 2)
        ).partition(lengths))
        cam = self.camera
        apex = xy + cam.forward_offset_m * unit
        half = math.radians(0.5 * cam.fov_deg)
        sweep = np.linspace(-half, half, _WEDGE_POINTS)
        arc = heading[..., None] + sweep  # (T, n, P)
        rim = apex[..., None, :] + _WEDGE_M * np.stack([np.cos(arc), np.sin(arc)], -1)
        strips = np.concatenate([apex[..., None, :], rim, apex[..., None, :]], axis=2)
        self._send("arena/wedges", frames, times, rr.LineStrips2D.columns(
            strips=strips.reshape(count * n, -1, 2), colors=colors).partition(lengths))
        if self._others.size:
            discs = np.stack(rows["discs"])[:, self._others]  # (T, m', 3)
            self._send("arena/discs", frames, times, rr.Points2D.columns(
                positions=_flip(discs[..., :2]).reshape(-1, 2), radii=discs[..., 2].ravel()
            ).partition([self._others.size] * count))


def _append(columns, frame, t, value):
    frames, times, values = columns
    frames.append(int(frame))
    times.append(float(t))
    values.append(value)


def _flip(xy):
    """Arena metres to the viewer's 2D frame (y down): negate y."""
    out = np.array(xy, np.float64)
    out[..., 1] *= -1.0
    return out


class _TrialObserver:
    """``run_trial``'s observer feeding a :class:`TrialLogger`; ``close()`` closes it."""

    def __init__(self, logger: TrialLogger):
        self.logger = logger
        self._thresholds = None

    def __call__(self, trial) -> None:
        log, f = self.logger, trial.frame - 1
        if self._thresholds is None:
            log.log_static(trial.walls, trial.config.to_dict())
            self._thresholds = np.array(trial.vision.params.spike_thresholds)
        out = trial.out
        layers = out.layers if log.wants_images(f) else None
        # the vision system copies the maps only on the frames that log images
        trial.record = log.robot if log.wants_images(f + 1) else None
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

    Run the trial with ``layers_of=robot`` so that frame 0 carries layer maps
    too; the observer then asks for them only on the frames that log images.
    """
    if isinstance(robot, bool) or not isinstance(robot, int) or not 0 <= robot < config.robots:
        raise ValueError(f"the chosen robot (--rerun-robot) must be in [0, {config.robots}), "
                         f"got {robot!r}")
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"--rerun-every must be an int >= 1, got {every!r}")
    window = _check_window("--rerun-window", window)
    logger = TrialLogger(path, robot=robot, every=every, fps=config.fps,
                         camera=render.Camera(noise_std=config.camera_noise), window=window)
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
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"--rerun-every must be an int >= 1, got {every!r}")
    logger = TrialLogger(path, robot=0, every=every, fps=params.fps)
    return CourseRecorder(logger, walls, config, params.spike_thresholds)
