"""Modelling profiles: the shipped ones load, bad ones fail with the value named,
and every vision command takes --profile."""

import json

import pytest

from runs.cli import main
from runs.fidelity.profile import DEFAULT_PROFILE, PROFILES, load_profile, profile_path, read_profile_file


def test_profiles_load_and_unknown_names_fail():
    assert PROFILES == ("literal", "calibrated")
    assert load_profile("literal") == {"trial": {}, "vision": {}}
    with pytest.raises(ValueError, match="unknown profile 'fast'"):
        load_profile("fast")


def test_profile_files_are_checked(tmp_path):
    bad = tmp_path / "p.toml"
    bad.write_text('[trial]\ntracking = "steady"\n')
    with pytest.raises(ValueError, match="tracking must be one of"):
        read_profile_file(bad)
    bad.write_text('[vision]\n"lgmd1.k_sig" = 0.3\n[extra]\n')
    with pytest.raises(ValueError, match="unknown table 'extra'"):
        read_profile_file(bad)


def test_calibrated_profile_is_the_default():
    assert DEFAULT_PROFILE == "calibrated"
    profile = load_profile("calibrated")
    assert profile["trial"]["tracking"] in ("literal", "rate_limit")
    assert "Never fitted to Table II" in profile_path("calibrated").read_text()


def test_profile_flag_on_the_commands(tmp_path, capsys):
    for name in PROFILES:
        out = tmp_path / name
        assert main(["arena", "--robots", "2", "--minutes", "0.02", "--profile", name,
                     "--out", str(out)]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["config"]["vision"] == load_profile(name)["vision"]
    assert main(["arena", "--minutes", "0.02", "--profile", "fast", "--out",
                 str(tmp_path / "x")]) == 2
    assert "unknown profile 'fast'" in capsys.readouterr().err
    for argv in (["openloop", "--pattern", "left", "--speed", "15", "--repeats", "1"],
                 ["angular", "--repeats", "1", "--speed", "15"]):
        assert main([*argv, "--profile", "literal", "--out", str(tmp_path / "o")]) == 0
