"""The report's open-loop sections (Figs. 4-6, the 28 checks), in document blocks."""

from __future__ import annotations

from runs.reproduce import verdicts as v

__all__ = ["figure_block", "not_run", "openloop_sections"]

PROFILES = ("literal", "calibrated")
_PATTERN_TITLES = {"looming": "looming", "recession": "recession", "right": "rightward",
                   "left": "leftward"}
#: What Fig. 5 shows for each pattern (the paper's caption and Section IV.A).
_FIG5 = {"looming": "LGMDs fire, most for the fastest, not at 3 cm/s; DSNs silent",
         "recession": "LGMD1 fires, LGMD2 quiet; DSNs silent",
         "right": "DSN-R far above the LGMDs and DSN-L, at every speed",
         "left": "DSN-L far above the LGMDs and DSN-R, at every speed"}


def not_run(reason: str) -> dict:
    return {"kind": "p", "text": f"Not run: {reason}."}


def figure_block(result: dict, name: str) -> dict:
    fig = result["figures"][name]
    return {"kind": "figure", "name": name, "title": fig["title"], "png": fig["png"]}


def _spikes(means) -> str:
    return " / ".join(f"{m:.1f}" for m in means)


def _absent(results, plan, part) -> list[dict] | None:
    if results.get(part) is None:
        return [not_run(plan.get(part) or "the part has no result")]
    return None


def _grid(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Figs. 4-5: the open-loop grid", "id": "fig5"}]
    missing = _absent(results, plan, "openloop")
    if missing:
        return blocks + missing
    r = results["openloop"]
    rows = []
    for s in r["speeds"]:
        for profile in PROFILES:
            rows.append([f"{s:g} cm/s", profile,
                         *(_spikes(r["means"][profile][f"{p}@{s:g}"]) for p in r["patterns"])])
    rows.append(["paper (Fig. 5)", "-", *(_FIG5[p] for p in r["patterns"])])
    blocks.append({"kind": "table", "caption": f"{ctx.budget.line()}. Mean spikes a course, "
                                               f"LGMD1 / LGMD2 / DSN-R / DSN-L, "
                                               f"{r['repeats']} repeats, 17.5 cm crossings, "
                                               f"the LGMDs & DSNs model.",
                   "header": ["speed", "profile",
                              *(_PATTERN_TITLES[p] for p in r["patterns"])], "rows": rows})
    for profile in PROFILES:
        blocks.append(figure_block(r, f"fig5_{profile}"))
    for profile in PROFILES:
        blocks.append(figure_block(r, f"fig4_{profile}"))
    return blocks


def _fig6_expected(angle: int) -> str:
    if abs(angle) <= 15:
        return "LGMDs (direct or small angle)"
    side = "DSN-R" if angle > 0 else "DSN-L"
    checked = " (the claim's angle)" if angle in v.LARGE_ANGLES else ""
    return f"{side} above the LGMDs{checked}"


def _angular(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "Fig. 6: the angular sweep", "id": "fig6"}]
    missing = _absent(results, plan, "angular")
    if missing:
        return blocks + missing
    r = results["angular"]
    rows = [[f"{a:+d}", *(_spikes(r["means"][p][f"{a:+d}"]) for p in PROFILES),
             _fig6_expected(a)] for a in r["angles_deg"]]
    blocks.append({"kind": "table", "caption": f"{ctx.budget.line()}. Mean spikes a course, "
                                               f"LGMD1 / LGMD2 / DSN-R / DSN-L, "
                                               f"{r['repeats']} repeats at "
                                               f"{r['speed_cm_s']:g} cm/s (+ = from the left).",
                   "header": ["angle (deg)", *PROFILES, "paper (Fig. 6)"], "rows": rows})
    items = []
    for profile in PROFILES:
        verdict = v.angular_verdict(r["means"][profile])
        items.append(f"{profile}: **{verdict['verdict']}**: {verdict['number']}")
    blocks += [{"kind": "p", "text": v.ANGULAR_CLAIM + " (beyond 30 degrees the 4 cm stop "
                                     "comes before the disc enters the 70 degree view: README, "
                                     "Calibration)."},
               {"kind": "list", "items": items}]
    return blocks + [figure_block(r, f"fig6_{p}") for p in PROFILES]


def _mark(check) -> str:
    holds, margin = check
    return f"{'holds' if holds else 'fails'} ({margin:+.2f})"


def _claims(ctx, results, plan) -> list[dict]:
    blocks = [{"kind": "h2", "text": "The open-loop claims: the calibration's 28 checks",
               "id": "claims"}]
    missing = _absent(results, plan, "claims")
    if missing:
        return blocks + missing
    r = results["claims"]
    families = {p: v.family_verdicts(r["claims"][p]) for p in PROFILES}
    caption = (f"{ctx.budget.line()}. The calibration's bank (runs/fidelity/bank.py), "
               f"{r['repeats']} repeats a course, as synvis fit-table --confirm checks a "
               f"point; margins in log-spikes.")
    met = {p: sum(bool(h) for h, _ in r["claims"][p].values()) for p in PROFILES}
    blocks += [
        {"kind": "p", "text": "; ".join(f"{p}: {met[p]} of {len(r['claims'][p])} checks met"
                                        for p in PROFILES) + "."},
        {"kind": "table", "caption": caption, "header": ["claim", *PROFILES],
         "rows": [[text, *(f"{families[p][f]['verdict']}: {families[p][f]['number']}"
                           for p in PROFILES)] for f, text in v.FAMILY_CLAIMS.items()]},
        {"kind": "table", "caption": caption, "header": ["check", *PROFILES],
         "rows": [[name, *(_mark(r["claims"][p][name]) for p in PROFILES)]
                  for name in r["checks"]]}]
    return blocks


def openloop_sections(ctx, results, plan) -> list[dict]:
    return _grid(ctx, results, plan) + _angular(ctx, results, plan) + _claims(ctx, results,
                                                                               plan)

