"""``synvis bench``: throughput of the kernels, measured in one run.

Figures are robot-frames per second on one core (numba kernels run
single-threaded). Each measurement warms up first (JIT compile or cache
load), then takes the best of several timed repeats, which is the figure
least disturbed by other work on the machine.
"""

from __future__ import annotations

import contextlib
import importlib.util
import pathlib
import time

import numpy as np

from runs.experiments.trial import Trial

__all__ = [
    "arena_scene",
    "bench_all",
    "bench_loop",
    "bench_neural",
    "bench_render_sizes",
    "best_rate",
    "format_all",
    "load_reference",
    "main_neural",
    "peak_memory_mb",
]

COUNTS = (1, 4, 7, 16, 64)
SIZES = ((99, 72), (198, 144), (396, 288))
LOOP_PARTS = Trial.PARTS
#: The split's names for Trial.PARTS, in the words of the per-frame split:
#: rendering, the neural vision system, behaviours and wheels, Chipmunk, events.
SPLIT_NAMES = {"render": "render", "see": "neural", "control": "control",
               "physics": "physics", "count": "events"}

REPO = pathlib.Path(__file__).resolve().parents[2]


def best_rate(step, items_per_call: int, seconds: float, repeats: int = 5) -> float:
    """Items per second of ``step()``: the best of ``repeats`` timed blocks."""
    step()
    t0 = time.perf_counter()
    calls = 0
    while time.perf_counter() - t0 < 0.05 or calls < 3:
        step()
        calls += 1
    per_call = (time.perf_counter() - t0) / calls
    block = max(1, int(seconds / repeats / per_call))
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(block):
            step()
        best = min(best, (time.perf_counter() - t0) / block)
    return items_per_call / best


