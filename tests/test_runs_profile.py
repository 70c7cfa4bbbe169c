"""Modelling profiles: the shipped ones load, bad ones fail with the value named."""

import pytest


def test_profiles_load_and_unknown_names_fail():
    from runs.profile import PROFILES, load_profile, read_profile_file

    assert PROFILES[0] == "literal" and load_profile("literal") == {"trial": {}, "vision": {}}
    with pytest.raises(ValueError, match="unknown profile 'fast'"):
        load_profile("fast")


def test_profile_files_are_checked(tmp_path):
    from runs.profile import read_profile_file

    bad = tmp_path / "p.toml"
    bad.write_text('[trial]\ntracking = "steady"\n')
    with pytest.raises(ValueError, match="tracking must be one of"):
        read_profile_file(bad)
    bad.write_text('[vision]\n"lgmd1.k_sig" = 0.3\n[extra]\n')
    with pytest.raises(ValueError, match="unknown table 'extra'"):
        read_profile_file(bad)
