"""Settings fields that declare their own bounds, and the one check of them in ``runs``.

Each scalar field of a ``runs`` config dataclass is made by :func:`number`,
:func:`integer` or :func:`choice`; the bounds live in the field's metadata,
the dataclass's ``__post_init__`` calls :func:`check_fields`, and the command
line reads the same bounds back (:func:`check_value`), so that a range is
written once, beside its field.

``runs`` composes the packages, so it uses the arena's check itself rather
than a copy of it (``neural``, ``arena`` and ``render`` each keep their own,
as they do not import each other): an int field takes a Python or NumPy
integer, a number field any finite Python or NumPy real; never a bool, NaN
or an infinity. NumPy scalars are stored as the Python int or float of the
same value, so that a config holds plain values (its JSON and its key do not
depend on where a value came from).
"""

from __future__ import annotations

from arena._fields import (accepts, check_fields, check_value, choice, describe, field_meta,
                           integer, is_integer, is_number, number, plain)

__all__ = ["accepts", "check_fields", "check_value", "choice", "describe", "field_meta",
           "integer", "is_integer", "is_number", "number", "plain"]
