"""``synvis bench``: every figure in one run, as text, JSON and a plot."""

from __future__ import annotations

from runs.bench.kernels import (COUNTS, SIZES, bench_neural, bench_render_sizes, format_neural,
                                format_render)
from runs.bench.batch import BATCH_TRIALS, bench_batch, format_batch, format_table
from runs.bench.loop import bench_loop, format_loop, peak_memory_mb

__all__ = ['bench_all', 'format_all', 'plot_bench']


def bench_all(seconds=1.0, frames=600, plot=None, trials=None, table=None) -> dict:
    """Every figure; ``table()`` (when given) times the whole Table II last: an
    iterable of bench_table rows (runs.bench.batch), run as it is read."""
    result = bench_neural(counts=COUNTS, seconds=seconds)
    result["neural_sizes"] = [
        row for (w, h) in SIZES[1:]
        for row in bench_neural(counts=(4,), height=h, width=w, seconds=seconds,
                                reference=False)["neural"]]
    result["render"] = bench_render_sizes(COUNTS, SIZES[:1], seconds)
    result["render_sizes"] = bench_render_sizes((4,), SIZES[1:], seconds)
    result["loop"] = bench_loop(COUNTS, frames)
    result["batch"] = bench_batch(trials=BATCH_TRIALS if trials is None else trials,
                                  frames=frames, seconds=seconds)
    result["peak_memory_mb"] = {"robots_7_trial": peak_memory_mb()}
    from runs.bench.logging_cost import bench_logging

    result["logging"] = bench_logging()
    if table is not None:
        # the whole Table II, at 1 seed and (when asked) at more
        result["tables"] = list(table())
        result["table"] = result["tables"][-1]
    if plot:
        plot_bench(result, plot)
        result["plot"] = str(plot)
    return result


def format_all(result) -> str:
    lines = [format_neural(result), "", "neural kernel by image size (4 robots)"]
    for row in result["neural_sizes"]:
        lines.append(f"  {row['width']:>4}x{row['height']:<4} {row['robot_frames_per_s']:>12,.0f}"
                     " robot-frames/s")
    lines += ["", format_render(result["render"] + result["render_sizes"]), "",
              format_loop(result["loop"]), "", format_batch(result["batch"]), "",
              f"peak memory of one worker (7-robot trial): "
              f"{result['peak_memory_mb']['robots_7_trial']:.0f} MB", ""]
    from runs.bench.logging_cost import format_logging

    lines.append(format_logging(result["logging"]))
    if "table" in result:
        lines.append("")
        lines += [format_table(row) for row in result.get("tables", [result["table"]])]
    return "\n".join(lines)


def plot_bench(result, path) -> None:
    """Robot-frames/s against robots and against image size."""
    from runs.recording.plots import figure

    fig, (a, b) = figure(1, 2, figsize=(11, 4))
    for key, label in (("neural", "neural kernel"), ("render", "renderer"), ("loop", "whole loop")):
        rows = result[key]
        a.plot([r["n"] for r in rows], [r["robot_frames_per_s"] for r in rows], "o-", label=label)
    a.set_xscale("log", base=2)
    a.set_yscale("log")
    a.set_xlabel("robots")
    a.set_ylabel("robot-frames per second (one core)")
    a.legend()
    a.grid(alpha=0.3)
    for key, base, label in (("neural_sizes", "neural", "neural kernel"),
                             ("render_sizes", "render", "renderer")):
        rows = [r for r in result[base] if r["n"] == 4] + result[key]
        pixels = [r["width"] * r["height"] for r in rows]
        b.plot(pixels, [r["robot_frames_per_s"] for r in rows], "o-", label=label)
    b.set_xscale("log")
    b.set_yscale("log")
    b.set_xlabel("pixels per image (99x72 .. 396x288), 4 robots")
    b.set_ylabel("robot-frames per second")
    b.legend()
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
