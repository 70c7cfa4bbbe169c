"""The paper's Table II: success rates of the three models in the arena.

Trials: every model x robot count x speed x seed. Rates pool the counts of
all seeds (and robots) of a row: SR1 = AP / (AP + CwP),
SR2 = ALR / (ALR + ATR + CwR), each with a 95 % Wilson score interval.
"""

from __future__ import annotations

import csv
import itertools
import math
import pathlib

import arena
from runs.execution.parallel import run_trials
from runs.experiments.trial import TrialConfig
from runs.outputs import write_json_atomic
from runs.provenance import provenance

__all__ = ["MODELS", "PAPER_SR", "RULES", "ROBOTS", "SPEEDS", "run_table", "table_configs",
           "table_rows", "wilson", "write_table"]

RULES = arena.RULE_SET_NAMES

MODELS = ("lgmd2", "lgmd1+lgmd2", "lgmds+dsns")
ROBOTS = (4, 7)
SPEEDS = (6.0, 10.0)

#: Table II of the paper: (model, robots) -> (SR1, SR2), speeds pooled.
PAPER_SR = {
    ("lgmd2", 4): (0.967, 0.800), ("lgmd1+lgmd2", 4): (0.881, 0.739),
    ("lgmds+dsns", 4): (0.903, 0.873),
    ("lgmd2", 7): (0.950, 0.752), ("lgmd1+lgmd2", 7): (0.817, 0.678),
    ("lgmds+dsns", 7): (0.834, 0.906),
}
MODEL_TITLES = {"lgmd2": "LGMD2", "lgmd1+lgmd2": "LGMD1 & LGMD2", "lgmds+dsns": "LGMDs & DSNs"}


def wilson(successes: int, total: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion; (nan, nan) for no trials."""
    if total == 0:
        return math.nan, math.nan
    p = successes / total
    denom = 1 + z * z / total
    centre = (p + z * z / (2 * total)) / denom
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def table_configs(minutes=60.0, seeds=1, models=MODELS, robots=ROBOTS, speeds=SPEEDS,
                  base: TrialConfig | None = None, first_seed=1) -> list[TrialConfig]:
    """Every model x robots x speed x seed (seeds first_seed .. first_seed + seeds - 1)."""
    import dataclasses

    base = base or TrialConfig()
    seed_range = range(first_seed, first_seed + seeds)
    return [dataclasses.replace(base, model=m, robots=r, speed_cm_s=float(v), minutes=minutes,
                                seed=s)
            for m, r, v, s in itertools.product(models, robots, speeds, seed_range)]


def _rate(num, den):
    return num / den if den else math.nan


def _counts(summary, rules):
    """A trial's counts under the rule set ``rules`` (its own counts for the first)."""
    if rules is None or rules == RULES[0]:
        return summary["counts"]
    by_rules = summary.get("counts_by_rules", {})
    if rules not in by_rules:
        raise ValueError(f"trial {summary.get('model')} seed {summary.get('seed')} has no "
                         f"counts under the rule set {rules!r}; run it again")
    return by_rules[rules]


def table_rows(summaries, rules=None) -> list[dict]:
    """One row per (model, robots, speed): pooled counts, rates and intervals,
    under the rule set ``rules`` (default: the first, arena.RULE_SET_NAMES)."""
    groups: dict[tuple, list] = {}
    for s in summaries:
        groups.setdefault((s["model"], s["robots"], s["speed_cm_s"]), []).append(s)
    rows = []
    for (model, robots, speed), group in groups.items():
        counts: dict[str, int] = {}
        for s in group:
            for key, value in _counts(s, rules).items():
                counts[key] = counts.get(key, 0) + value
        ap, cwp = counts["AP"], counts["CwP"]
        alr, atr, cwr = counts["ALR"], counts["ATR"], counts["CwR"]
        lo1, hi1 = wilson(ap, ap + cwp)
        lo2, hi2 = wilson(alr, alr + atr + cwr)
        rows.append({
            "rules": rules or RULES[0],
            "model": model, "robots": robots, "speed_cm_s": speed, "seeds": len(group),
            "minutes": sum(s["minutes"] for s in group), **counts,
            "sr1": _rate(ap, ap + cwp), "sr1_low": lo1, "sr1_high": hi1,
            "sr2": _rate(alr, alr + atr + cwr), "sr2_low": lo2, "sr2_high": hi2,
            "wall_seconds": sum(s["wall_seconds"] for s in group),
        })
    return rows


def _pct(x):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f}%"


def _ci(row, key):
    return f"{_pct(row[key])} [{_pct(row[key + '_low'])}, {_pct(row[key + '_high'])}]"


def _markdown(rows, by_rules=None) -> str:
    lines = ["# Success rates of looming recognition in arena tests (Table II)", "",
             "Events: colliding with robots / peripheries (CwR / CwP); avoiding looming /",
             "translating robots (ALR / ATR) or peripheries (AP).",
             "SR1 = AP / (AP + CwP), SR2 = ALR / (ALR + ATR + CwR); 95 % Wilson intervals.",
             f"Labelled under the rule set '{RULES[0]}' (arena.rules); the others follow.", ""]
    lines += _rate_tables(rows, "")
    for name, other in (by_rules or {}).items():
        if name != RULES[0]:
            lines += [f"# The same trials under the rule set '{name}'", ""]
            lines += _rate_tables(other, f" ({name} rules)")
    keys = list(CSV_COUNTS)
    lines += ["## Every count", "",
              "| model | robots | speed (cm/s) | minutes | " + " | ".join(keys) + " |",
              "|" + "---|" * (4 + len(keys))]
    for r in rows:
        lines.append(f"| {r['model']} | {r['robots']} | {r['speed_cm_s']:g} | {r['minutes']:g} | "
                     + " | ".join(str(r.get(k, 0)) for k in keys) + " |")
    lines += ["", "AN: avoidance with no cause in view; HwR / HwP: hit by a robot or pushed into",
              "a wall from outside the view; reflex: stuck-reflex turns (not vision avoidances).", ""]
    return "\n".join(lines)


