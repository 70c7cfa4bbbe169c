"""The command line: ``synvis`` (argument parsing and the ``_cmd_*`` functions only)."""

from runs.cli.main import main, profile_argument, profile_of

__all__ = ["main", "profile_argument", "profile_of"]
