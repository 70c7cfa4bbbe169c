"""Every JSON file the commands write is strict JSON: null, never NaN or Infinity."""

import json
import math

import numpy as np
import pytest

from runs.cli import main
from runs.outputs import dumps_json
from runs.experiments.synthetic import make_clip
from runs.experiments.video import write_gray_video


def _strict(text):
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_dumps_json_writes_null_for_every_non_finite_float():
    data = {"nan": math.nan, "inf": [math.inf, -math.inf], "np": np.float64("nan"),
            "np32": np.float32(1.5), "int": np.int64(3), "flag": np.bool_(True),
            "array": np.array([1.0, np.nan]), "pair": (1, 2.5), "nested": {"x": [{"y": math.nan}]}}
    back = _strict(dumps_json(data))
    assert back == {"nan": None, "inf": [None, None], "np": None, "np32": 1.5, "int": 3,
                    "flag": True, "array": [1.0, None], "pair": [1, 2.5],
                    "nested": {"x": [{"y": None}]}}


def test_dumps_json_keeps_the_format_of_finite_data():
    data = {"b": [1, 2.5, np.float64(0.1)], "a": {"z": None, "y": "text"}}
    plain = {"b": [1, 2.5, 0.1], "a": {"z": None, "y": "text"}}
    for options in ({}, {"indent": 1}, {"indent": 1, "sort_keys": True}, {"indent": 2}):
        assert dumps_json(data, **options) == json.dumps(plain, **options)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """Every command that writes JSON, run cheaply into one folder each."""
    root = tmp_path_factory.mktemp("json")
    arena_dir = root / "arena"
    # one robot in 3 s: some avoidance classes have no onset, whose shares are NaN
    assert main(["arena", "--robots", "1", "--minutes", "0.05", "--no-frames",
                 "--out", str(arena_dir)]) == 0
    assert main(["explain", str(arena_dir)]) == 0
    assert main(["table", "--minutes", "0.05", "--models", "lgmd2", "--robot-counts", "1",
                 "--speeds", "10", "--workers", "1", "--out", str(root / "table")]) == 0
    clip = root / "clip.avi"
    write_gray_video(clip, make_clip("looming", 20.0)[:20])
    assert main(["video", str(clip), "--out", str(root / "video")]) == 0
    assert main(["calibrate", "--trials", "1", "--repeats", "1", "--workers", "1",
                 "--out", str(root / "calibrate")]) == 0
    assert main(["sensitivity", "--trajectories", "2", "--minutes", "0.02", "--models", "lgmd2",
                 "--workers", "1", "--out", str(root / "sensitivity")]) == 0
    return root


def test_every_json_written_is_strict(written):
    files = sorted(written.rglob("*.json"))
    names = {p.name for p in files}
    assert {"summary.json", "explain.json", "neurons.json", "candidates.json"} <= names
    assert any(p.parent.name == "trials" for p in files)
    for path in files:
        _strict(path.read_text())  # raises on NaN, Infinity, -Infinity


def test_explain_json_holds_null_where_a_class_has_no_onset(written):
    stats = _strict((written / "arena" / "explain.json").read_text())
    empty = [name for name, entry in stats.items() if entry["onsets"] == 0]
    assert empty and all(stats[name]["dsn_spiking"] is None for name in empty)


def test_calibrate_and_sensitivity_record_provenance(written):
    for folder in ("calibrate", "sensitivity", "table"):
        record = _strict((written / folder / "provenance.json").read_text())
        assert {"synvis", "git", "python", "packages", "kernels"} == set(record)
    assert "provenance" in _strict((written / "arena" / "summary.json").read_text())
