"""``synvis video`` and ``synvis demo`` end to end, and their one-line errors."""

import csv

import numpy as np

from runs.cli import main
from runs.synthetic import make_clip
from runs.video import read_gray_video, write_gray_video


def test_video_writes_csv_and_png(tmp_path):
    clip = np.concatenate([make_clip("looming", 20.0), make_clip("right", 20.0)])
    path = tmp_path / "clip.avi"
    write_gray_video(path, clip)
    back = read_gray_video(path, native=True)[:, :, :99]  # written padded to 100 wide
    assert np.abs(back.astype(int) - clip).max() <= 1  # FFV1 is (nearly) lossless
    assert main([ "video", str(path), "--out", str(tmp_path / "out")]) == 0
    rows = list(csv.DictReader(open(tmp_path / "out" / "neurons.csv")))
    assert len(rows) == len(clip)
    assert set(rows[0]) == {"frame", "LGMD1", "LGMD2", "DSN-R", "DSN-L", "spikes_LGMD1",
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
