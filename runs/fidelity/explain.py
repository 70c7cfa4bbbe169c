"""``synvis explain DIR``: what triggered each class of avoidance in a trial.

Reads DIR/summary.json and DIR/events.csv of ``synvis arena`` (the columns
of runs.experiments.onsets at every avoidance onset) and, with a
counterfactual replay (runs.experiments.counterfactual, needs
DIR/frames.parquet), what still fires when the other robots or the wall
texture are taken away.
"""

from __future__ import annotations

import csv
import json
import math
import pathlib

import numpy as np

from runs.errors import UserError

__all__ = ["CLASSES", "TURN_FAST_RAD_S", "load_onsets", "load_poses", "summarise",
           "format_summary", "plot_explain"]

#: The avoidance classes of Table II, and AN.
CLASSES = ("ALR", "ATR", "AP", "AN")

#: A tracking turn at least this fast fires the LGMDs over the textured wall
#: by itself (open-loop: 24 of 24 runs at 0.3 rad/s, 0 of 24 at 0.2).
TURN_FAST_RAD_S = 0.25

_TRANSLATION = ("translation_right", "translation_left")


def load_onsets(out_dir, rules=None) -> tuple[dict, list[dict]]:
    """(summary, avoidance rows) of a ``synvis arena`` folder; each row's
    ``class`` is its cause under ``rules`` (default: the first rule set).
    events.csv must hold every event summary.json counts, no more, no fewer."""
    out_dir = pathlib.Path(out_dir)
    summary_path, events_path = out_dir / "summary.json", out_dir / "events.csv"
    for path in (summary_path, events_path):
        if not path.is_file():
            raise UserError(f"{str(path)!r} not found: explain reads a 'synvis arena --out' folder")
    try:
        summary = json.loads(summary_path.read_text())
        with open(events_path, newline="") as handle:
            reader = csv.DictReader(handle)
            header, rows = reader.fieldnames, list(reader)
    except (OSError, ValueError) as error:
        raise UserError(f"cannot read {str(out_dir)!r}: {error}") from None
    _check_summary(summary, summary_path)
    column = "cause" if rules in (None, "strict") else f"cause_{rules}"
    _check_header(header, events_path, column)
    _check_rows(rows, header, events_path)
    _check_counts(rows, header, summary, events_path, summary_path)
    rows = [r for r in rows if r["event"] == "avoid"]
    for r in rows:
        r["class"] = r[column]
    return summary, rows


def load_poses(out_dir, robots: int) -> np.ndarray:
    """(frames, robots, 3) x, y, heading of every robot as recorded in a ``synvis arena``
    folder's frames.parquet (the counterfactual replay's input)."""
    import pyarrow.parquet as pq

    table = pq.read_table(pathlib.Path(out_dir) / "frames.parquet", columns=["x", "y", "heading"])
    poses = np.stack([table[c].to_numpy() for c in ("x", "y", "heading")], 1)
    return poses.reshape(-1, int(robots), 3)


_SUMMARY_KEYS = ("model", "robots", "speed_cm_s", "minutes", "seed", "counts")


def _check_summary(summary, path) -> None:
    if not isinstance(summary, dict):
        raise UserError(f"{path} is not the summary of a 'synvis arena' run")
    for key in _SUMMARY_KEYS:
        if key not in summary:
            raise UserError(f"{path} has no {key!r}: it is not the summary of a 'synvis arena' run")
    if not isinstance(summary["counts"], dict):
        raise UserError(f"{path}: 'counts' must be a table of counts, got {summary['counts']!r}")


def _check_header(header, path, column) -> None:
    from runs.experiments.arena_run import EVENT_COLUMNS
    from runs.experiments.onsets import EXPLAIN_COLUMNS

    if not header:
        raise UserError(f"{path} is empty: the run that wrote it did not finish")
    rule_sets = ", ".join(c[6:] for c in header if c.startswith("cause_")) or "none"
    for name in (*EVENT_COLUMNS, column, *EXPLAIN_COLUMNS):
        if name not in header:
            hint = {column: f" (rule sets: {rule_sets})"}.get(name, ": run 'synvis arena' again")
            raise UserError(f"{path} has no column {name!r}{hint}")


def _check_rows(rows, header, path) -> None:
    from runs.experiments.onsets import EXPLAIN_COLUMNS

    blank = ("other", *(c for c in EXPLAIN_COLUMNS if not c.startswith("pattern_")))
    for line, row in enumerate(rows, 2):  # line 1 is the header
        if None in row or None in row.values():
            raise UserError(f"{path}: line {line} does not have the header's {len(header)} "
                            f"columns: the file is truncated or damaged")
        for name in ("frame", "robot", *blank):
            if name in blank and row[name] == "":  # blank but at avoidance onsets
                continue
            try:
                float(row[name])
            except ValueError:
                raise UserError(f"{path}: line {line}: {name} {row[name]!r} is not a number: "
                                f"the file is damaged") from None


