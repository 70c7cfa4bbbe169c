"""Figures never touch the process's matplotlib state (no pyplot, no backend switch)."""

import os
import subprocess
import sys

CODE = """
import sys, numpy as np, neural
from runs.recording.plots import plot_potentials
plot_potentials(sys.argv[1], np.full((10, 4), 0.6), np.zeros((10, 4), int), neural.VisionParams())
import matplotlib
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
print(matplotlib.get_backend())
"""


def test_a_figure_leaves_pyplot_and_the_backend_alone(tmp_path):
    env = {**os.environ, "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-c", CODE, str(tmp_path / "p.png")], env=env,
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"  # a user's chosen backend survives
    assert (tmp_path / "p.png").stat().st_size > 5_000
