"""``synvis table``: pooled rates, Wilson intervals, resume, pool versus Dask."""

import csv
import json
import math

import pytest

from runs.cli import main
from runs.execution.parallel import run_trials
from runs.fidelity.table import table_configs, table_rows, wilson
from runs.experiments.trial import TrialConfig

GRID = ["--robot-counts", "3", "--speeds", "10", "--minutes", "0.05"]


def _strip(summary):
    return {k: v for k, v in summary.items() if k != "wall_seconds"}


def test_wilson_interval():
    lo, hi = wilson(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    assert all(math.isnan(v) for v in wilson(0, 0))
    lo, hi = wilson(0, 5)
    assert lo == 0.0 and hi > 0.0


def test_rows_pool_counts_over_seeds():
    base = {"model": "lgmd2", "robots": 4, "speed_cm_s": 6.0, "minutes": 1.0, "wall_seconds": 1.0}
    counts = {"AP": 3, "CwP": 1, "ALR": 2, "ATR": 1, "CwR": 1}
    rows = table_rows([{**base, "counts": counts}, {**base, "counts": counts}])
    assert len(rows) == 1
    row = rows[0]
    assert row["AP"] == 6 and row["seeds"] == 2 and row["sr1"] == pytest.approx(6 / 8)
    assert row["sr2"] == pytest.approx(4 / 8)
    assert row["sr1_low"] < row["sr1"] < row["sr1_high"]


def test_table_command_writes_md_csv_png(tmp_path):
    out = tmp_path / "t"
    assert main(["table", *GRID, "--out", str(out), "--workers", "2"]) == 0
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert len(rows) == 3
    assert {r["model"] for r in rows} == {"lgmd2", "lgmd1+lgmd2", "lgmds+dsns"}
    for col in ("robots", "speed_cm_s", "AP", "CwP", "ALR", "ATR", "CwR", "sr1", "sr2",
                "sr1_low", "sr1_high", "sr2_low", "sr2_high"):
        assert col in rows[0]
    md = (out / "table.md").read_text()
    assert "LGMDs & DSNs" in md and "SR1" in md
    assert (out / "table.png").stat().st_size > 5000


def _default_profile_base():
    from runs.fidelity.profile import DEFAULT_PROFILE, load_profile

    profile = load_profile(DEFAULT_PROFILE)
    return TrialConfig(**profile["trial"], vision=tuple(profile["vision"].items()))


def test_interrupted_table_resumes_to_the_same_table(tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    assert main(["table", *GRID, "--out", str(full), "--workers", "1"]) == 0
    # an 'interrupted' run: only the first trial finished
    configs = table_configs(0.05, 1, robots=(3,), speeds=(10.0,), base=_default_profile_base())
    run_trials(configs[:1], part, workers=1)
    first = part / "trials" / f"{configs[0].key}.json"
    mtime = first.stat().st_mtime_ns
    assert main(["table", *GRID, "--out", str(part), "--workers", "1", "--resume"]) == 0
    assert first.stat().st_mtime_ns == mtime  # skipped, not re-run
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_seconds"} for r in rows]  # noqa: E731
    assert strip(csv.DictReader(open(full / "table.csv"))) == strip(
        csv.DictReader(open(part / "table.csv")))


def test_process_pool_and_dask_give_identical_summaries(tmp_path):
    distributed = pytest.importorskip("distributed")
    configs = [TrialConfig(minutes=0.05, robots=3, speed_cm_s=10.0, seed=s) for s in (1, 2)]
    pooled = run_trials(configs, tmp_path / "pool", workers=2)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        dasked = run_trials(configs, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert [_strip(s) for s in pooled] == [_strip(s) for s in dasked]
    for config in configs:
        on_disk = json.loads((tmp_path / "dask" / "trials" / f"{config.key}.json").read_text())
        assert _strip(on_disk) == _strip(dasked[configs.index(config)])
    assert not math.isnan(pooled[0]["frames"])


def test_table_bad_input(tmp_path, capsys):
    assert main(["table", "--out", str(tmp_path), "--models", "lgmd7", "--minutes", "0.01"]) == 2
    assert "lgmd7" in capsys.readouterr().err
    assert main(["table", "--out", str(tmp_path), "--scheduler", "tcp://127.0.0.1:1",
                 *GRID]) == 2
    assert "127.0.0.1:1" in capsys.readouterr().err


def test_first_seed_and_rule_sets(tmp_path):
    from runs.fidelity.table import RULES, run_table, table_configs

    configs = table_configs(minutes=0.1, seeds=2, first_seed=11, models=("lgmd2",),
                            robots=(4,), speeds=(10.0,))
    assert [c.seed for c in configs] == [11, 12]
    rows, files = run_table(tmp_path, minutes=0.2, seeds=1, workers=1, models=("lgmd2",),
                            robots=(4,), speeds=(10.0,), first_seed=5)
    with open(files["rules_csv"], newline="") as handle:
        every = list(csv.DictReader(handle))
    assert [r["rules"] for r in every] == list(RULES)
    with open(files["csv"], newline="") as handle:
        primary = next(csv.DictReader(handle))
    assert {k: v for k, v in every[0].items() if k != "rules"} == primary
    assert "under the rule set 'video'" in (tmp_path / "table.md").read_text()


def test_batches_share_a_render_call_hold_every_trial_once_and_balance_the_workers():
    from runs.execution.parallel import DSN_SHARE, plan_batches

    def cost(batch):  # robots, the DSN model's weighted as the planner weighs them
        return sum(c.robots * (1 + DSN_SHARE * (c.model == "lgmds+dsns")) for c in batch)

    configs = table_configs(60.0, 5)  # 60 trials, 4 and 7 robots
    odd = TrialConfig(minutes=30.0, seed=3)  # another frame count: a batch of its own
    batches = plan_batches([*configs, odd], workers=2, largest=8)
    assert sorted(c.key for b in batches for c in b) == sorted(c.key for c in [*configs, odd])
    assert all(1 <= len(b) <= 8 for b in batches)
    assert [odd] in batches
    table = [b for b in batches if b != [odd]]
    assert len(table) == 8  # 60 / 8 -> 8, a multiple of the workers
    # few vision and controller calls a frame: at most two runs of (model, speed) a batch
    assert max(len({(c.model, c.speed_cm_s) for c in b}) for b in table) <= 2
    # taken costliest first by whichever worker is free, the two finish together
    for seeds, largest in ((1, 12), (3, 12), (5, 8), (10, 12)):
        work = [0, 0]
        for batch in plan_batches(table_configs(60.0, seeds), workers=2, largest=largest):
            work[work.index(min(work))] += cost(batch)
        assert abs(work[0] - work[1]) <= 7 * (1 + DSN_SHARE), (seeds, work)
    one = plan_batches(table_configs(60.0, 1), workers=2)
    assert sorted(len(b) for b in one) == [6, 6]  # 12 trials: one batch a worker
    few = plan_batches(configs[:3], workers=2)
    assert sorted(len(b) for b in few) == [1, 2]


def test_batched_workers_give_each_trial_its_summary_alone(tmp_path):
    from runs.execution.parallel import run_one

    configs = [TrialConfig(minutes=0.05, robots=r, speed_cm_s=v, seed=s, model=m)
               for r, v, s, m in ((3, 10.0, 1, "lgmd2"), (2, 6.0, 2, "lgmds+dsns"),
                                  (3, 6.0, 3, "lgmds+dsns"), (4, 10.0, 4, "lgmd1+lgmd2"))]
    batched = run_trials(configs, tmp_path, workers=1)
    assert [_strip(s) for s in batched] == [_strip(run_one(c.to_dict())) for c in configs]
