"""The files of ``synvis calibrate``: profile.toml, report.md, candidates.csv, claims.png."""

from __future__ import annotations

import csv
import itertools
import pathlib

import numpy as np

from runs.fidelity import search_space
from runs.fidelity.calibrate import best, family_score
from runs.fidelity.claims import claim_families
from runs.outputs import write_json_atomic
from runs.provenance import provenance

__all__ = ["conflicts", "profile_toml", "write_outputs"]


def _held(records, names) -> np.ndarray:
    return np.array([[r["claims"][n][0] for n in names] for r in records], bool)


def conflicts(records, names) -> dict:
    """What the sample says about claims that cannot hold together.

    -> {"never": claims no candidate met; "pairs": [(a, b, n_a, n_b)] for
    claims each met by some candidate but never by the same one; "cost":
    {claim: the most claims a candidate meeting it meets}}.
    """
    held = _held(records, names)
    total = held.sum(axis=1)
    never = [n for k, n in enumerate(names) if not held[:, k].any()]
    pairs = []
    for a, b in itertools.combinations(range(len(names)), 2):
        na, nb = int(held[:, a].sum()), int(held[:, b].sum())
        if na and nb and not (held[:, a] & held[:, b]).any():
            pairs.append((names[a], names[b], na, nb))
    cost = {n: int(total[held[:, k]].max()) for k, n in enumerate(names) if held[:, k].any()}
    return {"never": never, "pairs": pairs, "cost": cost, "most": int(total.max())}


def profile_toml(record, n_candidates, seed, without=()) -> str:
    """The best candidate as a profile (loadable with --config and --profile)."""
    profile = search_space.to_profile(record["values"], record["turn_limit"])
    held = sum(h for h, _ in record["claims"].values())
    families = len(claim_families(list(record["claims"])))
    lines = [f"# synvis profile \"calibrated\": written by synvis calibrate (seed {seed}, "
             f"{n_candidates} candidates)" if not without else
             f"# a profile written by synvis calibrate --without {' '.join(without)} (seed "
             f"{seed}, {n_candidates} candidates): not the shipped calibrated profile",
             f"# on the paper's open-loop claims only: {family_score(record['claims']):.2f} of "
             f"{families} claims, {held} of {len(record['claims'])} checks (report.md).",
             "# Never fitted to Table II.", "[trial]"]
    lines += [f"{k} = {_toml(v)}" for k, v in profile["trial"].items()]
    lines += ["", "[vision]"]
    lines += [f"\"{k}\" = {_toml(v)}" for k, v in profile["vision"].items()]
    return "\n".join(lines) + "\n"


def _toml(value):
    if isinstance(value, str):
        return f"\"{value}\""
    if isinstance(value, float):
        return repr(round(value, 6))
    return str(value)


def _values_table(chosen, literal) -> list[str]:
    lines = ["| parameter | range | literal | calibrated |", "|---|---|---|---|"]
    for p in search_space.PARAMETERS:
        rng = " / ".join(p.choices) if p.kind == "choice" else f"{p.low:g} - {p.high:g}"
        lines.append(f"| {p.name} ({p.source}) | {rng} | {_fmt(literal[p.name])} | "
                     f"{_fmt(chosen[p.name])} |")
    return lines


