"""The open-loop claims, the bank they are checked on, and ``synvis calibrate``."""

import concurrent.futures as cf
import csv
import json

import numpy as np
import pytest

import neural
from runs.fidelity import search_space
from runs.fidelity.bank import BankSpec, course_list, render_bank
from runs.fidelity.calibrate import best, evaluate_candidates, family_score, score, search
from runs.fidelity.claims import claim_names, evaluate, run_bank, tracking_limit
from runs.cli import main
from runs.fidelity.profile import read_profile_file

SMALL = BankSpec(repeats=1, speeds_cm_s=(3.0, 15.0), crossings_m=(0.175,),
                 angles_deg=(-30, 0, 30), run_speeds_cm_s=(10.0,), turn_rates_rad_s=(0.05, 0.857),
                 approach_speeds_cm_s=(10.0,), approach_angles_deg=(0, 30))


@pytest.fixture(scope="module")
def bank():
    return render_bank(SMALL)


def test_own_approach_ends_with_the_shell_at_the_wall():
    from runs.fidelity.bank import _approach
    from runs.experiments.openloop import Scene

    scene = Scene()
    poses, _, lengths = _approach(scene, 10.0, 30.0, SMALL, np.random.default_rng(0), 15)
    end = poses[0, -1]
    assert end[0] == pytest.approx(scene.arena_width_m - scene.robot_radius_m)
    assert end[2] == pytest.approx(np.radians(30.0))
    step = np.diff(poses[0, :, :2], axis=0)
    assert np.allclose(np.hypot(*step.T)[:-1], 0.1 / 30)  # 10 cm/s along the heading
    assert lengths[0] == poses.shape[1]


def test_bank_holds_every_course_once(bank):
    assert [c.name for c in bank] == [name for name, *_ in course_list(SMALL)]
    for course in bank:
        assert course.frames.dtype == np.uint8 and course.frames.shape[2:] == (72, 99)
        assert course.frames.shape[0] == course.length.max()
    # the bank is a function of its spec
    again = render_bank(SMALL)
    assert all(np.array_equal(a.frames, b.frames) for a, b in zip(bank, again))


def test_run_bank_equals_each_course_on_its_own(bank):
    params = neural.VisionParams()
    grouped = run_bank(bank, params)
    for course in bank[:6] + bank[-3:]:
        vision = neural.VisionSystem(params, course.frames.shape[1])
        counts = np.zeros((course.frames.shape[1], 4), np.int64)
        for t in range(course.frames.shape[0]):
            out = vision.step(course.frames[t])
            counted = (t >= course.count_from) & (t < course.length)
            counts += out.spikes * counted[:, None]
        np.testing.assert_array_equal(grouped[course.name][0], counts, err_msg=course.name)


def test_literal_claims(bank):
    results = run_bank(bank, neural.VisionParams())
    claims = evaluate(results, SMALL, "literal")
    assert list(claims) == claim_names(SMALL)
    for name in ("looming_slow_silent", "dsn_silent_in_depth", "recession_lgmd2_quiet",
                 "translation_15_17.5cm", "angular_direct_to_lgmds", "still_silent",
                 "own_wall_approach_collision"):
        assert claims[name][0], (name, claims[name])
    assert not claims["translation_3_17.5cm"][0]  # the DSNs miss slow crossings
    assert not claims["own_turn_lgmds_silent"][0]  # Eq. 13's fastest turn fires the LGMDs
    # a rate limit is the fastest rate of the ladder where the LGMDs stay quiet
    assert tracking_limit(results, SMALL, "rate_limit") == 0.05
    assert evaluate(results, SMALL, "rate_limit")["own_turn_lgmds_silent"][0]
    for holds, margin in claims.values():
        assert holds == (margin > 0) or margin == 0


def test_score_weighs_each_claim_once():
    from runs.fidelity.calibrate import family_score
    from runs.fidelity.claims import claim_families

    names = claim_names(BankSpec())  # 12 crossing checks: one claim
    families = claim_families(names)
    assert families["translation"] == [n for n in names if n.startswith("translation_")]
    assert families["switch"] == ["switch_translation_no_collision",
                                  "switch_angular_no_collision", "switch_looming_collision"]
    assert sum(len(v) for v in families.values()) == len(names)
    every = {n: (True, 0.0) for n in names}
    assert family_score(every) == len(families)
    # one switch check outweighs a crossing check, and margins only break ties
    no_switch = {**every, "switch_looming_collision": (False, -1.0)}
    no_crossing = {**every, names[0]: (False, -1.0)}
    assert score(no_crossing) > score(no_switch)
    assert score(every) - family_score(every) < 1 / 12


