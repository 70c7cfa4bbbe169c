"""How a Rerun recording looks: the viewer's layout, the event log's lines and the
config page."""

from __future__ import annotations

import json

import rerun.blueprint as rrb

import arena
import neural
from runs.recording.trial_video import STATE_COLORS_RGB

__all__ = ["blueprint", "config_markdown", "describe_event"]

_CAUSES = {
    arena.events.ALR: "avoids robot {other}, a looming robot",
    arena.events.ATR: "avoids robot {other}, a translating robot",
    arena.events.AP: "avoids wall {other}, the periphery ahead",
    arena.events.AN: "avoids nothing identifiable",
    arena.events.CWR: "collides with robot {other}, in its view",
    arena.events.CWP: "collides with wall {other}, in its view",
    arena.events.HWR: "is hit by robot {other} from outside its view",
    arena.events.HWP: "is pushed into wall {other} outside its view",
    arena.events.REFLEX: "is stuck: reflex turn",
}
_LEVELS = {"avoid": "INFO", "contact": "WARN", "reflex": "DEBUG"}


def describe_event(event) -> tuple[str, str]:
    """(text, level) of an ``arena.Event`` (frame, robot, event, cause, other)."""
    frame, robot, kind, cause, other = event
    what = _CAUSES.get(cause, f"{kind}").format(other=other)
    return f"frame {frame}: robot {robot} {what} ({kind} {cause})", _LEVELS.get(kind, "INFO")


def blueprint(robot: int = 0, names=neural.NEURONS) -> rrb.Blueprint:
    """Arena, the chosen robot's camera and its four potentials side by side."""
    r = f"robot/{robot}"
    potentials = [rrb.TimeSeriesView(origin=f"{r}/neurons/{name}", name=f"{name} (robot {robot})")
                  for name in names]
    layers = [rrb.Spatial2DView(origin=f"{r}/layers/{layer}", name=layer)
              for layer in neural.kernels.LAYER_NAMES]
    more = rrb.Tabs(
        rrb.Grid(*layers, name=f"layers (robot {robot})"),
        rrb.TimeSeriesView(origin=r, contents=[f"{r}/spikes/**", f"{r}/pattern", f"{r}/state"],
                           name=f"spikes, pattern, state (robot {robot})"),
        rrb.TextLogView(origin="events", name="events"),
        rrb.TextDocumentView(origin="config", name="config"),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial2DView(origin="arena", name="arena"),
                         rrb.Spatial2DView(origin=f"{r}/camera", name=f"robot {robot} camera"),
                         row_shares=[3, 2]),
            rrb.Vertical(*potentials),
            more,
            column_shares=[3, 3, 2],
        ),
        rrb.TimePanel(timeline="frame"),
        collapse_panels=False,
    )


def config_markdown(config: dict) -> str:
    states = ", ".join(f"{name} {rgb}" for name, rgb in zip(arena.STATE_NAMES, STATE_COLORS_RGB))
    patterns = ", ".join(f"{k} {name}" for k, name in enumerate(arena.PATTERN_NAMES))
    return "\n".join([
        "# synvis trial", "",
        "```json", json.dumps(config, indent=1, sort_keys=True, default=str), "```", "",
        f"- robot colour = behaviour state (RGB): {states}",
        "- `robot/<i>/state` codes: "
        + ", ".join(f"{k} {name}" for k, name in enumerate(arena.STATE_NAMES)),
        f"- `robot/<i>/pattern` codes: {patterns}",
        "- the arena is drawn with y negated (metres), so that +y is up",
    ])
