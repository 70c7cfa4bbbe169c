"""Experiment settings from the command line and from TOML files (``--config``).

A TOML file holds the same names as the command's options (``robots = 7``,
``speed_cm_s = 10``), plus optional tables ``[trial]`` (any TrialConfig
field) and ``[vision]`` (vision parameter overrides by dotted name,
e.g. ``"lgmd1.k_sig" = 0.4``). An unknown key, a bad value or an unknown
model is a one-line error before any trial starts.
"""

from __future__ import annotations

import dataclasses
import pathlib
import tomllib

from runs.errors import UserError
from runs.experiments.trial import TrialConfig

__all__ = ["load_toml", "trial_config"]


def load_toml(path, allowed: set[str]) -> dict:
    """The file's settings; keys outside ``allowed`` (and the two tables) are errors."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise UserError(f"config file not found: {str(path)!r}")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise UserError(f"cannot parse config file {str(path)!r}: {error}") from None
    fields = {f.name for f in dataclasses.fields(TrialConfig)}
    for key, value in data.items():
        if key == "trial":
            if not isinstance(value, dict):
                raise UserError(f"{path}: [trial] must be a table")
            for inner in value:
                if inner not in fields:
                    raise UserError(f"{path}: unknown trial setting {inner!r}")
        elif key == "vision":
            if not isinstance(value, dict):
                raise UserError(f"{path}: [vision] must be a table")
        elif key not in allowed:
            raise UserError(f"{path}: unknown setting {key!r}")
    return data


def trial_config(labels=None, **settings) -> TrialConfig:
    """A TrialConfig, with its ValueError turned into a one-line user error naming
    the setting as ``labels`` ({field: flag or file key}) say the user gave it."""
    from runs.cli.checks import relabel

    vision = settings.pop("vision", None) or {}
    try:
        return TrialConfig(**settings, vision=tuple(vision.items()))
    except (ValueError, TypeError) as error:
        raise relabel(error, labels or {}) from None
