"""``synvis reproduce``: every part of the paper's evaluation in one folder, resumable.

OUT/parts/<part>.json holds each finished part's result (with the budget it ran
under and its wall time); ``resume`` keeps those of the same budget and runs
the others, whose trials it reads back from OUT/trials/. Then OUT/report.md,
OUT/report.html, OUT/figures/*.png and OUT/timing.csv are written from the parts.
"""

from __future__ import annotations

import json
import pathlib
import sys
import time
from typing import Callable, NamedTuple

from runs.execution.stopping import Interrupted, RunFailed
from runs.outputs import dumps_json, remove_stale, write_json_atomic, write_text_atomic
from runs.reproduce import parts, parts_trials
from runs.reproduce.parts import Context

__all__ = ["PARTS", "Part", "part_plan", "reproduce"]


class Part(NamedTuple):
    name: str
    title: str
    run: Callable[[Context], dict]


PARTS = (
    Part("openloop", "the open-loop grid (Figs. 4-5)", parts.openloop_part),
    Part("angular", "the angular sweep (Fig. 6)", parts.angular_part),
    Part("claims", "the 28 open-loop checks under each profile", parts.claims_part),
    Part("table_literal", "Table II, literal profile",
         lambda ctx: parts_trials.table_part(ctx, "literal")),
    Part("table_calibrated", "Table II, calibrated profile",
         lambda ctx: parts_trials.table_part(ctx, "calibrated")),
    Part("departure", "the held-out departure (capped switch, no tracking turn)",
         parts_trials.departure_part),
    Part("explain", "explain --counterfactual", parts_trials.explain_part),
    Part("sensitivity", "the sensitivity screening", parts_trials.sensitivity_part),
    Part("confirm", "the fit-table confirmation points", parts_trials.confirm_part),
)


def part_plan(ctx: Context) -> dict[str, str | None]:
    """{part: None when it runs, else why not}."""
    b = ctx.budget
    plan = {p.name: None for p in PARTS}
    if not b.sensitivity_trajectories:
        plan["sensitivity"] = f"the paper budget only (this is {b.name})"
    if not b.confirm_minutes:
        plan["confirm"] = f"the paper budget only (this is {b.name})"
    elif not ctx.study:
        plan["confirm"] = "no --study given"
    return plan


def _key(ctx: Context, name: str) -> dict:
    """What a part's result depends on: a kept part of another key is run again."""
    study = str(pathlib.Path(ctx.study).resolve()) if ctx.study and name == "confirm" else None
    return {"part": name, "budget": ctx.budget.as_dict(), "study": study}


def _say(text: str) -> None:
    print(f"synvis: {text}", file=sys.stderr, flush=True)


def _kept(path: pathlib.Path, key: dict) -> dict | None:
    try:
        held = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as error:
        _say(f"warning: {path}: unreadable ({str(error) or type(error).__name__}); running "
             f"that part again")
        return None
    if not isinstance(held, dict) or "result" not in held:
        _say(f"warning: {path}: not a part's result; running that part again")
        return None
    if held.get("key") != json.loads(dumps_json(key)):
        _say(f"warning: {path}: from another budget or study; running that part again")
        return None
    return held


def _run_parts(ctx: Context, plan: dict) -> dict:
    """{part: {"result", "wall_seconds", "kept"} or None}, running what is not kept."""
    folder = ctx.out / "parts"
    done, todo = {}, [p for p in PARTS if plan[p.name] is None]
    remove_stale(folder, [f"{p.name}.json" for p in PARTS if plan[p.name] is not None])
    for k, part in enumerate(todo, 1):
        path, key = folder / f"{part.name}.json", _key(ctx, part.name)
        held = _kept(path, key) if ctx.resume and path.is_file() else None
        if held is not None:
            _say(f"[{k}/{len(todo)}] {part.title}: finished earlier, kept ({path})")
            done[part.name] = {**held, "kept": True}
            continue
        _say(f"[{k}/{len(todo)}] {part.title}")
        t0 = time.perf_counter()
        try:
            # as the file gives it back (NaN as null, keys sorted): a kept part reads the same
            result = json.loads(dumps_json(part.run(ctx), sort_keys=True))
        except Interrupted as stop:
            raise stop.with_message(f"{stop.message.split('; run again')[0]} in "
                                    f"{part.title}; {k - 1} of {len(todo)} parts are kept in "
                                    f"{folder}; run again with --resume") from None
        except RunFailed as failure:
            raise RunFailed(f"{part.title}: {failure}") from None
        wall = time.perf_counter() - t0
        write_json_atomic(path, {"key": key, "result": result, "wall_seconds": wall})
        _say(f"[{k}/{len(todo)}] {part.title}: done in {wall:.0f} s")
        done[part.name] = {"key": key, "result": result, "wall_seconds": wall, "kept": False}
    return done


def reproduce(ctx: Context) -> dict:
    """Run (or keep) every part and write the report; -> {"md", "html", ...} paths."""
    from runs.reproduce import document, report_html, report_md

    t0 = time.perf_counter()
    ctx.out.mkdir(parents=True, exist_ok=True)
    plan = part_plan(ctx)
    done = _run_parts(ctx, plan)
    results = {name: (done[name]["result"] if name in done else None) for name in plan}
    walls = [(p.title, done[p.name]["wall_seconds"], done[p.name]["kept"])
             for p in PARTS if p.name in done]
    walls.append(("the whole command (this run)", time.perf_counter() - t0, False))
    blocks = document.build(ctx, results, plan, walls)
    figures = ctx.out / "figures"
    figures.mkdir(exist_ok=True)
    drawn = document.figures_of(results)
    for name, fig in drawn.items():
        (figures / f"{name}.png").write_bytes(document.png_bytes(fig))
    # a figure of a part this run has not (another budget's) would read as this run's
    remove_stale(figures, [p.name for p in figures.glob("*.png") if p.stem not in drawn])
    write_text_atomic(ctx.out / "report.md", report_md.render(blocks))
    write_text_atomic(ctx.out / "report.html", report_html.render(blocks))
    _write_timing(ctx.out / "timing.csv", walls)
    return {"md": str(ctx.out / "report.md"), "html": str(ctx.out / "report.html"),
            "figures": str(figures), "timing": str(ctx.out / "timing.csv")}


def _write_timing(path, walls) -> None:
    lines = ["part,wall_seconds,kept"]
    lines += [f"\"{title}\",{wall:.1f},{int(kept)}" for title, wall, kept in walls]
    write_text_atomic(path, "\n".join(lines) + "\n")