def _fmt(x):
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def report_markdown(records, names, seed, literal, chosen, without=()) -> str:
    c = conflicts(records, names)
    families = claim_families(names)
    family_of = {n: f for f, checks in families.items() for n in checks}
    n_lit = sum(literal["claims"][n][0] for n in names)
    n_cal = sum(chosen["claims"][n][0] for n in names)
    f_lit, f_cal = family_score(literal["claims"]), family_score(chosen["claims"])
    lines = ["# Calibration on the paper's open-loop claims", "",
             f"{len(records)} candidates (seed {seed}); candidate 0 is the literal profile.",
             f"Each of the {len(families)} claims weighs one, the share of its checks that "
             f"hold. The literal profile scores **{f_lit:.2f} of {len(families)}** "
             f"({n_lit} of {len(names)} checks); the best candidate (#{chosen['number']}) "
             f"**{f_cal:.2f}** ({n_cal} checks); no candidate met more than {c['most']} checks.",
             *([] if not without else [
                 "", f"The objective left out {', '.join(without)} (the best candidate is the "
                 "best on the other checks; the left-out checks are reported below all the "
                 "same)."]),
             "", "## Claims and their checks", "",
             "| claim | check | literal | calibrated | candidates meeting it | "
             "most checks met alongside it |", "|---|---|---|---|---|---|"]
    held = _held(records, names)
    for k, n in enumerate(names):
        lit, cal = literal["claims"][n], chosen["claims"][n]
        lines.append(f"| {family_of[n]} | {n} | {'yes' if lit[0] else 'no'} ({lit[1]:+.2f}) | "
                     f"{'yes' if cal[0] else 'no'} ({cal[1]:+.2f}) | {int(held[:, k].sum())} | "
                     f"{c['cost'].get(n, '-')} |")
    lines += ["", "Margins in log-spikes (positive: holds). The own-turn claims are checked at "
              "the fastest turn the tracking option allows (Eq. 13's 0.857 rad/s for the "
              f"literal profile); the calibrated candidate keeps tracking = "
              f"'{chosen['tracking']}' at {chosen['turn_limit']:g} rad/s (each candidate is "
              "checked under both options; the rate limit, the fastest turn that leaves the "
              "LGMDs silent, is kept where it meets more claims).", "",
              "## Which claims cannot hold together", ""]
    lines.append("Never met by any candidate: " + (", ".join(c["never"]) or "none") + ".")
    lines.append("")
    if c["pairs"]:
        lines += ["Met separately but never by the same candidate:", "",
                  "| claim | claim | candidates meeting the first | the second |",
                  "|---|---|---|---|"]
        lines += [f"| {a} | {b} | {na} | {nb} |" for a, b, na, nb in c["pairs"]]
    else:
        lines.append("Every two claims that were met at all were met together by some candidate.")
    lines += ["", "## Parameters", ""] + _values_table(chosen["values"], literal["values"])
    lines.append(f"| tracking (measured, not searched) | literal / rate_limit | literal | "
                 f"{chosen['tracking']} ({chosen['turn_limit']:g} rad/s) |")
    return "\n".join(lines) + "\n"


def _write_candidates(path, records, names) -> None:
    keys = [p.name for p in search_space.PARAMETERS]
    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["number", "score", "claims_met", "tracking", "turn_limit", *keys, *names])
        for r in records:
            out.writerow([r["number"], f"{r['score']:.4f}",
                          sum(r["claims"][n][0] for n in names), r["tracking"], r["turn_limit"],
                          *(_fmt(r["values"][k]) for k in keys),
                          *(int(r["claims"][n][0]) for n in names)])


def _plot(path, records, names, literal, chosen) -> None:
    from runs.recording.plots import figure

    fig, axes = figure(1, 2, figsize=(12, 6.5), gridspec_kw={"width_ratios": [1, 1.2]})
    y = np.arange(len(names))
    for k, (who, rec, color) in enumerate((("literal", literal, "tab:gray"),
                                           ("calibrated", chosen, "tab:blue"))):
        margins = np.clip([rec["claims"][n][1] for n in names], -3, 3)
        axes[0].barh(y + (k - 0.5) * 0.4, margins, 0.4, color=color, label=who)
    axes[0].axvline(0, color="k", lw=0.8)
    axes[0].set_yticks(y, names, fontsize=7)
    axes[0].invert_yaxis()
    axes[0].set_xlabel("margin (log-spikes; > 0 holds)")
    axes[0].legend(fontsize=8)
    held = _held(records, names).astype(float)
    both = held.T @ held
    axes[1].imshow(both > 0, cmap="Greens", vmin=0, vmax=1.5)
    axes[1].set_xticks(y, names, rotation=90, fontsize=6)
    axes[1].set_yticks(y, names, fontsize=6)
    axes[1].set_title("met together by some candidate (white: never)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def literal_record(records) -> dict:
    """Candidate 0 with its literal tracking: the literal profile itself."""
    first = records[0]
    claims = first["claims_by_tracking"]["literal"]
    return {**first, "values": {**first["values"], "tracking": "literal"}, "claims": claims,
            "tracking": "literal", "turn_limit": None}


def write_outputs(out_dir, records, names, seed, without=()) -> dict:
    """Every file; -> their paths. ``without``: the checks the objective left out."""
    out_dir = pathlib.Path(out_dir)
    literal, chosen = literal_record(records), best(records)
    files = {"profile": out_dir / "profile.toml", "report": out_dir / "report.md",
             "candidates": out_dir / "candidates.csv", "figure": out_dir / "claims.png",
             "provenance": out_dir / "provenance.json"}
    files["profile"].write_text(profile_toml(chosen, len(records), seed, without))
    files["report"].write_text(report_markdown(records, names, seed, literal, chosen, without))
    _write_candidates(files["candidates"], records, names)
    _plot(files["figure"], records, names, literal, chosen)
    write_json_atomic(files["provenance"], provenance())
    return {k: str(v) for k, v in files.items()}
