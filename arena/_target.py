"""The CPU that numba compiles the kernels for: one fixed target by default.

numba compiles for the host CPU unless told otherwise, and under fastmath
LLVM vectorises (and so sums and fuses) a loop as the host's vector unit
allows: the same trial config then gives different bits on two machines.
So every kernel is compiled for one documented baseline per architecture,
and every machine of that architecture gives the same results:

- x86-64: Haswell (x86-64-v3: AVX2 and FMA, no AVX-512), which nearly every
  x86 machine made since 2013 runs;
- ARM64: ARMv8-A with NEON (``generic``).

``SYNVIS_KERNELS=native`` compiles for the host instead (numba's default,
a few per cent faster at best); results are then specific to the host.

This file is the same in ``neural/``, ``render/`` and ``arena/``: each
package compiles kernels and none may import another (the layout), so each
sets the target before its first kernel module is imported.
tests/test_target.py checks that the three copies are identical.
"""

import os
import platform
import warnings

__all__ = ["MODE_VARIABLE", "PORTABLE", "configure", "kernel_target"]

#: The environment variable that chooses the target: "portable" (default) or "native".
MODE_VARIABLE = "SYNVIS_KERNELS"

#: {architecture: (LLVM CPU name, LLVM features)} of the portable targets.
PORTABLE = {
    "x86_64": ("haswell", "+avx,+avx2,+bmi,+bmi2,+cx16,+f16c,+fma,+lzcnt,+movbe,+popcnt,"
                          "+sse3,+sse4.1,+sse4.2,+ssse3,+xsave"),
    "aarch64": ("generic", "+neon"),
}


def _architecture() -> str:
    machine = platform.machine().lower()
    return {"amd64": "x86_64", "x64": "x86_64", "arm64": "aarch64"}.get(machine, machine)


def _mode() -> str:
    mode = os.environ.get(MODE_VARIABLE, "").strip().lower() or "portable"
    if mode not in ("portable", "native"):
        warnings.warn(f"{MODE_VARIABLE}={mode!r} is neither 'portable' nor 'native'; "
                      f"compiling portable kernels", stacklevel=2)
        return "portable"
    return mode


def _compiled_already() -> bool:
    # numba fixes its target machine when it builds the CPU target context,
    # at the first compilation of the process
    from numba.core.registry import cpu_target

    return "_toplevel_target_context" in vars(cpu_target)


def configure() -> None:
    """Have numba compile this process's kernels for the chosen target.

    Sets ``NUMBA_CPU_NAME`` and ``NUMBA_CPU_FEATURES`` (so that pool and
    Dask workers started from here inherit them, and numba's own
    ``reload_config`` keeps them) before anything is compiled. Where numba
    compiled something before synvis was imported, its target is fixed for
    the process: a warning says so and :func:`kernel_target` reports it."""
    from numba.core import config

    target = PORTABLE.get(_architecture())
    present = (config.CPU_NAME, config.CPU_FEATURES)
    if target is None or _mode() == "native":
        if target is not None and present == target and not _compiled_already():
            # inherited from a portable parent process: native means the host
            for name in ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"):
                os.environ.pop(name, None)
            config.reload_config()
        return
    if present == target:
        return
    if _compiled_already():
        warnings.warn("numba compiled code before synvis was imported, for the host CPU: "
                      "synvis's kernels follow it and their results are host-specific",
                      stacklevel=2)
        return
    os.environ["NUMBA_CPU_NAME"], os.environ["NUMBA_CPU_FEATURES"] = target
    config.reload_config()


def kernel_target() -> dict:
    """What the kernels of this process are compiled for: ``mode`` ("portable"
    or "native"), ``architecture``, ``cpu`` and ``features`` (LLVM's names)."""
    from numba.core import codegen, config

    configure()
    target = (config.CPU_NAME, config.CPU_FEATURES)
    portable = target == PORTABLE.get(_architecture())
    return {
        "mode": "portable" if portable else "native",
        "architecture": _architecture(),
        "cpu": config.CPU_NAME or codegen.ll.get_host_cpu_name(),  # llvmlite, as numba has it
        "features": config.CPU_FEATURES if config.CPU_FEATURES is not None else "host",
    }
