"""Faults in the middle of a run: a worker killed, the trials folder made unwritable, a
trial file holding another trial's result, an unreachable scheduler, more workers than
work. Each is one line, leaves no process behind and loses no finished trial."""

import errno
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest

from runs.cli import main

ROOT = pathlib.Path(__file__).resolve().parents[1]
# 28 four-robot trials: four batches of seven on two workers, so that two are still to
# come when the first two are written (three batches of nine or ten on one worker)
TABLE = ["table", "--minutes", "0.1", "--seeds", "14", "--models", "lgmd2", "--robot-counts",
         "4"]
FAILED = 3  # the exit status of a run that broke off (README: Bad input, stopping and resuming)
# even root cannot create a file in sysfs: a trials folder that points there is unwritable
UNWRITABLE = "/sys"

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def _start(out, workers):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "runs.cli", *TABLE, "--workers", str(workers),
                             "--out", str(out)], env=env, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, start_new_session=True)


def _stat(pid):
    return pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def _children(pid):
    kids = []
    for entry in pathlib.Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if int(_stat(entry.name)[1]) == pid:
                    kids.append(int(entry.name))
            except OSError:
                continue
    return kids


def _cpu_ticks(pid):
    fields = _stat(pid)
    return int(fields[11]) + int(fields[12])


def _alive(pid):
    try:
        return _stat(pid)[0] != "Z"  # a zombie has exited; only its entry waits to be reaped
    except OSError:
        return False


