"""The import directions of the product design: only ``runs`` composes."""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

# package -> top-level modules it must never import
FORBIDDEN = {
    "neural": {"arena", "render", "runs", "pymunk", "rerun", "cv2"},
    "render": {"arena", "neural", "runs", "pymunk", "rerun"},
    "arena": {"neural", "render", "runs", "rerun"},
}
# neural imports numpy and numba only (plus the standard library)
NEURAL_THIRD_PARTY = {"numpy", "numba"}


def _imports(path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


def _files(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"package {package} has no modules"
    return files


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_forbidden_imports(package):
    bad = [
        f"{path.relative_to(ROOT)} imports {name}"
        for path in _files(package)
        for name in _imports(path)
        if name in FORBIDDEN[package]
    ]
    assert not bad, bad


def test_neural_imports_numpy_and_numba_only():
    import sys

    stdlib = set(sys.stdlib_module_names)
    bad = [
        f"{path.relative_to(ROOT)} imports {name}"
        for path in _files("neural")
        for name in _imports(path)
        if name not in stdlib and name not in NEURAL_THIRD_PARTY and name != "neural"
    ]
    assert not bad, bad
