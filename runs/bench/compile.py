"""What a first run waits for: the kernels of ``synvis demo`` compiled afresh.

Each round runs two child processes with an empty numba cache of their own
(``NUMBA_CACHE_DIR``), alternating: one compiles as ``synvis demo`` does (the
renderer's kernels in a process of its own, runs.execution.warmup), the other
everything in one process. A figure is the child's wall time from its start
(imports included) to every kernel compiled, and the CPU time of it and its
own child. The machine may be loaded: the CPU time of the busier process
(the critical path; the parallel compile's renderer child and its parent
run at once) is what the compile takes on idle cores. Each mode's best
round (least wall time) is kept.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time

__all__ = ["MODES", "bench_compile", "format_compile"]

MODES = ("parallel", "serial")

_CHILD = ("from runs.bench.compile import _measure; _measure({parallel!r})")


def _measure(parallel: bool) -> None:
    """In the child: compile the demo's kernels; their compile time as JSON on stdout."""
    from runs.execution.warmup import compile_kernels
    from runs.experiments.demo import DEMO

    start = time.perf_counter()
    compile_kernels(DEMO, parallel=parallel)
    print(json.dumps({"compile_seconds": time.perf_counter() - start,
                      "cpu_seconds_main": _cpu(resource.RUSAGE_SELF),
                      "cpu_seconds_render": _cpu(resource.RUSAGE_CHILDREN)}))


def _cpu(who=resource.RUSAGE_CHILDREN) -> float:
    used = resource.getrusage(who)
    return used.ru_utime + used.ru_stime


def _child(mode: str) -> dict:
    from runs.execution.warmup import child_environment

    with tempfile.TemporaryDirectory(prefix="synvis-numba-") as cache:
        env = {**child_environment(), "NUMBA_CACHE_DIR": cache}
        code = _CHILD.format(parallel=mode == "parallel")
        cpu, start = _cpu(), time.perf_counter()
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, check=True)
        wall = time.perf_counter() - start
        cpu = _cpu() - cpu
    got = json.loads(done.stdout.strip().splitlines()[-1])
    # on idle cores the compile takes about as long as its busier process's CPU time
    busiest = max(got["cpu_seconds_main"], got["cpu_seconds_render"])
    return {"seconds": wall, "cpu_seconds": cpu, "critical_cpu_seconds": busiest, **got}


def bench_compile(rounds: int = 1, progress=None) -> dict:
    """Each mode's best (least wall time) of ``rounds`` alternating rounds, and the
    speed-up of the parallel compile (serial seconds / parallel seconds)."""
    best: dict[str, dict] = {}
    for k in range(rounds):
        for mode in MODES:
            got = _child(mode)
            if progress is not None:
                progress(f"round {k + 1} of {rounds}, {mode}: {got['seconds']:.1f} s, "
                         f"{got['cpu_seconds']:.1f} s of CPU")
            if mode not in best or got["seconds"] < best[mode]["seconds"]:
                best[mode] = got
    return {"rounds": rounds, **best,
            "speedup": best["serial"]["seconds"] / best["parallel"]["seconds"]}


def format_compile(result) -> str:
    lines = [f"the demo's kernels compiled afresh (best of {result['rounds']} alternating "
             f"rounds, each a child process with an empty numba cache)",
             f"{'compile':>9} {'wall':>8} {'CPU':>8} {'busier process CPU':>19}"]
    for mode in MODES:
        row = result[mode]
        lines.append(f"{mode:>9} {row['seconds']:>7.1f}s {row['cpu_seconds']:>7.1f}s "
                     f"{row['critical_cpu_seconds']:>18.1f}s")
    lines.append(f"parallel is {result['speedup']:.2f}x as fast as serial")
    return "\n".join(lines)
