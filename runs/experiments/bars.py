"""The progress bar an experiment reports to, passed in by its caller.

An experiment that runs many steps (courses, video frames) takes a bar
factory, ``progress(total, unit, desc=None)``, returning a context manager
whose ``update(n)`` counts n steps done; the command line passes
``runs.execution.progress.bar``. Experiments never import that layer, so a
library caller gets no bar unless it asks for one.
"""

from __future__ import annotations

from typing import Callable, Protocol

__all__ = ["Bar", "BarFactory", "bar_or_silent", "silent"]


class Bar(Protocol):
    def __enter__(self) -> "Bar": ...

    def __exit__(self, *exc) -> None: ...

    def update(self, n: int = 1) -> None: ...


BarFactory = Callable[..., Bar]


class _Silent:
    """A bar that shows nothing."""

    def __enter__(self) -> "_Silent":
        return self

    def __exit__(self, *exc) -> None:
        return None

    def update(self, n: int = 1) -> None:
        return None


def silent(total, unit: str, desc: str | None = None) -> Bar:
    """The factory of a bar that shows nothing."""
    return _Silent()


def bar_or_silent(progress: BarFactory | None) -> BarFactory:
    """``progress``, or :func:`silent` when the caller passed none."""
    return silent if progress is None else progress
