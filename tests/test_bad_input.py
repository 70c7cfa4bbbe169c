"""Every bad value is one line naming the key and the value, exit 2, before any work,
whether it came from a flag or from a --config file."""

import json
import pathlib

import pytest

from runs.cli import main

UNWRITABLE = "/proc/synvis-test"  # even root cannot make a folder here


def _toml(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return str(path)


CASES = [
    # (argv, a needle the one line must hold); {tmp} is the test's folder, {file} a plain file
    (["table", "--out", "{file}"], "is a file"),
    (["table", "--out", "{file}/sub"], "{file}/sub"),
    (["table", "--out", UNWRITABLE], UNWRITABLE),
    (["arena", "--out", UNWRITABLE, "--minutes", "0.05"], UNWRITABLE),
    (["arena", "--out", "{tmp}/a", "--minutes", "0.05", "--rerun", UNWRITABLE + "/x.rrd"],
     "--rerun"),
    (["arena", "--out", "{tmp}/a", "--minutes", "0.05", "--rerun", "{tmp}/x.txt"], "x.txt"),
    (["arena", "--out", "{tmp}/a", "--minutes", "0.05", "--video", UNWRITABLE + "/x.mp4"],
     "--video"),
    (["demo", "--out", "{file}"], "is a file"),
    (["openloop", "--pattern", "looming", "--out", UNWRITABLE], UNWRITABLE),
    (["angular", "--out", "{tmp}/o", "--rerun", UNWRITABLE + "/x.rrd"], "--rerun"),
    (["sensitivity", "--out", UNWRITABLE], UNWRITABLE),
    (["calibrate", "--out", UNWRITABLE, "--trials", "1"], UNWRITABLE),
    (["bench", "neural", "--json", UNWRITABLE + "/b.json"], "--json"),
    (["table", "--out", "{tmp}/t", "--config", "robots = 7"], "robot_counts"),
    (["table", "--out", "{tmp}/t", "--config", "speed_cm_s = 10"], "speeds"),
    (["table", "--out", "{tmp}/t", "--config", "seed = 5"], "first_seed"),
    (["table", "--out", "{tmp}/t", "--config", 'model = "lgmd2"'], "models"),
    (["table", "--out", "{tmp}/t", "--config", 'speeds = "fast"'], "'fast'"),
    (["table", "--out", "{tmp}/t", "--config", 'workers = "two"'], "'two'"),
    (["table", "--out", "{tmp}/t", "--config", 'models = "lgmd2"'], "'lgmd2'"),
    (["table", "--out", "{tmp}/t", "--config", "seeds = 0"], "seeds"),
    (["arena", "--out", "{tmp}/a", "--config", 'robots = "four"'], "'four'"),
    (["table", "--out", "{tmp}/t", "--robot-counts", "1000"], "1000"),
    (["table", "--out", "{tmp}/t", "--robot-counts", "0"], "--robot-counts must"),
    (["table", "--out", "{tmp}/t", "--speeds", "-3"], "-3"),
    (["table", "--out", "{tmp}/t", "--workers", "0"], "--workers must"),
    (["table", "--out", "{tmp}/t", "--scheduler", "notanaddress"], "notanaddress"),
    (["sensitivity", "--out", "{tmp}/s", "--workers", "0"], "workers"),
    (["calibrate", "--out", "{tmp}/c", "--scheduler", "nowhere"], "nowhere"),
    (["bench", "loop", "--frames", "0"], "--frames"),
    (["bench", "neural", "--seconds", "0"], "--seconds"),
    (["openloop", "--pattern", "looming", "--speed", "0.001", "--out", "{tmp}/o"], "0.001"),
    (["arena", "--out", "{tmp}/a", "--config", '[vision]\n"lgmd1.k_sig" = -1'], "lgmd1.k_sig"),
    (["arena", "--out", "{tmp}/a", "--config",
      '[vision]\n"medulla.correlator_spacing_px" = 1.5'], "1.5"),
    (["table", "--out", "{tmp}/t", "--config", '[vision]\n"recognition.window_frames" = 4.0'],
     "window_frames"),
    (["arena", "--out", "{tmp}/a", "--config", '[vision]\n"dsn.delta_c" = 1.0'], "delta_c"),
    (["arena", "--out", "{tmp}/a", "--model", "lgmd3"], "--model must be one of"),
    (["video", "{tmp}/missing.mp4", "--out", "{tmp}/v"], "missing.mp4"),
    (["arena", "--out", "{tmp}/a", "--config", "{tmp}/none.toml"], "none.toml"),
    (["arena", "--out", "{tmp}/a", "--rerun", "{tmp}/r.rrd", "--rerun-window", "soon"], "soon"),
    (["arena", "--out", "{tmp}/a", "--rerun", "{tmp}/r.rrd", "--rerun-every", "0"],
     "--rerun-every"),
    (["arena", "--out", "{tmp}/a", "--rerun", "{tmp}/r.rrd", "--rerun-robot", "9"],
     "--rerun-robot"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--rerun", "{tmp}/r.rrd",
      "--rerun-every", "0"], "--rerun-every"),
    (["video", "{file}", "--out", "{tmp}/v", "--fps", "0"], "--fps must"),
]

