"""Errors that reach the user as one line, without a traceback."""

__all__ = ["UserError"]


class UserError(Exception):
    """Bad input from the user: a missing file, a bad value, an unknown name."""
