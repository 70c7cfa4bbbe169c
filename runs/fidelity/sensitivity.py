"""``synvis sensitivity``: Morris screening of SR1 and SR2 (SALib).

Each model's factors: Table 1's ranges (as ``synvis calibrate`` searches
them), the modelling options (the switch's comparison, the tracking turn and
its rate) for the model with DSNs, the arena's free appearance (wall gray
levels, texture period, robot gray, camera noise), and a dummy factor that
changes nothing, whose mu* is the screening's noise floor. Every point is a
short closed-loop trial of the same scene and seed (common random numbers),
run on the local pool or a Dask cluster like any table (runs.execution.parallel).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from runs.fidelity import search_space
from runs.experiments.trial import TrialConfig

__all__ = ["FACTORS", "Factor", "design", "factors_for", "point_config", "analyse"]

LEVELS = 4


class Factor(NamedTuple):
    name: str
    kind: str  # 'int', 'float', 'log', 'choice'
    low: float = 0.0
    high: float = 0.0
    choices: tuple = ()
    dsn_only: bool = False


_DSN = {"correlator_count", "correlator_spacing_px", "dsn_k_sig", "dsn_delta_c", "dsn_k_sp",
        "correlator_scale", "comparison"}

FACTORS = tuple(
    Factor(p.name, p.kind, p.low, p.high, p.choices, p.name in _DSN)
    for p in search_space.PARAMETERS if p.name != "tracking"
) + (
    Factor("tracking", "choice", choices=("literal", "rate_limit", "efference"), dsn_only=True),
    Factor("turn_limit_rad_s", "float", 0.05, 0.857, dsn_only=True),
    Factor("wall_dark", "float", 0.45, 0.7),
    Factor("wall_light", "float", 0.75, 0.95),
    Factor("texture_period_m", "float", 0.02, 0.08),
    Factor("robot_gray", "float", 0.05, 0.35),
    Factor("camera_noise", "float", 0.0, 3.0),
    Factor("dummy", "float", 0.0, 1.0),
)

_ARENA = ("wall_dark", "wall_light", "texture_period_m", "robot_gray", "camera_noise")


def factors_for(model: str) -> tuple[Factor, ...]:
    """The factors that can act in ``model`` (the DSN ones only with DSNs)."""
    return tuple(f for f in FACTORS if model == "lgmds+dsns" or not f.dsn_only)


def _value(factor: Factor, u: float):
    """The factor's value at the unit coordinate u in [0, 1]."""
    if factor.kind == "choice":
        return factor.choices[min(int(u * len(factor.choices)), len(factor.choices) - 1)]
    if factor.kind == "int":
        return int(round(factor.low + u * (factor.high - factor.low)))
    if factor.kind == "log":
        return float(math.exp(math.log(factor.low) + u * math.log(factor.high / factor.low)))
    return float(factor.low + u * (factor.high - factor.low))


def design(model: str, trajectories: int, seed: int) -> np.ndarray:
    """Morris trajectories in the unit cube: (trajectories x (k + 1), k)."""
    from SALib.sample import morris

    return morris.sample(_problem(model), N=trajectories, num_levels=LEVELS, seed=seed)


def _problem(model):
    names = [f.name for f in factors_for(model)]
    return {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}


def point_config(model: str, unit_row, base: TrialConfig) -> TrialConfig:
    """The trial of one design point: ``base`` with the factors' values."""
    values = {f.name: _value(f, u) for f, u in zip(factors_for(model), unit_row)}
    searched = {**search_space.literal_values(), **{k: v for k, v in values.items()
                                                    if k in search_space.literal_values()}}
    profile = search_space.to_profile(searched, values.get("turn_limit_rad_s"))
    trial = {k: values[k] for k in _ARENA}
    trial.update(profile["trial"])
    # the design alone sets the tracking: nothing of the base's may leak in
    if model == "lgmds+dsns":
        trial["turn_limit_rad_s"] = values["turn_limit_rad_s"]
    else:
        trial["tracking"] = "literal"
        trial["turn_limit_rad_s"] = TrialConfig.turn_limit_rad_s
    fields = {**base.to_dict(), **trial, "model": model, "vision": profile["vision"]}
    fields["vision"] = tuple(fields["vision"].items())
    return TrialConfig(**fields)


def analyse(model: str, unit, outputs: dict, seed: int) -> list[dict]:
    """Morris indices of each output ({name: (points,) values}): one row a factor."""
    from SALib.analyze import morris

    rows = []
    problem = _problem(model)
    for output, y in outputs.items():
        y = np.asarray(y, float)
        # a trial whose denominator was 0 has no rate: take the output's mean there
        y = np.where(np.isfinite(y), y, np.nanmean(y))
        res = morris.analyze(problem, np.asarray(unit), y, num_levels=LEVELS, seed=seed,
                             print_to_console=False)
        for k, name in enumerate(problem["names"]):
            rows.append({"model": model, "output": output, "factor": name,
                         "mu_star": float(res["mu_star"][k]), "mu": float(res["mu"][k]),
                         "sigma": float(res["sigma"][k]),
                         "mu_star_conf": float(res["mu_star_conf"][k])})
    return rows