# A grid that names one value twice would run one trial and count it twice.
_GRID = ["table", "--out", "{tmp}/t", "--minutes", "0.05", "--workers", "1"]
DUPLICATES = [
    ([*_GRID, "--models", "lgmd2", "lgmd2", "--robot-counts", "4", "--speeds", "10"],
     "--models lists 'lgmd2' twice"),
    ([*_GRID, "--models", "lgmd2", "--robot-counts", "4", "--speeds", "10", "10"],
     "--speeds lists 10 twice"),
    ([*_GRID, "--models", "lgmd2", "--robot-counts", "4", "--speeds", "10", "6", "10.0"],
     "--speeds lists 10 twice"),
    ([*_GRID, "--models", "lgmd2", "--robot-counts", "3", "3", "--speeds", "10"],
     "--robot-counts lists 3 twice"),
    ([*_GRID, "--config", 'models = ["lgmd2", "lgmd2"]\nrobot_counts = [4]\nspeeds = [10]'],
     "error: models lists 'lgmd2' twice"),
    ([*_GRID, "--config", 'models = ["lgmd2"]\nrobot_counts = [4]\nspeeds = [10, 10.0]'],
     "error: speeds lists 10 twice"),
    ([*_GRID, "--config", 'models = ["lgmd2"]\nrobot_counts = [4, 4]\nspeeds = [10]'],
     "error: robot_counts lists 4 twice"),
    (["sensitivity", "--out", "{tmp}/s", "--minutes", "0.02", "--trajectories", "2",
      "--workers", "1", "--models", "lgmd2", "lgmd2"], "--models lists 'lgmd2' twice"),
]

# A value typed as a flag is named as the flag; from a --config file, as its key.
NAMES = [
    (["arena", "--out", "{tmp}/a", "--speed", "99999"], "--speed must"),
    (["arena", "--out", "{tmp}/a", "--robots", "0"], "--robots must"),
    (["arena", "--out", "{tmp}/a", "--minutes", "0"], "--minutes must"),
    (["arena", "--out", "{tmp}/a", "--seed", "-1"], "--seed must"),
    (["arena", "--out", "{tmp}/a", "--texture", "plaid"], "--texture must"),
    (["arena", "--out", "{tmp}/a", "--config", "speed_cm_s = 99"], "error: speed_cm_s must"),
    (["arena", "--out", "{tmp}/a", "--config", "speed = 99"], "error: speed must"),
    (["table", "--out", "{tmp}/t", "--first-seed", "-1"], "--first-seed must"),
    (["table", "--out", "{tmp}/t", "--seeds", "0"], "--seeds must"),
    (["table", "--out", "{tmp}/t", "--minutes", "0"], "--minutes must"),
    (["table", "--out", "{tmp}/t", "--models", "lgmd3"], "--models: unknown model 'lgmd3'"),
    (["table", "--out", "{tmp}/t", "--speeds", "99"], "--speeds must"),
    (["table", "--out", "{tmp}/t", "--config", "first_seed = -1"], "error: first_seed must"),
    (["table", "--out", "{tmp}/t", "--config", 'scheduler = "nowhere"'], "error: scheduler must"),
    (["table", "--out", "{tmp}/t", "--config", "minutes = 0"], "error: minutes must"),
    (["table", "--out", "{tmp}/t", "--config", 'models = ["lgmd3"]'],
     "error: models: unknown model 'lgmd3'"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--repeats", "0"],
     "--repeats must"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--seed", "-1"], "--seed must"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--speed", "999"], "--speed must"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--stop-gap", "99"],
     "--stop-gap must"),
    (["openloop", "--pattern", "looming", "--out", "{tmp}/o", "--model", "lgmd3"],
     "--model must"),
    (["openloop", "--pattern", "spiral", "--out", "{tmp}/o"], "--pattern: unknown pattern"),
    (["angular", "--out", "{tmp}/o", "--repeats", "0"], "--repeats must"),
    (["angular", "--out", "{tmp}/o", "--speed", "0"], "--speed must"),
    (["sensitivity", "--out", "{tmp}/s", "--trajectories", "0"], "--trajectories must"),
    (["sensitivity", "--out", "{tmp}/s", "--minutes", "0"], "--minutes must"),
    (["sensitivity", "--out", "{tmp}/s", "--robots", "0"], "--robots must"),
    (["sensitivity", "--out", "{tmp}/s", "--speed", "99"], "--speed must"),
    (["sensitivity", "--out", "{tmp}/s", "--seed", "-1"], "--seed must"),
    (["sensitivity", "--out", "{tmp}/s", "--models", "lgmd3"], "--models: unknown model"),
    (["calibrate", "--out", "{tmp}/c", "--repeats", "0"], "--repeats must"),
    (["video", "{file}", "--out", "{tmp}/v", "--model", "lgmd3"], "--model must"),
]
CASES += DUPLICATES + NAMES


