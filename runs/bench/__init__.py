"""Benchmarks: ``synvis bench`` (kernels alone, the whole loop, logging costs)."""

from runs.bench.kernels import (COUNTS, SIZES, arena_scene, bench_neural, bench_render_sizes,
                                best_rate, format_neural, format_render, load_reference,
                                main_neural)
from runs.bench.loop import LOOP_PARTS, SPLIT_NAMES, bench_loop, format_loop, peak_memory_mb
from runs.bench.report import bench_all, format_all, plot_bench

__all__ = ["COUNTS", "LOOP_PARTS", "SIZES", "SPLIT_NAMES", "arena_scene", "bench_all",
           "bench_loop", "bench_neural", "bench_render_sizes", "best_rate", "format_all",
           "format_loop", "format_neural", "format_render", "load_reference", "main_neural",
           "peak_memory_mb", "plot_bench"]
