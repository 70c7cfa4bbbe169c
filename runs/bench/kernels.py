"""The compiled kernels alone: the vision system and the renderer, robot-frames/s on one
core (best of several timed repeats, after a warm-up)."""

from __future__ import annotations

import time

import numpy as np

__all__ = ['COUNTS', 'SIZES', 'arena_scene', 'bench_neural', 'bench_render_sizes', 'best_rate', 'format_neural', 'format_render', 'load_reference', 'main_neural']


COUNTS = (1, 4, 7, 16, 64)


SIZES = ((99, 72), (198, 144), (396, 288))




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
    """The slow NumPy reference of the vision system (neural.reference)."""
    from neural.reference import ReferenceVision

    return ReferenceVision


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
    lines.append("NumPy reference (neural/reference.py): "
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


def format_render(rows) -> str:
    lines = ["renderer (one core, no sensor noise), robot-frames per second"]
    for row in rows:
        lines.append(f"  {row['n']:>3} robots {row['width']:>4}x{row['height']:<4} "
                     f"{row['robot_frames_per_s']:>12,.0f}")
    return "\n".join(lines)
