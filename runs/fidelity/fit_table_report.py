"""The files of ``synvis fit-table``, every one labelled a fit to Table II: front.csv,
candidates.csv, front.png, report.md, chosen.json, profiles/<point>.toml and
provenance.json, all read off the study (what every process sharing it told)."""

from __future__ import annotations

import csv
import io
import math
import pathlib

from runs.fidelity import fit_table_objectives as objectives
from runs.fidelity import fit_table_space as space
from runs.outputs import remove_stale, write_json_atomic, write_text_atomic
from runs.provenance import provenance

__all__ = ["FIT", "ROLES", "chosen", "front", "knee", "parameter_table", "point_names", "records",
           "write_outputs"]

RULES = objectives.RULES
#: The words every file of the search carries in its header.
FIT = "a fit to Table II"
ROLES = ("best_margin", "closest_fit", "knee")
_PAPER_MARGIN = (7.3 + 15.4) / 2


def _nan(x):
    return math.nan if x is None else x


def records(study) -> list[dict]:
    """One a finished candidate: number, values, label, rung, minutes, feasible,
    constraints, looming and metrics ({rules: {...}}, NaN where undefined)."""
    from optuna.trial import TrialState

    out = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        a = t.user_attrs
        metrics = {r: {k: (_nan(v) if k != "rates" else v) for k, v in m.items()}
                   for r, m in (a.get("metrics") or {}).items()}
        out.append({"number": t.number, "values": dict(t.params), "label": a.get("label", ""),
                    "rung": a.get("rung", -1), "minutes": a.get("minutes", 0.0),
                    "feasible": bool(a.get("feasible")), "constraints": a.get("constraints", {}),
                    "looming": a.get("looming", {}), "metrics": metrics})
    return out


def _objectives(record, rules):
    m = record["metrics"][rules]
    return m["margin"], m["rmse"]


def front(records_, rules) -> tuple[list[dict], bool]:
    """(the non-dominated candidates under ``rules``, sorted by margin, whether they
    are feasible). Only the longest rung a feasible candidate reached is compared:
    the shorter ones are too noisy to stand on a front. With no feasible candidate,
    the front of the infeasible ones, so that the report still says where they are."""
    ran = [r for r in records_ if r["rung"] >= 0 and not math.isnan(_objectives(r, rules)[0])
           and not math.isnan(_objectives(r, rules)[1])]
    ok = [r for r in ran if r["feasible"]]
    pool = ok or ran
    if not pool:
        return [], False
    top = max(r["rung"] for r in pool)
    pool = [r for r in pool if r["rung"] == top]
    ranks = objectives.pareto_ranks([_objectives(r, rules) for r in pool])
    points = [r for r, k in zip(pool, ranks) if k == 0]
    return sorted(points, key=lambda r: (-_objectives(r, rules)[0], r["number"])), bool(ok)


def knee(points, rules) -> dict:
    """The front's knee: farthest from the chord between its two ends, both objectives
    scaled to [0, 1] over the front (ties: the better sum, then the earlier)."""
    pairs = [_objectives(r, rules) for r in points]
    margins, rmses = [p[0] for p in pairs], [p[1] for p in pairs]

    def unit(x, lo, hi):
        return 0.5 if hi == lo else (x - lo) / (hi - lo)

    scaled = [(unit(m, min(margins), max(margins)), unit(-e, -max(rmses), -min(rmses)))
              for m, e in pairs]
    # the chord from the best-margin end (1, y0) to the closest-fit end (x1, 1)
    (ax, ay), (bx, by) = scaled[0], scaled[-1]
    length = math.hypot(bx - ax, by - ay) or 1.0
    gap = [((bx - ax) * (ay - y) - (ax - x) * (by - ay)) / length for x, y in scaled]
    k = min(range(len(points)), key=lambda i: (-round(gap[i], 12), -sum(scaled[i]),
                                               points[i]["number"]))
    return points[k]


def point_names() -> list[str]:
    return [f"{role}_{rules}" for rules in RULES for role in ROLES]


def chosen(records_) -> list[dict]:
    """The best margin, the closest fit and the knee of each rule set's front."""
    out = []
    for rules in RULES:
        points, feasible = front(records_, rules)
        if not points:
            continue
        picks = {"best_margin": points[0],
                 "closest_fit": min(points, key=lambda r: (_objectives(r, rules)[1],
                                                           r["number"])),
                 "knee": knee(points, rules)}
        out += [{"point": f"{role}_{rules}", "role": role, "rules": rules,
                 "feasible": feasible, **picks[role]} for role in ROLES]
    return out


def _fmt(x):
    if isinstance(x, float):
        return "-" if math.isnan(x) else f"{x:.4g}"
    return str(x)


def _columns():
    objective = [f"{k}_{r}" for r in RULES for k in ("margin", "margin_4", "margin_7", "rmse")]
    return (["number", "label", "rung", "minutes", "feasible", *objective,
             *objectives.CONSTRAINTS, *(p.name for p in space.PARAMETERS)])


