"""What ``synvis calibrate`` may change: Table 1's ranges, our free choices,
and the modelling options, each mapped onto vision overrides and trial settings.

Ranges are Table 1's where it gives one, narrowed where the paper's text
fixes more (the DSN's Delta_C keeps its rest at 0, "normalised within
[0, 1)"); W_e and W_i keep their 5 x 5 and 9 x 9 sizes and 2:1 sigmas, only
their spread changes; one K_sig and one K_sp serve both LGMDs, and the LGMDs'
K_sp stays high enough for Eq. 11 to be met by LGMD2 alone (``LGMD_K_SP_LOW``). The tracking
option is measured for each candidate rather than searched (``TRACKING``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import arena
import neural

__all__ = ["PARAMETERS", "TRACKING", "Parameter", "in_ranges", "literal_values", "suggest",
           "to_profile"]


#: The LGMD2 model confirms a collision (Eq. 11) with N_sp = 6 spikes of LGMD2
#: alone in N_t = 4 frames (Table 1), so an LGMD must be able to fire twice a
#: frame: floor(e^{K_sp (1 - T_sp)}) >= 2 needs K_sp >= ln 2 / (1 - 0.7).
LGMD_K_SP_LOW = math.log(2.0) / (1.0 - 0.7) + 1e-3


class Parameter(NamedTuple):
    """One searched value: ``kind`` 'int', 'float', 'log' or 'choice'."""

    name: str
    kind: str
    low: float = 0.0
    high: float = 0.0
    choices: tuple = ()
    source: str = ""


PARAMETERS = (
    Parameter("correlator_count", "int", 2, 4, source="N_c, Table 1: 2~4"),
    Parameter("correlator_spacing_px", "int", 2, 4, source="d, Table 1: 2~4"),
    Parameter("tau_delay_ms", "log", 10.0, 200.0, source="tau_s, Table 1: 10~200 ms"),
    Parameter("lgmd_k_sig", "float", 0.1, 0.6, source="K_sig (LGMDs), Table 1: 0.1~0.6"),
    Parameter("dsn_k_sig", "float", 0.1, 0.6, source="K_sig (DSNs), Table 1: 0.1~0.6"),
    Parameter("dsn_delta_c", "float", 0.5, 0.9, source="Delta_C (DSNs), Table 1: 0~1"),
    Parameter("lgmd_k_sp", "float", LGMD_K_SP_LOW, 6.0,
              source="K_sp (LGMDs), Table 1: 1~6, at least ln 2 / (1 - T_sp)"),
    Parameter("dsn_k_sp", "float", 1.0, 6.0, source="K_sp (DSNs), Table 1: 1~6"),
    Parameter("excitatory_sigma_px", "float", 1.0, 3.0,
              source="W_e / W_i spread, Table 1: weights 1/(4~128)"),
    Parameter("lateral_scale", "float", 0.5, 1.0, source="W_l, Table 1: 1/(4~8)"),
    Parameter("correlator_scale", "log", 1 / 256, 1 / 8, source="the correlator unit (ours)"),
    Parameter("inhibitory_weight", "float", 0.0, 1.0, source="the band-pass's w (ours)"),
    Parameter("comparison", "choice", choices=neural.COMPARISONS, source="the switch (option)"),
)

#: The tracking options a calibration measures (not searches): every candidate
#: is checked under each, and the rate limit is kept only where it meets more claims.
TRACKING = ("literal", "rate_limit")


def literal_values() -> dict:
    """The literal profile's value of every searched parameter (and its tracking)."""
    p = neural.VisionParams()
    return {
        "correlator_count": p.medulla.correlator_count,
        "correlator_spacing_px": p.medulla.correlator_spacing_px,
        "tau_delay_ms": p.medulla.tau_delay_ms,
        "lgmd_k_sig": p.lgmd1.k_sig, "dsn_k_sig": p.dsn.k_sig, "dsn_delta_c": p.dsn.delta_c,
        "lgmd_k_sp": p.lgmd1.k_sp, "dsn_k_sp": p.dsn.k_sp,
        "excitatory_sigma_px": p.lamina.excitatory_sigma_px,
        "lateral_scale": p.medulla.lateral_scale, "correlator_scale": p.dsn.correlator_scale,
        "inhibitory_weight": p.lamina.inhibitory_weight,
        "comparison": p.recognition.comparison, "tracking": "literal",
    }


def to_profile(values: dict, turn_limit_rad_s: float | None = None) -> dict:
    """{"trial": ..., "vision": ...} of a point of the search space."""
    v = values
    vision = {
        "medulla.correlator_count": int(v["correlator_count"]),
        "medulla.correlator_spacing_px": int(v["correlator_spacing_px"]),
        "medulla.tau_delay_ms": float(v["tau_delay_ms"]),
        "lgmd1.k_sig": float(v["lgmd_k_sig"]), "lgmd2.k_sig": float(v["lgmd_k_sig"]),
        "dsn.k_sig": float(v["dsn_k_sig"]), "dsn.delta_c": float(v["dsn_delta_c"]),
        "lgmd1.k_sp": float(v["lgmd_k_sp"]), "lgmd2.k_sp": float(v["lgmd_k_sp"]),
        "dsn.k_sp": float(v["dsn_k_sp"]),
        "lamina.excitatory_sigma_px": float(v["excitatory_sigma_px"]),
        "lamina.inhibitory_sigma_px": 2.0 * float(v["excitatory_sigma_px"]),
        "medulla.lateral_scale": float(v["lateral_scale"]),
        "dsn.correlator_scale": float(v["correlator_scale"]),
        "lamina.inhibitory_weight": float(v["inhibitory_weight"]),
        "recognition.comparison": str(v["comparison"]),
    }
    tracking = str(v.get("tracking", "literal"))
    trial = {"tracking": tracking}
    if tracking != "literal" and turn_limit_rad_s is not None:
        trial["turn_limit_rad_s"] = float(turn_limit_rad_s)
    return {"trial": trial, "vision": vision}


def vision_params(values: dict, model="lgmds+dsns") -> neural.VisionParams:
    return neural.with_overrides(neural.VisionParams(model=model), to_profile(values)["vision"])


def suggest(trial, parameters=PARAMETERS) -> dict:
    """One value of each of ``parameters`` from an Optuna trial."""
    values = {}
    for p in parameters:
        if p.kind == "int":
            values[p.name] = trial.suggest_int(p.name, int(p.low), int(p.high))
        elif p.kind == "choice":
            values[p.name] = trial.suggest_categorical(p.name, list(p.choices))
        else:
            values[p.name] = trial.suggest_float(p.name, p.low, p.high, log=p.kind == "log")
    return values


def in_ranges(values: dict, parameters=PARAMETERS) -> None:
    """Every value of ``parameters`` in its range (an AssertionError naming it if not)."""
    for p in parameters:
        x = values[p.name]
        if p.kind == "choice":
            assert x in p.choices, (p.name, x)
        else:
            assert p.low - 1e-12 <= x <= p.high + 1e-12 and math.isfinite(x), (p.name, x)


def check(values: dict) -> None:
    """Every searched value in its range (the literal one included), and a tracking option."""
    in_ranges(values)
    assert values.get("tracking", "literal") in arena.TRACKING_MODES
