"""Parameter fields that declare their own bounds, and the one check of them.

Each scalar field of the parameter dataclasses is made by :func:`number`,
:func:`integer` or :func:`choice`, and each nested layer by :func:`layer`;
the bounds live in the field's metadata, and every dataclass's
``__post_init__`` calls :func:`check_fields`, so that a bound is written
once, beside its field.  :func:`with_overrides` sets fields by their dotted
path, and its errors name the path as written.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["check_fields", "choice", "integer", "layer", "number", "with_overrides"]


def number(default: float, low: float, high: float):
    """A float field in [low, high]: a Python or NumPy real (an int too), never a
    bool or NaN; every bound is finite, so an infinity is out of range."""
    return dataclasses.field(default=default, metadata={"kind": float, "range": (low, high)})


def integer(default: int, low: int, high: int, *, odd: bool = False):
    """An int field in [low, high]: a Python or NumPy integer; floats and bools
    are rejected, as a float would be truncated, or fail, somewhere downstream."""
    return dataclasses.field(default=default,
                             metadata={"kind": int, "range": (low, high), "odd": odd})


def choice(default: str, options: tuple[str, ...]):
    """A field taking one of ``options``."""
    return dataclasses.field(default=default, metadata={"kind": str, "choices": options})


def layer(cls, factory=None):
    """A nested parameter dataclass of type ``cls``, made by ``factory`` (``cls``
    by default)."""
    return dataclasses.field(default_factory=factory or cls, metadata={"kind": cls})


def _is_integer(value) -> bool:
    # a bool is an int to Python, never a count to a user
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _number_ok(value, low, high) -> bool:
    # NaN fails the comparison too, so it is rejected with the same message
    number = _is_integer(value) or isinstance(value, (float, np.floating))
    return number and low <= value <= high


def _integer_ok(value, low, high, odd) -> bool:
    return _is_integer(value) and low <= value <= high and (not odd or value % 2 == 1)


def _plain(value):
    """A NumPy scalar as the Python int or float of the same value: the
    parameters then hash, compare and print alike wherever a value came from."""
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def check_fields(params, prefix: str) -> None:
    """Check every declared field of the dataclass ``params``; raise a
    ValueError naming ``prefix.field`` (the field alone when prefix is '')."""
    for spec in dataclasses.fields(params):
        kind = spec.metadata.get("kind")
        value = getattr(params, spec.name)
        name = f"{prefix}.{spec.name}" if prefix else spec.name
        if kind is float:
            low, high = spec.metadata["range"]
            if not _number_ok(value, low, high):
                raise ValueError(f"{name} must be in [{low}, {high}], got {value!r}")
            object.__setattr__(params, spec.name, _plain(value))
        elif kind is int:
            low, high = spec.metadata["range"]
            if not _integer_ok(value, low, high, spec.metadata["odd"]):
                what = "an odd int" if spec.metadata["odd"] else "an int"
                raise ValueError(f"{name} must be {what} in [{low}, {high}], got {value!r}")
            object.__setattr__(params, spec.name, _plain(value))
        elif kind is str:
            options = spec.metadata["choices"]
            if value not in options:
                raise ValueError(f"{name} must be one of {', '.join(options)}, got {value!r}")
        elif isinstance(kind, type) and not isinstance(value, kind):
            raise ValueError(f"{name} must be a {kind.__name__}, got {value!r}")


def with_overrides(params, overrides: dict):
    """A copy of the VisionParams ``params`` with dotted-name overrides, e.g.
    {"lgmd1.k_sig": 0.4}.

    Unknown names raise a ValueError naming them; values are range-checked by
    the dataclasses.
    """
    nested: dict[str, dict] = {}
    top: dict = {}
    for key, value in overrides.items():
        head, _, tail = key.partition(".")
        names = {f.name for f in dataclasses.fields(params)}
        if head not in names or (tail and not dataclasses.is_dataclass(getattr(params, head))):
            raise ValueError(f"unknown vision parameter {key!r}")
        if tail:
            section = getattr(params, head)
            if tail not in {f.name for f in dataclasses.fields(section)}:
                raise ValueError(f"unknown vision parameter {key!r}")
            nested.setdefault(head, {})[tail] = value
        else:
            top[head] = value
    for head, changes in nested.items():
        try:
            top[head] = dataclasses.replace(getattr(params, head), **changes)
        except ValueError as error:
            raise ValueError(_as_written(str(error), head)) from None
    return dataclasses.replace(params, **top)


def _as_written(message: str, head: str) -> str:
    """A layer's error under the name the user wrote: 'lgmd1.k_sig', not 'lgmd.k_sig'."""
    prefix, dot, rest = message.partition(".")
    return f"{head}.{rest}" if dot and prefix.isidentifier() else message
