"""What ``synvis fit-table`` may change, and the seeds it may use.

The space is the calibration's (Table 1's ranges, our free choices, the
switch's comparison: runs.fidelity.search_space), the tracking option and
its rate with the Morris screening's ranges (runs.fidelity.sensitivity),
Eq. 13's g_w, and the arena's appearance (the screening's ranges, plus the
texture's kind). A point is one profile that all three models share: the
LGMD parameters and the appearance act in every model, the DSN ones only
where there are DSNs.
"""

from __future__ import annotations

from runs.experiments import stage
from runs.experiments.trial import TrialConfig
from runs.experiments.trial_config import TEXTURES
from runs.fidelity import search_space, sensitivity
from runs.fidelity.bank import TURN_RATES_RAD_S
from runs.fidelity.search_space import Parameter

__all__ = ["APPEARANCE", "CONFIRM_SEEDS", "PARAMETERS", "RUNG_SEEDS", "TRAINING_SEEDS",
           "base_config", "check", "fastest_turn", "literal_values", "profile", "rung_seeds",
           "scene", "starting_points", "suggest", "values_from_profile"]

#: Every seed a search may run: rung k of the schedule uses 1001 + 10 k onwards.
#: The README's own experiments use seeds 0-21 and 101-104; 16-20 are held out.
TRAINING_SEEDS = range(1001, 1100)
#: The held-out confirmation seeds of ``--confirm``: never run by a search.
CONFIRM_SEEDS = range(2001, 2101)
#: Seeds a rung may have (rung k's block of TRAINING_SEEDS).
RUNG_SEEDS = 10

_SCREENED = {f.name: f for f in sensitivity.FACTORS}


def _screened(name: str, source: str) -> Parameter:
    f = _SCREENED[name]
    return Parameter(f.name, f.kind, f.low, f.high, f.choices, source)


#: The appearance: in every model and in the open-loop stage.
APPEARANCE = ("texture", "texture_period_m", "wall_dark", "wall_light", "robot_gray",
              "camera_noise")

PARAMETERS = search_space.PARAMETERS + (
    _screened("tracking", "the tracking turn (option)"),
    _screened("turn_limit_rad_s", "its rate, rad/s (rate_limit, efference)"),
    Parameter("steer_gain", "float", 0.0, 0.2,
              source="g_w of Eq. 13 (ours 0.1; 0: no tracking turn)"),
    Parameter("texture", "choice", choices=TEXTURES, source="the wall's texture"),
    _screened("texture_period_m", "its period, m"),
    _screened("wall_dark", "the wall's dark gray"),
    _screened("wall_light", "the wall's light gray"),
    _screened("robot_gray", "the robots' gray"),
    _screened("camera_noise", "camera noise, gray levels"),
)


def literal_values() -> dict:
    """The literal profile at the closed-loop arena's look: TrialConfig's defaults."""
    d = TrialConfig()
    return {**search_space.literal_values(), "turn_limit_rad_s": d.turn_limit_rad_s,
            "steer_gain": d.steer_gain, **{k: getattr(d, k) for k in APPEARANCE}}


def suggest(trial) -> dict:
    """The point an Optuna trial asks for (a fixed one for an enqueued trial)."""
    return search_space.suggest(trial, PARAMETERS)


def profile(values: dict) -> dict:
    """{"trial": ..., "vision": ...} of a point: a ``--config`` file's tables. Every
    setting is written (the turn limit too), so that no profile under it leaks in."""
    vision = search_space.to_profile(values)["vision"]
    trial = {"tracking": str(values["tracking"]),
             "turn_limit_rad_s": float(values["turn_limit_rad_s"]),
             "steer_gain": float(values["steer_gain"]), "texture": str(values["texture"])}
    trial.update({k: float(values[k]) for k in APPEARANCE if k != "texture"})
    return {"trial": trial, "vision": vision}


def base_config(values: dict) -> TrialConfig:
    """The trial settings of a point (model, scene and seed left to the table)."""
    p = profile(values)
    return TrialConfig(**p["trial"], vision=tuple(p["vision"].items()))


def scene(values: dict) -> stage.Scene:
    """The open-loop stage in the point's appearance."""
    return stage.Scene(**{k: values[k] for k in APPEARANCE})


def fastest_turn(values: dict) -> float:
    """The fastest tracking turn the point lets a robot make, rad/s: Eq. 13's at its
    g_w (the ladder's top is Eq. 13's at ours), under the rate limit if it has one."""
    top = TURN_RATES_RAD_S[-1] * float(values["steer_gain"]) / TrialConfig.steer_gain
    if values["tracking"] == "rate_limit":
        return min(top, float(values["turn_limit_rad_s"]))
    return top


def rung_seeds(rung: int, seeds: int) -> tuple[int, ...]:
    """The training seeds of rung ``rung``: its own block, so that a promoted point
    is judged on new trajectories, not on the ones that promoted it."""
    first = TRAINING_SEEDS.start + RUNG_SEEDS * rung
    return tuple(range(first, first + seeds))


def _vision_keys() -> dict:
    """{searched name: the first vision override it sets}, read off to_profile."""
    start = search_space.literal_values()
    base = search_space.to_profile(start)["vision"]
    keys = {}
    for p in search_space.PARAMETERS:
        other = (p.choices[1] if p.choices[0] == start[p.name] else p.choices[0]) \
            if p.kind == "choice" else (p.high if start[p.name] != p.high else p.low)
        moved = search_space.to_profile({**start, p.name: other})["vision"]
        keys[p.name] = next(k for k in base if moved[k] != base[k])
    return keys


def values_from_profile(loaded: dict) -> dict:
    """The point of a profile ({"trial", "vision"}, e.g. a shipped one); what it
    leaves out is the literal profile's."""
    values = literal_values()
    for name, key in _vision_keys().items():
        if key in loaded["vision"]:
            values[name] = loaded["vision"][key]
    for name in values:
        if name in loaded["trial"]:
            values[name] = loaded["trial"][name]
    return values


def starting_points() -> list[tuple[str, dict]]:
    """The points a new study runs first: the literal and calibrated profiles, and
    the README's held-out departure (the capped switch without a tracking turn)."""
    from runs.fidelity.profile import load_profile

    literal = literal_values()
    return [("literal", literal),
            ("calibrated", values_from_profile(load_profile("calibrated"))),
            ("capped, no turn", {**literal, "comparison": "capped", "steer_gain": 0.0})]


def check(values: dict) -> None:
    """Every value in its range."""
    search_space.in_ranges(values, PARAMETERS)