def _row(record) -> list:
    cells = [record["number"], record["label"], record["rung"], record["minutes"],
             int(record["feasible"])]
    for r in RULES:
        m = record["metrics"].get(r, {})
        cells += [_fmt(_nan(m.get(k))) for k in ("margin", "margin_4", "margin_7", "rmse")]
    cells += [_fmt(float(record["constraints"].get(k, math.nan))) for k in objectives.CONSTRAINTS]
    return cells + [_fmt(record["values"][p.name]) for p in space.PARAMETERS]


def _csv(rows, first=()) -> str:
    handle = io.StringIO()
    handle.write(f"# synvis fit-table: {FIT} (training seeds, never a default profile)\n")
    out = csv.writer(handle, lineterminator="\n")
    out.writerow([*first, *_columns()])
    out.writerows(rows)
    return handle.getvalue()


def profile_toml(pick, storage, study_name) -> str:
    """A chosen point as a ``--config`` file (floats written whole: the confirmation
    runs exactly the searched point)."""
    p = space.profile(pick["values"])
    m = pick["metrics"][pick["rules"]]
    lines = [f"# synvis fit-table profile \"{pick['point']}\": {FIT}, NOT a calibration.",
             f"# Candidate #{pick['number']} of study {study_name!r} in {storage}: the "
             f"{pick['role'].replace('_', ' ')} of the {pick['rules']} front, at rung "
             f"{pick['rung']} ({pick['minutes']:g} min on training seeds): margin "
             f"{m['margin']:+.1f} pp, RMSE {m['rmse']:.1f} pp"
             + ("" if pick["feasible"] else " (INFEASIBLE: no feasible candidate yet)") + ".",
             "# Held out: synvis fit-table --confirm. Never a default or the calibrated "
             "profile.", "[trial]"]
    lines += [f"{k} = {_toml(v)}" for k, v in p["trial"].items()]
    lines += ["", "[vision]"] + [f"\"{k}\" = {_toml(v)}" for k, v in p["vision"].items()]
    return "\n".join(lines) + "\n"


def _toml(value):
    return f"\"{value}\"" if isinstance(value, str) else repr(value)


def _pct(x, signed=False):
    return "-" if x is None or math.isnan(x) else (f"{x:+.1f}" if signed else f"{x:.1f}")


def _cells(record, rules) -> str:
    m = record["metrics"].get(rules)
    if not m:
        return "- | - | - | -"
    return (f"{_pct(m['margin'], True)} | {_pct(m['margin_4'], True)} | "
            f"{_pct(m['margin_7'], True)} | {_pct(m['rmse'])}")


def parameter_table(points: dict) -> list[str]:
    """Markdown rows: every parameter, its range, the literal profile's value and each
    point's ({name: values})."""
    literal = space.literal_values()
    lines = ["| parameter | range | literal | " + " | ".join(points) + " |",
             "|---|---|---|" + "---|" * len(points)]
    for p in space.PARAMETERS:
        rng = " / ".join(map(str, p.choices)) if p.kind == "choice" else f"{p.low:g} - {p.high:g}"
        lines.append(f"| {p.name} ({p.source}) | {rng} | {_fmt(literal[p.name])} | "
                     + " | ".join(_fmt(v[p.name]) for v in points.values()) + " |")
    return lines


def _rung_name(k, minutes) -> str:
    return "stopped by the open-loop looming check" if k < 0 else f"rung {k} ({minutes[k]:g} min)"


def _summary(every, study, storage) -> list[str]:
    from optuna.trial import TrialState

    schedule = study.user_attrs.get("schedule", {})
    states = [t.state for t in study.get_trials(deepcopy=False)]
    minutes = schedule.get("minutes", [])
    reached = {k: sum(r["rung"] == k for r in every) for k in range(-1, len(minutes))}
    why = {k: sum(r["constraints"].get(k, 0) > 0 for r in every) for k in objectives.CONSTRAINTS}
    return [
        f"Study `{study.study_name}` in `{storage}` (look at it with `optuna-dashboard "
        f"{storage}`): {len(every)} candidates finished, "
        f"{states.count(TrialState.FAIL)} failed (stopped; their points were asked again), "
        f"{states.count(TrialState.RUNNING)} running, {states.count(TrialState.WAITING)} "
        f"waiting.", "",
        f"Schedule: rungs of {' / '.join(f'{m:g}' for m in minutes)} simulated minutes, "
        f"{schedule.get('seeds')} seed(s) a rung (rung k: seeds "
        f"{space.rung_seeds(0, 1)[0]} + {space.RUNG_SEEDS} k on), the best "
        f"1/{schedule.get('eta')} of a rung going on, rounds of {schedule.get('round')}. "
        "Every rung runs the three models at 4 and 7 robots and 6 and 10 cm/s.", "",
        "Candidates by the last rung they ran: " + ", ".join(
            f"{n} {_rung_name(k, minutes)}" for k, n in reached.items()) + ".",
        "Infeasible: " + ", ".join(f"{n} {k}" for k, n in why.items()) + " (a candidate may "
        f"break several; SR2 floor {objectives.SR2_FLOOR:g} %).", ""]


