"""The thresholds of the ground-truth rules, and the named rule sets.

The paper labelled its events from a top-down video and gives no rule; the
rules are ours (``arena.causes``), and how strict they are decides the
absolute level of SR1 and SR2. So the choice is stated and varied: every
trial labels each event under every named rule set at once, and the tables
report the rates under each, from the same trials.

- ``strict`` (the default): an avoidance is ALR only when the predicted
  closest approach is a contact (a gap of at most 5 mm); a contact is CwR
  when any part of the other disc was in view.
- ``video``: what a person labelling the top-down video would call it: a
  robot whose closest approach within the horizon leaves a gap under 4 cm
  (one body length) was looming; a contact is CwR only when the other
  robot's centre was inside the field of view (a robot that only grazed
  the edge of the view hit from the side, HwR).
"""

from dataclasses import dataclass

from arena._fields import check_fields, choice, number

__all__ = ["CONTACT_VIEWS", "RULE_SET_NAMES", "EventRules", "rule_set"]

#: How much of the other robot must be in view for a contact to count as CwR.
CONTACT_VIEWS = ("edge", "centre")

#: The named rule sets; the first is the default.
RULE_SET_NAMES = ("strict", "video")


@dataclass(frozen=True)
class EventRules:
    """Thresholds of the ground-truth rules (see ``arena.causes``).

    - ``horizon_s`` 1.5 s: how far ahead a closest approach is predicted;
      at 6 cm/s each, two robots closing head-on are 'looming' from 22 cm.
    - ``contact_margin_m`` 5 mm added to the touching distance ``2 r``: a
      predicted closest gap up to this is a looming robot (ALR).
    - ``view_range_m`` 0.30 m: robots farther away (under 8 of the camera's
      99 columns wide) are not taken as an avoidance's cause.
    - ``wall_ahead_m`` 0.15 m: a wall is 'close ahead' when the robot would
      touch it after this much straight travel (2.5 s at 6 cm/s, 1.5 s at
      10 cm/s): the LGMDs fire for a wall 8-15 cm ahead.
    - ``wall_view_margin_deg`` 30 degrees: a wall contact is CwP when the
      wall's nearest point is within the view widened by this on each side,
      the angular radius of a touching robot, so walls and robots are seen
      alike.
    - ``contact_view`` "edge": a contact is CwR when any part of the other
      disc was in view; "centre": only when its centre was.
    """

    horizon_s: float = number(1.5, 0, low_open=True)
    contact_margin_m: float = number(0.005, 0)
    view_range_m: float = number(0.30, 0, low_open=True)
    wall_ahead_m: float = number(0.15, 0, low_open=True)
    wall_view_margin_deg: float = number(30.0, 0, 180, high_open=True)
    contact_view: str = choice("edge", CONTACT_VIEWS)

    def __post_init__(self):
        check_fields(self, "EventRules.")


def rule_set(name: str) -> EventRules:
    """The named rule set (``RULE_SET_NAMES``)."""
    if name == "strict":
        return EventRules()
    if name == "video":
        return EventRules(contact_margin_m=0.04, contact_view="centre")
    raise ValueError(f"unknown rule set {name!r}; choose one of {', '.join(RULE_SET_NAMES)}")

