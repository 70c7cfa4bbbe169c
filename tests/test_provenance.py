"""Every file that carries results records where it came from (runs.provenance)."""

import json

import pytest

from runs.cli import main
from runs.provenance import PACKAGES, provenance

KEYS = {"synvis", "git", "python", "packages", "kernels"}


def _check(record):
    assert set(record) == KEYS
    assert set(record["packages"]) == set(PACKAGES) and all(record["packages"].values())
    assert record["kernels"]["mode"] in ("portable", "native")
    assert {"architecture", "cpu", "features"} <= set(record["kernels"])
    git = record["git"]
    assert git is None or (len(git["commit"]) == 40 and isinstance(git["dirty"], bool))


def test_provenance_names_the_code_its_dependencies_and_the_kernel_target():
    record = provenance()
    _check(record)
    assert record == json.loads(json.dumps(record))  # plain JSON, nothing of this run in it


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    root = tmp_path_factory.mktemp("provenance")
    table = ["table", "--minutes", "0.02", "--models", "lgmd2", "--robot-counts", "1", "--speeds",
             "10", "--workers", "1"]
    assert main(["arena", "--robots", "1", "--minutes", "0.02", "--no-frames",
                 "--out", str(root / "arena")]) == 0
    for name in ("table", "again"):
        assert main([*table, "--out", str(root / name)]) == 0
    return root


def test_arena_and_table_outputs_record_provenance(outputs):
    _check(json.loads((outputs / "arena" / "summary.json").read_text())["provenance"])
    _check(json.loads((outputs / "table" / "provenance.json").read_text()))


def test_identical_runs_still_give_identical_result_files(outputs):
    for name in ("table.csv", "table_rules.csv", "table.md", "provenance.json"):
        assert (outputs / "table" / name).read_bytes() == (outputs / "again" / name).read_bytes()
