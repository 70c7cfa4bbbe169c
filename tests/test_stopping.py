"""Stopping a long run: Ctrl-C, SIGTERM and SIGKILL leave no process behind and
lose no finished trial; --resume then gives the table an uninterrupted run gives."""

import contextlib
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
# 28 trials: four batches of seven, so that two are still to come when the first two are written
TABLE = ["table", "--minutes", "0.1", "--seeds", "7", "--models", "lgmd2", "--workers", "2"]


def _start(out):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "runs.cli", *TABLE, "--out", str(out)],
                            env=env, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            text=True, start_new_session=True)


def _children(pid):
    kids = []
    for entry in pathlib.Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                kids.append(int(entry.name))
    return kids


def _alive(pid):
    try:
        state = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has exited; only its entry waits to be reaped


def _wait_for_first_trial(process, out, timeout_s=180):
    t0 = time.monotonic()
    while not list((out / "trials").glob("*.json")):
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() - t0 < timeout_s, "no trial finished"
        time.sleep(0.05)
    kids = _children(process.pid)
    assert kids, "the pool's workers should be running"
    return kids


def _gone(kids, timeout_s=3.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and any(_alive(k) for k in kids):
        time.sleep(0.05)
    return [k for k in kids if _alive(k)]


pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_table_and_resume_finishes_it(tmp_path, signum, code):
    out = tmp_path / "stopped"
    process, kids = _running(out)
    t0 = time.monotonic()
    if signum == signal.SIGINT:
        os.killpg(process.pid, signum)  # as a terminal's Ctrl-C: the whole group
    else:
        os.kill(process.pid, signum)
    assert process.wait(10) == code
    assert time.monotonic() - t0 < 2.5
    err = process.stderr.read()
    assert "run again with --resume" in err and "Traceback" not in err, err
    done = err.strip().splitlines()[-1]
    assert done.startswith("synvis: interrupted after ") and " of 28 trials" in done
    assert not _gone(kids)
    kept = len(list((out / "trials").glob("*.json")))
    assert kept >= 1
    from runs.cli import main

    assert main([*TABLE, "--out", str(out), "--resume"]) == 0
    assert main([*TABLE, "--out", str(tmp_path / "whole")]) == 0
    for name in ("table.csv", "table_rules.csv", "table.md"):
        assert (out / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def _running(out):
    """A table started in a subprocess, once its first trial is on disk; its workers."""
    process = _start(out)
    return process, _wait_for_first_trial(process, out)


def test_a_second_ctrl_c_does_not_hang(tmp_path):
    process, kids = _running(tmp_path / "twice")
    os.killpg(process.pid, signal.SIGINT)
    time.sleep(0.02)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGINT)
    assert process.wait(10) == 130
    assert "Traceback" not in process.stderr.read()
    assert not _gone(kids)


def test_workers_do_not_outlive_a_killed_parent(tmp_path):
    process, kids = _running(tmp_path / "killed")
    os.kill(process.pid, signal.SIGKILL)
    process.wait(10)
    assert not _gone(kids, timeout_s=5.0)


def test_an_interrupt_cancels_the_futures_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    from runs.execution.parallel import executor
    from runs.execution.stopping import Interrupted

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with pytest.raises(Interrupted):
            with executor(scheduler=cluster.scheduler_address) as pool:
                futures = [pool.submit(time.sleep, 3) for _ in range(3)]
                raise Interrupted(signal.SIGINT)
        deadline = time.monotonic() + 5
        while cluster.scheduler.tasks and time.monotonic() < deadline:
            time.sleep(0.05)
        assert all(f.cancelled() for f in futures)
        assert not cluster.scheduler.tasks
