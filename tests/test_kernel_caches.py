"""numba keys the disk cache of a kernel on the file that defines it alone
(numba issue 1833; on its text in numba 0.68, its mtime in older releases),
while the machine code cached with it holds the code and constants of the
modules it calls into. Each such kernel's module names them (DEPENDENCIES)
and carries their digest (DEPENDENCY_DIGEST), so that an edit to one of them
changes that module too, and a cache written before the edit is not loaded.
"""

import hashlib
import importlib
import pathlib

import numba
import pytest

#: (module, the cached kernel's file prefix) of every kernel that calls into other modules.
ENTRY_KERNELS = (
    ("neural.kernels", "kernels.vision_step"),
    ("render.raycast", "raycast.render_kernel"),
    ("render.noise", "noise._fill"),
    ("arena.behaviour", "behaviour.behaviour_step"),
)


def _folder(module):
    return pathlib.Path(module.__file__).parent


def dependency_digest(module) -> str:
    h = hashlib.sha256()
    for name in module.DEPENDENCIES:
        h.update(name.encode() + b"\0")
        h.update((_folder(module) / f"{name}.py").read_bytes().replace(b"\r\n", b"\n") + b"\0")
    return h.hexdigest()[:16]


@pytest.mark.parametrize("name", [name for name, _ in ENTRY_KERNELS])
def test_a_kernel_module_changes_with_every_module_its_cached_code_holds(name):
    module = importlib.import_module(name)
    assert module.DEPENDENCY_DIGEST == dependency_digest(module), (
        f"a module that the cached machine code of {name} holds has changed: set "
        f"DEPENDENCY_DIGEST in {name.replace('.', '/')}.py to {dependency_digest(module)!r}")


@pytest.mark.parametrize("name, prefix", ENTRY_KERNELS)
def test_no_cached_kernel_is_older_than_a_module_it_holds(name, prefix):
    module = importlib.import_module(name)
    folder = _folder(module)
    entry = pathlib.Path(module.__file__).stat().st_mtime
    newest = max((folder / f"{dep}.py").stat().st_mtime for dep in module.DEPENDENCIES)
    places = [folder / "__pycache__"]
    if numba.config.CACHE_DIR:
        places.append(pathlib.Path(numba.config.CACHE_DIR))
    cached = [path for place in places if place.is_dir() for path in place.rglob(f"{prefix}-*.nbc")]
    # a file older than the module's own is not loaded (numba checks that file's stamp)
    stale = [path.name for path in cached if entry <= path.stat().st_mtime < newest]
    assert not stale, (f"{module.__file__} is older than a module its cached machine code "
                       f"holds: touch it")


@pytest.mark.parametrize("name", [name for name, _ in ENTRY_KERNELS])
def test_every_dependency_is_a_module_of_the_same_package(name):
    module = importlib.import_module(name)
    package = name.split(".")[0]
    for dep in module.DEPENDENCIES:
        importlib.import_module(f"{package}.{dep}")
