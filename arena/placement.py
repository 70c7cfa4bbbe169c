"""Where things are: the arena's wall faces and the robots' starting poses.

The arena is the rectangle ``[0, width_m] x [0, height_m]``; its four walls,
indexed 0 bottom (y = 0), 1 right (x = width), 2 top (y = height), 3 left
(x = 0), run counter-clockwise. Headings are CCW from +x.
"""

import math

import numpy as np

__all__ = ["arena_walls", "checked_poses", "random_poses"]

_PLACEMENT_TRIES = 10_000


def arena_walls(width_m, height_m):
    """(4, 4) float64 wall faces ``x0, y0, x1, y1``, counter-clockwise."""
    w, h = float(width_m), float(height_m)
    return np.array(
        [[0.0, 0.0, w, 0.0], [w, 0.0, w, h], [w, h, 0.0, h], [0.0, h, 0.0, 0.0]]
    )


def random_poses(cfg, rng):
    """(n, 3) uniform non-overlapping poses, one robot at a time by rejection,
    ``placement_gap_m`` apart and from the walls."""
    r, gap = cfg.robot_radius_m, cfg.placement_gap_m
    low = r + gap
    high_x, high_y = cfg.width_m - low, cfg.height_m - low
    if high_x <= low or high_y <= low:
        raise ValueError(f"robots of radius {r} m do not fit in the arena")
    min_dist_sq = (2 * r + gap) ** 2
    poses = np.empty((cfg.n_robots, 3))
    for i in range(cfg.n_robots):
        for _ in range(_PLACEMENT_TRIES):
            x, y = rng.uniform(low, high_x), rng.uniform(low, high_y)
            d = (poses[:i, 0] - x) ** 2 + (poses[:i, 1] - y) ** 2
            if not (d < min_dist_sq).any():
                break
        else:
            raise ValueError(f"n_robots={cfg.n_robots} do not fit in the arena without overlap")
        poses[i] = x, y, rng.uniform(-math.pi, math.pi)
    return poses


def checked_poses(cfg, poses):
    """``poses`` as a (n, 3) float64 array, checked to be finite, inside the
    arena and free of overlaps."""
    poses = np.array(poses, dtype=np.float64)
    n, r = cfg.n_robots, cfg.robot_radius_m
    if poses.shape != (n, 3) or not np.isfinite(poses).all():
        raise ValueError(f"poses must be a finite ({n}, 3) array, got shape {poses.shape}")
    x, y = poses[:, 0], poses[:, 1]
    if ((x < r) | (x > cfg.width_m - r) | (y < r) | (y > cfg.height_m - r)).any():
        raise ValueError(f"poses must keep the robots inside the arena, got {poses.tolist()}")
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    np.fill_diagonal(d, np.inf)
    if (d < 2 * r).any():
        raise ValueError(f"poses must not overlap robots, got {poses.tolist()}")
    return poses