@pytest.mark.parametrize("argv, needle", CASES, ids=[" ".join(a[:1] + a[-2:]) for a, _ in CASES])
def test_bad_input_is_one_line_before_any_work(tmp_path, capsys, argv, needle):
    plain = tmp_path / "plain.txt"
    plain.write_text("keep me")
    args = [a.format(tmp=tmp_path, file=plain) for a in argv]
    if "--config" in args:
        at = args.index("--config") + 1
        if not args[at].endswith(".toml"):
            args[at] = _toml(tmp_path, args[at])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("synvis: error: ") and err.count("\n") == 1, err
    assert needle.format(tmp=tmp_path, file=plain) in err, err
    assert plain.read_text() == "keep me"
    made = [p for p in tmp_path.rglob("*") if p.name not in ("plain.txt", "bad.toml")]
    assert not made  # no work done: no trial, no figure, no probe, no folder left behind


def test_resume_over_a_damaged_trial_file_runs_it_again(tmp_path, capsys):
    args = ["table", "--minutes", "0.05", "--models", "lgmd2", "--robot-counts", "4",
            "--speeds", "6", "--workers", "1", "--out", str(tmp_path)]
    assert main(args) == 0
    first = (tmp_path / "table.csv").read_bytes()
    trial = next((tmp_path / "trials").glob("*.json"))
    for damage in (b"", b'{"counts": '):
        trial.write_bytes(damage)
        capsys.readouterr()
        assert main([*args, "--resume"]) == 0
        err = capsys.readouterr().err
        assert "warning" in err and str(trial) in err
        assert json.loads(trial.read_text())["counts"]  # computed again and rewritten
        assert (tmp_path / "table.csv").read_bytes() == first


def test_results_are_byte_identical_and_files_share_a_mode(tmp_path):
    args = ["table", "--minutes", "0.05", "--models", "lgmd2", "--robot-counts", "4",
            "--speeds", "6", "--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    for name in ("table.csv", "table_rules.csv", "table.md"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert "wall_seconds" in (tmp_path / "a" / "timing.csv").read_text()
    modes = {p.stat().st_mode & 0o777 for p in pathlib.Path(tmp_path / "a").rglob("*")
             if p.is_file()}
    assert len(modes) == 1, modes


SYNTAX = [
    (["arena", "--out", "{tmp}/a", "--robots", "four"], "invalid int value: 'four'"),
    (["table", "--out", "{tmp}/t", "--minutes", "soon"], "invalid float value: 'soon'"),
    (["arena", "--minutes", "1"], "required: --out"),
    (["nosuch"], "invalid choice: 'nosuch'"),
    (["fit-table", "--out", "{tmp}/f", "--rungs"], "--rungs"),
]


@pytest.mark.parametrize("argv, needle", SYNTAX, ids=[" ".join(a[:2]) for a, _ in SYNTAX])
def test_a_bad_command_line_is_one_line_too(tmp_path, capsys, argv, needle):
    # argparse's own errors (a wrong type, a missing flag) as every other bad input:
    # one line naming the value, exit 2, no usage block and nothing made
    with pytest.raises(SystemExit) as stop:
        main([a.format(tmp=tmp_path) for a in argv])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("synvis") and ": error: " in err and err.count("\n") == 1, err
    assert needle in err and "--help" in err, err
    assert not list(tmp_path.iterdir())
