"""The report's closed-loop sections: Table II under each profile and rule set, the
held-out departure, the avoidance explanation, the sensitivity screening and the
fit-table confirmation points, in document blocks."""

from __future__ import annotations

import arena
from runs.fidelity.fit_table_objectives import DENSITIES, DSN_MODEL
from runs.fidelity.table import MODEL_TITLES, MODELS, PAPER_SR, RULES
from runs.reproduce import verdicts as v
from runs.reproduce.document_sections import figure_block, not_run

__all__ = ["table_sections"]

PROFILES = ("literal", "calibrated")


def _ci(pooled, model, robots, key) -> str:
    cell = (pooled or {}).get(f"{model}@{robots}")
    if cell is None or cell[key][0] is None:
        return "-"
    rate, low, high = cell[key]
    return f"{rate:.1f} [{low:.1f}, {high:.1f}]"


def _paper(model, robots, k) -> str:
    return f"{100 * PAPER_SR[(model, robots)][k]:.1f}"


def _pooled(results, part, rules):
    result = results.get(part)
    return None if result is None else result["pooled"][rules]


def _number(x, fmt="{:+.1f}") -> str:
    return "-" if x is None else fmt.format(x)


def _table_ii(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Table II, the held-out test", "id": "table2"}]
    ran = [p for p in PROFILES if results.get(f"table_{p}") is not None]
    for p in PROFILES:
        if p not in ran:
            blocks.append(not_run(f"Table II under {p}: "
                                  + (plan.get(f"table_{p}") or "the part has no result")))
    if not ran:
        return blocks
    for rules in RULES:
        rows = []
        for robots in DENSITIES:
            for model in MODELS:
                rows.append([f"{robots} robots", MODEL_TITLES[model],
                             *(_ci(_pooled(results, f"table_{p}", rules), model, robots, "sr1")
                               for p in PROFILES), _paper(model, robots, 0),
                             *(_ci(_pooled(results, f"table_{p}", rules), model, robots, "sr2")
                               for p in PROFILES), _paper(model, robots, 1)])
        blocks.append({"kind": "table", "caption": f"{ctx.budget.line()}. {rules} rules; "
                                                   f"speeds and seeds pooled; per cent with "
                                                   f"95 % Wilson intervals.",
                       "header": ["scene", "model", "SR1 literal", "SR1 calibrated",
                                  "SR1 paper", "SR2 literal", "SR2 calibrated", "SR2 paper"],
                       "rows": rows})
    items = []
    for p in ran:
        for rules in RULES:
            m = results[f"table_{p}"]["metrics"][rules]
            items.append(f"{p}, {rules}: SR2 margin over the better baseline "
                         f"{_number(m['margin_4'])} / {_number(m['margin_7'])} pp at 4 / 7 "
                         f"robots (paper +{v.PAPER_MARGINS[4]:.1f} / "
                         f"+{v.PAPER_MARGINS[7]:.1f}); RMSE of the 12 rates against the "
                         f"paper's {_number(m['rmse'], '{:.1f}')} pp")
    folders = ", ".join(f"`{results[f'table_{p}']['folder']}/table.md`" for p in ran)
    blocks += [{"kind": "list", "items": items},
               {"kind": "p", "text": f"Per speed, every count: {folders} (as synvis table "
                                     f"writes them; trials in `trials/`)."}]
    return blocks + [figure_block(results[f"table_{p}"], f"table_{p}") for p in ran]


def _departure(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Table II: the held-out departure", "id": "departure"},
              {"kind": "p", "text": "The paper's system under the literal profile with the "
                                    "switch capped at the LGMD ceiling "
                                    "(`recognition.comparison = \"capped\"`) and no tracking "
                                    "turn (`steer_gain = 0`), on the held-out seeds, beside "
                                    "the literal table's models (the same trials)."}]
    if results.get("departure") is None:
        return blocks + [not_run(plan.get("departure") or "the part has no result")]
    literal = results.get("table_literal")
    rows = []
    for robots in DENSITIES:
        lines = [(f"{MODEL_TITLES[m]} (literal)", m, "table_literal") for m in MODELS]
        lines.append((f"{MODEL_TITLES[DSN_MODEL]}, capped + no tracking turn", DSN_MODEL,
                      "departure"))
        for title, model, part in lines:
            cells = [_ci(_pooled(results, part, r), model, robots, "sr2") for r in RULES]
            rows.append([f"{robots} robots", title, *cells,
                         _ci(_pooled(results, part, RULES[0]), model, robots, "sr1"),
                         _paper(model, robots, 1)])
    blocks.append({"kind": "table", "caption": f"{ctx.budget.line()}. Speeds and seeds "
                                               f"pooled; per cent, 95 % Wilson intervals.",
                   "header": ["scene", "model", *(f"SR2 {r}" for r in RULES),
                              f"SR1 {RULES[0]}", "SR2 paper"], "rows": rows})
    if literal is None:
        blocks.append(not_run("the literal Table II, which gives the baselines"))
    return blocks


def _explain(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Why the avoidances happen (explain --counterfactual)",
               "id": "explain"}]
    r = results.get("explain")
    if r is None:
        return blocks + [not_run(plan.get("explain") or "the part has no result")]
    counts = ", ".join(f"{k} {r['counts'][k]}" for k in arena.COUNT_KEYS if k in r["counts"])
    rates = " / ".join(_number(None if x is None else 100 * x, "{:.1f}")
                       for x in (r["sr1"], r["sr2"]))
    return blocks + [
        {"kind": "p", "text": f"{ctx.budget.line()}. synvis arena (literal profile) then "
                              f"synvis explain --counterfactual on its folder (`explain/`): "
                              f"counts {counts}; SR1 / SR2 {rates} %."},
        {"kind": "pre", "text": r["text"]}, figure_block(r, "explain")]


