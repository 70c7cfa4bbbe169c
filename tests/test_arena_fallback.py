"""The frame loop without its fast paths: the compiled Chipmunk calls
(arena.native) and pymunk's private handles (arena.chipmunk) are optional,
and without them the arena steps bit for bit as with them."""

import builtins
import logging
import platform
import subprocess
import sys
import types
from pathlib import Path

import numba.core.cgutils
import numpy as np
import pymunk
import pytest

import arena
import arena.chipmunk as chipmunk
import arena.native as native

ROOT = Path(__file__).resolve().parents[1]

# pymunk's private names arena reaches for (arena.chipmunk, arena.native)
_SPACE_NAMES = ("_space", "_locked", "_bodies_to_check", "_add_later", "_remove_later",
                "_post_step_callbacks")
_BODY_NAMES = ("_body",)


def _configs():
    # substeps differ between the first two and the last two: two compiled calls a frame
    return [arena.ArenaConfig(n_robots=3), arena.ArenaConfig(n_robots=5, substeps=10,
                                                              steer_every=5),
            arena.ArenaConfig(n_robots=2), arena.ArenaConfig(n_robots=4)]


def _run_worlds(frames=240):
    worlds = arena.Worlds(arena.World(cfg, seed=k) for k, cfg in enumerate(_configs()))
    rng = np.random.default_rng(11)
    out = []
    for _ in range(frames):
        n = worlds.n_robots
        worlds.set_wheels(rng.uniform(-0.35, 0.35, n), rng.uniform(-0.35, 0.35, n))
        worlds.step()
        out.append(np.hstack([worlds.poses(), worlds.velocities(), worlds.stuck()[:, None]]))
    return np.array(out), [[tuple(e) for e in w.contacts] for w in worlds.worlds]


def _same(a, b):
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1] and any(a[1])  # the runs had contacts to compare


@pytest.fixture
def fresh_probe():
    """arena.native.available() probed again in the test, and after it."""
    native.available.cache_clear()
    yield
    native.available.cache_clear()


@pytest.fixture
def compiled_calls(monkeypatch):
    """Counts the compiled frames."""
    calls = []
    step_spaces = native.step_spaces
    monkeypatch.setattr(native, "step_spaces", lambda *args: (calls.append(1), step_spaces(*args)))
    return calls


def test_a_worlds_without_the_compiled_calls_steps_bit_for_bit(monkeypatch, compiled_calls):
    compiled = _run_worlds()
    assert compiled_calls  # the platforms the project runs on
    monkeypatch.setattr(native, "available", lambda: False)
    compiled_calls.clear()
    _same(compiled, _run_worlds())
    assert not compiled_calls


class _PymunkOnly:
    """An instance attribute that only pymunk's own modules see: a pymunk
    release without that private name, as arena meets it."""

    def __init__(self, name):
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        if not _from_pymunk():
            raise AttributeError(self.name)
        return obj.__dict__[self.name]

    def __set__(self, obj, value):
        if not _from_pymunk():
            raise AttributeError(self.name)
        obj.__dict__[self.name] = value


def _from_pymunk():
    frame = sys._getframe(2)
    # past the mixin through which pymunk's classes get and set every attribute
    while frame.f_globals.get("__name__") == "pymunk._typing_attr":
        frame = frame.f_back
    return frame.f_globals.get("__name__", "").startswith("pymunk")


def _hide_names(monkeypatch):
    for cls, names in ((pymunk.Space, _SPACE_NAMES), (pymunk.Body, _BODY_NAMES)):
        for name in names:
            monkeypatch.setattr(cls, name, _PymunkOnly(name), raising=False)


def _block_imports(monkeypatch, blocked):
    """``import`` in arena's modules raises ImportError for the modules
    ``blocked(name, fromlist)`` names; everyone else imports as usual."""
    real = builtins.__import__

    def guarded(name, globals=None, locals=None, fromlist=(), level=0):
        if (globals or {}).get("__name__", "").startswith("arena") and blocked(name, fromlist):
            raise ImportError(f"no module named {name!r} (blocked)")
        return real(name, globals, locals, fromlist, level)

    monkeypatch.setattr(builtins, "__import__", guarded)


def _cffi_module(name, fromlist):
    return name == "pymunk._chipmunk_cffi" or (name == "pymunk" and "_chipmunk_cffi" in fromlist)


