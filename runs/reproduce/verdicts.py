"""The paper's claims and a verdict on each: holds, fails or not tested, with the
number that decides it.

The claims: the open-loop claims of Figs. 4-6 as the calibration checks them
(runs/fidelity/claims.py, grouped by ``claim_families``), Fig. 6's angular
claim on the angular sweep itself, and Table II's: the paper's system has the
highest SR2 at both densities, by the paper's margins, and avoids the
peripheries less well than LGMD2 (SR1). The paper's rates are
``runs.fidelity.table.PAPER_SR``; its margins are computed from them.
"""

from __future__ import annotations

import math

from runs.fidelity.claims import claim_families
from runs.fidelity.fit_table_objectives import BASELINES, DENSITIES, DSN_MODEL
from runs.fidelity.table import PAPER_SR

__all__ = ["ANGULAR_CLAIM", "FAILS", "FAMILY_CLAIMS", "HOLDS", "LARGE_ANGLES", "MARGIN_CLAIM",
           "NOT_TESTED", "ORDER_CLAIM", "PAPER_MARGINS", "SR1_CLAIM", "angular_verdict",
           "family_verdicts", "not_tested", "sr1_verdict", "table_verdicts"]

HOLDS, FAILS, NOT_TESTED = "holds", "fails", "not tested"

#: The paper's SR2 margin of its system over the better baseline, points, by density.
PAPER_MARGINS = {r: 100.0 * (PAPER_SR[(DSN_MODEL, r)][1] - max(PAPER_SR[(m, r)][1]
                                                                for m in BASELINES))
                 for r in DENSITIES}

#: What each family of open-loop checks stands for (Figs. 4-6, Section IV.A; the
#: own-motion ones are the fidelity study's, which a robot in closed loop needs).
FAMILY_CLAIMS = {
    "translation": "Fig. 5: a crossing drives the DSN of its direction, more than both LGMDs "
                   "and the other DSN, at all tested speeds",
    "looming_slow_silent": "Fig. 5: no LGMD fires for very slow (3 cm/s) looming",
    "looming_fastest_highest": "Fig. 5: both LGMDs respond most strongly to the fastest looming",
    "recession_lgmd2_quiet": "Fig. 5: LGMD2 stays quiet in recession",
    "recession_lgmd1_fires": "Fig. 5: LGMD1 spikes in recession",
    "dsn_silent_in_depth": "Fig. 5: the DSNs are inhibited by looming and recession",
    "angular": "Fig. 6 (the bank's approaches): large angles drive the DSN of their side more "
               "than the LGMDs, a direct approach the LGMDs",
    "switch": "Eq. 11: crossings and large-angle approaches confirm no collision, fast looming "
              "always does (in all three models)",
    "still_silent": "(fidelity study) no neuron fires for a still scene",
    "own_run": "(fidelity study) no neuron fires for the robot's own run past a textured wall",
    "own_turn": "(fidelity study) no neuron fires for the robot's own fastest tracking turn",
    "own_wall_approach_collision": "(Fig. 6 extended) the robot's own approach to a wall "
                                   "confirms a collision",
}

ANGULAR_CLAIM = ("Fig. 6 (the angular sweep): approaches from +-30 degrees drive the DSN of "
                 "their side more than both LGMDs; the direct one drives the LGMDs more than "
                 "the DSNs")
ORDER_CLAIM = "Table II: LGMDs & DSNs has the highest SR2 at 4 and 7 robots"
MARGIN_CLAIM = (f"Table II: by the paper's margins, +{PAPER_MARGINS[4]:.1f} / "
                f"+{PAPER_MARGINS[7]:.1f} points over the better baseline at 4 / 7 robots")
SR1_CLAIM = "Table II: LGMDs & DSNs avoids the peripheries less well than LGMD2 (SR1)"

#: The approach angles of the Fig. 6 claim: beyond 30 degrees the 4 cm stop comes
#: before the disc enters the 70 degree view (README, Calibration).
LARGE_ANGLES = (-30, 30)


def _verdict(holds: bool | None, number: str) -> dict:
    return {"verdict": NOT_TESTED if holds is None else HOLDS if holds else FAILS,
            "number": number}


def not_tested(reason: str) -> dict:
    return _verdict(None, reason)


