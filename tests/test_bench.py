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
    assert data["provenance"]["kernels"]["mode"] in ("portable", "native")
    assert "robot-frames/s" in capsys.readouterr().out
    assert main(["bench", "neural", "--plot", str(tmp_path / "x.png")]) == 2


def test_bench_batch_and_table_report_their_figures(tmp_path, capsys):
    from runs.bench.batch import bench_batch, bench_table, format_batch, format_table

    rows = bench_batch(counts=(2,), trials=2, frames=8, seconds=0.05)
    row = rows[0]
    assert (row["n"], row["trials"]) == (2, 2)
    assert set(row["split_us"]) == {"render", "see", "control", "physics", "count"}
    assert row["hour_seconds"] > 0 and 0 < row["loop_to_kernel"] < 5
    assert "loop/kernel" in format_batch(rows)
    table = bench_table(minutes=0.02, seeds=1, workers=1)
    assert table["trials"] == 12 and table["wall_seconds"] > 0
    assert "12 trials" in format_table(table)
    path = tmp_path / "t.json"
    assert main(["bench", "table", "--table-minutes", "0.02", "--workers", "1",
                 "--json", str(path)]) == 0
    assert json.loads(path.read_text())["table"]["seeds"] == 1
    assert main(["bench", "batch", "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err


def test_bench_all_times_table_ii_at_one_seed_then_at_the_seeds_asked():
    import argparse

    from runs.cli.bench import _tables

    args = argparse.Namespace(table_minutes=0.02, table_seeds=2, workers=1)
    rows = list(_tables(args))
    assert [r["seeds"] for r in rows] == [1, 2] and [r["trials"] for r in rows] == [12, 24]
    args.table_seeds = 1
    assert [r["seeds"] for r in _tables(args)] == [1]


def test_bench_target_alternates_the_two_targets_and_keeps_each_ones_best(monkeypatch, capsys):
    # the children themselves: the figures of this process's kernels (a child of each
    # mode would compile the native kernels afresh, a minute of the suite)
    from runs.bench import target

    target._measure(0.02, 3, 1)
    measured = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(measured) == {"target", "kernel_4", "kernel_48", "hour_seconds_4"}
    calls = []

    def child(mode, seconds, frames, trials):
        calls.append(mode)
        k = len(calls)
        return {**measured, "target": {**measured["target"], "mode": mode},
                "kernel_4": 100.0 * k, "kernel_48": 50.0 * k, "hour_seconds_4": 100.0 / k}

    monkeypatch.setattr(target, "_child", child)
    result = target.bench_target(rounds=2, seconds=0.01, frames=3, trials=1)
    assert calls == ["portable", "native"] * 3  # one untimed round, then two timed ones
    assert result["portable"]["kernel_4"] == 500.0 and result["native"]["kernel_4"] == 600.0
    assert result["hour_4_ratio"] == (100.0 / 6) / (100.0 / 5)
    assert "portable / native" in target.format_target(result)


def test_bench_compile_alternates_the_two_compiles_and_keeps_each_ones_best(monkeypatch,
                                                                             capsys):
    # the child itself, on this process's warm cache (a cold one is minutes of the suite)
    from runs.bench import compile as bench_compile

    bench_compile._measure(True)
    measured = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(measured) == {"compile_seconds", "cpu_seconds_main", "cpu_seconds_render"}
    calls = []

    def child(mode):
        calls.append(mode)
        k = len(calls)
        return {"seconds": 100.0 / k, "cpu_seconds": 80.0, "critical_cpu_seconds": 40.0 + k,
                **measured}

    monkeypatch.setattr(bench_compile, "_child", child)
    assert main(["bench", "compile", "--rounds", "2"]) == 0
    assert calls == ["parallel", "serial"] * 2
    out = capsys.readouterr().out
    assert "round 2 of 2, serial: 25.0 s" in out and "busier process CPU" in out
    result = bench_compile.bench_compile(rounds=1)
    assert result["speedup"] == (100.0 / 6) / (100.0 / 5)
    assert main(["bench", "compile", "--rounds", "0"]) == 2
    assert "--rounds" in capsys.readouterr().err