def _sensitivity(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Sensitivity (Morris screening)", "id": "sensitivity"}]
    r = results.get("sensitivity")
    if r is None:
        return blocks + [not_run(plan.get("sensitivity") or "the part has no result")]
    rows = []
    for model in MODELS:
        for output in ("sr1", "sr2"):
            part = sorted((x for x in r["rows"] if x["model"] == model
                           and x["output"] == output), key=lambda x: -float(x["mu_star"]))
            floor = next((x for x in part if x["factor"] == "dummy"), None)
            top = [f"{x['factor']} {100 * float(x['mu_star']):.1f}" for x in part[:3]]
            rows.append([f"{MODEL_TITLES[model]}, {output.upper()}", *top,
                         "-" if floor is None else f"{100 * float(floor['mu_star']):.1f}"])
    return blocks + [
        {"kind": "table", "caption": f"{ctx.budget.line()}. mu* in points of the rate "
                                     f"({r['trials']} trials; every factor in "
                                     f"`sensitivity/sensitivity.csv`).",
         "header": ["model, rate", "first", "second", "third", "dummy (noise floor)"],
         "rows": rows}, figure_block(r, "sensitivity")]


def _confirm(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Fit-table confirmation points", "id": "confirm"}]
    r = results.get("confirm")
    if r is None:
        return blocks + [not_run(plan.get("confirm") or "the part has no result")]
    for name, point in r["points"].items():
        rows = [[rules, f"{robots} robots", MODEL_TITLES[model],
                 _ci(point["pooled"][rules], model, robots, "sr1"),
                 _ci(point["pooled"][rules], model, robots, "sr2"),
                 f"{_paper(model, robots, 0)} / {_paper(model, robots, 1)}"]
                for rules in RULES for robots in DENSITIES for model in MODELS]
        met = sum(bool(h) for h, _ in point["claims"].values())
        items = []
        for rules in RULES:
            verdict = v.table_verdicts(point["metrics"][rules], point["pooled"][rules])
            items.append(f"{rules}: ordering **{verdict['order']['verdict']}**, margin "
                         f"**{verdict['margin']['verdict']}**: {verdict['order']['number']}")
        items.append(f"open-loop: {met} of {len(point['claims'])} checks met")
        blocks += [{"kind": "p", "text": f"**{name}** ({'; '.join(point['roles'])}): a fit to "
                                         f"Table II, held out."},
                   {"kind": "table", "caption": f"{ctx.budget.line()}. Confirmation seeds, "
                                                f"speeds pooled.",
                    "header": ["rules", "scene", "model", "SR1", "SR2", "paper SR1 / SR2"],
                    "rows": rows}, {"kind": "list", "items": items}]
    return blocks


def table_sections(ctx, results, plan) -> list[dict]:
    out = []
    for section in (_table_ii, _departure, _explain, _sensitivity, _confirm):
        out += section(ctx, results, plan)
    return out

