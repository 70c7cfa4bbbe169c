"""``synvis bench`` runs and reports every figure it promises (no timing asserted)."""

import json

from runs import bench
from runs.cli import main


def test_bench_parts_report_their_figures(tmp_path):
    neural = bench.bench_neural(counts=(1, 2), seconds=0.05)
    assert [r["n"] for r in neural["neural"]] == [1, 2]
    assert neural["reference_robot_frames_per_s"] > 0
    assert all(r["ratio_to_reference"] > 1 for r in neural["neural"])
    render = bench.bench_render_sizes((2,), ((99, 72), (198, 144)), seconds=0.05)
    assert [(r["width"], r["n"]) for r in render] == [(99, 2), (198, 2)]
    loop = bench.bench_loop(counts=(2,), frames=8)
    row = loop[0]
    assert set(row["split_us"]) == {"render", "neural", "control", "physics", "events", "glue"}
    assert {"render", "neural", "control", "physics"} <= set(row["kernel_us"])
    assert 0 <= row["glue_fraction"] < 1 and row["hour_seconds"] > 0
    result = {**neural, "neural_sizes": neural["neural"], "render": render,
              "render_sizes": render, "loop": loop}
    bench.plot_bench(result, tmp_path / "bench.png")
    assert (tmp_path / "bench.png").stat().st_size > 5000
    assert "glue" in bench.format_loop(loop)


def test_bench_command_writes_json(tmp_path, capsys):
    path = tmp_path / "b.json"
    assert main(["bench", "loop", "--frames", "8", "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    assert [r["n"] for r in data["loop"]] == list(bench.COUNTS)
    assert "robot-frames/s" in capsys.readouterr().out
    assert main(["bench", "neural", "--plot", str(tmp_path / "x.png")]) == 2
