"""Sending a Rerun recording's buffered rows as columns (``send_columns``): one
call per entity and chunk instead of one ``log`` per entity and frame."""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from runs.recording.trial_video import STATE_COLORS_RGB

__all__ = ["ColumnSender", "flip"]

_NO_STATE_RGB = (200, 120, 0)
_WEDGE_M = 0.12
_WEDGE_POINTS = 9


class ColumnSender:
    """The sending half of runs.recording.rerun_log.TrialLogger: it reads the
    logger's buffers (``_rows``, ``_images``, ``_scales``, ``_thresholds``,
    ``_events``) and its stream ``rec``."""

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
        xy = flip(poses[..., :2])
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
                positions=flip(discs[..., :2]).reshape(-1, 2), radii=discs[..., 2].ravel()
            ).partition([self._others.size] * count))


def flip(xy):
    """Arena metres to the viewer's 2D frame (y down): negate y."""
    out = np.array(xy, np.float64)
    out[..., 1] *= -1.0
    return out
