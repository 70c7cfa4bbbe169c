"""The report of a reproduction as a list of blocks, which report_md and report_html
render alike: {"kind": "h1" | "h2" | "p" | "list" | "table" | "figure" | "pre" |
"wall", ...}. The blocks depend only on the parts' results and the budget, apart
from the one "wall" block (the wall times), so that two identical runs give the
same report but for it.
"""

from __future__ import annotations

import base64
import json

from runs.fidelity.table import RULES
from runs.provenance import provenance
from runs.reproduce import verdicts as v
from runs.reproduce.budgets import PAPER
from runs.reproduce.document_sections import openloop_sections
from runs.reproduce.document_tables import table_sections

__all__ = ["build", "figures_of", "png_bytes"]

TITLE = ("synvis reproduce: Fu, Hu, Liu & Yue, Synthetic Neural Vision System Design for "
         "Motion Pattern Recognition in Dynamic Robot Scenes")


def figures_of(results: dict) -> dict:
    """{figure name: {"title", "png"}} of every part that ran, in the parts' order."""
    out = {}
    for result in results.values():
        out.update((result or {}).get("figures", {}))
    return out


def png_bytes(fig: dict) -> bytes:
    return base64.b64decode(fig["png"])


def _cell(verdict: dict) -> str:
    if verdict["verdict"] == v.NOT_TESTED:
        return f"not tested ({verdict['number']})"
    return f"**{verdict['verdict']}**: {verdict['number']}"


def _table(results, part, rules):
    """(metrics, pooled rates) of a table part under ``rules``, or (None, None)."""
    result = results.get(part)
    if result is None:
        return None, None
    return result["metrics"][rules], result["pooled"][rules]


def summary_rows(results: dict) -> list[list[str]]:
    """One row a claim: the claim, then its verdict under literal, calibrated and the
    held-out departure."""
    claims = (results.get("claims") or {}).get("claims", {})
    angular = (results.get("angular") or {}).get("means", {})
    by_profile = {p: v.family_verdicts(claims.get(p)) for p in ("literal", "calibrated")}
    rows = [[text, _cell(by_profile["literal"][f]), _cell(by_profile["calibrated"][f]), "-"]
            for f, text in v.FAMILY_CLAIMS.items()]
    rows.append([v.ANGULAR_CLAIM, _cell(v.angular_verdict(angular.get("literal"))),
                 _cell(v.angular_verdict(angular.get("calibrated"))), "-"])
    for rules in RULES:
        cells = [v.table_verdicts(*_table(results, part, rules))
                 for part in ("table_literal", "table_calibrated", "departure")]
        for key, text in (("order", v.ORDER_CLAIM), ("margin", v.MARGIN_CLAIM),
                          ("sr1", v.SR1_CLAIM)):
            rows.append([f"{text} ({rules} rules)", *(_cell(c[key]) for c in cells)])
    return rows


_LEGEND = ("A verdict holds or fails on the number beside it; not tested when its part "
           "did not run or a rate is undefined. Open-loop claims: each family of the "
           "calibration's 28 checks (runs/fidelity/claims.py), margins in log-spikes "
           "(positive holds). Table II: speeds and seeds pooled, points (pp). The departure "
           "(the literal profile with the switch capped at the LGMD ceiling and no tracking "
           "turn) changes only the closed loop, so its open-loop cells are '-'; its "
           "baselines are the literal table's.")


def _summary(ctx, results) -> list[dict]:
    return [
        {"kind": "h2", "text": "Summary: every claim of the paper and its verdict",
         "id": "summary"},
        {"kind": "p", "text": _LEGEND},
        {"kind": "table", "caption": ctx.budget.line(),
         "header": ["claim", "literal", "calibrated", "departure"],
         "rows": summary_rows(results)},
    ]


def _profiles() -> list[str]:
    from runs.fidelity.profile import PROFILES, load_profile
    from runs.reproduce.parts_trials import DEPARTURE

    out = []
    for name in PROFILES:
        loaded = load_profile(name)
        settings = {**loaded["trial"], **loaded["vision"]}
        shown = ", ".join(f"`{k} = {json.dumps(x)}`" for k, x in settings.items())
        out.append(f"profile `{name}`: {shown or 'every setting the default'}")
    dep = {**DEPARTURE["trial"], **DEPARTURE["vision"]}
    out.append("the departure: `literal` with "
               + ", ".join(f"`{k} = {json.dumps(x)}`" for k, x in dep.items()))
    return out


def _seeds(ctx) -> str:
    from runs.fidelity import fit_table_space as space
    from runs.reproduce.budgets import EXPLAIN_SEED

    b, first = ctx.budget, space.CONFIRM_SEEDS.start
    seeds = b.seeds
    held = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"
    return (f"seeds: open-loop courses and the calibration's bank 0; Table II and the "
            f"departure {held} (held out); the explanation {EXPLAIN_SEED}; "
            f"the sensitivity screening 1; the confirmation points {first}-"
            f"{first + b.confirm_seeds - 1}")


def _provenance(ctx, walls) -> list[dict]:
    prov = provenance()
    git = prov["git"]
    items = [f"synvis {prov['synvis']}, Python {prov['python']}",
             "git: " + (f"commit `{git['commit']}`" + (" (tree dirty)" if git["dirty"] else "")
                        if git else "not run from a checkout"),
             "packages: " + ", ".join(f"{k} {x}" for k, x in prov["packages"].items()),
             f"kernels: `{json.dumps(prov['kernels'], sort_keys=True)}`",
             *_profiles(), _seeds(ctx),
             f"the paper budget: {PAPER.lengths()}",
             "this budget: " + ", ".join(f"`{k} = {json.dumps(x)}`"
                                    for k, x in ctx.budget.as_dict().items())]
    wall = {"kind": "wall", "header": ["part", "wall time (s)", ""],
            "rows": [[title, f"{seconds:.1f}", "kept from an earlier run" if kept else ""]
                     for title, seconds, kept in walls]}
    return [{"kind": "h2", "text": "Provenance", "id": "provenance"},
            {"kind": "list", "items": items}, wall]


def build(ctx, results: dict, plan: dict, walls) -> list[dict]:
    """The report's blocks: the summary first, then provenance, then each part."""
    blocks = [{"kind": "h1", "text": TITLE}, {"kind": "p", "text": ctx.budget.line()}]
    blocks += _summary(ctx, results)
    blocks += _provenance(ctx, walls)
    blocks += openloop_sections(ctx, results, plan)
    blocks += table_sections(ctx, results, plan)
    return blocks
