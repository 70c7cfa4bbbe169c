"""The closed-loop parts of a reproduction: Table II under each profile, the held-out
departure, the avoidance explanation (``synvis explain --counterfactual``), the
Morris screening and the fit-table confirmation points, through the library
functions of ``synvis table``, ``arena``, ``explain``, ``sensitivity`` and
``fit-table --confirm``. Every trial goes to ``OUT/trials/`` (runs.execution).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import pathlib

from runs.execution.parallel import run_trials
from runs.experiments.trial import TrialConfig
from runs.fidelity import fit_table_objectives as objectives
from runs.fidelity.fit_table_objectives import BASELINES
from runs.fidelity.profile import load_profile
from runs.fidelity.table import MODELS, RULES, table_configs, table_rows, write_table
from runs.reproduce.budgets import EXPLAIN_SEED, HELD_OUT_FIRST_SEED
from runs.reproduce.parts import MODEL, Context, figure

__all__ = ["DEPARTURE", "confirm_part", "departure_part", "explain_part", "profile_base",
           "sensitivity_part", "table_part"]

#: The held-out departure (README, "Which modelling choice is responsible"): the literal
#: profile with the switch capped at the LGMD ceiling and no tracking turn.
DEPARTURE = {"trial": {"steer_gain": 0.0}, "vision": {"recognition.comparison": "capped"}}


def profile_base(profile: str, extra: dict | None = None) -> TrialConfig:
    """The trial settings of a shipped profile (as ``--profile`` gives them), with
    ``extra`` ({"trial", "vision"}) over them."""
    loaded = load_profile(profile)
    extra = extra or {"trial": {}, "vision": {}}
    vision = {**loaded["vision"], **extra["vision"]}
    return TrialConfig(**{**loaded["trial"], **extra["trial"]}, vision=tuple(vision.items()))


def _pooled(summaries, rules) -> dict:
    """{"model@robots": {"sr1": [rate, low, high], "sr2": ...}} in points, speeds pooled
    (``synvis fit-table --confirm``'s)."""
    from runs.fidelity.fit_table_confirm import pooled_rates

    return {f"{model}@{robots}": {k: list(v) for k, v in rates.items()}
            for (model, robots), rates in pooled_rates(summaries, rules).items()}


def _rows(summaries, rules) -> list[dict]:
    # wall times differ between identical runs: they stay out of a part's result
    return [{k: v for k, v in row.items() if k != "wall_seconds"}
            for row in table_rows(summaries, rules)]


def _copy(png):
    """A figure's ``draw`` for a PNG a command's own writer made."""
    return lambda path: path.write_bytes(pathlib.Path(png).read_bytes())


def _table_result(ctx: Context, summaries, name: str, title: str) -> dict:
    by_rules = {rules: table_rows(summaries, rules) for rules in RULES}
    files = write_table(by_rules[RULES[0]], ctx.out / "tables" / name, by_rules)
    png = files["png"]
    return {"rows": {r: _rows(summaries, r) for r in RULES},
            "pooled": {r: _pooled(summaries, r) for r in RULES},
            "trials": len(summaries), "folder": f"tables/{name}",
            "figures": {f"table_{name}": figure(title, _copy(png))}}


def _metrics(summaries) -> dict:
    out = {}
    for rules in RULES:
        m = objectives.metrics(summaries, rules)
        out[rules] = {k: m[k] for k in ("margin", "margin_4", "margin_7", "rmse")}
    return out


def table_part(ctx: Context, profile: str) -> dict:
    """Table II under ``profile`` on the held-out seeds, every labelling rule set."""
    b = ctx.budget
    configs = table_configs(b.table_minutes, b.table_seeds, robots=b.table_robots,
                            speeds=b.table_speeds, base=profile_base(profile),
                            first_seed=HELD_OUT_FIRST_SEED)
    summaries = run_trials(configs, ctx.out, resume=ctx.resume, **ctx.runner)
    result = _table_result(ctx, summaries, profile, f"Table II, {profile} profile (strict "
                                                    f"rules, per speed)")
    return {**result, "profile": profile, "metrics": _metrics(summaries)}


def departure_part(ctx: Context) -> dict:
    """The held-out departure on the paper's system alone, beside the baselines of the
    literal Table II (the same trials, read back from OUT/trials/)."""
    b = ctx.budget
    grid = {"robots": b.table_robots, "speeds": b.table_speeds,
            "first_seed": HELD_OUT_FIRST_SEED}
    own = run_trials(table_configs(b.table_minutes, b.table_seeds, models=(MODEL,),
                                   base=profile_base("literal", DEPARTURE), **grid),
                     ctx.out, resume=ctx.resume, **ctx.runner)
    baselines = run_trials(table_configs(b.table_minutes, b.table_seeds, models=BASELINES,
                                         base=profile_base("literal"), **grid),
                           ctx.out, resume=True, **ctx.runner)
    summaries = own + baselines
    return {"rows": {r: _rows(own, r) for r in RULES},
            "pooled": {r: _pooled(summaries, r) for r in RULES}, "trials": len(own),
            "metrics": _metrics(summaries), "settings": DEPARTURE, "figures": {}}


def _kept_arena(folder, config: TrialConfig):
    """The summary of the explanation's trial when ``folder`` already holds it."""
    path = folder / "summary.json"
    if not (path.is_file() and (folder / "frames.parquet").is_file()):
        return None
    try:
        held = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return held if held.get("config") == json.loads(json.dumps(config.to_dict())) else None


def explain_part(ctx: Context) -> dict:
    """``synvis arena`` (literal profile, seed 21) then ``synvis explain --counterfactual``."""
    from runs.execution.progress import bar
    from runs.experiments.arena_run import run_arena
    from runs.experiments.counterfactual import REPLAY_FRAMES, replay_config, replay_onsets
    from runs.fidelity import explain

    config = dataclasses.replace(profile_base("literal"), model=MODEL, robots=4,
                                 speed_cm_s=10.0, minutes=ctx.budget.explain_minutes,
                                 seed=EXPLAIN_SEED)
    folder = ctx.out / "explain"
    if not (ctx.resume and _kept_arena(folder, config)):
        run_arena(config, folder, frames=True)
    summary, rows = explain.load_onsets(folder, RULES[0])
    onsets = [(int(r["frame"]), int(r["robot"])) for r in rows]
    with bar(REPLAY_FRAMES, "frame", desc=f"replaying {len(onsets)} onsets") as shown:
        poses = explain.load_poses(folder, summary["robots"])
        fired = replay_onsets(replay_config(summary), poses, onsets, REPLAY_FRAMES,
                              progress=lambda k: shown.update(1))
    stats = explain.summarise(rows, fired)
    title = (f"{MODEL}, 4 robots, 10 cm/s, {config.minutes:g} min, seed {EXPLAIN_SEED}, "
             f"literal: avoidance onsets by {RULES[0]} class")
    return {"stats": stats, "text": explain.format_summary(stats, title),
            "counts": summary["counts"], "sr1": summary["sr1"], "sr2": summary["sr2"],
            "figures": {"explain": figure(title, lambda path: explain.plot_explain(
                rows, stats, path, title))}}


def sensitivity_part(ctx: Context) -> dict:
    """``synvis sensitivity --profile literal`` at the budget's trajectories and length."""
    from runs.fidelity import sensitivity_report

    b = ctx.budget
    seed = 1
    base = dataclasses.replace(profile_base("literal"), robots=4, speed_cm_s=10.0,
                               minutes=b.sensitivity_minutes, seed=seed)
    results = sensitivity_report.run_screening(ctx.out, MODELS, b.sensitivity_trajectories,
                                               seed, base, ctx.workers, ctx.scheduler,
                                               ctx.resume)
    folder = ctx.out / "sensitivity"
    folder.mkdir(parents=True, exist_ok=True)
    files = sensitivity_report.write_outputs(folder, results, seed)
    with open(files["csv"], newline="") as handle:
        rows = list(csv.DictReader(handle))
    png = files["png"]
    return {"rows": rows, "trials": sum(len(s) for _, s in results.values()),
            "figures": {"sensitivity": figure("Morris screening: mu* and sigma of SR1 and SR2",
                                              _copy(png))}}


def confirm_part(ctx: Context) -> dict:
    """The chosen points of a ``synvis fit-table`` study (``ctx.study``) held out as
    ``--confirm`` runs them: a full Table II on the confirmation seeds and the 28
    open-loop checks; the study's folder is only read."""
    from runs.fidelity.fit_table_confirm import claims_of, load_points, point_configs

    b = ctx.budget
    points = {}
    for point in load_points(ctx.study):
        summaries = run_trials(point_configs(point, b.confirm_minutes, b.confirm_seeds),
                               ctx.out, resume=ctx.resume, **ctx.runner)
        points[point["point"]] = {
            "roles": point["roles"], "metrics": _metrics(summaries),
            "pooled": {r: _pooled(summaries, r) for r in RULES},
            "claims": claims_of(point["values"], b.claims_repeats)}
    return {"points": points, "figures": {}}

