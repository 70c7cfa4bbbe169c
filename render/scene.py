"""The scene, or a batch of independent scenes, as plain arrays: checked and converted,
with one-line errors.

Shapes are checked in Python, values in one numba pass (a frame's check costs
about a microsecond, not one NumPy call per rule).
"""

import functools

import numpy as np
from numba import njit

from render.hashing import as_key

__all__ = ["check_frame", "check_keys", "check_scene", "check_scenes"]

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
    return check_scenes(poses, discs, walls, own)[:4]


def check_scenes(poses, discs, walls, own, view_starts=None, disc_starts=None):
    """check_scene's arrays, and int64 view_starts, disc_starts (K + 1,) of K scenes
    (render.render_scenes): own[i] indexes the discs of observer i's scene.

    Starts None (both) mean one scene: (0, n) and (0, m).
    """
    poses, discs = _table("poses", poses), _table("discs", discs)
    walls = _table("walls", walls)
    own = _own(own, poses.shape[0])
    if view_starts is None and disc_starts is None:
        view_starts, disc_starts = _one_scene(poses.shape[0], discs.shape[0])
    else:
        view_starts = _starts("view_starts", view_starts)
        disc_starts = _starts("disc_starts", disc_starts)
        if view_starts.shape != disc_starts.shape:
            raise ValueError(
                "view_starts and disc_starts must have the same length (scenes + 1), got"
                f" {view_starts.shape[0]} and {disc_starts.shape[0]}"
            )
    poses, discs = check_frame(poses, discs, walls, own, view_starts, disc_starts)
    return poses, discs, walls, own, view_starts, disc_starts


def check_frame(poses, discs, walls, own, view_starts, disc_starts):
    """A frame's poses and discs (check_scene's) against walls, own and starts
    that :func:`check_scenes` has already checked and converted: their layout,
    then every value in one numba pass. Returns the two as float64 arrays."""
    poses, discs = _table("poses", poses), _table("discs", discs)
    code, i, j = _first_problem(poses, discs, walls, own, view_starts, disc_starts)
    if code:
        message = _message(code, i, j, poses, discs, walls, own, view_starts, disc_starts)
        raise ValueError(message)
    return poses, discs


def check_keys(name, value, count):
    """value (count,) of ints (any sign or size, as render.hashing.as_key) as uint64 keys."""
    if not isinstance(value, np.ndarray):
        try:
            items = list(value)
        except TypeError:
            message = f"{name} must have shape ({count},), one per scene, got {value!r}"
            raise ValueError(message) from None
        if len(items) == count and all(_is_int(v) for v in items):
            return np.array([as_key(v) for v in items], dtype=np.uint64)  # any int, exactly
        value = np.array(items, dtype=object)  # for the message below
    if value.shape != (count,):
        raise ValueError(f"{name} must have shape ({count},), one per scene, got {value.shape}")
    if value.dtype.kind == "i":
        return value.astype(np.int64).view(np.uint64)  # two's complement: as_key's wrap
    if value.dtype.kind == "u" or value.size == 0:
        return value.astype(np.uint64)
    bad = next((v for v in value if not _is_int(v)), None)
    if value.dtype.kind == "O" and bad is None:
        return np.array([as_key(v) for v in value], dtype=np.uint64)
    what = value.dtype if value.dtype.kind != "O" else type(bad).__name__
    raise ValueError(f"{name} must hold integers, got {what}")


@functools.lru_cache(maxsize=64)
def _one_scene(n, m):
    """The starts (0, n) and (0, m) of one scene; kept, as a frame's allocations cost
    more than its checks (the kernel only reads them, and they are never handed out)."""
    return np.array((0, n), dtype=np.int64), np.array((0, m), dtype=np.int64)


_FLOAT64 = np.dtype(np.float64)
_INT64 = np.dtype(np.int64)


def _table(name, value):
    columns, layout = _LAYOUTS[name]
    if (
        type(value) is np.ndarray
        and value.dtype is _FLOAT64  # `is`: cheaper than ==; a miss takes the general path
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
    if (
        type(own) is np.ndarray
        and own.dtype is _INT64
        and own.shape == (n,)
        and own.flags.c_contiguous
    ):
        return own  # the common case, without a copy
    if own is None:
        return np.full(n, -1, dtype=np.int64)
    arr = np.asarray(own)
    if arr.shape != (n,):
        raise ValueError(f"own must have shape ({n},) to match poses, got {arr.shape}")
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"own must hold integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _starts(name, value):
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be an int array of shape (scenes + 1,): {error}") from None
    if arr.ndim != 1 or arr.shape[0] < 1:
        raise ValueError(f"{name} must have shape (scenes + 1,), got {arr.shape}")
    if not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name} must hold integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _is_int(value):
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


@njit(cache=True)
def _first_problem(poses, discs, walls, own, view_starts, disc_starts):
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
    for code, starts, total in ((8, view_starts, poses.shape[0]), (9, disc_starts, discs.shape[0])):
        last = starts.shape[0] - 1
        if starts[0] != 0:
            return code, 0, 0
        for i in range(1, last + 1):
            if starts[i] < starts[i - 1]:
                return code, i, 0
        if starts[last] != total:
            return code, last, 0
    for scene in range(view_starts.shape[0] - 1):
        scene_discs = disc_starts[scene + 1] - disc_starts[scene]
        for i in range(view_starts[scene], view_starts[scene + 1]):
            if own[i] < -1 or own[i] >= scene_discs:
                return 7, i, scene
    return 0, 0, 0


def _message(code, i, j, poses, discs, walls, own, view_starts, disc_starts):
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
    if code == 7:
        scenes = view_starts.shape[0] - 1
        scene_discs = disc_starts[j + 1] - disc_starts[j]
        where = f" (observer {i} is in scene {j})" if scenes > 1 else ""
        return f"own[{i}] = {own[i]} is not -1 or a disc index below {scene_discs}{where}"
    if code == 8:
        name, starts, total, count = "view_starts", view_starts, "poses", poses.shape[0]
    else:
        name, starts, total, count = "disc_starts", disc_starts, "discs", discs.shape[0]
    if i == 0 and starts[0] != 0:
        return f"{name}[0] must be 0, got {starts[0]}"
    if starts[i] < starts[i - 1]:
        return (
            f"{name}[{i}] = {starts[i]} is below {name}[{i - 1}] = {starts[i - 1]}: starts must"
            " not decrease"
        )
    return f"{name}[{i}] (the last) must be the number of {total}, {count}, got {starts[i]}"
