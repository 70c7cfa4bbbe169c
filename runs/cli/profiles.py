"""The ``--profile`` option every command that runs the vision system takes."""

from __future__ import annotations

from runs.errors import UserError

__all__ = ["profile_argument", "profile_of"]


def profile_of(args) -> dict:
    """The --profile's {"trial": ..., "vision": ...} (runs.fidelity.profile), a user
    error if unknown."""
    from runs.fidelity.profile import DEFAULT_PROFILE, load_profile

    try:
        return load_profile(getattr(args, "profile", None) or DEFAULT_PROFILE)
    except ValueError as error:
        raise UserError(str(error)) from None


def profile_argument(parser) -> None:
    from runs.fidelity.profile import DEFAULT_PROFILE, PROFILES

    parser.add_argument("--profile", help=f"modelling profile: {', '.join(PROFILES)} "
                                          f"(default {DEFAULT_PROFILE}; README, Modelling choices)")