@pytest.mark.parametrize("missing", ["private names", "cffi module", "both"])
def test_without_pymunks_private_names_the_public_path_steps_bit_for_bit(
        monkeypatch, compiled_calls, missing):
    compiled = _run_worlds()
    alone = arena.World(arena.ArenaConfig(n_robots=3), seed=2)
    _run_alone(alone)
    compiled_calls.clear()
    if missing != "cffi module":
        _hide_names(monkeypatch)
    if missing != "private names":
        _block_imports(monkeypatch, _cffi_module)
    _same(compiled, _run_worlds())
    public = arena.World(arena.ArenaConfig(n_robots=3), seed=2)
    _run_alone(public)
    np.testing.assert_array_equal(public.poses(), alone.poses())
    assert public.contacts == alone.contacts
    assert not compiled_calls


def _run_alone(world):
    rng = np.random.default_rng(5)
    for _ in range(120):
        world.set_wheels(rng.uniform(-0.35, 0.35, 3), rng.uniform(-0.35, 0.35, 3))
        world.step()


def test_without_the_private_names_nothing_reaches_for_them(monkeypatch):
    stand_in = types.SimpleNamespace()
    assert chipmunk.pending(stand_in)  # pymunk's own step, which needs none of them
    robots = chipmunk.reach([stand_in], [stand_in])
    assert robots.lib is None and robots.bodies == [stand_in]
    assert native.spaces_of([stand_in], [], [], [0, 0]) is None
    _hide_names(monkeypatch)
    space = pymunk.Space()
    assert chipmunk.pending(space)
    assert chipmunk.reach([pymunk.Body(1.0, 1.0)], []).lib is None


@pytest.mark.parametrize("system, machine, maxsize", [
    ("win32", "AMD64", sys.maxsize), ("linux", "riscv64", sys.maxsize),
    ("linux", "ppc64le", sys.maxsize), ("freebsd14", "amd64", sys.maxsize),
    ("linux", "x86_64", 2**31 - 1),
])
def test_the_platform_is_checked_before_any_compiled_call(monkeypatch, caplog, fresh_probe,
                                                          system, machine, maxsize):
    def never():
        raise AssertionError("a compiled call on an unknown calling convention")

    for name in ("_register", "_agrees"):
        monkeypatch.setattr(native, name, never)
    monkeypatch.setattr(sys, "platform", system)
    monkeypatch.setattr(sys, "maxsize", maxsize)
    monkeypatch.setattr(platform, "machine", lambda: machine)
    with caplog.at_level(logging.DEBUG, logger="arena.native"):
        assert not native.available()
        assert not native.available()
    assert [r.levelno for r in caplog.records if r.name == "arena.native"] == [logging.DEBUG]


def test_a_numba_without_what_the_compiled_calls_use_leaves_the_python_path(
        monkeypatch, caplog, fresh_probe):
    monkeypatch.delattr(numba.core.cgutils, "get_or_insert_function")
    with caplog.at_level(logging.DEBUG, logger="arena.native"):
        assert not native.available()
        assert not native.available()
    notes = [r for r in caplog.records if r.name == "arena.native"]
    assert len(notes) == 1 and notes[0].levelno == logging.DEBUG
    assert "AttributeError" in notes[0].getMessage()


_WITHOUT_LLVM = """
import builtins, logging, sys
real = builtins.__import__

def guarded(name, globals=None, locals=None, fromlist=(), level=0):
    if (globals or {}).get("__name__", "").startswith("arena") and (
            name.startswith("llvmlite") or name == "numba.core.cgutils"
            or (name == "numba.core" and "cgutils" in (fromlist or ()))):
        raise ImportError(f"no module named {name!r} (blocked)")
    return real(name, globals, locals, fromlist, level)

builtins.__import__ = guarded
logging.basicConfig(level=logging.DEBUG, stream=sys.stdout, format="%(name)s %(levelname)s")
import numpy as np
import arena
import arena.native
world = arena.World(arena.ArenaConfig(n_robots=3), seed=2)
rng = np.random.default_rng(5)
for _ in range(120):
    world.set_wheels(rng.uniform(-0.35, 0.35, 3), rng.uniform(-0.35, 0.35, 3))
    world.step()
print("available", arena.native.available())
print("poses", world.poses().tobytes().hex())
"""


def test_import_arena_survives_a_numba_or_llvmlite_that_moved_what_native_imports():
    """arena.native reaches llvmlite and numba.core.cgutils only for the
    compiled calls: without them arena imports, and steps from Python."""
    done = subprocess.run([sys.executable, "-c", _WITHOUT_LLVM], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "available False" in lines
    assert [line for line in lines if line.startswith("arena.native")] == ["arena.native DEBUG"]
    world = arena.World(arena.ArenaConfig(n_robots=3), seed=2)
    _run_alone(world)
    assert f"poses {world.poses().tobytes().hex()}" in lines
