"""The kernels' CPU target (neural/_target.py, the same in render/ and arena/)."""

import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

# a reduction LLVM vectorises: its machine code shows the vector unit compiled for
_PROBE = """
import json, sys, warnings
import numpy as np
{before}
warnings.simplefilter("error" if {strict} else "default")
import {package}
from {package}._target import kernel_target
from numba import njit

@njit(fastmath=True)
def total(x):
    s = 0.0
    for v in x:
        s += v
    return s

total(np.ones(64))
asm = "".join(total.inspect_asm().values())
print(json.dumps({{"target": kernel_target(), "zmm": "zmm" in asm, "ymm": "ymm" in asm}}))
"""


def _probe(package="neural", before="", env=None, strict=True):
    """Run the probe in a fresh process; this one's own NUMBA_CPU_* (set by
    importing synvis here) are not passed on unless ``env`` says so."""
    import os

    if env is None:
        env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU_")}
    code = _PROBE.format(before=before, package=package, strict=strict)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout), done.stderr


def test_the_three_copies_are_one_file():
    texts = {p: (ROOT / p / "_target.py").read_text() for p in ("neural", "render", "arena")}
    assert len(set(texts.values())) == 1, "neural/, render/ and arena/_target.py differ"


def _x86_only():
    from neural._target import _architecture

    if _architecture() != "x86_64":
        pytest.skip("the portable x86-64 target's machine code is checked on x86-64")


@pytest.mark.parametrize("package", ["neural", "render", "arena"])
def test_each_package_compiles_for_the_portable_target(package):
    _x86_only()
    out, _ = _probe(package)
    assert out["target"]["mode"] == "portable" and out["target"]["cpu"] == "haswell"
    assert out["ymm"] and not out["zmm"]  # AVX2, never AVX-512, whatever the host has


def test_numba_imported_first_changes_nothing():
    _x86_only()
    out, _ = _probe(before="import numba, numba.core.config")
    assert out["target"]["mode"] == "portable" and not out["zmm"]


def test_a_shell_setting_of_numba_is_overridden():
    _x86_only()
    import os

    env = dict(os.environ, NUMBA_CPU_NAME="skylake-avx512", NUMBA_CPU_FEATURES="+avx512f")
    out, _ = _probe(env=env)
    assert out["target"]["mode"] == "portable" and not out["zmm"]


def test_native_mode_compiles_for_the_host():
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU_")}
    env["SYNVIS_KERNELS"] = "native"
    out, _ = _probe(env=env)
    import llvmlite.binding

    assert out["target"] == {"mode": "native", "architecture": out["target"]["architecture"],
                             "cpu": llvmlite.binding.get_host_cpu_name(), "features": "host"}


def test_native_mode_ignores_a_portable_parent():
    import os

    env = dict(os.environ, SYNVIS_KERNELS="native")  # NUMBA_CPU_* as this process set them
    out, _ = _probe(env=env)
    assert out["target"]["mode"] == "native" and out["target"]["features"] == "host"


def test_code_compiled_before_import_is_reported_not_hidden():
    before = "from numba import njit\nnjit(lambda: 1)()"
    out, err = _probe(before=before, strict=False)
    assert out["target"]["mode"] == "native"
    assert "numba compiled code before synvis was imported" in err


def test_pool_workers_inherit_the_target():
    import concurrent.futures as cf
    import multiprocessing

    from neural._target import kernel_target

    for method in ("fork", "spawn"):
        context = multiprocessing.get_context(method)
        with cf.ProcessPoolExecutor(1, mp_context=context) as pool:
            assert pool.submit(_worker_target).result() == kernel_target(), method


def _worker_target():
    from neural._target import kernel_target

    return kernel_target()
