"""Checks of command settings, the same whether a value came from a flag or a file.

Every check raises a one-line UserError naming the setting and the value it
got, before any work starts. A setting that is a config field (a trial's
seed, a grid's robot counts and speeds) is checked against the range the
field declares (:func:`field`, :func:`listed`), never a range written here;
the others are the commands' own options. Every check accepts what the
configs accept (:mod:`runs.experiments.fields`).
"""

from __future__ import annotations

from runs.errors import UserError
from runs.experiments.fields import accepts, describe, field_meta, is_integer, is_number

__all__ = ["TABLE_HINTS", "field", "field_range", "integer", "integers", "listed", "names",
           "number", "numbers", "positive_seconds", "relabel", "runner"]

#: Settings of one trial that a table file may not hold: a table runs a grid.
TABLE_HINTS = {
    "model": "models = [...]", "robots": "robot_counts = [...]",
    "speed": "speeds = [...]", "speed_cm_s": "speeds = [...]", "seed": "first_seed = N",
}


def integer(name: str, value, low: int, high: int) -> int:
    if not is_integer(value) or not low <= value <= high:
        raise UserError(f"{name} must be an int in [{low}, {high}], got {value!r}")
    return int(value)


def number(name: str, value, low: float, high: float, unit: str = "") -> float:
    if not is_number(value) or not low <= value <= high:
        raise UserError(f"{name} must be a number in [{low:g}, {high:g}]{unit}, got {value!r}")
    return float(value)


def positive_seconds(name: str, value, high: float = 3600.0) -> float:
    if not is_number(value) or not 0 < value <= high:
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
        if not is_integer(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of ints in [{low}, {high}], got {value!r}")
    items = [int(v) for v in items]
    _distinct(name, items)
    return tuple(items)


def numbers(name: str, value, low: float, high: float, unit: str = "") -> tuple[float, ...]:
    items = _items(name, value, f"numbers in [{low:g}, {high:g}]{unit}")
    for item in items:
        if not is_number(item) or not low <= item <= high:
            raise UserError(f"{name} must be a list of numbers in [{low:g}, {high:g}]{unit}, "
                            f"got {value!r}")
    items = [float(v) for v in items]
    _distinct(name, items)
    return tuple(items)


def field_range(config, key: str) -> tuple:
    """The (low, high) that the field ``key`` of the config class ``config`` declares."""
    return field_meta(config, key)["range"]


def field(name: str, value, config, key: str, high=None):
    """``value`` of the setting ``name``, checked as the field ``key`` of the config
    class ``config`` declares it; ``high`` lowers the field's upper bound (a table's
    first seed leaves room for its other seeds)."""
    meta = dict(field_meta(config, key))
    if high is not None:
        meta["range"] = (meta["range"][0], min(high, meta["range"][1]))
    if not accepts(meta, value):
        raise UserError(f"{name} must be {describe(meta)}, got {value!r}")
    return _as_kind(meta, value)


def _as_kind(meta, value):
    # a grid's speeds are floats whether the file wrote 10 or 10.0: one trial key each
    return {int: int, float: float}.get(meta["kind"], lambda v: v)(value)


def _plural(what: str) -> str:
    for one, many in (("an int", "ints"), ("a finite number", "finite numbers"),
                      ("a number", "numbers")):
        if what.startswith(one):
            return many + what[len(one):]
    return what


def listed(name: str, value, config, key: str) -> tuple:
    """A non-empty list of distinct values of the setting ``name``, each checked as
    the field ``key`` of the config class ``config`` declares it."""
    meta = field_meta(config, key)
    what = _plural(describe(meta))
    items = _items(name, value, what)
    if not all(accepts(meta, item) for item in items):
        raise UserError(f"{name} must be a list of {what}, got {value!r}")
    items = [_as_kind(meta, item) for item in items]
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
