"""Renderer throughput: robot-frames per second in the 70 x 55 cm arena, one core.

Each of n observers is also a disc (a Colias robot, 4 cm wide), placed at
random without overlap (fixed seed); one call renders every view of a frame.
"""

import argparse
import time

import numpy as np

import render

__all__ = ["arena_scene", "bench_render", "main"]

ARENA_M = (0.70, 0.55)
ROBOT_RADIUS_M = 0.02


def arena_scene(n, seed=0):
    """poses (n, 3), discs (n, 4) and walls (4, 4) of n robots scattered in the walled arena."""
    rng = np.random.default_rng(seed)
    width, depth = ARENA_M
    margin = ROBOT_RADIUS_M + 0.005
    centres = []
    for _ in range(100_000):
        if len(centres) == n:
            break
        p = rng.uniform((margin, margin), (width - margin, depth - margin))
        if all(np.hypot(*(p - q)) >= 2 * ROBOT_RADIUS_M + 0.002 for q in centres):
            centres.append(p)
    else:
        raise ValueError(f"could not place {n} robots in the arena")
    centres = np.array(centres).reshape(n, 2)
    poses = np.column_stack([centres, rng.uniform(-np.pi, np.pi, n)])
    discs = np.column_stack([centres, np.full(n, ROBOT_RADIUS_M), np.full(n, render.ROBOT_GRAY)])
    walls = np.array(
        [[0, 0, width, 0], [width, 0, width, depth], [width, depth, 0, depth], [0, depth, 0, 0]],
        float,
    )
    return poses, discs, walls


def bench_render(counts=(4, 7, 64), seconds=1.0, **keywords) -> list:
    """[{"n": n, "robot_frames_per_s": ...}] for each observer count; keywords go to render_views.

    The rate is the best of five equal slices of ``seconds`` (timeit's rule: the
    least disturbed slice is the closest to the code's own speed).
    """
    cam = render.Camera()
    results = []
    for n in counts:
        poses, discs, walls = arena_scene(n)
        own = np.arange(n)
        render.render_views(
            cam, poses, discs, walls, own, **keywords
        )  # compile, or load the cached kernel
        best = 0.0
        for _ in range(5):
            frames = 0
            start = time.perf_counter()
            elapsed = 0.0
            while elapsed < seconds / 5:
                for _ in range(5):
                    render.render_views(cam, poses, discs, walls, own, **keywords)
                frames += 5
                elapsed = time.perf_counter() - start
            best = max(best, frames / elapsed)
        results.append({"n": n, "robot_frames_per_s": n * best})
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="synvis bench render", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--counts", type=int, nargs="+", default=[4, 7, 64], help="observer counts")
    parser.add_argument("--seconds", type=float, default=1.0, help="timing per count")
    parser.add_argument(
        "--rays-per-column", type=int, default=None, help="override the anti-aliasing rays"
    )
    parser.add_argument(
        "--no-antialias", action="store_true", help="one ray a column, hard span edges"
    )
    args = parser.parse_args(argv)
    keywords = {}
    if args.rays_per_column is not None:
        keywords["rays_per_column"] = args.rays_per_column
    if args.no_antialias:
        keywords["antialias"] = False
    results = bench_render(tuple(args.counts), args.seconds, **keywords)
    print(f"{'observers':>9}  {'robot-frames/s':>14}  {'frames/s':>9}")
    for row in results:
        rate = row["robot_frames_per_s"]
        print(f"{row['n']:>9}  {rate:>14,.0f}  {rate / row['n']:>9,.0f}")
    return results


if __name__ == "__main__":
    main()
