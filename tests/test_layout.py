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


# The rooms of ``runs`` and their layers: a module imports only rooms of a lower
# layer, and its own (README, Layout, says the same in one sentence). A room is a
# subpackage or a module at the top of ``runs``; ``runs`` itself holds nothing.
RUNS_LAYERS = {
    "runs": 0, "runs.errors": 0, "runs.provenance": 0,
    "runs.outputs": 1,
    "runs.recording": 2,
    "runs.experiments": 3,
    "runs.execution": 4, "runs.envs": 4,
    "runs.fidelity": 5,
    "runs.bench": 6, "runs.reproduce": 6,
    "runs.cli": 7,
}


def _module_name(root, path):
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(root, name):
    path = root.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _imported_modules(root, path):
    """Every module ``path`` imports, anywhere in it (a function's lazy imports
    too), relative imports resolved; ``from P import name`` counts P.name when
    that is a module."""
    module = _module_name(root, path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                full = f"{base}.{alias.name}"
                yield full if _is_module(root, full) else base


def _room(name):
    parts = name.split(".")
    return ".".join(parts[:2]) if parts[0] == "runs" else None


def layer_violations(root, layers):
    """``module imports module`` for each import of a room not below the importer's."""
    bad = []
    for path in sorted((root / "runs").rglob("*.py")):
        own = _room(_module_name(root, path))
        if own not in layers:
            bad.append(f"{path.relative_to(root)}: room {own} has no layer")
            continue
        for name in _imported_modules(root, path):
            room = _room(name)
            if room is None or room == own:
                continue
            if room not in layers or layers[room] >= layers[own]:
                bad.append(f"{_module_name(root, path)} imports {name}")
    return list(dict.fromkeys(bad))


def test_runs_rooms_import_only_lower_layers():
    bad = layer_violations(ROOT, RUNS_LAYERS)
    assert not bad, bad


def _tree(tmp_path, files):
    for name, text in files.items():
        path = tmp_path.joinpath(*name.split("/"))
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


@pytest.mark.parametrize("text", [
    "from runs.execution.parallel import run_trials\n",
    "import runs.execution.parallel\n",
    "def f():\n    from runs.execution import parallel\n",
    "from ..execution import parallel\n",
    "from runs import cli\n",
])
def test_an_import_going_up_fails(tmp_path, text):
    root = _tree(tmp_path, {"runs/__init__.py": "", "runs/execution/__init__.py": "",
                            "runs/execution/parallel.py": "", "runs/cli/__init__.py": "",
                            "runs/experiments/__init__.py": "",
                            "runs/experiments/table.py": text})
    assert layer_violations(root, RUNS_LAYERS), text


def test_an_import_going_down_passes(tmp_path):
    root = _tree(tmp_path, {"runs/__init__.py": "", "runs/errors.py": "",
                            "runs/experiments/__init__.py": "",
                            "runs/execution/__init__.py": "",
                            "runs/execution/parallel.py":
                                "from runs.errors import UserError\n"
                                "from ..experiments import trial\n"
                                "from runs.execution import relay\n",
                            "runs/experiments/trial.py": ""})
    assert layer_violations(root, RUNS_LAYERS) == []


def test_a_room_without_a_layer_fails(tmp_path):
    root = _tree(tmp_path, {"runs/__init__.py": "", "runs/studies/__init__.py": ""})
    assert layer_violations(root, RUNS_LAYERS) == ["runs/studies/__init__.py: room "
                                                   "runs.studies has no layer"]


def _own_package_names(path):
    """The names ``path`` imports from its own package's ``__init__`` (not submodules)."""
    package = _module_name(ROOT, path).rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module == package:
            for alias in node.names:
                if not _is_module(ROOT, f"{package}.{alias.name}"):
                    yield alias.name


def test_no_module_imports_names_from_its_own_package():
    """A package's ``__init__`` imports its modules; a module taking a name from it
    would import itself in a cycle."""
    bad = [f"{_module_name(ROOT, path)} imports {name} from its package"
           for path in sorted((ROOT / "runs").rglob("*.py")) if path.name != "__init__.py"
           for name in _own_package_names(path)]
    assert not bad, bad
