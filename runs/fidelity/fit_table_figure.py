"""front.png of ``synvis fit-table`` (a fit to Table II): margin against RMSE under
each labelling rule set, every candidate by the rung it reached, the front, the
chosen points and the paper's own place."""

from __future__ import annotations

import math

from runs.fidelity import fit_table_objectives as objectives

__all__ = ["plot_front"]


def plot_front(path, every, fronts, picks) -> None:
    from runs.recording.plots import figure

    rules = objectives.RULES
    fig, axes = figure(1, len(rules), figsize=(6 * len(rules), 5), squeeze=False)
    paper = (7.3 + 15.4) / 2
    rungs = sorted({r["rung"] for r in every if r["rung"] >= 0})
    for ax, name in zip(axes[0], rules):
        for k in rungs:
            mine = [r for r in every if r["rung"] == k and _has(r, name)]
            for ok, marker in ((True, "o"), (False, "x")):
                part = [r for r in mine if r["feasible"] == ok]
                ax.scatter([_get(r, name, "rmse") for r in part],
                           [_get(r, name, "margin") for r in part], s=12 + 18 * k,
                           marker=marker, alpha=0.6,
                           label=f"rung {k}" + ("" if ok else ", infeasible") if part else None)
        line = sorted(fronts[name], key=lambda r: _get(r, name, "rmse"))
        ax.plot([_get(r, name, "rmse") for r in line], [_get(r, name, "margin") for r in line],
                color="tab:blue", lw=1.2, label="front")
        for pick in (p for p in picks if p["rules"] == name):
            ax.annotate(f"{pick['role']} #{pick['number']}",
                        (_get(pick, name, "rmse"), _get(pick, name, "margin")), fontsize=7)
        for r in (r for r in every if r["label"] and _has(r, name)):
            ax.annotate(r["label"], (_get(r, name, "rmse"), _get(r, name, "margin")),
                        fontsize=7, color="0.4")
        ax.scatter([0.0], [paper], marker="*", s=120, color="tab:red", label="the paper")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel(f"RMSE of the 12 rates against the paper's, {name} rules (pp)")
        ax.set_ylabel("SR2 margin over the better baseline (pp)")
        ax.set_title(f"a fit to Table II: {name} rules", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _get(record, rules, key) -> float:
    return record["metrics"][rules][key]


def _has(record, rules) -> bool:
    m = record["metrics"].get(rules)
    return bool(m) and not (math.isnan(m["margin"]) or math.isnan(m["rmse"]))
