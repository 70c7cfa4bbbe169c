"""``synvis fit-table --confirm``: the chosen points of a search (a fit to Table II)
held out, each as a full Table II on the confirmation seeds, which no search runs,
and through the calibration's 28 open-loop checks in its own appearance.

A point's table is the one ``synvis table --config DIR/profiles/<point>.toml
--first-seed 2001`` gives (the same trial configs): OUT/confirm/<point>/ holds
table.md, table.csv, table_rules.csv, table.png, timing.csv, provenance.json
and trials/, plus claims.json; OUT/confirm/report.md puts the points side by side.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib

from runs.execution.parallel import run_trials
from runs.experiments.trial import TrialConfig
from runs.fidelity import fit_table_objectives as objectives
from runs.fidelity import fit_table_space as space
from runs.fidelity.bank import BankSpec, render_bank
from runs.fidelity.calibrate import family_score
from runs.fidelity.claims import BASELINE_COURSES, claim_families, evaluate, run_bank
from runs.fidelity.fit_table_report import FIT, parameter_table
from runs.fidelity.profile import PROFILES, load_profile, read_profile_file
from runs.fidelity.search_space import vision_params
from runs.fidelity.table import MODEL_TITLES, PAPER_SR, table_configs, table_rows, wilson
from runs.fidelity.table import write_table
from runs.outputs import write_json_atomic, write_text_atomic
from runs.provenance import provenance

__all__ = ["claims_of", "confirm", "load_points", "point_configs", "pooled_rates"]

RULES = objectives.RULES


def load_points(out_dir, names=None) -> list[dict]:
    """The points to confirm: {"point", "profile", "values", "roles"}. By default every
    distinct candidate chosen by the search in ``out_dir`` (its first role names it);
    ``names`` picks chosen points, or the shipped profiles (``literal``, ``calibrated``)
    for comparison. Raises ValueError naming what is missing."""
    out_dir = pathlib.Path(out_dir)
    path = out_dir / "chosen.json"
    picks = json.loads(path.read_text())["points"] if path.is_file() else []
    by_name = {p["point"]: p for p in picks}
    if names is None:
        if not picks:
            raise ValueError(f"{str(path)!r} not found or empty: run synvis fit-table "
                             f"--out {out_dir} first")
        first = {}
        for p in picks:
            first.setdefault(p["number"], p)
        names = [p["point"] for p in first.values()]
    points = []
    for name in names:
        if name in PROFILES:
            loaded = load_profile(name)
            points.append({"point": name, "profile": loaded, "roles": [f"the {name} profile"],
                           "values": space.values_from_profile(loaded)})
        elif name in by_name:
            pick = by_name[name]
            loaded = read_profile_file(out_dir / "profiles" / f"{name}.toml")
            roles = [p["point"] for p in picks if p["number"] == pick["number"]]
            points.append({"point": name, "profile": loaded, "values": pick["values"],
                           "roles": [f"candidate #{pick['number']}: " + ", ".join(roles)]})
        else:
            raise ValueError(f"unknown point {name!r}; choose from "
                             f"{', '.join([*by_name, *PROFILES])}")
    return points


def point_configs(point, minutes, seeds) -> list[TrialConfig]:
    """Table II of a point on the first ``seeds`` confirmation seeds."""
    p = point["profile"]
    base = TrialConfig(**p["trial"], vision=tuple(p["vision"].items()))
    return table_configs(minutes, seeds, base=base, first_seed=space.CONFIRM_SEEDS.start)


def claims_of(values, repeats=3) -> dict:
    """{check: [holds, margin]} of the calibration's open-loop claims for a point: the
    calibration's bank (the same courses) in the point's appearance, the own-turn
    checks at the fastest tracking turn the point allows (a course of its own when
    that rate is not on the ladder)."""
    spec, turn = BankSpec(repeats=repeats), space.fastest_turn(values)
    bank = render_bank(spec, space.scene(values))
    if f"turn_{turn:g}" not in {c.name for c in bank}:
        alone = BankSpec(repeats=repeats, speeds_cm_s=(), crossings_m=(), angles_deg=(),
                         run_speeds_cm_s=(), turn_rates_rad_s=(turn,), approach_speeds_cm_s=())
        bank += [c for c in render_bank(alone, space.scene(values)) if c.kind == "turn"]
    looming = [c for c in bank if c.name in BASELINE_COURSES]
    baselines = {m: run_bank(looming, vision_params(values, m)) for m in objectives.BASELINES}
    # 'literal' checks the own turn at the ladder's top: here the point's own fastest turn
    ladder = dataclasses.replace(spec, turn_rates_rad_s=(turn,))
    claims = evaluate(run_bank(bank, vision_params(values)), ladder, "literal", baselines)
    return {k: [bool(h), float(m)] for k, (h, m) in claims.items()}


def pooled_rates(summaries, rules) -> dict:
    """{(model, robots): {"sr1": (rate, low, high), "sr2": ...}} in points, speeds pooled."""
    out = {}
    for key, c in objectives.pooled_counts(summaries, rules).items():
        rates = {}
        for name, hits, total in (("sr1", c["AP"], c["AP"] + c["CwP"]),
                                  ("sr2", c["ALR"], c["ALR"] + c["ATR"] + c["CwR"])):
            low, high = wilson(hits, total)
            rates[name] = tuple(100.0 * x for x in (hits / total if total else math.nan,
                                                     low, high))
        out[key] = rates
    return out


def confirm(out_dir, points, minutes, seeds, repeats=3, runner=None) -> dict:
    """Run every point's table and claims; write OUT/confirm/; -> {name: path}."""
    root = pathlib.Path(out_dir) / "confirm"
    results = []
    for point in points:
        folder = root / point["point"]
        summaries = run_trials(point_configs(point, minutes, seeds), folder, resume=True,
                               **(runner or {}))
        by_rules = {name: table_rows(summaries, name) for name in RULES}
        table = pathlib.Path(write_table(by_rules[RULES[0]], folder, by_rules)["md"])
        write_text_atomic(table, f"**{FIT}, held out**: the point {point['point']} of "
                                 f"`synvis fit-table` (../report.md).\n\n{table.read_text()}")
        claims = claims_of(point["values"], repeats)
        write_json_atomic(folder / "claims.json", {"note": f"{FIT}, held out", "claims": claims})
        results.append({**point, "summaries": summaries, "claims": claims,
                        "metrics": {r: objectives.metrics(summaries, r) for r in RULES},
                        "pooled": {r: pooled_rates(summaries, r) for r in RULES}})
    write_text_atomic(root / "report.md", _markdown(results, minutes, seeds))
    write_json_atomic(root / "provenance.json", {"note": f"{FIT}, held out", **provenance()})
    return {"report": str(root / "report.md"),
            **{r["point"]: str(root / r["point"] / "table.md") for r in results}}


