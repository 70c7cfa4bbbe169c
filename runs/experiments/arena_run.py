"""``synvis arena``: one closed-loop trial and its files."""

from __future__ import annotations

import csv
import pathlib

import numpy as np

import neural

from runs.experiments.onsets import EXPLAIN_COLUMNS
from runs.experiments.trial import TrialConfig, TrialResult, run_trial
from runs.outputs import dumps_json, remove_stale
from runs.provenance import provenance

__all__ = ["EVENT_COLUMNS", "event_columns", "run_arena", "write_events", "write_frames"]

EVENT_COLUMNS = ("frame", "robot", "event", "cause", "other")


def event_columns(result: TrialResult) -> tuple[str, ...]:
    """events.csv's header: the event, its cause under each further rule set
    (``cause_<name>``), and what preceded an avoidance (runs.experiments.onsets)."""
    return (*EVENT_COLUMNS, *(f"cause_{name}" for name in result.causes_by_rules),
            *EXPLAIN_COLUMNS)


def write_events(path, result: TrialResult) -> None:
    """events.csv: one row per counted event (avoidance onsets, contacts, reflexes)."""
    alternatives = list(result.causes_by_rules.values())
    explanations = result.explanations or [None] * len(result.events)
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(event_columns(result))
        for k, event in enumerate(result.events):
            why = explanations[k] or {}
            out.writerow([*event, *(causes[k] for causes in alternatives),
                          *(why.get(name, "") for name in EXPLAIN_COLUMNS)])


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
    for k, name in enumerate(neural.NEURONS):
        columns[name] = rec["potentials"][:, :, k].ravel()
    for k, name in enumerate(neural.NEURONS):
        columns[f"spikes_{name}"] = rec["spikes"][:, :, k].ravel()
    columns["pattern"] = rec["pattern"].ravel()
    columns["collision"] = rec["collision"].ravel()
    columns["state"] = rec["state"].ravel()
    pq.write_table(pa.table(columns), path, compression="zstd")


def run_arena(config: TrialConfig, out_dir, frames=True, observer=None, layers_of=None) -> dict:
    """Run one trial; write summary.json, events.csv and (``frames``) frames.parquet,
    removing an older frames.parquet when not ``frames``."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = run_trial(config, records=frames, observer=observer, layers_of=layers_of)
    summary = {**result.summary(), "provenance": provenance()}
    (out_dir / "summary.json").write_text(dumps_json(summary, indent=1))
    write_events(out_dir / "events.csv", result)
    if frames:
        write_frames(out_dir / "frames.parquet", result)
    else:
        remove_stale(out_dir, ("frames.parquet",))
    return summary
