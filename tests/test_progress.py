"""Progress: a word before the kernels compile, a bar on a terminal, lines otherwise."""

import io

from runs.execution import progress
from runs.cli import main
from runs.experiments.trial import TrialConfig, run_trial


def test_compiling_is_announced_only_when_the_cache_is_cold(capsys, monkeypatch):
    run_trial(TrialConfig(minutes=0.01, robots=1))  # compiles (or loads) every kernel
    assert progress.kernels_cached()
    progress.announce_compile()
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(progress, "kernels_cached", lambda: False)
    progress.announce_compile()
    assert capsys.readouterr().err == "compiling kernels (first run only)\n"


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_trial_shows_a_bar_on_a_terminal(monkeypatch):
    config = TrialConfig(minutes=0.05, robots=2)
    assert progress.trial_progress(config) is None  # pytest's stderr is no terminal
    screen = _Terminal()
    monkeypatch.setattr("sys.stderr", screen)
    shown = progress.trial_progress(config)
    run_trial(config, observer=shown)
    shown.close()
    assert "3.0/3.0" in screen.getvalue()


def test_a_table_prints_a_line_per_trial_off_a_terminal(tmp_path, capsys):
    assert main(["table", "--minutes", "0.05", "--models", "lgmd2", "--robot-counts", "4",
                 "--speeds", "6", "10", "--workers", "1", "--out", str(tmp_path)]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("[")]
    assert len(lines) == 2 and lines[0].startswith("[1/2] lgmd2, 4 robots, ")
    assert "SR1" in lines[0] and "SR2" in lines[0]


def test_a_fresh_numba_cache_dir_counts_as_cold(tmp_path):
    # numba then reads and writes that directory only, whatever the packages'
    # __pycache__ holds, so the first run there compiles and must say so
    import os
    import subprocess
    import sys

    from runs.execution.warmup import child_environment

    env = {**child_environment(), "NUMBA_CACHE_DIR": str(tmp_path)}
    code = "from runs.execution.progress import kernels_cached; print(kernels_cached())"
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, check=True, cwd=os.path.dirname(tmp_path))
    assert done.stdout.strip() == "False"
