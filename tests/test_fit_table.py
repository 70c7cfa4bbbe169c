"""``synvis fit-table``: the space, the objectives, the study, the files, --confirm.

Tiny: rungs of 0.02-0.04 simulated minutes, one worker, one seed a rung."""

import csv
import json
import math
import pathlib
import re

import pytest

from runs.cli import main
from runs.experiments.trial import TrialConfig
from runs.fidelity import fit_table, fit_table_objectives as objectives, fit_table_report
from runs.fidelity import fit_table_space as space
from runs.fidelity import search_space, sensitivity
from runs.fidelity.profile import load_profile, read_profile_file
from runs.fidelity.table import PAPER_SR

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"
TINY = ["--rungs", "0.02", "0.04", "--round", "3", "--workers", "1"]


def _readme_blocks():
    """The README's paragraphs and table rows but those about the fit itself."""
    blocks, block = [], []
    for line in README.read_text().splitlines() + [""]:
        if line.startswith("|") or not line.strip():
            blocks += ["\n".join(block)] + ([line] if line.startswith("|") else [])
            block = []
        else:
            block.append(line)
    return [b for b in blocks if "fit-table" not in b and "fit to table ii" not in b.lower()]


def _readme_seeds() -> set[int]:
    """Every seed the README's experiments name: 'seed N', '--seed N', 'seeds A-B',
    '--seeds K --first-seed N' (N .. N + K - 1)."""
    seeds = set()
    for text in _readme_blocks():
        for a, b in re.findall(r"seeds? (\d+)(?:-| to )(\d+)", text):
            seeds |= set(range(int(a), int(b) + 1))
        seeds |= {int(n) for n in re.findall(r"(?:--)?seed[s =]+(\d+)", text)}
        for count, first in re.findall(r"--seeds (\d+) --first-seed (\d+)", text):
            seeds |= set(range(int(first), int(first) + int(count)))
    return seeds


def test_seeds_are_disjoint_from_every_seed_of_the_readme():
    used = _readme_seeds()
    assert {1, 11, 16, 20, 21, 101, 104} <= used  # the parser finds what is there
    rung_seeds = {s for k in range(9) for s in space.rung_seeds(k, space.RUNG_SEEDS)}
    assert rung_seeds <= set(space.TRAINING_SEEDS)
    assert not (set(space.TRAINING_SEEDS) | set(space.CONFIRM_SEEDS)) & used
    assert not set(space.TRAINING_SEEDS) & set(space.CONFIRM_SEEDS)
    assert not set(space.TRAINING_SEEDS) & set(range(16, 21))


def test_the_space_is_the_calibrations_and_the_screenings():
    names = [p.name for p in space.PARAMETERS]
    assert names[:len(search_space.PARAMETERS)] == [p.name for p in search_space.PARAMETERS]
    screened = {f.name: f for f in sensitivity.FACTORS}
    for p in space.PARAMETERS:
        if p.name in screened:
            f = screened[p.name]
            assert (p.kind, p.low, p.high, p.choices) == (f.kind, f.low, f.high, f.choices)
    added = {"tracking", "turn_limit_rad_s", "steer_gain", "texture", *space.APPEARANCE}
    assert added <= set(names)
    for _, values in space.starting_points():
        space.check(values)


def test_a_profile_round_trips_and_every_model_shares_it():
    values = space.values_from_profile(load_profile("calibrated"))
    assert space.profile(values)["vision"] == pytest.approx(
        {**load_profile("calibrated")["vision"],
         "lamina.inhibitory_sigma_px": 2 * values["excitatory_sigma_px"]})
    assert space.base_config(space.literal_values()).to_dict() == {
        **TrialConfig().to_dict(), "vision": search_space.to_profile(
            search_space.literal_values())["vision"]}
    configs = fit_table.table_configs(0.02, 1, base=space.base_config(values), first_seed=1001)
    assert len({(c.vision, c.tracking, c.steer_gain, c.wall_dark) for c in configs}) == 1
    assert space.fastest_turn(values) == 0.1  # calibrated: the rate limit
    assert space.fastest_turn({**values, "tracking": "literal", "steer_gain": 0.0}) == 0.0


def _summaries(rates):
    """Trials whose pooled rates are ``rates`` {(model, robots): (sr1, sr2)}, 1000 events."""
    out = []
    for (model, robots), (sr1, sr2) in rates.items():
        counts = {k: 0 for k in ("AP", "CwP", "ALR", "ATR", "CwR", "AN", "HwR", "HwP", "reflex")}
        counts.update(AP=round(1000 * sr1), CwP=1000 - round(1000 * sr1),
                      ALR=round(1000 * sr2), ATR=1000 - round(1000 * sr2))
        out.append({"model": model, "robots": robots, "speed_cm_s": 10.0, "minutes": 1.0,
                    "wall_seconds": 1.0, "counts": counts, "counts_by_rules": {"video": counts}})
    return out