def _ci(rate) -> str:
    value, low, high = rate
    return "-" if math.isnan(value) else f"{value:.1f} [{low:.1f}, {high:.1f}]"


def _point_lines(result) -> list[str]:
    claims = result["claims"]
    missed = [k for k, (holds, _) in claims.items() if not holds]
    lines = [f"## {result['point']} ({'; '.join(result['roles'])})", "",
             "| rules | robots | model | SR1 | SR2 | paper SR1 / SR2 |",
             "|---|---|---|---|---|---|"]
    for rules in RULES:
        for (model, robots), rates in sorted(result["pooled"][rules].items(),
                                             key=lambda kv: (kv[0][1], kv[0][0])):
            paper = PAPER_SR.get((model, robots), (math.nan, math.nan))
            lines.append(f"| {rules} | {robots} | {MODEL_TITLES[model]} | {_ci(rates['sr1'])} | "
                         f"{_ci(rates['sr2'])} | {100 * paper[0]:.1f} / {100 * paper[1]:.1f} |")
    lines.append("")
    for rules in RULES:
        m = result["metrics"][rules]
        lines.append(f"- {rules}: margin {m['margin']:+.1f} pp (4 robots {m['margin_4']:+.1f}, "
                     f"7 robots {m['margin_7']:+.1f}; the paper +7.3 / +15.4), RMSE "
                     f"{m['rmse']:.1f} pp against the paper's 12 rates")
    lines += [f"- open-loop: {sum(h for h, _ in claims.values())} of {len(claims)} checks "
              f"({family_score({k: tuple(v) for k, v in claims.items()}):.2f} of "
              f"{len(claim_families(list(claims)))} claims); not met: "
              f"{', '.join(missed) or 'none'}", ""]
    return lines


def _markdown(results, minutes, seeds) -> str:
    first = space.CONFIRM_SEEDS.start
    lines = [f"# synvis fit-table --confirm: {FIT}, held out", "",
             f"Each point as a full Table II: {minutes:g} simulated minutes a trial, "
             f"confirmation seeds {first}-{first + seeds - 1} (never run by the search), "
             "4 and 7 robots at 6 and 10 cm/s; speeds pooled, 95 % Wilson intervals over "
             "the pooled counts (per speed: <point>/table.md). Open-loop: the calibration's "
             "checks (runs/fidelity/claims.py) in the point's appearance, the own-turn checks "
             "at its fastest tracking turn.", ""]
    for result in results:
        lines += _point_lines(result)
    lines += ["## Parameters beside the literal profile's", ""]
    lines += parameter_table({r["point"]: r["values"] for r in results})
    return "\n".join(lines) + "\n"
