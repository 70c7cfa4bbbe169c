"""The command line: ``synvis`` (argument parsing and the ``_cmd_*`` functions only)."""

from runs.cli.main import main

__all__ = ["main"]
