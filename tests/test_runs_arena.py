"""Closed-loop trials and ``synvis arena`` / ``synvis demo`` end to end."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from runs.cli import main
from runs.experiments.trial import TrialConfig, run_trial

SHORT = dict(minutes=0.1, robots=4, speed_cm_s=10.0, seed=3)


def test_same_config_same_trial_bit_for_bit():
    a = run_trial(TrialConfig(**SHORT), records=True)
    b = run_trial(TrialConfig(**SHORT), records=True)
    assert a.counts == b.counts and a.events == b.events
    for key in a.records:
        np.testing.assert_array_equal(a.records[key], b.records[key])
    c = run_trial(TrialConfig(**{**SHORT, "seed": 4}), records=True)
    assert not np.array_equal(a.records["poses"], c.records["poses"])


_DIGEST = """
import hashlib
import neural
from runs.experiments.synthetic import make_clip
from runs.experiments.trial import TrialConfig, run_trial

digest = hashlib.sha1()
for model in neural.MODELS:
    run_trial(TrialConfig(model=model, robots=3, minutes=5 / 60, seed=2),
              observer=lambda trial: digest.update(trial.out.potentials.tobytes()))
general = neural.with_overrides(neural.VisionParams(), {
    "lamina.excitatory_size_px": 7, "lamina.inhibitory_size_px": 13,
    "retina.persistence_frames": 3, "medulla.correlator_count": 2})
vision = neural.VisionSystem(general, n_robots=1)
for frame in make_clip("looming", 20.0, seed=3):
    digest.update(vision.step(frame[None], record=0).potentials.tobytes())
print(digest.hexdigest())
"""


def test_trials_are_the_same_compiled_afresh_or_loaded_from_the_cache(tmp_path):
    # the first run after an install compiles the kernels in-process, every
    # later run loads them from the disk cache; both must give the same bits
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    digests = [subprocess.run([sys.executable, "-c", _DIGEST], env=env, capture_output=True,
                              text=True, check=True).stdout for _ in range(2)]
    assert digests[0] == digests[1] != ""


def test_records_and_counts_are_consistent():
    result = run_trial(TrialConfig(**SHORT), records=True)
    frames, n = result.frames, SHORT["robots"]
    assert result.records["potentials"].shape == (frames, n, 4)
    assert result.records["poses"].shape == (frames, n, 3)
    assert sum(result.counts.values()) == len(result.events)
    x, y = result.records["poses"][..., 0], result.records["poses"][..., 1]
    assert x.min() > 0 and x.max() < 0.70 and y.min() > 0 and y.max() < 0.55


def test_arena_command_writes_summary_and_events(tmp_path, capsys):
    out = tmp_path / "a"
    assert main(["arena", "--model", "lgmd2", "--robots", "3", "--speed", "6", "--minutes",
                 "0.1", "--seed", "2", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("model", "robots", "speed_cm_s", "minutes", "seed", "frames", "wall_seconds",
                "counts", "sr1", "sr2"):
        assert key in summary
    assert summary["model"] == "lgmd2" and summary["robots"] == 3 and summary["frames"] == 180
    assert {"AP", "CwP", "ALR", "ATR", "CwR"} <= set(summary["counts"])
    rows = list(csv.DictReader(open(out / "events.csv")))
    with open(out / "events.csv") as handle:
        assert next(csv.reader(handle))[:4] == ["frame", "robot", "event", "cause"]
    assert len(rows) == sum(summary["counts"].values())
    import pyarrow.parquet as pq

    frames = pq.read_table(out / "frames.parquet")
    assert frames.num_rows == 180 * 3
    assert "SR1" in capsys.readouterr().out


def test_arena_without_frames_removes_older_frames(tmp_path, capsys):
    out = tmp_path / "a"
    args = ["arena", "--robots", "2", "--minutes", "0.05", "--out", str(out)]
    assert main(args) == 0
    assert (out / "frames.parquet").is_file()
    (out / "notes.txt").write_text("mine")
    assert main([*args, "--seed", "4", "--no-frames"]) == 0
    assert not (out / "frames.parquet").exists()  # it held the frames of seed 0
    assert json.loads((out / "summary.json").read_text())["seed"] == 4
    assert (out / "notes.txt").read_text() == "mine"
    assert "frames.parquet" not in capsys.readouterr().out.splitlines()[-1]


def test_arena_config_file(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text('robots = 2\nminutes = 0.05\n[trial]\ntexture = "checkers"\n'
                      '[vision]\n"lgmd1.k_sig" = 0.5\n')
    out = tmp_path / "o"
    assert main(["arena", "--config", str(config), "--out", str(out), "--seed", "5"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robots"] == 2 and summary["seed"] == 5
    assert summary["config"]["texture"] == "checkers"
    # the file's overrides go over the default profile's
    from runs.fidelity.profile import DEFAULT_PROFILE, load_profile

    profile = load_profile(DEFAULT_PROFILE)
    assert summary["config"]["vision"] == {**profile["vision"], "lgmd1.k_sig": 0.5}
    assert summary["config"]["tracking"] == profile["trial"].get("tracking", "literal")


@pytest.mark.parametrize("argv, needle", [
    (["--model", "lgmd9"], "lgmd9"),
    (["--robots", "0"], "--robots must"),
    (["--speed", "-3"], "--speed must"),
    (["--texture", "plaid"], "plaid"),
    (["--config", "/nonexistent/x.toml"], "x.toml"),
])
def test_arena_bad_input_is_one_line(tmp_path, capsys, argv, needle):
    assert main(["arena", "--out", str(tmp_path / "o"), "--minutes", "0.01", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("synvis: error:") and "\n" not in err and needle in err
    assert not (tmp_path / "o" / "summary.json").exists()


def test_config_file_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("robotz = 3\n")
    assert main(["arena", "--config", str(bad), "--out", str(tmp_path)]) == 2
    assert "robotz" in capsys.readouterr().err
    bad.write_text('[vision]\n"lgmd1.nope" = 1\n')
    assert main(["arena", "--config", str(bad), "--out", str(tmp_path)]) == 2
    assert "lgmd1.nope" in capsys.readouterr().err
    bad.write_text("robots = [\n")
    assert main(["arena", "--config", str(bad), "--out", str(tmp_path)]) == 2
    assert "bad.toml" in capsys.readouterr().err


def test_demo_runs(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "d")]) == 0
    out = capsys.readouterr().out
    assert "SR1" in out and "SR2" in out
    assert (tmp_path / "d" / "summary.json").is_file()


def test_the_field_of_view_has_one_source():
    from runs.experiments.trial import Trial

    config = TrialConfig(robots=2, minutes=0.01, field_of_view_deg=90.0)
    trial = Trial(config)
    assert trial.camera.fov_deg == trial.arena_config.field_of_view_deg == 90.0
    assert config.camera().fov_deg == 90.0
    trial.step()
    default = Trial(TrialConfig(robots=2, minutes=0.01))
    assert default.camera.fov_deg == default.arena_config.field_of_view_deg == 70.0
