"""The objectives and constraints of ``synvis fit-table`` (a fit to Table II).

Under each labelling rule set (arena.RULE_SET_NAMES): the SR2 margin of
``lgmds+dsns`` over the better of the two baselines, in points, the mean of
the two densities' (the paper's: +7.3 and +15.4, mean 11.35); and the RMSE,
in points, of the 12 rates (SR1 and SR2, three models, two densities,
speeds pooled) against the paper's. A point that blinds a baseline is
infeasible: one that confirms no collision in either open-loop looming
course of the calibration (BASELINE_COURSES, in the point's appearance),
or whose closed-loop SR2 stays below SR2_FLOOR at some density, or that
leaves a rate undefined (no event to count).
"""

from __future__ import annotations

import json
import math

import numpy as np

import arena
from runs.fidelity import fit_table_space as space
from runs.fidelity.bank import BankSpec, render_bank
from runs.fidelity.claims import BASELINE_COURSES, run_bank
from runs.fidelity.search_space import vision_params
from runs.fidelity.table import PAPER_SR, table_rows
from runs.outputs import dumps_json

__all__ = ["BASELINES", "CONSTRAINTS", "DENSITIES", "RULES", "SR2_FLOOR", "blind",
           "constraints", "feasible", "looming_shares", "metrics", "objective_names",
           "pareto_ranks", "plain", "pooled_counts", "promote", "told"]

RULES = arena.RULE_SET_NAMES
DSN_MODEL = "lgmds+dsns"
BASELINES = ("lgmd2", "lgmd1+lgmd2")
DENSITIES = (4, 7)
#: A baseline whose SR2 (points) stays below this at some density is blinded.
SR2_FLOOR = 5.0
#: The constraints, each feasible at 0 or below.
CONSTRAINTS = ("openloop_blind", "sr2_floor", "undefined_rates")
#: What an undefined objective is told as: the worst a point can be.
WORST_MARGIN, WORST_RMSE = -100.0, 100.0


def objective_names() -> list[str]:
    return [f"margin {r} (pp)" for r in RULES] + [f"rmse {r} (pp)" for r in RULES]


def pooled_counts(summaries, rules) -> dict:
    """{(model, robots): counts under ``rules``}, speeds and seeds pooled (as the
    paper's table pools its speeds)."""
    counts: dict[tuple, dict] = {}
    for row in table_rows(summaries, rules):
        total = counts.setdefault((row["model"], row["robots"]), {})
        for key in arena.COUNT_KEYS:
            total[key] = total.get(key, 0) + row[key]
    return counts


def _pooled(summaries, rules) -> dict:
    """{(model, robots): (SR1, SR2) in points}, speeds and seeds pooled."""
    return {k: tuple(100.0 * x for x in arena.success_rates(c))
            for k, c in pooled_counts(summaries, rules).items()}


def _defined(values) -> list[float]:
    return [v for v in values if not math.isnan(v)]


def metrics(summaries, rules) -> dict:
    """The objectives of one rung's trials under ``rules``: margin at each density
    and their mean, the RMSE of the 12 rates, and what the constraints read."""
    rates = _pooled(summaries, rules)
    margins = {}
    for robots in DENSITIES:
        own = rates[(DSN_MODEL, robots)][1]
        best = _defined(rates[(m, robots)][1] for m in BASELINES)
        margins[robots] = own - max(best) if best and not math.isnan(own) else math.nan
    errors = [rates[key][k] - 100.0 * PAPER_SR[key][k] for key in PAPER_SR for k in (0, 1)]
    floor = _defined(rates[(m, robots)][1] for m in BASELINES for robots in DENSITIES)
    defined_margins, defined_errors = _defined(margins.values()), _defined(errors)
    return {
        "margin": float(np.mean(defined_margins)) if defined_margins else math.nan,
        **{f"margin_{robots}": margins[robots] for robots in DENSITIES},
        "rmse": (float(np.sqrt(np.mean(np.square(defined_errors)))) if defined_errors
                 else math.nan),
        "baseline_sr2_min": min(floor) if floor else math.nan,
        "undefined": len(errors) - len(defined_errors),
        "rates": {f"{m}@{r}": list(rates[(m, r)]) for m, r in PAPER_SR},
    }