#: What each count of summary.json counts, as events.csv's rows say it.
_KIND = {**{name: "avoidances" for name in CLASSES}, "reflex": "reflex turns"}


def _check_counts(rows, header, summary, events_path, summary_path) -> None:
    """Each count of summary.json (under every rule set it has) against the rows."""
    expected = {"cause": summary["counts"]}
    for name, counts in (summary.get("counts_by_rules") or {}).items():
        if f"cause_{name}" in header:
            expected[f"cause_{name}"] = counts
    for column, counts in expected.items():
        held = {}
        for row in rows:
            held[row[column]] = held.get(row[column], 0) + 1
        for key in sorted(set(counts) | set(held)):
            if held.get(key, 0) != counts.get(key, 0):
                rules = "" if column == "cause" else f" under the {column[6:]} rules"
                raise UserError(
                    f"{events_path} holds {held.get(key, 0)} {key} {_KIND.get(key, 'contacts')}"
                    f"{rules} but {summary_path} counts {counts.get(key, 0)}: the files are "
                    f"from different runs or truncated")


def _number(row, key):
    value = row.get(key, "")
    return math.nan if value in ("", None) else float(value)


def _share(flags):
    return float(np.mean(flags)) if len(flags) else math.nan


def _median(values):
    values = [v for v in values if not math.isnan(v)]
    return float(np.median(values)) if values else math.nan


def summarise(rows, fired=None) -> dict:
    """Per class: how many, and the share of onsets with each kind of evidence.

    ``fired`` (len(rows), 4) bool from runs.experiments.counterfactual.replay_onsets.
    """
    stats = {}
    for name in CLASSES:
        idx = [k for k, r in enumerate(rows) if r["class"] == name]
        group = [rows[k] for k in idx]
        dsn = [_number(r, "window_DSN-R") + _number(r, "window_DSN-L") for r in group]
        lgmd = [_number(r, "window_LGMD1") + _number(r, "window_LGMD2") for r in group]
        seen = [any(r[f"pattern_prev{k}"] in _TRANSLATION for k in (1, 2, 3)) for r in group]
        turn = [_number(r, "max_turn_rate_1s") for r in group]
        gaps = [_number(r, "near_closest_gap_m") for r in group]
        entry = {
            "onsets": len(group),
            "dsn_spiking": _share([d > 0 for d in dsn]),
            "translation_before": _share(seen),
            "tracking_before": _share([_number(r, "tracking_frames_1s") > 0 for r in group]),
            "fast_turn_before": _share([t >= TURN_FAST_RAD_S for t in turn]),
            "median_lgmd_spikes": _median(lgmd),
            "median_dsn_spikes": _median(dsn),
            "median_turn_rad_s": _median(turn),
            "robot_in_view": _share([not math.isnan(g) for g in gaps]),
            "median_distance_m": _median([_number(r, "near_distance_m") for r in group]),
            "median_abs_bearing_deg": _median([abs(_number(r, "near_bearing_deg")) for r in group]),
            "median_closest_gap_m": _median(gaps),
            "near_miss_under_4cm": _share([g < 0.04 for g in gaps if not math.isnan(g)]),
        }
        if fired is not None and group:
            f = np.asarray(fired)[idx]
            entry.update({f"fires_{scene}": float(f[:, k].mean())
                          for k, scene in enumerate(("recorded", "no_robots", "plain_walls",
                                                     "neither"))})
        stats[name] = entry
    return stats


_LINES = (
    ("onsets", "onsets", "{:.0f}"),
    ("dsn_spiking", "DSNs spiking in the onset window", "{:.0%}"),
    ("translation_before", "translation recognised in the 3 windows before", "{:.0%}"),
    ("tracking_before", "tracking in the second before", "{:.0%}"),
    ("fast_turn_before", f"own turn >= {TURN_FAST_RAD_S} rad/s in the second before", "{:.0%}"),
    ("median_lgmd_spikes", "median LGMD spikes in the window", "{:.1f}"),
    ("median_dsn_spikes", "median DSN spikes in the window", "{:.1f}"),
    ("robot_in_view", "a robot in view", "{:.0%}"),
    ("median_distance_m", "median distance to it (m)", "{:.3f}"),
    ("median_abs_bearing_deg", "median |bearing| (deg)", "{:.1f}"),
    ("median_closest_gap_m", "median predicted closest gap (m)", "{:.3f}"),
    ("near_miss_under_4cm", "closest gap under 4 cm", "{:.0%}"),
    ("fires_recorded", "replay: confirmed again as recorded", "{:.0%}"),
    ("fires_no_robots", "replay: still fires without the other robots", "{:.0%}"),
    ("fires_plain_walls", "replay: still fires with plain walls", "{:.0%}"),
    ("fires_neither", "replay: still fires with neither", "{:.0%}"),
)