def _gone(kids, timeout_s=3.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and any(_alive(k) for k in kids):
        time.sleep(0.05)
    return [k for k in kids if _alive(k)]


def _trials(folder):
    return sorted(folder.glob("*.json"))


def _wait_for_trials(process, folder, settle_s=0.0, timeout_s=180):
    """Wait until a trial is on disk and (``settle_s``) no other one came for that long."""
    t0, count, since = time.monotonic(), 0, time.monotonic()
    while True:
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() - t0 < timeout_s, "no trial finished"
        now = len(_trials(folder))
        if now != count:
            count, since = now, time.monotonic()
        if count and time.monotonic() - since >= settle_s:
            return count
        time.sleep(0.02)


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The table of an uninterrupted run."""
    out = tmp_path_factory.mktemp("whole")
    assert main([*TABLE, "--workers", "2", "--out", str(out)]) == 0
    return out


def _same_table(out, whole):
    for name in ("table.csv", "table_rules.csv", "table.md"):
        assert (out / name).read_bytes() == (whole / name).read_bytes(), name


def _last_line(err):
    assert "Traceback" not in err and "Process " not in err, err
    return err.strip().splitlines()[-1]


def test_a_killed_worker_is_one_line_and_resume_finishes_the_table(tmp_path, whole):
    out = tmp_path / "killed"
    process = _start(out, workers=2)
    _wait_for_trials(process, out / "trials")
    kids = _children(process.pid)  # the two workers and the relay's manager
    assert len(kids) == 3, kids
    os.kill(max(kids, key=_cpu_ticks), signal.SIGKILL)  # a worker: the manager idles
    assert process.wait(20) == FAILED
    line = _last_line(process.stderr.read())
    kept = len(_trials(out / "trials"))
    assert line == (f"synvis: error: a worker process died (killed by signal 9, SIGKILL); "
                    f"{kept} of 28 trials are kept; run again with --resume"), line
    assert not _gone(kids)
    assert 0 < kept < 28
    assert main([*TABLE, "--workers", "2", "--out", str(out), "--resume"]) == 0
    _same_table(out, whole)


def test_an_unwritable_trials_folder_is_one_line_and_keeps_the_finished_trials(tmp_path, whole):
    out = tmp_path / "unwritable"
    process = _start(out, workers=1)  # batches one after the other: none lands mid-swap
    # a batch's files land within 10 ms, and the next batch takes some 0.4 s on
    # an idle machine: a longer settle let the whole run finish before the swap
    _wait_for_trials(process, out / "trials", settle_s=0.05)
    kids = _children(process.pid)
    (out / "trials").rename(out / "kept")
    (out / "trials").symlink_to(UNWRITABLE)  # chmod a-w would not stop root
    assert process.wait(60) == FAILED
    line = _last_line(process.stderr.read())
    kept = _trials(out / "kept")
    assert line.startswith(f"synvis: error: cannot write '{out / 'trials'}/"), line
    assert line.endswith(f".json': Permission denied; {len(kept)} of 28 trials are kept; "
                         f"run again with --resume"), line
    assert not _gone(kids)
    (out / "trials").unlink()
    (out / "kept").rename(out / "trials")
    assert main([*TABLE, "--workers", "2", "--out", str(out), "--resume"]) == 0
    _same_table(out, whole)


def test_a_failed_run_stops_its_workers_before_their_relay(tmp_path, monkeypatch, capfd):
    """A worker that takes its next batch after the relay's manager is gone would die
    printing 'Process ForkProcess-N:' and a traceback: the pool must stop first."""
    from runs.execution import parallel
    from runs.execution.stopping import RunFailed
    from runs.experiments.trial import TrialConfig

    real_stop = parallel.stop_workers

    def slow_stop(pool, *args, **kwargs):
        time.sleep(1.5)  # time for the worker to finish its batch and take the next
        return real_stop(pool, *args, **kwargs)

    def refused(path, data):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(parallel, "stop_workers", slow_stop)
    monkeypatch.setattr(parallel, "write_json_atomic", refused)
    # three batches of a few tenths of a second each
    configs = [TrialConfig(robots=2, minutes=0.05, seed=s) for s in range(25)]
    with pytest.raises(RunFailed) as failed:
        parallel.run_trials(configs, tmp_path, workers=1)
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Process " not in err, err
    assert str(failed.value).startswith(f"cannot write '{tmp_path / 'trials'}/")
    assert str(failed.value).endswith(": Permission denied; 0 of 25 trials are kept; "
                                      "run again with --resume")


def test_resume_runs_a_trial_again_whose_file_holds_another_trial(tmp_path, capsys):
    args = ["table", "--minutes", "0.1", "--seeds", "2", "--models", "lgmd2", "--robot-counts",
            "4", "--speeds", "10", "--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "whole")]) == 0
    out = tmp_path / "resumed"
    shutil.copytree(tmp_path / "whole", out)
    first, second = (next((out / "trials").glob(f"*_s{s}_*.json")) for s in (1, 2))
    assert json.loads(first.read_text())["counts"] != json.loads(second.read_text())["counts"]
    shutil.copyfile(second, first)  # seed 2's result under seed 1's key
    capsys.readouterr()
    assert main([*args, "--out", str(out), "--resume"]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert warnings == [f"synvis: warning: {first}: holds another trial's result (seed 2, not 1); "
                        f"running that trial again"], warnings
    assert json.loads(first.read_text())["config"]["seed"] == 1  # computed again and rewritten
    _same_table(out, tmp_path / "whole")


@pytest.fixture
def pool_sizes(monkeypatch):
    """The max_workers of every process pool started."""
    import concurrent.futures as cf

    sizes, real = [], cf.ProcessPoolExecutor

    def spy(max_workers=None, **kwargs):
        sizes.append(max_workers)
        return real(max_workers=max_workers, **kwargs)

    monkeypatch.setattr(cf, "ProcessPoolExecutor", spy)
    return sizes


def test_workers_beyond_the_batches_are_not_started(tmp_path, pool_sizes, capsys):
    args = ["table", "--minutes", "0.05", "--models", "lgmd2", "--robot-counts", "4", "--speeds",
            "6"]
    assert main([*args, "--workers", "1000", "--out", str(tmp_path / "many")]) == 0
    assert pool_sizes == [1]  # one trial: one batch
    assert "cores" not in capsys.readouterr().err
    assert main([*args, "--workers", "1", "--out", str(tmp_path / "one")]) == 0
    _same_table(tmp_path / "many", tmp_path / "one")


def test_more_workers_than_cores_is_said_once(pool_sizes, monkeypatch, capsys):
    from runs.execution.parallel import executor

    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    with executor(8, jobs=3) as pool:
        assert pool.submit(os.getpid).result() != os.getpid()
    assert pool_sizes == [3]
    said = [line for line in capsys.readouterr().err.splitlines() if "cores" in line]
    assert said == ["synvis: warning: --workers 8: 3 worker processes on 1 core; "
                    "the extra 2 share the cores"], said


SCHEDULER_COMMANDS = [
    ["table", *TABLE[1:]],
    ["sensitivity", "--trajectories", "2", "--minutes", "0.05"],
    ["calibrate", "--trials", "1"],
    ["openloop", "--all"],
]


@pytest.fixture
def silent():
    """The address of a port that takes connections and never answers."""
    import socket

    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        yield f"tcp://127.0.0.1:{listener.getsockname()[1]}"


def _unreachable(argv, address, tmp_path, capsys):
    import distributed  # noqa: F401  (imported ahead: the time is the reaching's)

    out = tmp_path / "new" / "out"
    t0 = time.monotonic()
    assert main([*argv, "--scheduler", address, "--out", str(out)]) == 2
    assert time.monotonic() - t0 <= 3.0
    err = capsys.readouterr().err
    assert err.startswith("synvis: error: cannot reach the Dask scheduler") and \
        err.count("\n") == 1 and address in err, err
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("command", SCHEDULER_COMMANDS, ids=lambda c: c[0])
def test_every_command_reaches_its_scheduler_before_making_its_folder(tmp_path, capsys,
                                                                      command):
    _unreachable(command, "tcp://127.0.0.1:1", tmp_path, capsys)  # refused


def test_a_scheduler_that_does_not_answer_fails_within_seconds(tmp_path, capsys, silent):
    _unreachable(SCHEDULER_COMMANDS[0], silent, tmp_path / "silent", capsys)
    # nothing listens there, or something that is no Dask scheduler
    _unreachable(SCHEDULER_COMMANDS[0], "tcp://10.255.255.1:8786", tmp_path / "away", capsys)
