"""``synvis video`` and ``synvis demo`` end to end, and their one-line errors."""

import csv
import json
import tracemalloc

import numpy as np
import pytest

from runs.cli import main
from runs.experiments.synthetic import make_clip
from runs.experiments.video import read_gray_video, write_gray_video


def test_video_writes_csv_and_png(tmp_path):
    clip = np.concatenate([make_clip("looming", 20.0), make_clip("right", 20.0)])
    path = tmp_path / "clip.avi"
    write_gray_video(path, clip)
    back = read_gray_video(path, native=True)[:, :, :99]  # written padded to 100 wide
    assert np.abs(back.astype(int) - clip).max() <= 1  # FFV1 is (nearly) lossless
    assert main([ "video", str(path), "--out", str(tmp_path / "out")]) == 0
    rows = list(csv.DictReader(open(tmp_path / "out" / "neurons.csv")))
    assert len(rows) == len(clip)
    assert set(rows[0]) == {"frame", "time_s", "LGMD1", "LGMD2", "DSN-R", "DSN-L", "spikes_LGMD1",
                            "spikes_LGMD2", "spikes_DSN-R", "spikes_DSN-L", "pattern",
                            "collision"}
    patterns = {row["pattern"] for row in rows}
    assert "LOOMING" in patterns and "TRANSLATION_RIGHT" in patterns
    assert (tmp_path / "out" / "neurons.png").stat().st_size > 10_000


def test_video_native_size(tmp_path):
    clip = make_clip("looming", 20.0, height=96, width=128)
    path = tmp_path / "big.avi"
    write_gray_video(path, clip)
    assert main(["video", str(path), "--out", str(tmp_path / "o"), "--native"]) == 0
    assert len(list(csv.reader(open(tmp_path / "o" / "neurons.csv")))) == len(clip) + 1


def test_video_errors_are_one_line(tmp_path, capsys):
    assert main(["video", str(tmp_path / "missing.mp4"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "missing.mp4" in err
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"not a video")
    assert main(["video", str(junk), "--out", str(tmp_path)]) == 2
    assert "junk.mp4" in capsys.readouterr().err
    path = tmp_path / "c.avi"
    write_gray_video(path, make_clip("static"))
    assert main(["video", str(path), "--out", str(tmp_path), "--model", "lgmd3"]) == 2
    assert "lgmd3" in capsys.readouterr().err


def test_video_uses_the_files_frame_rate_or_fps(tmp_path):
    clip = make_clip("looming", 20.0)
    path = tmp_path / "c25.avi"
    write_gray_video(path, clip, fps=25.0)
    assert main(["video", str(path), "--out", str(tmp_path / "a")]) == 0
    info = json.loads((tmp_path / "a" / "neurons.json").read_text())
    assert (info["fps"], info["fps_source"], info["frames"]) == (25.0, "file", len(clip))
    rows = list(csv.DictReader(open(tmp_path / "a" / "neurons.csv")))
    assert float(rows[-1]["time_s"]) == (len(clip) - 1) / 25.0
    assert main(["video", str(path), "--out", str(tmp_path / "b"), "--fps", "30"]) == 0
    info = json.loads((tmp_path / "b" / "neurons.json").read_text())
    assert (info["fps"], info["fps_source"]) == (30.0, "--fps")
    # the time constants follow the rate: the two runs see different dynamics
    a = open(tmp_path / "a" / "neurons.csv").read().splitlines()[1:]
    b = open(tmp_path / "b" / "neurons.csv").read().splitlines()[1:]
    assert [r.split(",")[2:] for r in a] != [r.split(",")[2:] for r in b]


def _peak_bytes(path, out):
    tracemalloc.start()
    try:
        assert main(["video", str(path), "--out", str(out), "--native"]) == 0
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_video_frames_are_streamed(tmp_path):
    frame = make_clip("right", 20.0, height=120, width=160)
    short, long = tmp_path / "short.avi", tmp_path / "long.avi"
    write_gray_video(short, (frame[i % len(frame)] for i in range(60)))
    write_gray_video(long, (frame[i % len(frame)] for i in range(1200)))
    small, large = _peak_bytes(short, tmp_path / "s"), _peak_bytes(long, tmp_path / "l")
    # 1,140 more frames of 160 x 120 would be 21 MB if they were held
    assert large - small < 2_000_000, (small, large)


def test_damaged_video_is_a_warning(tmp_path, capsys):
    clip = np.concatenate([make_clip("looming", 20.0)] * 2)
    path = tmp_path / "d.mp4"
    write_gray_video(path, clip)
    data = bytearray(path.read_bytes())
    third = len(data) // 3
    data[third:third + 4000] = np.random.default_rng(0).integers(0, 256, 4000, np.uint8).tobytes()
    path.write_bytes(bytes(data))
    assert main(["video", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and f"of the {len(clip)} frames" in warnings[0], err
    assert err.count("\n") == 1  # FFmpeg's own complaints are silenced
    info = json.loads((tmp_path / "o" / "neurons.json").read_text())
    assert info["frames"] < info["announced_frames"] == len(clip)


def test_bad_video_input_creates_nothing(tmp_path, capsys):
    clip = tmp_path / "c.avi"
    write_gray_video(clip, make_clip("static"))
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"not a video")
    for argv in ([str(clip), "--fps", "0"], [str(clip), "--model", "lgmd3"], [str(junk)],
                 [str(tmp_path / "missing.mp4")]):
        assert main(["video", *argv, "--out", str(tmp_path / "new" / "out")]) == 2
        err = capsys.readouterr().err
        assert err.startswith("synvis: error: ") and err.count("\n") == 1, err
        assert not (tmp_path / "new").exists(), argv


@pytest.mark.parametrize("suffix", [".png", ".jpg"])
def test_a_still_image_is_not_a_video(tmp_path, capsys, suffix):
    import cv2

    image = tmp_path / f"still{suffix}"
    assert cv2.imwrite(str(image), make_clip("static")[0])
    assert main(["video", str(image), "--out", str(tmp_path / "new")]) == 2
    assert capsys.readouterr().err == f"synvis: error: {str(image)!r} is not a video: 1 frame\n"
    assert not (tmp_path / "new").exists()
