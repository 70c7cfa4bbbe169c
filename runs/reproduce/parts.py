"""The open-loop parts of a reproduction: the grid of Figs. 4-5, the angular sweep of
Fig. 6 and the calibration's 28 checks, under each profile, through the library
functions of ``synvis openloop``, ``synvis angular`` and ``synvis fit-table --confirm``.

Each part takes a :class:`Context` and returns a plain dict (strict JSON), its
figures as base64 PNG under ``"figures"``: {name: {"title", "png"}}.
"""

from __future__ import annotations

import base64
import contextlib
import pathlib
import tempfile
from dataclasses import dataclass

import neural
from runs.execution.progress import bar
from runs.experiments.openloop import PATTERNS, angular_sweep, openloop_grid
from runs.fidelity.profile import PROFILES, load_profile
from runs.reproduce.budgets import Budget

__all__ = ["MODEL", "OPENLOOP_SEED", "Context", "angular_part", "claims_part", "figure",
           "openloop_part", "profile_values"]

#: The model the open-loop figures show: the paper's system.
MODEL = "lgmds+dsns"
#: The seed of the open-loop courses (synvis openloop's and angular's default).
OPENLOOP_SEED = 0


@dataclass(frozen=True)
class Context:
    """What every part needs: the output folder, the budget, the runner's settings."""

    out: pathlib.Path
    budget: Budget
    workers: int | None = None
    scheduler: str | None = None
    resume: bool = False
    study: str | None = None

    @property
    def runner(self) -> dict:
        return {"workers": self.workers, "scheduler": self.scheduler}


def figure(title: str, draw) -> dict:
    """{"title", "png"}: ``draw(path)`` writes a PNG (one of runs.recording.plots' or a
    command's own figure), kept as base64 so that a finished part holds its figures."""
    with tempfile.TemporaryDirectory(prefix="synvis-figure-") as folder:
        path = pathlib.Path(folder) / "figure.png"
        draw(path)
        return {"title": title, "png": base64.b64encode(path.read_bytes()).decode("ascii")}


def _means(course) -> list[float]:
    return [round(float(m), 6) for m in course.counts.mean(axis=0)]


def openloop_part(ctx: Context) -> dict:
    """Figs. 4-5 under each profile: mean spikes a course of every pattern and speed."""
    from runs.execution.parallel import executor
    from runs.recording.plots import plot_potential_grid, plot_spike_grid

    b = ctx.budget
    out = {"speeds": list(b.openloop_speeds), "patterns": list(PATTERNS),
           "repeats": b.openloop_repeats, "means": {}, "figures": {}}
    alone = ctx.workers == 1 and not ctx.scheduler  # one worker: here, no pool to start
    with (contextlib.nullcontext() if alone else
          executor(ctx.workers, ctx.scheduler, jobs=len(b.openloop_speeds))) as pool:
        grids = {profile: openloop_grid(PATTERNS, b.openloop_speeds, b.openloop_repeats,
                                        OPENLOOP_SEED, MODEL,
                                        vision=load_profile(profile)["vision"], pool=pool,
                                        progress=bar)
                 for profile in PROFILES}
    for profile, grid in grids.items():
        out["means"][profile] = {f"{p}@{s:g}": _means(c) for (p, s), c in grid.items()}
        counts = {k: c.counts for k, c in grid.items()}
        out["figures"][f"fig5_{profile}"] = figure(
            f"Fig. 5, {profile} profile: spikes a course ({b.openloop_repeats} repeats)",
            lambda path: plot_spike_grid(path, counts, PATTERNS, b.openloop_speeds,
                                         title=f"{MODEL}, {profile}, "
                                               f"{b.openloop_repeats} repeats"))
        fastest = float(b.openloop_speeds[-1])
        courses = [grid[(p, fastest)] for p in PATTERNS]
        out["figures"][f"fig4_{profile}"] = figure(
            f"Fig. 4, {profile} profile: potentials and spikes at {fastest:g} cm/s (repeat 0)",
            lambda path: plot_potential_grid(
                path, [(f"{c.label}, {fastest:g} cm/s", c.potentials[0, :c.frames[0]],
                        c.spikes[0, :c.frames[0]]) for c in courses], courses[0].params))
    return out


def angular_part(ctx: Context) -> dict:
    """Fig. 6 under each profile: mean spikes a course of each approach angle."""
    import numpy as np

    from runs.experiments.openloop import DEFAULT_SPEED_CM_S
    from runs.recording.plots import plot_angular

    b = ctx.budget
    out = {"angles_deg": list(b.angles_deg), "repeats": b.angular_repeats,
           "speed_cm_s": DEFAULT_SPEED_CM_S, "means": {}, "figures": {}}
    for profile in PROFILES:
        sweep = angular_sweep(b.angles_deg, DEFAULT_SPEED_CM_S, b.angular_repeats,
                              OPENLOOP_SEED, MODEL, vision=load_profile(profile)["vision"],
                              progress=bar)
        out["means"][profile] = {f"{a:+d}": _means(c) for a, c in sweep.items()}
        angles = list(sweep)
        counts = np.stack([sweep[a].counts for a in angles])
        out["figures"][f"fig6_{profile}"] = figure(
            f"Fig. 6, {profile} profile: spikes a course against the approach angle",
            lambda path: plot_angular(path, angles, counts,
                                      title=f"angular approach, {DEFAULT_SPEED_CM_S:g} cm/s, "
                                            f"{MODEL}, {profile}, {b.angular_repeats} repeats "
                                            f"(+ = from the left)"))
    return out


def profile_values(profile: str) -> dict:
    """The fit's point of a shipped profile (runs.fidelity.fit_table_space)."""
    from runs.fidelity import fit_table_space as space

    return space.values_from_profile(load_profile(profile))


def claims_part(ctx: Context) -> dict:
    """The calibration's 28 open-loop checks under each profile, as ``synvis fit-table
    --confirm`` checks a point: {"claims": {profile: {check: [holds, margin]}}}."""
    from runs.fidelity.fit_table_confirm import claims_of

    claims = {}
    with bar(len(PROFILES), "profile", desc="open-loop checks") as shown:
        for profile in PROFILES:
            claims[profile] = claims_of(profile_values(profile), ctx.budget.claims_repeats)
            shown.update(1)
    return {"repeats": ctx.budget.claims_repeats, "claims": claims,
            "checks": list(claims[PROFILES[0]]),
            "neurons": list(neural.NEURONS)}