def test_the_papers_rates_score_its_margin_and_no_distance():
    m = objectives.metrics(_summaries(PAPER_SR), "strict")
    assert m["rmse"] == pytest.approx(0.0)
    assert (m["margin_4"], m["margin_7"]) == pytest.approx((7.3, 15.4))
    assert m["margin"] == pytest.approx(11.35)
    assert objectives.constraints(0, {"strict": m, "video": m}) == pytest.approx(
        {"openloop_blind": 0.0, "sr2_floor": 5.0 - 67.8, "undefined_rates": 0.0})


def test_a_blinded_baseline_is_infeasible_not_a_win():
    rates = {**PAPER_SR, ("lgmd2", 4): (0.9, 0.0), ("lgmd1+lgmd2", 4): (0.9, 0.02)}
    m = objectives.metrics(_summaries(rates), "strict")
    assert m["margin_4"] == pytest.approx(87.3 - 2.0)
    c = objectives.constraints(0, {"strict": m})
    assert c["sr2_floor"] > 0 and not objectives.feasible(c)
    assert objectives.blind({"lgmd2": {"looming_10": 0.0, "looming_15": 0.0},
                             "lgmd1+lgmd2": {"looming_10": 0.0, "looming_15": 1.0}}) == 1
    assert not objectives.feasible(objectives.constraints(1, None))


def _candidate(number, margin, rmse, ok=True):
    m = {"margin": margin, "rmse": rmse}
    return {"number": number, "metrics": {r: m for r in objectives.RULES},
            "constraints": {"openloop_blind": 0.0 if ok else 1.0}}


def test_successive_halving_promotes_the_front_and_no_infeasible_point():
    pool = [_candidate(0, 5, 10), _candidate(1, 1, 30), _candidate(2, 9, 20),
            _candidate(3, 20, 5, ok=False), _candidate(4, 0, 40), _candidate(5, -3, 50)]
    assert [c["number"] for c in objectives.promote(pool, 3)] == [2, 0]
    assert objectives.pareto_ranks([(5, 10), (1, 30), (9, 20)]) == [0, 1, 0]


def test_the_knee_lies_between_the_best_margin_and_the_closest_fit():
    def record(n, margin, rmse):
        return {"number": n, "rung": 2, "feasible": True, "label": "", "values": {},
                "metrics": {r: {"margin": margin, "rmse": rmse} for r in objectives.RULES}}

    every = [record(0, 10, 30), record(1, 8, 12), record(2, 2, 10), record(3, 1, 40),
             {**record(4, 50, 1), "feasible": False}, {**record(5, 30, 2), "rung": 1}]
    points, feasible = fit_table_report.front(every, "strict")
    assert feasible and [r["number"] for r in points] == [0, 1, 2]
    assert fit_table_report.knee(points, "strict")["number"] == 1
    roles = {p["point"]: p["number"] for p in fit_table_report.chosen(every)}
    assert roles["best_margin_strict"] == 0 and roles["closest_fit_strict"] == 2


def test_two_study_objects_share_one_sqlite_study(tmp_path):
    url = f"sqlite:///{tmp_path / 'study.db'}"
    schedule = fit_table.Schedule()
    a = fit_table.open_study(url, "shared", 0, schedule)
    b = fit_table.open_study(url, "shared", 1, schedule)
    ta, tb = a.ask(), b.ask()
    assert ta.number != tb.number
    assert ta.user_attrs["label"] == "literal" and tb.user_attrs["label"] == "calibrated"
    a.tell(ta, [0.0, 0.0, 1.0, 1.0])
    b.tell(tb, [1.0, 1.0, 0.0, 0.0])
    assert len(a.get_trials(states=None)) == len(b.get_trials(states=None)) == 3
    assert len({t.number for t in a.trials if t.state.is_finished()}) == 2


def _feasible_everywhere(monkeypatch):
    """Tiny trials count too few events to rate; pass them so the later rungs run."""
    real = objectives.constraints

    def lenient(blinded, by_rules):
        return {**real(blinded, by_rules), "sr2_floor": 0.0, "undefined_rates": 0.0}

    monkeypatch.setattr(objectives, "constraints", lenient)


def _rows(path):
    lines = path.read_text().splitlines()
    assert "a fit to Table II" in lines[0]
    return list(csv.DictReader(lines[1:]))


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    out = tmp_path_factory.mktemp("fit")
    with pytest.MonkeyPatch.context() as monkeypatch:
        _feasible_everywhere(monkeypatch)
        assert main(["fit-table", "--out", str(out), "--trials", "3", *TINY]) == 0
    return out


