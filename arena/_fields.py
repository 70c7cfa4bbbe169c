"""Config fields that declare their own bounds, and the one check of them in ``arena``.

Each scalar field of ``arena``'s config dataclasses is made by :func:`number`,
:func:`integer` or :func:`choice`; the bounds live in the field's metadata
and every ``__post_init__`` calls :func:`check_fields`, so that a range is
written once, beside its field.

What a field accepts is what ``neural`` and ``render`` accept (each package
has its own copy of this check, as they do not import each other; ``runs``
uses this one; tests/test_validators.py holds them to one behaviour): an int field takes a
Python or NumPy integer, a number field any finite Python or NumPy real;
never a bool, NaN or an infinity. NumPy scalars are stored as the Python
int or float of the same value.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["accepts", "check_fields", "check_value", "choice", "describe", "field_meta",
           "integer", "is_integer", "is_number", "number", "plain"]


def number(default: float, low: float = -math.inf, high: float = math.inf, *,
           low_open: bool = False, high_open: bool = False, unit: str = ""):
    """A finite real field in [low, high] (``low_open`` / ``high_open``: the bound
    itself excluded); ``unit`` is shown after the range in an error."""
    return dataclasses.field(default=default, metadata={
        "kind": float, "range": (low, high), "open": (low_open, high_open), "unit": unit})


def integer(default: int, low: int = -math.inf, high: int = math.inf):
    """An int field in [low, high]."""
    return dataclasses.field(default=default, metadata={
        "kind": int, "range": (low, high), "open": (False, False), "unit": ""})


def choice(default: str, options: tuple[str, ...]):
    """A field taking one of ``options``."""
    return dataclasses.field(default=default, metadata={"kind": str, "choices": tuple(options)})


def is_integer(value) -> bool:
    # a bool is an int to Python, never a count or a seed to a user
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def is_number(value) -> bool:
    if is_integer(value):
        return True  # an int too large for a float is still finite
    return isinstance(value, (float, np.floating)) and math.isfinite(value)


def plain(value):
    """A NumPy scalar as the Python int or float of the same value; others as they are."""
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _shown(bound) -> str:
    return str(bound) if isinstance(bound, int) else f"{bound:g}"


def describe(meta) -> str:
    """What a field of metadata ``meta`` takes, in words: 'an int in [1, 64]',
    'a number in (0, 1440]', 'a finite number > 0 (m)', 'one of a, b'."""
    if meta["kind"] is str:
        return f"one of {', '.join(meta['choices'])}"
    (low, high), (low_open, high_open) = meta["range"], meta["open"]
    bounded = math.isfinite(low) and math.isfinite(high)
    noun = "an int" if meta["kind"] is int else "a number" if bounded else "a finite number"
    if bounded:
        left, right = "(" if low_open else "[", ")" if high_open else "]"
        bounds = f" in {left}{_shown(low)}, {_shown(high)}{right}"
    elif math.isfinite(low):
        bounds = f" {'>' if low_open else '>='} {_shown(low)}"
    elif math.isfinite(high):
        bounds = f" {'<' if high_open else '<='} {_shown(high)}"
    else:
        bounds = ""
    return noun + bounds + (f" ({meta['unit']})" if meta["unit"] else "")


def accepts(meta, value) -> bool:
    """Whether a field of metadata ``meta`` takes ``value``."""
    if meta["kind"] is str:
        return isinstance(value, str) and value in meta["choices"]
    if not (is_integer(value) if meta["kind"] is int else is_number(value)):
        return False
    (low, high), (low_open, high_open) = meta["range"], meta["open"]
    above = low < value if low_open else low <= value
    below = value < high if high_open else value <= high
    return above and below


def check_value(meta, value, name: str):
    """``value`` as a field of metadata ``meta`` holds it (see :func:`plain`); a
    ValueError '``name`` must be ..., got ...' when the field does not take it."""
    if not accepts(meta, value):
        raise ValueError(f"{name} must be {describe(meta)}, got {value!r}")
    return plain(value)


def check_fields(config, prefix: str = "") -> None:
    """Check every declared field of the (frozen) dataclass ``config`` and store
    NumPy scalars as plain values; errors name ``prefix + field``."""
    for spec in dataclasses.fields(config):
        if "kind" not in spec.metadata:
            continue
        value = check_value(spec.metadata, getattr(config, spec.name), prefix + spec.name)
        object.__setattr__(config, spec.name, value)


def field_meta(cls, name: str):
    """The declared metadata of ``cls``'s field ``name``."""
    return {f.name: f for f in dataclasses.fields(cls)}[name].metadata
