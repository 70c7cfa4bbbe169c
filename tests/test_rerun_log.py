"""Rerun recordings of trials, read back with ``rerun.chunk.RrdReader``."""

import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

pytest.importorskip("rerun")

from rerun.chunk import RrdReader  # noqa: E402

import neural  # noqa: E402
from runs.recording import rerun_log, rerun_observers  # noqa: E402
from runs.cli import main  # noqa: E402
from runs.experiments.trial import TrialConfig, run_trial  # noqa: E402

CONFIG = TrialConfig(minutes=0.1, robots=3, speed_cm_s=10.0, seed=3)
EVERY = 4
ROBOT = 1


def read_rrd(path) -> dict:
    """entity path (no leading /) -> list of (frame or None, {component: column value})."""
    out = {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        frames = batch.column("frame").to_pylist() if "frame" in names else [None] * batch.num_rows
        columns = {name: batch.column(name) for name in names if ":" in name}
        rows = out.setdefault(chunk.entity_path.lstrip("/"), [])
        for j, frame in enumerate(frames):
            rows.append((frame, {name: column[j] for name, column in columns.items()}))
    for rows in out.values():
        rows.sort(key=lambda row: -1 if row[0] is None else row[0])
    return out


def series(data, entity, component="Scalars:scalars"):
    """(frames, values) of a scalar entity's temporal rows."""
    rows = [(f, c[component].as_py()) for f, c in data[entity] if f is not None and component in c]
    frames = np.array([f for f, _ in rows])
    values = np.array([v[0] for _, v in rows])
    return frames, values


def images(data, entity):
    """{frame: (H, W) uint8 array} of an entity of PNG-encoded images, decoded here."""
    media = [c["EncodedImage:media_type"].as_py()[0] for f, c in data[entity]
             if "EncodedImage:media_type" in c]
    assert media == ["image/png"], media
    out = {}
    for frame, columns in data[entity]:
        if frame is not None and "EncodedImage:blob" in columns:
            blob = np.frombuffer(bytes(columns["EncodedImage:blob"].as_py()[0]), np.uint8)
            assert blob[:8].tobytes() == b"\x89PNG\r\n\x1a\n"
            image = cv2.imdecode(blob, cv2.IMREAD_UNCHANGED)
            assert image is not None and image.dtype == np.uint8 and image.ndim == 2
            out[frame] = image
    return out


def record(path, config, robot=0, **kwargs):
    """``config`` run with a rerun observer on ``path``; the trial's result."""
    observer = rerun_observers.trial_observer(path, config, robot=robot, **kwargs)
    result = run_trial(config, records=True, observer=observer, layers_of=robot)
    observer.close()
    return result


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """One trial logged to .rrd, with what the trial itself saw and recorded."""
    path = tmp_path_factory.mktemp("rr") / "trial.rrd"
    seen = {"views": [], "poses": [], "layers": {}}
    rerun_observer = rerun_observers.trial_observer(path, CONFIG, robot=ROBOT, every=EVERY)

    def observer(trial):
        seen["views"].append(trial.views.copy())
        seen["poses"].append(trial.world.previous_poses())
        rerun_observer(trial)

    result = run_trial(CONFIG, records=True, observer=observer, layers_of=ROBOT)
    rerun_observer.close()

    def capture_layers(trial):
        f = trial.frame - 1
        if f % EVERY == 0:
            seen["layers"][f] = {k: v.copy() for k, v in trial.out.layers.items()}

    run_trial(CONFIG, observer=capture_layers, layers_of=ROBOT)
    return path, read_rrd(path), result, seen


def test_entity_paths(logged):
    _, data, _, _ = logged
    expected = {"config", "events", "arena/walls", "arena/robots", "arena/headings",
                "arena/wedges"}
    for i in range(CONFIG.robots):
        expected |= {f"robot/{i}/camera", f"robot/{i}/pattern", f"robot/{i}/state"}
        for name in neural.NEURONS:
            expected |= {f"robot/{i}/neurons/{name}", f"robot/{i}/neurons/{name}/threshold"}
    expected |= {f"robot/{ROBOT}/layers/{name}{part}" for name in neural.kernels.LAYER_NAMES
                 for part in ("", "/scale", "/offset")}
    assert expected <= set(data), sorted(expected - set(data))
    assert not any(p.startswith("robot/0/layers") for p in data)


def test_camera_images_are_the_rendered_views(logged):
    _, data, result, seen = logged
    for i in range(CONFIG.robots):
        logged_images = images(data, f"robot/{i}/camera")
        assert sorted(logged_images) == list(range(0, result.frames, EVERY))
        for f, image in logged_images.items():
            np.testing.assert_array_equal(image, seen["views"][f][i])


def test_potentials_pattern_state_equal_the_trial_records(logged):
    _, data, result, _ = logged
    rec = result.records
    for i in range(CONFIG.robots):
        for k, name in enumerate(neural.NEURONS):
            frames, values = series(data, f"robot/{i}/neurons/{name}")
            np.testing.assert_array_equal(frames, np.arange(result.frames))
            np.testing.assert_array_equal(values.astype(np.float32), rec["potentials"][:, i, k])
            frames, values = series(data, f"robot/{i}/neurons/{name}/threshold")
            assert frames[0] == 0 and frames[-1] == result.frames - 1
            assert np.all(values == CONFIG.vision_params().spike_thresholds[k])
            fired = np.flatnonzero(rec["spikes"][:, i, k])
            if fired.size:
                frames, values = series(data, f"robot/{i}/spikes/{name}")
                np.testing.assert_array_equal(frames, fired)
                np.testing.assert_array_equal(values, rec["spikes"][fired, i, k])
        _, pattern = series(data, f"robot/{i}/pattern")
        np.testing.assert_array_equal(pattern, rec["pattern"][:, i])
        _, state = series(data, f"robot/{i}/state")
        np.testing.assert_array_equal(state, rec["state"][:, i])


def test_arena_shows_the_poses_the_views_were_rendered_from(logged):
    _, data, result, seen = logged
    rows = [(f, c["Points2D:positions"].as_py()) for f, c in data["arena/robots"]
            if f is not None and "Points2D:positions" in c]
    assert [f for f, _ in rows] == list(range(result.frames))
    for f, positions in rows:
        xy = np.array(positions, np.float32)
        expected = result.records["poses"][f][:, :2] * np.float32([1, -1])
        np.testing.assert_allclose(xy, expected, atol=1e-6)
        np.testing.assert_allclose(xy, seen["poses"][f][:, :2] * [1, -1], atol=1e-6)


def test_layer_maps_of_the_chosen_robot(logged):
    """8-bit maps, dequantised within half a level of the float maps, on a full-range scale."""
    _, data, _, seen = logged
    signed_seen = False
    for name in neural.kernels.LAYER_NAMES:
        entity = f"robot/{ROBOT}/layers/{name}"
        maps = images(data, entity)
        assert sorted(maps) == sorted(seen["layers"])
        frames, scales = series(data, f"{entity}/scale")
        assert list(frames) == sorted(maps)
        frames, offsets = series(data, f"{entity}/offset")
        assert list(frames) == sorted(maps)
        for f, scale, offset in zip(frames, scales, offsets):
            truth = seen["layers"][f][name].astype(np.float64)
            codes = maps[f].astype(np.float64)
            assert codes.shape == truth.shape
            np.testing.assert_allclose(offset + scale * codes, truth, rtol=0,
                                       atol=0.5 * scale * (1 + 1e-9) + 1e-12)
            top = np.abs(truth).max()
            signed = name == "dsn" or truth.min() < 0
            signed_seen |= signed and top > 0
            # the scale spans the map: the largest magnitude is the last gray level
            assert scale == pytest.approx(top / (127 if signed else 255), rel=1e-9)
            assert offset == pytest.approx(-128 * scale if signed else 0.0, abs=1e-300)
            if top > 0:
                assert np.abs(codes - (128 if signed else 0)).max() == (127 if signed else 255)
    assert signed_seen, "the test trial should have a signed map"


def test_one_log_entry_per_counted_event(logged):
    _, data, result, _ = logged
    assert result.events, "the test trial should produce events"
    rows = [(f, c["TextLog:text"].as_py()[0]) for f, c in data["events"] if "TextLog:text" in c]
    assert len(rows) == len(result.events) == sum(result.counts.values())
    assert sorted(f for f, _ in rows) == sorted(e[0] for e in result.events)
    for event in result.events:
        text, _ = rerun_log.describe_event(event)
        assert text in [t for _, t in rows]
        assert f"robot {event[1]} " in text and event[3] in text


def test_config_blueprint_and_static_walls(logged):
    path, data, _, _ = logged
    (frame, columns), = data["config"]
    assert frame is None and f'"seed": {CONFIG.seed}' in columns["TextDocument:text"].as_py()[0]
    assert all(f is None for f, _ in data["arena/walls"])
    assert RrdReader(path).blueprints(), "the blueprint travels with the recording"


def test_generic_api_for_open_loop_scenes(tmp_path):
    """One observer, one stimulus disc it does not own, no behaviour states."""
    path = tmp_path / "open.rrd"
    walls = np.array([[0, 0, 0.7, 0], [0.7, 0, 0.7, 0.55]])
    with rerun_log.TrialLogger(path, robot=0, every=2) as log:
        log.log_static(walls, {"course": "looming"})
        for f in range(5):
            pose = np.array([[0.1, 0.2, 0.0]])
            discs = np.array([[0.1, 0.2, 0.02, 0.3], [0.5 - 0.05 * f, 0.2, 0.02, 0.3]])
            views = np.full((1, 72, 99), f, np.uint8)
            log.log_frame(f, f / 30, pose, discs, views, np.full((1, 4), 0.1 * f),
                          np.zeros((1, 4), int), np.zeros(1, int))
    data = read_rrd(path)
    assert "arena/discs" in data and "robot/0/state" not in data
    assert sorted(images(data, "robot/0/camera")) == [0, 2, 4]
    discs = [np.array(c["Points2D:positions"].as_py()) for f, c in data["arena/discs"]
             if f is not None]
    assert len(discs) == 5 and np.allclose(discs[4], [[0.3, -0.2]])


@pytest.mark.parametrize("kwargs, needle", [
    (dict(path="x.txt"), "x.txt"),
    (dict(robot=3), "--rerun-robot"),
    (dict(every=0), "--rerun-every"),
    (dict(window=(2.0, 1.0)), r"--rerun-window.*\(2\.0, 1\.0\)"),
    (dict(window=(-1, 2)), r"--rerun-window.*\(-1, 2\)"),
    (dict(window=(1.0, 1.0)), "--rerun-window"),
    (dict(window=(0.0, float("nan"))), "--rerun-window"),
    (dict(window=(1.0,)), "--rerun-window"),
    (dict(window="1:2"), "--rerun-window"),
])
def test_bad_input_is_a_clear_error(tmp_path, kwargs, needle):
    kwargs = {"path": tmp_path / "x.rrd", **kwargs}
    with pytest.raises(ValueError, match=needle):
        rerun_observers.trial_observer(kwargs.pop("path"), CONFIG, **kwargs)


def test_without_rerun_nothing_is_imported(tmp_path):
    argv = ["arena", "--robots", "2", "--minutes", "0.01", "--out", str(tmp_path)]
    code = (f"import sys; from runs.cli import main; assert main({argv!r}) == 0; "
            "assert 'rerun' not in sys.modules, 'rerun imported'")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def test_openloop_recording_holds_repeat_0_of_each_course(tmp_path):
    from runs.experiments import openloop
    from runs.cli import main

    path = tmp_path / "ol.rrd"
    assert main(["openloop", "--pattern", "right", "--speed", "15", "--repeats", "2",
                 "--out", str(tmp_path / "o"), "--rerun", str(path), "--rerun-every", "3",
                 "--profile", "literal"]) == 0
    course = openloop.run_course("right", 15.0, repeats=2, seed=0)
    n = int(course.frames.max())
    data = read_rrd(path)
    assert {"robot/0/camera", "robot/0/neurons/DSN-R", "robot/0/layers/dsn", "events",
            "arena/walls"} <= set(data)
    frames, values = series(data, "robot/0/neurons/DSN-R")
    np.testing.assert_array_equal(frames, np.arange(n))
    np.testing.assert_array_equal(values, course.potentials[0, :n, 2])
    assert sorted(images(data, "robot/0/camera")) == list(range(0, n, 3))
    texts = [c["TextLog:text"].as_py()[0] for _, c in data["events"] if "TextLog:text" in c]
    assert any("course: right, 15 cm/s" in t for t in texts)


def test_four_robots_every_frame_take_at_most_40_kb_a_frame(tmp_path):
    path = tmp_path / "size.rrd"
    config = TrialConfig(minutes=3.0 / 60, robots=4, speed_cm_s=10.0, seed=3)
    result = record(path, config, robot=0, every=1)
    assert result.frames == 90
    data = read_rrd(path)
    assert sorted(images(data, "robot/3/camera")) == list(range(90))
    assert sorted(images(data, "robot/0/layers/dsn")) == list(range(90))
    assert os.path.getsize(path) / result.frames <= 40_000


def test_window_records_only_its_frames(tmp_path):
    """(1.0, 2.0) s at 30 fps: frames 30..59; images still on frames 0, K, 2K, ..."""
    path = tmp_path / "window.rrd"
    config = TrialConfig(minutes=3.0 / 60, robots=3, speed_cm_s=10.0, seed=3)
    full = record(path, config, robot=1, every=4, window=(1.0, 2.0))
    assert full.frames == 90
    data = read_rrd(path)
    window = list(range(30, 60))
    temporal = {f for rows in data.values() for f, _ in rows if f is not None}
    assert min(temporal) == 30 and max(temporal) == 59
    for i in range(config.robots):
        frames, values = series(data, f"robot/{i}/neurons/{neural.NEURONS[0]}")
        assert list(frames) == window
        np.testing.assert_array_equal(values.astype(np.float32),
                                      full.records["potentials"][30:60, i, 0])
        frames, _ = series(data, f"robot/{i}/neurons/{neural.NEURONS[0]}/threshold")
        assert frames[0] == 30 and frames[-1] == 59
        assert sorted(images(data, f"robot/{i}/camera")) == list(range(32, 60, 4))
    rows = [f for f, c in data["arena/robots"] if f is not None and "Points2D:positions" in c]
    assert rows == window
    assert sorted(images(data, "robot/1/layers/on")) == list(range(32, 60, 4))
    events = sorted(f for f, c in data.get("events", []) if "TextLog:text" in c)
    assert events == sorted(e[0] for e in full.events if 30 <= e[0] < 60)
    assert 0 < len(events) < len(full.events), "the trial should have events in and out"
    assert data["config"][0][0] is None and all(f is None for f, _ in data["arena/walls"])


def test_rerun_window_flag(tmp_path):
    path = tmp_path / "w.rrd"
    assert main(["arena", "--minutes", "0.05", "--out", str(tmp_path / "a"), "--rerun", str(path),
                 "--rerun-window", "1:2", "--no-frames"]) == 0
    temporal = {f for rows in read_rrd(path).values() for f, _ in rows if f is not None}
    assert min(temporal) == 30 and max(temporal) == 59
    assert main(["arena", "--minutes", "0.05", "--out", str(tmp_path / "b"), "--rerun",
                 str(tmp_path / "open.rrd"), "--rerun-window", "2:", "--no-frames"]) == 0
    temporal = {f for rows in read_rrd(tmp_path / "open.rrd").values() for f, _ in rows
                if f is not None}
    assert min(temporal) == 60 and max(temporal) == 89
