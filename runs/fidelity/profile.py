"""Named modelling profiles: a [trial] and a [vision] table, like ``--config``.

- ``literal``: the paper read literally, our documented defaults (the raw
  spike counts in the switch, Eq. 13's tracking turn as it is).
- ``calibrated``: the result of ``synvis calibrate`` on the paper's
  open-loop claims (Figs. 4-6) only; never fitted to Table II.

``--profile NAME`` on every command that runs the vision system puts the
profile under the command's own settings: defaults < profile < ``--config``
file < flags. A profile file is also a valid ``--config`` file.
"""

from __future__ import annotations

import dataclasses
import pathlib
import tomllib

__all__ = ["DEFAULT_PROFILE", "PROFILES", "load_profile", "profile_path", "read_profile_file"]

#: The shipped profiles, in runs/fidelity/profiles/<name>.toml.
PROFILES = ("literal", "calibrated")

#: The profile a command uses without --profile: calibrated, because it meets
#: more of the paper's open-loop claims than literal (11.25 of 12 against 9.67).
DEFAULT_PROFILE = "calibrated"


def profile_path(name: str) -> pathlib.Path:
    if name not in PROFILES:
        raise ValueError(f"unknown profile {name!r}; choose one of {', '.join(PROFILES)}")
    return pathlib.Path(__file__).with_name("profiles") / f"{name}.toml"


def read_profile_file(path) -> dict:
    """{"trial": {...}, "vision": {...}} of a profile file, checked by building a TrialConfig."""
    from runs.experiments.trial import TrialConfig

    path = pathlib.Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"cannot read profile {str(path)!r}: {error}") from None
    unknown = set(data) - {"trial", "vision"}
    if unknown:
        raise ValueError(f"{path}: unknown table {sorted(unknown)[0]!r} (a profile has "
                         f"[trial] and [vision])")
    trial, vision = dict(data.get("trial", {})), dict(data.get("vision", {}))
    fields = {f.name for f in dataclasses.fields(TrialConfig)} - {"vision"}
    for key in trial:
        if key not in fields:
            raise ValueError(f"{path}: unknown trial setting {key!r}")
    TrialConfig(**trial, vision=tuple(vision.items()))  # every value checked here
    return {"trial": trial, "vision": vision}


def load_profile(name: str) -> dict:
    """The shipped profile ``name``: {"trial": {...}, "vision": {...}}."""
    return read_profile_file(profile_path(name))
