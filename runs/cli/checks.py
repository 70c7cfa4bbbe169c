"""Checks of command settings, the same whether a value came from a flag or a file.

Every check raises a one-line UserError naming the setting and the value it
got, before any work starts.
"""

from __future__ import annotations

import math

from runs.errors import UserError

__all__ = ["TABLE_HINTS", "integer", "integers", "names", "number", "numbers", "positive_seconds",
           "relabel", "runner"]

#: Settings of one trial that a table file may not hold: a table runs a grid.
TABLE_HINTS = {
    "model": "models = [...]", "robots": "robot_counts = [...]",
    "speed": "speeds = [...]", "speed_cm_s": "speeds = [...]", "seed": "first_seed = N",
}


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def integer(name: str, value, low: int, high: int) -> int:
    if not _is_int(value) or not low <= value <= high:
        raise UserError(f"{name} must be an int in [{low}, {high}], got {value!r}")
    return value


def number(name: str, value, low: float, high: float, unit: str = "") -> float:
    if not _is_number(value) or not low <= value <= high:
        raise UserError(f"{name} must be a number in [{low:g}, {high:g}]{unit}, got {value!r}")
    return float(value)


def positive_seconds(name: str, value, high: float = 3600.0) -> float:
    if not _is_number(value) or not 0 < value <= high:
        raise UserError(f"{name} must be a number of seconds in (0, {high:g}], got {value!r}")
    return float(value)


def _items(name: str, value, what: str) -> list:
    if not isinstance(value, (list, tuple)) or not value:
        raise UserError(f"{name} must be a non-empty list of {what}, got {value!r}")
    return list(value)


def _shown(item) -> str:
    """A list item as the user would type it: 10 for 10.0, 'lgmd2' quoted."""
    if isinstance(item, float) and item.is_integer():
        return str(int(item))
    return repr(item)


def _distinct(name: str, items) -> None:
    # a repeated value would run one trial and count it twice
    seen = set()
    for item in items:
        if item in seen:  # 10 == 10.0: the same speed
            raise UserError(f"{name} lists {_shown(item)} twice")
        seen.add(item)


def integers(name: str, value, low: int, high: int) -> tuple[int, ...]:
    items = _items(name, value, f"ints in [{low}, {high}]")
    for item in items:
        if not _is_int(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of ints in [{low}, {high}], got {value!r}")
    _distinct(name, items)
    return tuple(items)


def numbers(name: str, value, low: float, high: float, unit: str = "") -> tuple[float, ...]:
    items = _items(name, value, f"numbers in [{low:g}, {high:g}]{unit}")
    for item in items:
        if not _is_number(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of numbers in [{low:g}, {high:g}]{unit}, "
                            f"got {value!r}")
    items = [float(v) for v in items]
    _distinct(name, items)
    return tuple(items)


def names(name: str, value, allowed) -> tuple[str, ...]:
    items = _items(name, value, f"names ({', '.join(allowed)})")
    what = name.lstrip("-").rstrip("s").replace("_", " ")
    for item in items:
        if item not in allowed:
            raise UserError(f"{name}: unknown {what} {item!r}; choose from {', '.join(allowed)}")
    _distinct(name, items)
    return tuple(items)


def relabel(error: Exception, labels: dict[str, str]) -> UserError:
    """``error``'s one line with the setting it begins with named as the user gave it:
    ``labels`` maps a setting's internal key to its flag (or to its key in a file)."""
    text = str(error)
    for key, label in labels.items():
        if text.startswith((f"{key} ", f"{key}:")):
            return UserError(label + text[len(key):])
    return UserError(text)


def runner(workers, scheduler, prefix: str = "") -> None:
    """The pool's size and the Dask address, when given (``prefix``: '--' for flags)."""
    from runs.execution.parallel import check_scheduler

    if workers is not None:
        integer(f"{prefix}workers", workers, 1, 1024)
    if scheduler is not None:
        check_scheduler(scheduler)