def family_verdicts(claims: dict | None) -> dict:
    """{family: verdict} of one profile's {check: [holds, margin]}: a family holds when
    every check of it does; the number is the checks met and the worst margin."""
    names = list(FAMILY_CLAIMS)
    if claims is None:
        return {f: not_tested("part not run") for f in names}
    out = {}
    for family, checks in claim_families(list(claims)).items():
        met = sum(bool(claims[c][0]) for c in checks)
        worst = min(sorted(checks), key=lambda c: claims[c][1])
        if len(checks) == 1:
            number = f"margin {claims[worst][1]:+.2f}"
        else:
            number = f"{met} of {len(checks)} checks; worst {worst} {claims[worst][1]:+.2f}"
        out[family] = _verdict(met == len(checks), number)
    return out


def angular_verdict(means: dict | None) -> dict:
    """Fig. 6's claim on the sweep's mean spikes a course {"+30": [L1, L2, DR, DL]}."""
    if means is None:
        return not_tested("part not run")
    if "+0" not in means or not all(f"{a:+d}" in means for a in LARGE_ANGLES):
        return not_tested("the sweep lacks 0 or +-30 degrees")
    holds, parts = True, []
    for a in LARGE_ANGLES:
        c = means[f"{a:+d}"]
        own = c[2] if a > 0 else c[3]  # from the left the image moves right: DSN-R
        lgmd = max(c[0], c[1])
        holds = holds and own > lgmd and own >= 1
        parts.append(f"{a:+d} deg: DSN {own:.1f} vs LGMD {lgmd:.1f}")
    c = means["+0"]
    lgmd, dsns = max(c[0], c[1]), c[2] + c[3]
    holds = holds and lgmd > dsns and lgmd >= 1
    parts.append(f"0 deg: LGMD {lgmd:.1f} vs DSNs {dsns:.1f}")
    return _verdict(holds, "; ".join(parts) + " (mean spikes a course)")


def _rate(pooled: dict, model: str, robots: int, key: str) -> float:
    cell = pooled.get(f"{model}@{robots}")
    value = None if cell is None else cell[key][0]
    return math.nan if value is None else float(value)


def _shown(values) -> str:
    return " / ".join("-" if x is None or math.isnan(x) else f"{x:+.1f}" for x in values)


def _undefined(values) -> bool:
    return any(x is None or math.isnan(x) for x in values)


def table_verdicts(metrics: dict | None, pooled: dict | None) -> dict:
    """{"order", "margin", "sr1"} under one rule set: ``metrics`` as ``synvis fit-table``
    scores a table (runs.fidelity.fit_table_objectives.metrics: ``margin_4``,
    ``margin_7``, the SR2 of the paper's system minus the better baseline's, points),
    ``pooled`` its rates ({"model@robots": {"sr1": [rate, low, high], ...}})."""
    keys = ("order", "margin", "sr1")
    if metrics is None or pooled is None:
        return {k: not_tested("part not run") for k in keys}
    m = [metrics[f"margin_{r}"] for r in DENSITIES]
    if _undefined(m):
        return {k: not_tested("a rate is undefined (no event to count)") for k in keys}
    paper = _shown(PAPER_MARGINS[r] for r in DENSITIES)
    number = f"margin {_shown(m)} pp at 4 / 7 robots (paper {paper})"
    return {"order": _verdict(all(x > 0 for x in m), number),
            "margin": _verdict(all(x >= PAPER_MARGINS[r] for x, r in zip(m, DENSITIES)),
                               number),
            "sr1": sr1_verdict(pooled)}


def sr1_verdict(pooled: dict) -> dict:
    gaps = [_rate(pooled, DSN_MODEL, r, "sr1") - _rate(pooled, "lgmd2", r, "sr1")
            for r in DENSITIES]
    if _undefined(gaps):
        return not_tested("a rate is undefined (no event to count)")
    paper = _shown(100 * (PAPER_SR[(DSN_MODEL, r)][0] - PAPER_SR[("lgmd2", r)][0])
                   for r in DENSITIES)
    return _verdict(all(x < 0 for x in gaps),
                    f"SR1 minus LGMD2's {_shown(gaps)} pp at 4 / 7 robots (paper {paper})")
