"""A command leaves no older output of its own beside the new ones."""

from runs.cli import main


def test_openloop_pattern_removes_an_older_grid(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    for name in ("fig4.png", "fig5.png"):  # an earlier 'openloop --all' into the same folder
        (out / name).write_bytes(b"old")
    (out / "notes.txt").write_text("mine")
    assert main(["openloop", "--pattern", "looming", "--repeats", "1",
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["course.csv", "course.png", "notes.txt",
                                                     "spikes.csv", "spikes.png"]
    assert (out / "notes.txt").read_text() == "mine"
