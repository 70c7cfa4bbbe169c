"""The fidelity commands of ``synvis``: explain, calibrate, sensitivity."""

from __future__ import annotations

import json
import pathlib
import sys

from runs.errors import UserError

__all__ = ["register"]


def _cmd_explain(args) -> int:
    import arena
    from runs import explain

    if args.rules not in arena.RULE_SET_NAMES:
        raise UserError(f"unknown rule set {args.rules!r}; choose one of "
                        f"{', '.join(arena.RULE_SET_NAMES)}")
    out = pathlib.Path(args.dir)
    summary, rows = explain.load_onsets(out, args.rules)
    fired = _replay(out, summary, rows, args.frames) if args.counterfactual else None
    stats = explain.summarise(rows, fired)
    title = (f"{summary['model']}, {summary['robots']} robots, {summary['speed_cm_s']:g} cm/s, "
             f"{summary['minutes']:g} min, seed {summary['seed']}: avoidance onsets by "
             f"{args.rules} class")
    print(explain.format_summary(stats, title))
    png = out / "explain.png"
    explain.plot_explain(rows, stats, png, title)
    (out / "explain.json").write_text(json.dumps(stats, indent=1))
    print(f"wrote {png} and {out / 'explain.json'}"
          + (f" and {out / 'counterfactual.csv'}" if fired is not None else ""))
    return 0


def _replay(out, summary, rows, frames_back):
    import csv

    import numpy as np

    from runs.counterfactual import SCENES, replay_config, replay_onsets

    path = out / "frames.parquet"
    if not path.is_file():
        raise UserError(f"{str(path)!r} not found: --counterfactual needs the per-frame poses "
                        f"(run 'synvis arena' without --no-frames)")
    if not 1 <= frames_back <= 900:
        raise UserError(f"--frames must be in [1, 900], got {frames_back}")
    import pyarrow.parquet as pq

    table = pq.read_table(path, columns=["x", "y", "heading"])
    n = int(summary["robots"])
    poses = np.stack([table[c].to_numpy() for c in ("x", "y", "heading")], 1).reshape(-1, n, 3)
    onsets = [(int(r["frame"]), int(r["robot"])) for r in rows]
    from tqdm import tqdm

    with tqdm(total=frames_back, unit="frame", desc=f"replaying {len(onsets)} onsets",
              file=sys.stderr, disable=not sys.stderr.isatty()) as bar:
        fired = replay_onsets(replay_config(summary), poses, onsets, frames_back,
                              progress=lambda k: bar.update(1))
    with open(out / "counterfactual.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(("frame", "robot", "class", *SCENES))
        for (frame, robot), row, flags in zip(onsets, rows, fired):
            writer.writerow((frame, robot, row["class"], *(int(f) for f in flags)))
    return fired


def register(sub) -> None:
    """Add explain (and the other fidelity commands) to the synvis subcommands."""
    from runs.counterfactual import REPLAY_FRAMES

    ex = sub.add_parser("explain", help="what triggered each class of avoidance in a trial")
    ex.add_argument("dir", help="a 'synvis arena --out' folder")
    ex.add_argument("--rules", default="strict", help="the labelling rule set (strict, video)")
    ex.add_argument("--counterfactual", action="store_true",
                    help="replay the frames before each onset without the other robots and "
                         "with plain walls (needs frames.parquet)")
    ex.add_argument("--frames", type=int, default=REPLAY_FRAMES,
                    help=f"frames replayed before each onset (default {REPLAY_FRAMES})")
    ex.set_defaults(run=_cmd_explain)
