"""Checks of command settings, the same whether a value came from a flag or a file.

Every check raises a one-line UserError naming the setting and the value it
got, before any work starts.
"""

from __future__ import annotations

import math

from runs.errors import UserError

__all__ = ["TABLE_HINTS", "integer", "integers", "names", "number", "numbers", "positive_seconds",
           "runner"]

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


def integers(name: str, value, low: int, high: int) -> tuple[int, ...]:
    items = _items(name, value, f"ints in [{low}, {high}]")
    for item in items:
        if not _is_int(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of ints in [{low}, {high}], got {value!r}")
    return tuple(items)


def numbers(name: str, value, low: float, high: float, unit: str = "") -> tuple[float, ...]:
    items = _items(name, value, f"numbers in [{low:g}, {high:g}]{unit}")
    for item in items:
        if not _is_number(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of numbers in [{low:g}, {high:g}]{unit}, "
                            f"got {value!r}")
    return tuple(float(v) for v in items)


def names(name: str, value, allowed) -> tuple[str, ...]:
    items = _items(name, value, f"names ({', '.join(allowed)})")
    for item in items:
        if item not in allowed:
            raise UserError(f"{name}: unknown {name.rstrip('s')} {item!r}; choose from "
                            f"{', '.join(allowed)}")
    return tuple(items)


def runner(workers, scheduler, prefix: str = "") -> None:
    """The pool's size and the Dask address, when given (``prefix``: '--' for flags)."""
    from runs.execution.parallel import check_scheduler

    if workers is not None:
        integer(f"{prefix}workers", workers, 1, 1024)
    if scheduler is not None:
        check_scheduler(scheduler)