def test_the_search_writes_the_front_and_spends_long_trials_on_few_points(searched):
    for name in ("front.csv", "candidates.csv", "front.png", "report.md", "chosen.json",
                 "provenance.json", "timing.csv", "study.db"):
        assert (searched / name).is_file(), name
    assert "a fit to Table II" in (searched / "report.md").read_text().splitlines()[0]
    assert "a fit to Table II" in json.loads((searched / "provenance.json").read_text())["note"]
    candidates = _rows(searched / "candidates.csv")
    assert [r["label"] for r in candidates] == ["literal", "calibrated", "capped, no turn"]
    # 3 candidates at the first rung, 1 (a third) at the second
    minutes = [json.loads(p.read_text())["minutes"] for p in (searched / "trials").iterdir()]
    assert (minutes.count(0.02), minutes.count(0.04)) == (36, 12)
    assert sorted(r["rung"] for r in candidates) == ["0", "0", "1"]
    front = _rows(searched / "front.csv")
    assert front and {r["rung"] for r in front} == {"1"}
    picks = json.loads((searched / "chosen.json").read_text())["points"]
    for pick in picks:
        toml = searched / "profiles" / f"{pick['point']}.toml"
        assert "a fit to Table II" in toml.read_text().splitlines()[0]
        assert read_profile_file(toml) == space.profile(pick["values"])


def test_running_again_continues_the_same_study(searched, capsys):
    capsys.readouterr()
    assert main(["fit-table", "--out", str(searched), "--trials", "1", *TINY]) == 0
    assert "the study holds 4" in capsys.readouterr().out
    numbers = [r["number"] for r in _rows(searched / "candidates.csv")]
    assert numbers == ["0", "1", "2", "3"]
    timing = _rows(searched / "timing.csv")
    assert [int(r["candidates"]) for r in timing] in ([3, 1], [1, 3])


def test_confirm_writes_a_held_out_table_a_point(searched, capsys):
    args = ["fit-table", "--out", str(searched), "--confirm", "--minutes", "0.02", "--seeds",
            "1", "--repeats", "1", "--workers", "1"]
    pick = json.loads((searched / "chosen.json").read_text())["points"][0]["point"]
    assert main([*args, "--points", pick]) == 0
    folder = searched / "confirm" / pick
    for name in ("table.md", "table.csv", "table_rules.csv", "table.png", "claims.json"):
        assert (folder / name).is_file(), name
    assert "a fit to Table II" in (folder / "table.md").read_text().splitlines()[0]
    seeds = {json.loads(p.read_text())["seed"] for p in (folder / "trials").iterdir()}
    assert seeds == {space.CONFIRM_SEEDS.start}
    claims = json.loads((folder / "claims.json").read_text())["claims"]
    assert len(claims) == 28
    report = (searched / "confirm" / "report.md").read_text()
    assert "a fit to Table II, held out" in report.splitlines()[0]
    assert "of 28 checks" in report
    # the same trial as synvis table --config gives, under the default profile
    table = searched / "table"
    assert main(["table", "--config", str(searched / "profiles" / f"{pick}.toml"),
                 "--minutes", "0.02", "--first-seed", "2001", "--models", "lgmd2",
                 "--robot-counts", "4", "--speeds", "6", "--workers", "1",
                 "--out", str(table)]) == 0
    [key] = [p.name for p in (table / "trials").iterdir()]
    assert (folder / "trials" / key).is_file()


@pytest.mark.parametrize("argv, needle", [
    (["--rungs", "6", "2"], "--rungs must be increasing"),
    (["--rungs", "0", "2"], "--rungs must be increasing"),
    (["--trials", "-1"], "--trials must be an int in [0, 100000], got -1"),
    (["--eta", "1"], "--eta must be an int in [2, 100], got 1"),
    (["--train-seeds", "11"], "--train-seeds must be an int in [1, 10], got 11"),
    (["--minutes", "5"], "--minutes is a setting of --confirm"),
    (["--confirm", "--trials", "5"], "--trials is a setting of the search"),
    (["--storage", "nope://x"], "--storage 'nope://x' cannot be opened"),
    (["--confirm"], "chosen.json"),
    (["--workers", "0"], "--workers must be an int in [1, 1024], got 0"),
])
def test_bad_input_is_one_line_before_any_work(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert main(["fit-table", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("synvis: error: ") and err.count("\n") == 1 and needle in err, err
    assert not out.exists()


def test_a_study_keeps_its_schedule_and_a_point_must_exist(searched, capsys):
    assert main(["fit-table", "--out", str(searched), "--rungs", "1", "2"]) == 2
    assert "was started with --rungs 0.02 0.04" in capsys.readouterr().err
    assert main(["fit-table", "--out", str(searched), "--confirm", "--points", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown point 'nope'" in err


def test_told_values_are_finite_where_a_rate_is_undefined():
    silent = _summaries(PAPER_SR)
    for s in silent:  # no event at all: every rate 0 / 0
        s["counts"] = s["counts_by_rules"]["video"] = {k: 0 for k in s["counts"]}
    m = objectives.metrics(silent, "strict")
    assert math.isnan(m["margin"]) and math.isnan(m["rmse"]) and m["undefined"] == 12
    assert objectives.constraints(0, {"strict": m})["undefined_rates"] == 12
    assert objectives.told(None) == [-100.0, -100.0, 100.0, 100.0]
