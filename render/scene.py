"""The scene as plain arrays: checked and converted, with one-line errors.

Shapes are checked in Python, values in one numba pass (a frame's check costs
about a microsecond, not one NumPy call per rule).
"""

import numpy as np
from numba import njit

__all__ = ["check_scene"]

_LAYOUTS = {
    "poses": ((3,), "(n, 3)"),
    "discs": ((4, 5), "(m, 4) or (m, 5)"),
    "walls": ((4,), "(k, 4)"),
}
_DISC_COLUMNS = {2: "radius", 3: "gray level", 4: "height"}


def check_scene(poses, discs, walls, own):
    """C-contiguous float64 poses (n, 3), discs (m, 4|5), walls (k, 4) and int64 own (n,).

    own None means no exclusion (all -1). Raises ValueError naming the first bad value.
    """
    poses = _table("poses", poses)
    discs = _table("discs", discs)
    walls = _table("walls", walls)
    own = _own(own, poses.shape[0])
    code, i, j = _first_problem(poses, discs, walls, own)
    if code:
        raise ValueError(_message(code, i, j, poses, discs, walls, own))
    return poses, discs, walls, own


def _table(name, value):
    columns, layout = _LAYOUTS[name]
    if (
        type(value) is np.ndarray
        and value.dtype == np.float64
        and value.ndim == 2
        and value.flags.c_contiguous
    ):
        arr = value  # the common case, without a copy
    else:
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ValueError(f"{name} must be a float array of shape {layout}: {error}") from None
        if arr.size == 0 and arr.ndim <= 2:
            return np.zeros((0, columns[0]), dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] not in columns:
        raise ValueError(f"{name} must have shape {layout}, got {arr.shape}")
    return np.ascontiguousarray(arr)


def _own(own, n):
    if own is None:
        return np.full(n, -1, dtype=np.int64)
    arr = np.asarray(own)
    if arr.shape != (n,):
        raise ValueError(f"own must have shape ({n},) to match poses, got {arr.shape}")
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"own must hold integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


@njit(cache=True)
def _first_problem(poses, discs, walls, own):
    """(code, row, column) of the first bad value, code 0 if none (see _message)."""
    for i in range(poses.shape[0]):
        for j in range(poses.shape[1]):
            if not np.isfinite(poses[i, j]):
                return 1, i, j
    for i in range(discs.shape[0]):
        for j in range(discs.shape[1]):
            if not np.isfinite(discs[i, j]):
                return 2, i, j
        if not discs[i, 2] > 0.0:
            return 3, i, 2
        if not 0.0 <= discs[i, 3] <= 1.0:
            return 4, i, 3
        if discs.shape[1] == 5 and not discs[i, 4] > 0.0:
            return 3, i, 4
    for i in range(walls.shape[0]):
        for j in range(walls.shape[1]):
            if not np.isfinite(walls[i, j]):
                return 5, i, j
        if walls[i, 0] == walls[i, 2] and walls[i, 1] == walls[i, 3]:
            return 6, i, 0
    for i in range(own.shape[0]):
        if own[i] < -1 or own[i] >= discs.shape[0]:
            return 7, i, 0
    return 0, 0, 0


def _message(code, i, j, poses, discs, walls, own):
    if code == 1:
        return f"poses[{i}, {j}] is not finite ({poses[i, j]!r})"
    if code == 2:
        return f"discs[{i}, {j}] is not finite ({discs[i, j]!r})"
    if code == 3:
        return f"discs[{i}, {j}] ({_DISC_COLUMNS[j]}) must be > 0, got {discs[i, j]!r}"
    if code == 4:
        return f"discs[{i}, 3] (gray level) must be in [0, 1], got {discs[i, 3]!r}"
    if code == 5:
        return f"walls[{i}, {j}] is not finite ({walls[i, j]!r})"
    if code == 6:
        return f"walls[{i}] has zero length"
    return f"own[{i}] = {own[i]} is not -1 or a disc index below {discs.shape[0]}"