def _rate_tables(rows, suffix) -> list[str]:
    lines = []
    speeds = sorted({r["speed_cm_s"] for r in rows})
    for robots in sorted({r["robots"] for r in rows}):
        lines.append(f"## Neural systems ({robots}-robot scenes){suffix}")
        lines.append("")
        head = ["Neural system"]
        for v in speeds:
            head += [f"SR1 {v:g} cm/s", f"SR2 {v:g} cm/s"]
        head += ["paper SR1", "paper SR2"]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for model in MODELS:
            cells = [MODEL_TITLES[model]]
            found = False
            for v in speeds:
                match = [r for r in rows if (r["model"], r["robots"], r["speed_cm_s"]) == (model, robots, v)]
                if match:
                    found = True
                    cells += [_ci(match[0], "sr1"), _ci(match[0], "sr2")]
                else:
                    cells += ["-", "-"]
            if not found:
                continue
            paper = PAPER_SR.get((model, robots), (math.nan, math.nan))
            cells += [_pct(paper[0]), _pct(paper[1])]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def _plot(rows, path) -> None:
    import numpy as np

    from runs.recording.plots import figure

    fig, axes = figure(1, 2, figsize=(11, 4.2), sharey=True)
    labels = [f"{MODEL_TITLES[r['model']]}\n{r['robots']}R {r['speed_cm_s']:g}cm/s" for r in rows]
    x = np.arange(len(rows))
    for ax, key in zip(axes, ("sr1", "sr2")):
        values = np.array([r[key] for r in rows], float)
        low = values - np.array([r[key + "_low"] for r in rows], float)
        high = np.array([r[key + "_high"] for r in rows], float) - values
        colors = ["tab:gray" if r["model"] == "lgmd2" else "tab:orange"
                  if r["model"] == "lgmd1+lgmd2" else "tab:blue" for r in rows]
        errors = np.clip(np.nan_to_num([low, high]), 0.0, None)  # rounding can dip below 0
        ax.bar(x, np.nan_to_num(values), color=colors, yerr=errors, capsize=3)
        ax.set_xticks(x, labels, rotation=60, ha="right", fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.set_title(key.upper())
    axes[0].set_ylabel("success rate (95 % Wilson interval)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


CSV_COUNTS = arena.COUNT_KEYS
CSV_COLUMNS = ("model", "robots", "speed_cm_s", "seeds", "minutes", *CSV_COUNTS,
               "sr1", "sr1_low", "sr1_high", "sr2", "sr2_low", "sr2_high")
#: timing.csv: how long the rows took, apart, so that the results of two
#: identical runs are identical files.
TIMING_COLUMNS = ("model", "robots", "speed_cm_s", "seeds", "minutes", "wall_seconds")


def _sorted(rows):
    order = {m: i for i, m in enumerate(MODELS)}
    return sorted(rows, key=lambda r: (r["robots"], order.get(r["model"], 99), r["speed_cm_s"]))


def _write_csv(path, rows, columns) -> None:
    with open(path, "w", newline="") as handle:
        out = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        out.writeheader()
        for r in rows:
            out.writerow({k: (f"{r[k]:.6f}" if isinstance(r.get(k), float) else r.get(k, 0))
                          for k in columns})


def write_table(rows, out_dir, by_rules=None) -> dict:
    """table.csv, table.md, table.png, provenance.json (runs.provenance) and timing.csv of
    ``rows`` (the first rule set); with ``by_rules`` ({rule set: rows}), also
    table_rules.csv with every rule set."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = _sorted(rows)
    by_rules = {name: _sorted(r) for name, r in (by_rules or {}).items()}
    _write_csv(out_dir / "table.csv", rows, CSV_COLUMNS)
    _write_csv(out_dir / "timing.csv", rows, TIMING_COLUMNS)
    files = {"csv": str(out_dir / "table.csv"), "timing_csv": str(out_dir / "timing.csv")}
    if by_rules:
        every = [r for name in by_rules for r in by_rules[name]]
        _write_csv(out_dir / "table_rules.csv", every, ("rules", *CSV_COLUMNS))
        files["rules_csv"] = str(out_dir / "table_rules.csv")
    (out_dir / "table.md").write_text(_markdown(rows, by_rules))
    _plot(rows, out_dir / "table.png")
    write_json_atomic(out_dir / "provenance.json", provenance())
    return {**files, "md": str(out_dir / "table.md"), "png": str(out_dir / "table.png"),
            "provenance": str(out_dir / "provenance.json")}


def run_table(out_dir, minutes=60.0, seeds=1, workers=None, scheduler=None, resume=False,
              base=None, first_seed=1, **grid) -> tuple[list[dict], dict]:
    """Run the grid of :func:`table_configs` on the pool or a Dask cluster
    (runs.execution.parallel) and write its files; (rows of the first rule set, files)."""
    configs = table_configs(minutes, seeds, base=base, first_seed=first_seed, **grid)
    summaries = run_trials(configs, out_dir, workers=workers, scheduler=scheduler, resume=resume)
    by_rules = {name: table_rows(summaries, name) for name in RULES}
    return by_rules[RULES[0]], write_table(by_rules[RULES[0]], out_dir, by_rules)