def format_summary(stats, title="") -> str:
    """The stats as a plain-text table, one class a column."""
    width = max(len(label) for _, label, _ in _LINES) + 2
    lines = [title] if title else []
    lines.append(" " * width + "".join(f"{name:>8}" for name in stats))
    for key, label, fmt in _LINES:
        if not any(key in entry for entry in stats.values()):
            continue
        cells = []
        for entry in stats.values():
            value = entry.get(key, math.nan)
            cells.append(f"{'-' if value is None or math.isnan(value) else fmt.format(value):>8}")
        lines.append(f"{label:<{width}}" + "".join(cells))
    return "\n".join(lines)


def plot_explain(rows, stats, path, title="") -> None:
    """explain.png: the evidence before each class of avoidance, in four panels."""
    from runs.recording.plots import figure

    fig, axes = figure(2, 2, figsize=(11, 8))
    names = [c for c in CLASSES if stats[c]["onsets"]]
    _panel_context(axes[0, 0], rows, names)
    _panel_gaps(axes[0, 1], rows)
    _panel_spikes(axes[1, 0], rows, names)
    _panel_replay(axes[1, 1], stats, names)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _panel_context(ax, rows, names):
    kinds = ("translation before, no fast turn", "fast own turn", "neither")
    colors = ("tab:blue", "tab:red", "tab:gray")
    bottom = np.zeros(len(names))
    for kind, color in zip(kinds, colors):
        shares = []
        for name in names:
            group = [r for r in rows if r["class"] == name]
            fast = [_number(r, "max_turn_rate_1s") >= TURN_FAST_RAD_S for r in group]
            seen = [any(r[f"pattern_prev{k}"] in _TRANSLATION for k in (1, 2, 3)) for r in group]
            pick = {kinds[0]: [s and not f for s, f in zip(seen, fast)], kinds[1]: fast,
                    kinds[2]: [not s and not f for s, f in zip(seen, fast)]}[kind]
            shares.append(_share(pick))
        ax.bar(names, shares, bottom=bottom, color=color, label=kind)
        bottom += np.nan_to_num(shares)
    ax.set_ylim(0, 1)
    ax.set_ylabel("share of onsets")
    ax.set_title("what the robot did in the second before", fontsize=9)
    ax.legend(fontsize=7)


def _panel_gaps(ax, rows):
    for name, color in (("ALR", "tab:green"), ("ATR", "tab:orange")):
        group = [r for r in rows if r["class"] == name and r["near_closest_gap_m"] != ""]
        ax.scatter([_number(r, "near_distance_m") for r in group],
                   [100 * _number(r, "near_closest_gap_m") for r in group], s=8, alpha=0.6,
                   color=color, label=f"{name} ({len(group)})")
    ax.axhline(0.5, color="k", lw=0.8, ls="--", label="strict rule: 5 mm")
    ax.axhline(4.0, color="k", lw=0.8, ls=":", label="video rule: 4 cm")
    ax.set_xlabel("distance to the nearest robot in view (m)")
    ax.set_ylabel("predicted closest gap (cm)")
    ax.set_title("where the robot in view was going", fontsize=9)
    ax.legend(fontsize=7)


def _panel_spikes(ax, rows, names):
    data, labels = [], []
    for name in names:
        group = [r for r in rows if r["class"] == name]
        data.append([_number(r, "window_LGMD1") + _number(r, "window_LGMD2") for r in group])
        data.append([_number(r, "window_DSN-R") + _number(r, "window_DSN-L") for r in group])
        labels += [f"{name}\nLGMDs", f"{name}\nDSNs"]
    ax.boxplot(data, showfliers=False)
    ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
    ax.set_ylabel("spikes in the switch's window")
    ax.set_title("what the switch saw at the onset", fontsize=9)


def _panel_replay(ax, stats, names):
    scenes = ("recorded", "no_robots", "plain_walls", "neither")
    if not all(f"fires_{s}" in stats[n] for n in names for s in scenes):
        ax.text(0.5, 0.5, "no replay: run with --counterfactual", ha="center", va="center")
        ax.set_axis_off()
        return
    width = 0.8 / len(scenes)
    x = np.arange(len(names))
    for k, scene in enumerate(scenes):
        ax.bar(x + (k - 1.5) * width, [stats[n][f"fires_{scene}"] for n in names], width,
               label=scene.replace("_", " "))
    ax.set_xticks(x, names)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("share still confirmed (Eq. 11)")
    ax.set_title("replay of the 1.5 s before: what still fires", fontsize=9)
    ax.legend(fontsize=7)