def test_literal_point_is_the_default_vision_system():
    values = search_space.literal_values()
    search_space.check(values)
    assert search_space.vision_params(values) == neural.VisionParams()
    assert search_space.to_profile(values)["trial"] == {"tracking": "literal"}


def test_search_is_deterministic_and_starts_from_literal():
    spec = {"repeats": 1, "speeds_cm_s": (3.0, 15.0), "crossings_m": (0.175,),
            "angles_deg": (-30, 0, 30), "run_speeds_cm_s": (10.0,),
            "turn_rates_rad_s": (0.05, 0.857), "approach_speeds_cm_s": (10.0,),
            "approach_angles_deg": (0,)}
    runs = []
    for _ in range(2):
        with cf.ThreadPoolExecutor(1) as pool:
            runs.append(search(3, 7, BankSpec(**spec), pool))
    assert runs[0] == runs[1]
    literal = search_space.literal_values()
    first = runs[0][0]
    assert {k: v for k, v in first["values"].items() if k != "tracking"} == \
        {k: v for k, v in literal.items() if k != "tracking"}
    assert best(runs[0]) in runs[0]
    direct = evaluate_candidates(spec, [runs[0][1]["values"]])[0]
    assert direct["claims"] == runs[0][1]["claims"]
    # the tracking option is measured: the rate limit only where it meets more claims
    for r in runs[0]:
        held = {o: family_score(c) for o, c in r["claims_by_tracking"].items()}
        assert (r["tracking"] == "rate_limit") == (held["rate_limit"] > held["literal"])


def test_calibrate_command(tmp_path, capsys):
    out = tmp_path / "cal"
    assert main(["calibrate", "--out", str(out), "--trials", "3", "--repeats", "1",
                 "--workers", "1"]) == 0
    assert "open-loop claims" in capsys.readouterr().out
    profile = read_profile_file(out / "profile.toml")  # loadable as a profile or --config
    assert profile["vision"]["recognition.comparison"] in neural.COMPARISONS
    report = (out / "report.md").read_text()
    assert "Which claims cannot hold together" in report
    with open(out / "candidates.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 3 and rows[0]["number"] == "0"
    assert (out / "claims.png").stat().st_size > 10_000


def test_calibrate_without_a_check_leaves_it_out_of_the_objective_only(tmp_path):
    out = tmp_path / "cal"
    assert main(["calibrate", "--out", str(out), "--trials", "3", "--repeats", "1",
                 "--workers", "1", "--without", "own_run_dsns_silent"]) == 0
    records = json.loads((out / "candidates.json").read_text())
    for r in records:
        claims = {k: tuple(v) for k, v in r["claims"].items()}
        assert "own_run_dsns_silent" in claims  # still reported
        kept = {k: v for k, v in claims.items() if k != "own_run_dsns_silent"}
        assert r["score"] == pytest.approx(score(kept))
    assert "left out own_run_dsns_silent" in (out / "report.md").read_text()
    first = (out / "profile.toml").read_text().splitlines()[0]
    assert "--without own_run_dsns_silent" in first and "not the shipped" in first


@pytest.mark.parametrize("argv, message", [
    (["calibrate", "--out", "x", "--without", "own_run"], "--without: unknown"),
    (["calibrate", "--out", "x", "--without", "own_run_dsns_silent", "own_run_dsns_silent"],
     "--without lists 'own_run_dsns_silent' twice"),
    (["calibrate", "--out", "/proc/nope", "--trials", "2"], "cannot write to --out"),
    (["calibrate", "--out", "x", "--trials", "0"], "--trials must be in"),
    (["calibrate", "--out", "x", "--repeats", "0"], "repeats must be an int"),
])
def test_calibrate_bad_input(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_every_model_must_confirm_fast_looming(bank):
    """The LGMDs' parameters serve all three models: an LGMD that cannot fire
    twice a frame leaves LGMD2 alone below N_sp = 6 spikes in 4 frames."""
    from runs.fidelity.claims import BASELINE_COURSES

    looming = [c for c in bank if c.name in BASELINE_COURSES]
    assert [c.name for c in looming] == ["looming_15"]
    for k_sp, holds in ((4.0, True), (1.3, False)):
        values = {**search_space.literal_values(), "lgmd_k_sp": k_sp}
        results = run_bank(bank, search_space.vision_params(values))
        baselines = {m: run_bank(looming, search_space.vision_params(values, m))
                     for m in ("lgmd1+lgmd2", "lgmd2")}
        claims = evaluate(results, SMALL, "literal", baselines)
        assert claims["switch_looming_collision"][0] == holds, k_sp
