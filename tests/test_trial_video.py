"""``--video``: the arena beside a robot's view, and the CLI's --rerun / --video end to end."""

import cv2
import numpy as np
import pytest

import render
from runs.recording import trial_video
from runs.cli import main
from runs.experiments.trial import Trial, TrialConfig, run_trial

CONFIG = TrialConfig(minutes=0.05, robots=3, speed_cm_s=10.0, seed=2)


def read_video(path):
    capture = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(frame)
    capture.release()
    return frames


def test_video_has_one_frame_per_simulation_frame(tmp_path):
    path = tmp_path / "t.mp4"
    observer = trial_video.trial_observer(path, CONFIG, robot=2)
    run_trial(CONFIG, observer=observer)
    assert observer.close() == CONFIG.frames
    frames = read_video(path)
    assert len(frames) == CONFIG.frames
    height, width = frames[0].shape[:2]
    assert (width, height) == observer.video._size and width % 2 == 0 and height % 2 == 0
    # the camera panel (4x, top right of the topdown) shows robot 2's gray view
    trial = Trial(CONFIG)
    trial.step()
    top = render.topdown(trial.walls, trial.discs, trial.world.previous_poses(), own=trial.own)
    x0 = top.shape[1] + 10
    panel = frames[0][:72 * 4, x0:x0 + 99 * 4].astype(float)
    expected = np.kron(trial.views[2], np.ones((4, 4)))
    assert np.abs(panel.mean(axis=2) - expected).mean() < 6.0  # mp4v is lossy


def test_compose_places_topdown_and_scaled_view_exactly():
    trial = Trial(CONFIG)
    trial.step()
    video = trial_video.TrialVideo("unused.mp4", fps=30, robot=1, view_scale=3)
    poses = trial.world.previous_poses()
    frame = video.compose(trial.walls, trial.discs, poses, trial.views,
                          states=trial.ctrl.state, own=trial.own, caption=["hello"])
    colors = trial_video.state_colors_bgr(trial.ctrl.state, CONFIG.robots)
    top = render.topdown(trial.walls, trial.discs, poses, colors=colors, cam=video.camera,
                         own=trial.own)
    assert frame.shape[0] % 2 == 0 and frame.shape[1] % 2 == 0
    same = np.all(frame[:top.shape[0], :top.shape[1]] == top, axis=2)
    assert same.mean() > 0.98  # all but the robots' labels and the chosen robot's ring
    x0 = top.shape[1] + 10
    view = np.kron(trial.views[1], np.ones((3, 3), np.uint8))
    np.testing.assert_array_equal(frame[:216, x0:x0 + 297, 0], view)


@pytest.mark.parametrize("kwargs, needle", [
    (dict(path="x.avi"), "x.avi"),
    (dict(robot=5), "--rerun-robot"),
])
def test_bad_input_is_a_clear_error(kwargs, needle):
    kwargs = {"path": "x.mp4", **kwargs}
    with pytest.raises(ValueError, match=needle):
        trial_video.trial_observer(kwargs.pop("path"), CONFIG, **kwargs)


def test_arena_command_with_rerun_and_video(tmp_path, capsys):
    from test_rerun_log import images, read_rrd

    rrd, mp4 = tmp_path / "x.rrd", tmp_path / "x.mp4"
    argv = ["arena", "--robots", "2", "--minutes", "0.05", "--seed", "1", "--out",
            str(tmp_path / "o"), "--rerun", str(rrd), "--rerun-robot", "1",
            "--rerun-every", "10", "--video", str(mp4)]
    assert main(argv) == 0
    assert f"wrote {rrd} and {mp4}" in capsys.readouterr().out
    assert (tmp_path / "o" / "summary.json").exists()
    assert len(read_video(mp4)) == 90
    data = read_rrd(rrd)
    assert sorted(images(data, "robot/1/layers/dsn")) == list(range(0, 90, 10))
    assert sorted(images(data, "robot/0/camera")) == list(range(0, 90, 10))


@pytest.mark.parametrize("argv, needle", [
    (["--rerun", "x.rrd", "--rerun-robot", "2"], "--rerun-robot"),
    (["--rerun", "x.rrd", "--rerun-every", "0"], "--rerun-every"),
    (["--video", "x.avi"], "x.avi"),
])
def test_arena_command_bad_observer_options(tmp_path, capsys, argv, needle):
    argv = [a if not a.startswith("x.") else str(tmp_path / a) for a in argv]
    assert main(["arena", "--robots", "2", "--minutes", "0.01", "--out", str(tmp_path / "o"),
                 *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("synvis: error:") and "\n" not in err and needle in err
    assert not (tmp_path / "o" / "summary.json").exists()


def test_demo_command_with_rerun(tmp_path, monkeypatch):
    from runs.experiments import demo

    monkeypatch.setattr(demo, "DEMO", TrialConfig(robots=2, minutes=0.02, seed=1))
    rrd = tmp_path / "d.rrd"
    assert main(["demo", "--out", str(tmp_path / "d"), "--rerun", str(rrd),
                 "--video", str(tmp_path / "d.mp4")]) == 0
    from test_rerun_log import read_rrd

    assert "robot/1/camera" in read_rrd(rrd)
    assert len(read_video(tmp_path / "d.mp4")) == 36
