"""A cold first run compiles on two cores and still gives the recorded bits."""

import json
import os
import subprocess
import sys

from tests.test_digest import ROOT, _expected

# in a process with an empty cache: the parallel compile, then the digest trial,
# counting what numba still had to compile for it
_COLD = """
import json
from numba.core import event
import tests.test_digest as d
from runs.execution.progress import kernels_cached
from runs.execution.warmup import compile_kernels

cold = not kernels_cached()
compile_kernels(d.LITERAL)
compiled = []

class Count(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)

    def on_end(self, ev):
        pass

event.register("numba:compile", Count())
print(json.dumps({"cold": cold, "digest": d._trial(d.LITERAL), "compiled": compiled}))
"""


def test_a_parallel_cold_compile_leaves_nothing_to_compile_and_gives_the_recorded_bits(
        tmp_path):
    # the renderer's kernels come from the child's disk cache, the rest compiled here
    expected = _expected()["trial_literal"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    done = subprocess.run([sys.executable, "-c", _COLD], env=env, cwd=ROOT,
                          capture_output=True, text=True, check=True)
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got == {"cold": True, "digest": expected, "compiled": []}
    assert any((tmp_path / "numba").rglob("raycast.render_kernel-*.nbi"))