def load_reference():
    """The slow NumPy reference of tests/, when the source tree is at hand."""
    path = REPO / "tests" / "reference_neural.py"
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("reference_neural", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.ReferenceVision


def _frames(n, height, width, n_frames=32, seed=0):
    from runs.experiments.synthetic import bar_clip

    lefts = np.linspace(-12, width, n_frames)
    clip = bar_clip(lefts, height=height, width=width, noise=2.0, seed=seed,
                    bar_height_px=0.4 * height)
    return [np.ascontiguousarray(np.repeat(f[None], n, axis=0)) for f in clip]


def bench_neural(counts=(1, 4, 7, 64), height=72, width=99, seconds=1.0, reference=True):
    """Robot-frames/s of the vision system for each robot count, and the reference's."""
    import neural

    rows = []
    for n in counts:
        vision = neural.VisionSystem(neural.VisionParams(), n_robots=n, height=height, width=width)
        frames = _frames(n, height, width)
        state = {"k": 0}

        def step():
            vision.step(frames[state["k"] % len(frames)])
            state["k"] += 1

        rows.append({"n": n, "height": height, "width": width,
                     "robot_frames_per_s": best_rate(step, n, seconds)})
    result = {"neural": rows}
    ref_cls = load_reference() if reference else None
    if ref_cls is not None:
        ref = ref_cls(neural.VisionParams(), height, width)
        frames = _frames(1, height, width)
        state = {"k": 0}

        def ref_step():
            ref.step(frames[state["k"] % len(frames)][0])
            state["k"] += 1

        ref_rate = best_rate(ref_step, 1, min(seconds, 1.0), repeats=3)
        result["reference_robot_frames_per_s"] = ref_rate
        for row in rows:
            row["ratio_to_reference"] = row["robot_frames_per_s"] / ref_rate
    return result


def format_neural(result) -> str:
    lines = ["neural kernel (one core), robot-frames per second",
             f"{'robots':>7} {'size':>9} {'robot-frames/s':>15} {'x NumPy ref':>12}"]
    for row in result["neural"]:
        ratio = row.get("ratio_to_reference")
        lines.append(f"{row['n']:>7} {row['width']:>4}x{row['height']:<4} "
                     f"{row['robot_frames_per_s']:>15,.0f} "
                     f"{'' if ratio is None else f'{ratio:>11.0f}x'}")
    ref = result.get("reference_robot_frames_per_s")
    lines.append("NumPy reference (tests/reference_neural.py): "
                 + ("not available (no source tree)" if ref is None else f"{ref:,.0f} robot-frames/s"))
    return "\n".join(lines)


def main_neural(seconds=1.0) -> dict:
    result = bench_neural(seconds=seconds)
    print(format_neural(result), flush=True)
    return result


def arena_scene(n, seed=0):
    """poses (n, 3), discs (n, 4) and walls of n robots scattered in the walled arena."""
    import arena
    import render

    cfg = arena.ArenaConfig(n_robots=n)
    poses = arena.World(cfg, seed=seed).poses()  # its seeded, non-overlapping placement
    discs = np.column_stack([poses[:, :2], np.full(n, cfg.robot_radius_m),
                             np.full(n, render.ROBOT_GRAY)])
    return poses, discs, np.ascontiguousarray(arena.arena_walls(cfg.width_m, cfg.height_m))


def bench_render_sizes(counts=COUNTS, sizes=((99, 72),), seconds=1.0) -> list[dict]:
    """Robot-frames/s of the raycaster for each robot count and image size."""
    import render

    rows = []
    for width, height in sizes:
        cam = render.Camera(width=width, height=height)
        for n in counts:
            poses, discs, walls = arena_scene(n)
            own = np.arange(n)
            rate = best_rate(lambda: render.render_views(cam, poses, discs, walls, own), n, seconds)
            rows.append({"n": n, "width": width, "height": height, "robot_frames_per_s": rate})
    return rows


def _timed_frame(trial, totals):
    """One closed-loop frame, its parts (Trial.PARTS) timed one by one."""
    clock = time.perf_counter
    last = clock()
    for part in trial.PARTS:
        getattr(trial, part)()
        now = clock()
        totals[part] += now - last
        last = now


#: The compiled work of a frame: numba kernels and Chipmunk's solver, by the
#: module attribute through which the loop calls them.
KERNELS = (
    ("render", "render.views", "render_kernel"),
    ("neural", "neural.kernels", "vision_step"),
    ("control", "arena.behaviour", "behaviour_step"),
)


@contextlib.contextmanager
def kernel_clock(totals):
    """Accumulate the time spent inside the compiled kernels while active."""
    import importlib

    import pymunk

    clock = time.perf_counter
    patched = []

    def timed(name, function):
        def wrapper(*args, **kwargs):
            t0 = clock()
            try:
                return function(*args, **kwargs)
            finally:
                totals[name] = totals.get(name, 0.0) + clock() - t0
        return wrapper

    try:
        for name, module_name, attribute in KERNELS:
            module = importlib.import_module(module_name)
            original = getattr(module, attribute)
            setattr(module, attribute, timed(name, original))
            patched.append((module, attribute, original))
        original_step = pymunk.Space.step
        pymunk.Space.step = timed("physics", original_step)
        patched.append((pymunk.Space, "step", original_step))
        yield totals
    finally:
        for owner, attribute, original in reversed(patched):
            setattr(owner, attribute, original)


def bench_loop(counts=COUNTS, frames=600, speed_cm_s=10.0) -> list[dict]:
    """The whole closed loop per robot count: throughput, real-time factor, per-frame split.

    Three passes of ``frames`` frames: the loop as trials run it (best of four
    blocks) for the throughput; every part of a frame (Trial.PARTS) timed for
    the split; and the compiled kernels clocked (``kernel_clock``), 'glue'
    being the frame minus its kernels: the Python around them.
    """
    from runs.experiments.trial import Trial, TrialConfig

    rows = []
    for n in counts:
        config = TrialConfig(robots=n, speed_cm_s=speed_cm_s, seed=1, minutes=600.0)
        trial = Trial(config)
        for _ in range(30):  # compile / load caches, leave the start-up transient
            trial.step()
        block = max(1, frames // 4)
        loop = float("inf")
        for _ in range(4):  # the best block: least disturbed by the rest of the machine
            t0 = time.perf_counter()
            for _ in range(block):
                trial.step()
            loop = min(loop, (time.perf_counter() - t0) / block)
        totals = dict.fromkeys(LOOP_PARTS, 0.0)
        for _ in range(frames):
            _timed_frame(trial, totals)
        split = {SPLIT_NAMES[part]: 1e6 * totals[part] / frames for part in LOOP_PARTS}
        best = None
        for _ in range(4):
            kernels = {}
            t0 = time.perf_counter()
            with kernel_clock(kernels):
                for _ in range(block):
                    trial.step()
            clocked = (time.perf_counter() - t0) / block
            if best is None or clocked < best[0]:
                best = (clocked, kernels)
        clocked, kernels = best
        kernel_us = {k: 1e6 * v / block for k, v in kernels.items()}
        # Python is everything outside the compiled kernels
        split["glue"] = max(0.0, 1e6 * clocked - sum(kernel_us.values()))
        rows.append({
            "n": n,
            "frame_us": 1e6 * loop,
            "robot_frames_per_s": n / loop,
            "real_time_factor": (1.0 / config.fps) / loop,
            "hour_seconds": 108_000 * loop,
            "split_us": split,
            "kernel_us": kernel_us,
            "glue_fraction": split["glue"] / (1e6 * clocked),
        })
    return rows


def peak_memory_mb(robots=7, minutes=1.0) -> float:
    """Peak resident memory of a fresh worker process running one trial."""
    import subprocess
    import sys

    code = ("import resource; from runs.experiments.trial import TrialConfig, run_trial; "
            f"run_trial(TrialConfig(robots={robots}, minutes={minutes}, seed=1)); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1]) / 1024.0


def bench_all(seconds=1.0, frames=600, plot=None) -> dict:
    result = bench_neural(counts=COUNTS, seconds=seconds)
    result["neural_sizes"] = [
        row for (w, h) in SIZES[1:]
        for row in bench_neural(counts=(4,), height=h, width=w, seconds=seconds,
                                reference=False)["neural"]]
    result["render"] = bench_render_sizes(COUNTS, SIZES[:1], seconds)
    result["render_sizes"] = bench_render_sizes((4,), SIZES[1:], seconds)
    result["loop"] = bench_loop(COUNTS, frames)
    result["peak_memory_mb"] = {"robots_7_trial": peak_memory_mb()}
    from runs.bench.logging_cost import bench_logging

    result["logging"] = bench_logging()
    if plot:
        plot_bench(result, plot)
        result["plot"] = str(plot)
    return result


def format_render(rows) -> str:
    lines = ["renderer (one core, no sensor noise), robot-frames per second"]
    for row in rows:
        lines.append(f"  {row['n']:>3} robots {row['width']:>4}x{row['height']:<4} "
                     f"{row['robot_frames_per_s']:>12,.0f}")
    return "\n".join(lines)


def format_loop(rows) -> str:
    parts = (*(SPLIT_NAMES[p] for p in LOOP_PARTS), "glue")
    lines = ["whole closed loop (one core); split in us per frame by part of the loop; "
             "glue: Python outside the compiled kernels (numba, Chipmunk)",
             f"{'robots':>7} {'us/frame':>9} {'robot-frames/s':>15} {'x real time':>12} "
             f"{'1 h takes':>10} " + " ".join(f"{p:>8}" for p in parts) + f" {'glue %':>7}"]
    for row in rows:
        split = row["split_us"]
        lines.append(f"{row['n']:>7} {row['frame_us']:>9.0f} {row['robot_frames_per_s']:>15,.0f} "
                     f"{row['real_time_factor']:>12.1f} {row['hour_seconds']:>9.1f}s "
                     + " ".join(f"{split[p]:>8.1f}" for p in parts)
                     + f" {100 * row['glue_fraction']:>6.0f}%")
    return "\n".join(lines)


def format_all(result) -> str:
    lines = [format_neural(result), "", "neural kernel by image size (4 robots)"]
    for row in result["neural_sizes"]:
        lines.append(f"  {row['width']:>4}x{row['height']:<4} {row['robot_frames_per_s']:>12,.0f}"
                     " robot-frames/s")
    lines += ["", format_render(result["render"] + result["render_sizes"]), "",
              format_loop(result["loop"]), "",
              f"peak memory of one worker (7-robot trial): "
              f"{result['peak_memory_mb']['robots_7_trial']:.0f} MB", ""]
    from runs.bench.logging_cost import format_logging

    lines.append(format_logging(result["logging"]))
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