def report_markdown(every, fronts, picks, study, storage) -> str:
    head = ["| candidate | roles, label | rung | " + " | ".join(
        f"margin {r} | at 4 robots | at 7 robots | RMSE {r}" for r in RULES) + " |",
        "|---|---|---|" + "---|---|---|---|" * len(RULES)]
    lines = [f"# synvis fit-table: {FIT}", "",
             f"This is {FIT}: a closed-loop search of the whole space for the paper's rates, "
             "on training seeds only. Its points are hypotheses to confirm on held-out seeds "
             "(`synvis fit-table --confirm`), never a default or the calibrated profile. "
             f"Margins: SR2 of lgmds+dsns less the better baseline's, in points, and their "
             f"mean over the two densities (the paper: +7.3 at 4 robots, +15.4 at 7, "
             f"mean {_PAPER_MARGIN:+.2f}); RMSE: of the 12 rates against the paper's, in "
             "points. Speeds pooled.", ""] + _summary(every, study, storage)
    refs = [r for r in every if r["label"]]
    if refs:
        lines += ["## Reference points", ""] + head
        lines += [f"| {r['number']} | {r['label']} | {r['rung']} | "
                  + " | ".join(_cells(r, rules) for rules in RULES) + " |" for r in refs]
        lines.append("")
    roles = {}
    for pick in picks:
        roles.setdefault((pick["rules"], pick["number"]), []).append(pick["role"])
    for rules in RULES:
        lines += [f"## The front under the {rules} rules ({len(fronts[rules])} points)", ""]
        if not fronts[rules]:
            lines += ["No candidate has closed-loop values yet.", ""]
            continue
        if not any(r["feasible"] for r in fronts[rules]):
            lines += ["**No feasible candidate: these points are infeasible.**", ""]
        lines += head + [f"| {r['number']} | {', '.join(roles.get((rules, r['number']), []))} "
                         f"{r['label']} | {r['rung']} | "
                         + " | ".join(_cells(r, other) for other in RULES) + " |"
                         for r in fronts[rules]] + [""]
    distinct = {}
    for pick in picks:
        distinct.setdefault(pick["number"], pick)
    if distinct:
        lines += ["## The chosen points' parameters beside the literal profile's", ""]
        lines += parameter_table({f"#{n}": p["values"] for n, p in distinct.items()})
        lines += ["", f"Profiles: `profiles/<point>.toml` ({', '.join(p['point'] for p in picks)}"
                      "), each a `--config` file. Held out: `synvis fit-table --confirm --out "
                      "DIR`. What drives a point's avoidances: `synvis arena --config "
                      "DIR/profiles/<point>.toml --model lgmds+dsns --robots 4 --speed 10 "
                      "--minutes 10 --seed 2001 --out T && synvis explain T --counterfactual`.",
                  ""]
    return "\n".join(lines) + "\n"


def write_outputs(out_dir, study, storage) -> dict:
    """Every file of the study's state; -> {name: path}."""
    from runs.fidelity.fit_table_figure import plot_front

    out_dir = pathlib.Path(out_dir)
    every = records(study)
    picks = chosen(every)
    fronts = {r: front(every, r)[0] for r in RULES}
    files = {k: out_dir / name for k, name in (
        ("front", "front.csv"), ("candidates", "candidates.csv"), ("figure", "front.png"),
        ("report", "report.md"), ("chosen", "chosen.json"), ("provenance", "provenance.json"))}
    write_text_atomic(files["front"], _csv([[r, *_row(p)] for r in RULES for p in fronts[r]],
                                           ["front"]))
    write_text_atomic(files["candidates"], _csv([_row(p) for p in every]))
    plot_front(files["figure"], every, fronts, picks)
    write_text_atomic(files["report"], report_markdown(every, fronts, picks, study, storage))
    write_json_atomic(files["chosen"], {"note": f"{FIT}: the chosen points of the search",
                                        "storage": storage, "study": study.study_name,
                                        "points": picks})
    profiles = out_dir / "profiles"
    remove_stale(profiles, [f"{name}.toml" for name in point_names()])
    for pick in picks:
        path = profiles / f"{pick['point']}.toml"
        write_text_atomic(path, profile_toml(pick, storage, study.study_name))
        files[pick["point"]] = path
    write_json_atomic(files["provenance"], {"note": FIT, **provenance()})
    files["timing"] = out_dir / "timing.csv"
    write_text_atomic(files["timing"], _timing(study))
    return {k: str(v) for k, v in files.items()}


def _timing(study) -> str:
    """timing.csv: each run's candidates and wall time (apart from the results, which
    do not depend on them)."""
    handle = io.StringIO()
    handle.write(f"# synvis fit-table: {FIT}, the wall time of each run\n")
    out = csv.writer(handle, lineterminator="\n")
    out.writerow(["run", "candidates", "wall_seconds", "candidates_per_hour", "workers",
                  "scheduler"])
    for key, run in sorted(study.user_attrs.items()):
        if key.startswith("run "):
            rate = 3600 * run["candidates"] / run["wall_seconds"] if run["wall_seconds"] else ""
            out.writerow([key[4:], run["candidates"], run["wall_seconds"], _fmt(float(rate))
                          if rate != "" else "", run["workers"], run["scheduler"]])
    return handle.getvalue()
