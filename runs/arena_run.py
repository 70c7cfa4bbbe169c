"""``synvis arena``: one closed-loop trial and its files."""

from __future__ import annotations

import csv
import json
import pathlib

import numpy as np

from runs.trial import TrialConfig, TrialResult, run_trial

__all__ = ["run_arena", "write_events", "write_frames"]

EVENT_COLUMNS = ("frame", "robot", "event", "cause", "other")


def write_events(path, events) -> None:
    """events.csv: one row per counted event (avoidance onsets, contacts, reflexes)."""
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(EVENT_COLUMNS)
        for event in events:
            out.writerow(event)


def write_frames(path, result: TrialResult) -> None:
    """Per-frame records as Parquet: one row per frame and robot."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rec = result.records
    frames, n = rec["pattern"].shape
    columns = {
        "frame": np.repeat(np.arange(frames, dtype=np.int32), n),
        "robot": np.tile(np.arange(n, dtype=np.int16), frames),
        "x": rec["poses"][:, :, 0].ravel(), "y": rec["poses"][:, :, 1].ravel(),
        "heading": rec["poses"][:, :, 2].ravel(),
    }
    for k, name in enumerate(("LGMD1", "LGMD2", "DSN-R", "DSN-L")):
        columns[name] = rec["potentials"][:, :, k].ravel()
    for k, name in enumerate(("LGMD1", "LGMD2", "DSN-R", "DSN-L")):
        columns[f"spikes_{name}"] = rec["spikes"][:, :, k].ravel()
    columns["pattern"] = rec["pattern"].ravel()
    columns["collision"] = rec["collision"].ravel()
    columns["state"] = rec["state"].ravel()
    pq.write_table(pa.table(columns), path, compression="zstd")


def run_arena(config: TrialConfig, out_dir, frames=True, observer=None, layers_of=None) -> dict:
    """Run one trial; write summary.json, events.csv and (``frames``) frames.parquet."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = run_trial(config, records=frames, observer=observer, layers_of=layers_of)
    summary = result.summary()
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    write_events(out_dir / "events.csv", result.events)
    if frames:
        write_frames(out_dir / "frames.parquet", result)
    return summary
