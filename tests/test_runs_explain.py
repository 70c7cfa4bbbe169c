"""Why each avoidance happened: onset columns, rule sets, replays, ``synvis explain``."""

import csv
import json
import shutil

import numpy as np
import pyarrow.parquet as pq
import pytest

import arena
from runs.experiments.arena_run import run_arena
from runs.cli import main
from runs.experiments.counterfactual import SCENES, replay_config, replay_onsets
from runs.fidelity.explain import CLASSES, load_onsets, summarise
from runs.experiments.trial import TrialConfig, run_trial

CONFIG = TrialConfig(robots=4, speed_cm_s=10.0, minutes=1.0, seed=3)


@pytest.fixture(scope="module")
def trial_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("arena")
    run_arena(CONFIG, out)
    return out


def _frames(out):
    t = pq.read_table(out / "frames.parquet").to_pydict()
    n = CONFIG.robots
    return {k: np.asarray(v).reshape(-1, n) for k, v in t.items()}


def test_onset_columns_agree_with_the_frame_records(trial_dir):
    _, rows = load_onsets(trial_dir)
    frames = _frames(trial_dir)
    assert len(rows) > 20
    for r in rows:
        f, i = int(r["frame"]), int(r["robot"])
        for name in ("LGMD1", "LGMD2", "DSN-R", "DSN-L"):
            window = frames[f"spikes_{name}"][max(f - 3, 0):f + 1, i].sum()
            assert int(r[f"window_{name}"]) == window, (f, i, name)
        if f >= 4:
            assert r["pattern_prev1"] == arena.PATTERN_NAMES[frames["pattern"][f - 4, i]]
        before = frames["state"][max(f - 29, 0):f, i]
        assert int(r["tracking_frames_1s"]) == (before == arena.TRACKING).sum()
        assert int(r["avoiding_frames_1s"]) == (before == arena.AVOIDING).sum()
        if r["near_robot"] != "-1":
            assert float(r["near_distance_m"]) > 0.039