def looming_shares(values: dict, repeats: int = 3) -> dict:
    """{baseline: {looming course: share of repeats confirming a collision}} in the
    open-loop stage dressed in the point's appearance (the calibration's
    BASELINE_COURSES, rendered alone)."""
    speeds = tuple(float(name.split("_")[1]) for name in BASELINE_COURSES)
    spec = BankSpec(repeats=repeats, speeds_cm_s=speeds, crossings_m=(), angles_deg=(),
                    run_speeds_cm_s=(), turn_rates_rad_s=(), approach_speeds_cm_s=())
    looming = [c for c in render_bank(spec, space.scene(values)) if c.name in BASELINE_COURSES]
    return {m: {name: float(hit.mean()) for name, (_, hit) in
                run_bank(looming, vision_params(values, m)).items()} for m in BASELINES}


def blind(shares: dict) -> int:
    """Baselines that confirm no collision in any looming course."""
    return sum(max(courses.values()) == 0 for courses in shares.values())


def constraints(blinded: int, by_rules: dict | None) -> dict:
    """{constraint: value}, feasible at 0 or below; ``by_rules`` None before any trial."""
    if by_rules is None:
        return {"openloop_blind": float(blinded), "sr2_floor": 0.0, "undefined_rates": 0.0}
    floor = [m["baseline_sr2_min"] for m in by_rules.values()]
    return {"openloop_blind": float(blinded),
            "sr2_floor": max(SR2_FLOOR - (x if not math.isnan(x) else 0.0) for x in floor),
            "undefined_rates": float(max(m["undefined"] for m in by_rules.values()))}


def told(by_rules) -> list[float]:
    """The values told to Optuna: finite, the worst where undefined."""
    def value(rules, key, worst):
        x = math.nan if by_rules is None else by_rules[rules][key]
        return worst if x is None or math.isnan(x) else float(x)

    return ([value(r, "margin", WORST_MARGIN) for r in RULES]
            + [value(r, "rmse", WORST_RMSE) for r in RULES])


def plain(data):
    """``data`` as strict JSON holds it (NaN as None): the study's user attributes."""
    return json.loads(dumps_json(data))


def feasible(c: dict) -> bool:
    return all(v <= 0 for v in c.values())


def _dominates(a, b) -> bool:
    """a's (margin, rmse) at least as good as b's in both and better in one."""
    return a[0] >= b[0] and a[1] <= b[1] and (a[0] > b[0] or a[1] < b[1])


def pareto_ranks(points) -> list[int]:
    """Non-dominated sorting of (margin, rmse) pairs: 0 for the front, 1 the next..."""
    ranks, left, rank = [None] * len(points), set(range(len(points))), 0
    while left:
        front = {i for i in left if not any(_dominates(points[j], points[i]) for j in left)}
        for i in front:
            ranks[i] = rank
        left -= front
        rank += 1
    return ranks


def promote(candidates: list[dict], eta: int) -> list[dict]:
    """The feasible candidates that go on to the next rung, at most a 1/eta share:
    by their best Pareto rank under any rule set, then their best margin."""
    ok = [c for c in candidates if feasible(c["constraints"])]
    if not ok:
        return []
    best_rank = [min(ranks) for ranks in zip(*(
        pareto_ranks([(c["metrics"][r]["margin"], c["metrics"][r]["rmse"]) for c in ok])
        for r in RULES))]
    order = sorted(range(len(ok)), key=lambda k: (
        best_rank[k], -max(ok[k]["metrics"][r]["margin"] for r in RULES), ok[k]["number"]))
    return [ok[k] for k in order[:-(-len(candidates) // eta)]]
