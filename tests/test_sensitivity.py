"""``synvis sensitivity``: the Morris design, its trials and its indices."""

import csv

import numpy as np
import pytest

import neural
from runs.fidelity import sensitivity
from runs.cli import main
from runs.experiments.trial import TrialConfig


def test_factors_per_model():
    dsn = {f.name for f in sensitivity.factors_for("lgmds+dsns")}
    lgmd2 = {f.name for f in sensitivity.factors_for("lgmd2")}
    assert {"comparison", "tracking", "dsn_k_sig", "wall_dark", "dummy"} <= dsn
    assert not lgmd2 & {"comparison", "tracking", "dsn_k_sig", "correlator_count"}
    assert {"lgmd_k_sig", "tau_delay_ms", "camera_noise", "dummy"} <= lgmd2


def test_design_points_are_valid_trials():
    base = TrialConfig(minutes=0.1)
    unit = sensitivity.design("lgmds+dsns", 3, seed=2)
    k = len(sensitivity.factors_for("lgmds+dsns"))
    assert unit.shape == (3 * (k + 1), k)
    configs = [sensitivity.point_config("lgmds+dsns", row, base) for row in unit]
    for config in configs:
        config.vision_params()  # every value inside its range
        assert 0.45 <= config.wall_dark <= 0.7 and 0.0 <= config.camera_noise <= 3.0
    assert {c.tracking for c in configs} <= {"literal", "rate_limit", "efference"}
    assert len({c.key for c in configs}) > len(configs) // 2


def test_the_dummy_factor_changes_nothing():
    base = TrialConfig(minutes=0.1)
    names = [f.name for f in sensitivity.factors_for("lgmd2")]
    row = np.full(len(names), 1 / 3)
    other = row.copy()
    other[names.index("dummy")] = 1.0
    assert sensitivity.point_config("lgmd2", row, base) == \
        sensitivity.point_config("lgmd2", other, base)


def test_sensitivity_command(tmp_path, capsys):
    out = tmp_path / "sens"
    assert main(["sensitivity", "--out", str(out), "--trajectories", "2", "--minutes", "0.2",
                 "--models", "lgmd2", "--workers", "1"]) == 0
    assert "Morris screening" in capsys.readouterr().out
    with open(out / "sensitivity.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    k = len(sensitivity.factors_for("lgmd2"))
    assert len(rows) == 2 * k and {r["output"] for r in rows} == {"sr1", "sr2"}
    assert all(float(r["mu_star"]) >= 0 for r in rows)
    with open(out / "points.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 2 * (k + 1)
    assert (out / "sensitivity.png").stat().st_size > 10_000
    # resumable like a table: every distinct trial is on disk (Morris may repeat a point)
    unit = sensitivity.design("lgmd2", 2, seed=1)
    base = TrialConfig(minutes=0.2, seed=1, speed_cm_s=10.0, robots=4)
    keys = {sensitivity.point_config("lgmd2", row, base).key
            for row in unit}
    assert {p.stem for p in (out / "trials").glob("*.json")} == keys


@pytest.mark.parametrize("argv, message", [
    (["sensitivity", "--out", "x", "--models", "lgmd3"], "unknown model 'lgmd3'"),
    (["sensitivity", "--out", "x", "--trajectories", "1"], "--trajectories must be in"),
    (["sensitivity", "--out", "x", "--profile", "fast"], "unknown profile 'fast'"),
])
def test_sensitivity_bad_input(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_vision_factors_reach_the_vision_system():
    base = TrialConfig(minutes=0.1)
    names = [f.name for f in sensitivity.factors_for("lgmds+dsns")]
    row = np.zeros(len(names))
    params = sensitivity.point_config("lgmds+dsns", row, base).vision_params()
    assert params.medulla.correlator_count == 2 and params.dsn.k_sig == pytest.approx(0.1)
    assert params.recognition.comparison == neural.COMPARISONS[0]