def test_every_rule_set_is_counted_from_the_same_trial(trial_dir):
    summary = json.loads((trial_dir / "summary.json").read_text())
    assert set(summary["counts_by_rules"]) == set(arena.RULE_SET_NAMES)
    assert summary["counts_by_rules"]["strict"] == summary["counts"]
    with open(trial_dir / "events.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    video = {key: 0 for key in arena.COUNT_KEYS}
    for r in rows:
        video[r["cause_video"]] += 1
    assert video == summary["counts_by_rules"]["video"]
    assert summary["sr_by_rules"]["strict"][1] == pytest.approx(summary["sr2"])


def test_replay_reproduces_every_onset(trial_dir):
    summary, rows = load_onsets(trial_dir)
    frames = _frames(trial_dir)
    poses = np.stack([frames["x"], frames["y"], frames["heading"]], axis=-1)
    onsets = [(int(r["frame"]), int(r["robot"])) for r in rows[:40]]
    fired = replay_onsets(replay_config(summary), poses, onsets)
    assert fired.shape == (len(onsets), len(SCENES))
    assert fired[:, 0].all()  # as recorded: every onset fires again
    assert not fired[:, 3].all()  # with the robots and the texture gone, not all


def test_explain_command(trial_dir, capsys):
    assert main(["explain", str(trial_dir), "--counterfactual", "--frames", "30"]) == 0
    out = capsys.readouterr().out
    assert "replay: still fires without the other robots" in out
    stats = json.loads((trial_dir / "explain.json").read_text())
    assert set(stats) == set(CLASSES)
    assert (trial_dir / "explain.png").stat().st_size > 10_000
    with open(trial_dir / "counterfactual.csv", newline="") as handle:
        assert next(csv.reader(handle)) == ["frame", "robot", "class", *SCENES]
    assert main(["explain", str(trial_dir), "--rules", "video"]) == 0


@pytest.mark.parametrize("argv, message", [
    (["explain", "/nonexistent/dir"], "not found"),
    (["explain", ".", "--rules", "lenient"], "unknown rule set 'lenient'"),
])
def test_explain_bad_input(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1


def _copy(trial_dir, tmp_path):
    out = tmp_path / "copy"
    out.mkdir()
    for name in ("summary.json", "events.csv"):
        shutil.copy(trial_dir / name, out / name)
    return out


def _refused(out, capsys, *needles):
    assert main(["explain", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("synvis: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and "KeyError" not in err
    for needle in needles:
        assert needle in err, err
    assert not (out / "explain.json").exists() and not (out / "explain.png").exists()
    return err


def test_explain_refuses_events_that_disagree_with_the_summary(trial_dir, tmp_path, capsys):
    out = _copy(trial_dir, tmp_path)
    events = out / "events.csv"
    text = events.read_text()
    lines = text.splitlines(keepends=True)
    events.write_text("")
    _refused(out, capsys, f"{events} is empty")
    events.write_text("".join(lines[:-3]))  # the last rows lost
    _refused(out, capsys, str(events), f"but {out / 'summary.json'} counts",
             "different runs or truncated")
    events.write_text(text[:-25])  # cut in the middle of the last row
    _refused(out, capsys, str(events), f"line {len(lines)}")
    rows = list(csv.DictReader(open(trial_dir / "events.csv", newline="")))
    first = next(r for r in rows if r["event"] == "avoid")
    other = {"ALR": "ATR"}.get(first["cause"], "ALR")
    first["cause"] = other  # the same rows labelled by another run
    with open(events, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    summary = json.loads((out / "summary.json").read_text())
    _refused(out, capsys, f"holds {summary['counts'][other] + 1} {other} avoidances",
             f"counts {summary['counts'][other]}")


@pytest.mark.parametrize("column", ["event", "cause", "frame", "window_LGMD1"])
def test_explain_names_a_missing_column(trial_dir, tmp_path, capsys, column):
    out = _copy(trial_dir, tmp_path)
    rows = list(csv.DictReader(open(trial_dir / "events.csv", newline="")))
    with open(out / "events.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=[c for c in rows[0] if c != column],
                                extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    _refused(out, capsys, f"has no column {column!r}")


def test_explain_names_what_the_summary_lacks(trial_dir, tmp_path, capsys):
    out = _copy(trial_dir, tmp_path)
    summary = json.loads((out / "summary.json").read_text())
    del summary["counts"]
    (out / "summary.json").write_text(json.dumps(summary))
    _refused(out, capsys, f"{out / 'summary.json'} has no 'counts'")
    (out / "summary.json").write_text("[1, 2]")
    _refused(out, capsys, "summary.json")


def test_explain_without_replay_removes_an_older_replay(trial_dir, tmp_path, capsys):
    out = _copy(trial_dir, tmp_path)
    (out / "counterfactual.csv").write_text("frame,robot,class\n")  # an earlier --counterfactual
    (out / "notes.txt").write_text("mine")
    assert main(["explain", str(out)]) == 0
    assert not (out / "counterfactual.csv").exists()
    assert (out / "notes.txt").read_text() == "mine"
    assert "counterfactual.csv" not in capsys.readouterr().out


def test_summarise_counts_each_class():
    rows = [{"class": c, "window_LGMD1": "3", "window_LGMD2": "3", "window_DSN-R": "6",
             "window_DSN-L": "0", "pattern_prev1": "translation_right", "pattern_prev2": "",
             "pattern_prev3": "", "tracking_frames_1s": "5", "avoiding_frames_1s": "0",
             "max_turn_rate_1s": "0.5", "near_distance_m": "0.1", "near_bearing_deg": "-10",
             "near_closest_gap_m": "0.02"} for c in ("ATR", "ATR", "ALR")]
    stats = summarise(rows)
    assert stats["ATR"]["onsets"] == 2 and stats["AP"]["onsets"] == 0
    assert stats["ATR"]["translation_before"] == 1.0 and stats["ATR"]["near_miss_under_4cm"] == 1.0


def test_rate_limit_holds_the_tracking_turn():
    config = TrialConfig(robots=4, speed_cm_s=10.0, minutes=1.0, seed=3, tracking="rate_limit",
                         turn_limit_rad_s=0.1)
    result = run_trial(config)
    turns = [e["max_turn_rate_1s"] for e in result.explanations if e]
    assert turns and max(turns) <= 0.1 + 1e-9
    free = run_trial(CONFIG)
    assert max(e["max_turn_rate_1s"] for e in free.explanations if e) > 0.3


def test_tracking_setting_is_checked():
    with pytest.raises(ValueError, match="tracking must be one of"):
        TrialConfig(tracking="steady")
