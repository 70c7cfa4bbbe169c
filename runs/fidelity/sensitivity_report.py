"""Running the Morris design and writing its files: points.csv,
sensitivity.csv, sensitivity.md and the mu* / sigma figure."""

from __future__ import annotations

import csv
import pathlib

import numpy as np

import arena
from runs.fidelity import sensitivity
from runs.execution.parallel import run_trials
from runs.experiments.trial import TrialConfig
from runs.outputs import write_json_atomic
from runs.provenance import provenance

__all__ = ["run_screening", "write_outputs"]

OUTPUTS = ("sr1", "sr2")


def run_screening(out_dir, models, trajectories, seed, base: TrialConfig, workers=None,
                  scheduler=None, resume=False) -> dict:
    """Every model's design run as trials; -> {model: (unit design, summaries)}."""
    designs = {m: sensitivity.design(m, trajectories, seed) for m in models}
    configs = {m: [sensitivity.point_config(m, row, base) for row in designs[m]] for m in models}
    every = [c for m in models for c in configs[m]]
    summaries = run_trials(every, out_dir, workers=workers, scheduler=scheduler, resume=resume)
    out, start = {}, 0
    for m in models:
        n = len(configs[m])
        out[m] = (designs[m], summaries[start:start + n])
        start += n
    return out


def _rates(summaries):
    sr = {key: [] for key in OUTPUTS}
    for s in summaries:
        sr1, sr2 = arena.success_rates(s["counts"])
        sr["sr1"].append(sr1)
        sr["sr2"].append(sr2)
    return {k: np.array(v, float) for k, v in sr.items()}


def write_outputs(out_dir, results, seed) -> dict:
    out_dir = pathlib.Path(out_dir)
    rows, points = [], []
    for model, (unit, summaries) in results.items():
        rates = _rates(summaries)
        rows += sensitivity.analyse(model, unit, rates, seed)
        names = [f.name for f in sensitivity.factors_for(model)]
        for k, s in enumerate(summaries):
            config = s["config"]
            points.append({"model": model, "point": k, **{n: _point_value(config, n)
                                                         for n in names},
                           "sr1": rates["sr1"][k], "sr2": rates["sr2"][k]})
    files = {"csv": out_dir / "sensitivity.csv", "md": out_dir / "sensitivity.md",
             "png": out_dir / "sensitivity.png", "points": out_dir / "points.csv",
             "provenance": out_dir / "provenance.json"}
    _csv(files["csv"], rows, ("model", "output", "factor", "mu_star", "mu_star_conf", "mu",
                              "sigma"))
    every = sorted({k for p in points for k in p}, key=lambda k: (k not in ("model", "point"), k))
    _csv(files["points"], points, every)
    files["md"].write_text(_markdown(rows, results))
    _plot(files["png"], rows, list(results))
    write_json_atomic(files["provenance"], provenance())
    return {k: str(v) for k, v in files.items()}


def _point_value(config, name):
    vision = config.get("vision", {})
    keys = {"correlator_count": "medulla.correlator_count",
            "correlator_spacing_px": "medulla.correlator_spacing_px",
            "tau_delay_ms": "medulla.tau_delay_ms", "lgmd_k_sig": "lgmd2.k_sig",
            "dsn_k_sig": "dsn.k_sig", "dsn_delta_c": "dsn.delta_c", "lgmd_k_sp": "lgmd2.k_sp",
            "dsn_k_sp": "dsn.k_sp", "excitatory_sigma_px": "lamina.excitatory_sigma_px",
            "lateral_scale": "medulla.lateral_scale", "correlator_scale": "dsn.correlator_scale",
            "inhibitory_weight": "lamina.inhibitory_weight",
            "comparison": "recognition.comparison"}
    if name in keys:
        return vision.get(keys[name], "")
    return config.get(name, "")


def _csv(path, rows, columns):
    with open(path, "w", newline="") as handle:
        out = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        out.writeheader()
        for r in rows:
            out.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def _markdown(rows, results) -> str:
    lines = ["# Morris screening of SR1 and SR2", ""]
    for model, (unit, summaries) in results.items():
        lines.append(f"{model}: {len(summaries)} trials ({unit.shape[1]} factors).")
    for model in results:
        for output in OUTPUTS:
            part = sorted((r for r in rows if r["model"] == model and r["output"] == output),
                          key=lambda r: -r["mu_star"])
            floor = next(r["mu_star"] for r in part if r["factor"] == "dummy")
            lines += ["", f"## {model}, {output.upper()} (dummy factor, the noise floor: "
                          f"mu* = {100 * floor:.1f} pp)", "",
                      "| rank | factor | mu* (pp) | 95 % conf. (pp) | mu (pp) | sigma (pp) |",
                      "|---|---|---|---|---|---|"]
            for k, r in enumerate(part, 1):
                lines.append(f"| {k} | {r['factor']} | {100 * r['mu_star']:.1f} | "
                             f"{100 * r['mu_star_conf']:.1f} | {100 * r['mu']:+.1f} | "
                             f"{100 * r['sigma']:.1f} |")
    return "\n".join(lines) + "\n"


def _plot(path, rows, models) -> None:
    from runs.recording.plots import figure

    fig, axes = figure(len(OUTPUTS), len(models), figsize=(5 * len(models), 8.5), squeeze=False)
    for j, model in enumerate(models):
        for i, output in enumerate(OUTPUTS):
            ax = axes[i, j]
            part = [r for r in rows if r["model"] == model and r["output"] == output]
            x = [100 * r["mu_star"] for r in part]
            y = [100 * r["sigma"] for r in part]
            ax.scatter(x, y, s=14, color="tab:blue")
            top = sorted(part, key=lambda r: -r["mu_star"])[:6]
            for r in top + [r for r in part if r["factor"] == "dummy"]:
                ax.annotate(r["factor"], (100 * r["mu_star"], 100 * r["sigma"]), fontsize=7,
                            color="tab:red" if r["factor"] == "dummy" else "k")
            lim = max(x + y + [1.0]) * 1.1
            ax.plot([0, lim], [0, lim], color="0.7", lw=0.8)
            ax.set_xlim(0, lim)
            ax.set_ylim(0, lim)
            ax.set_title(f"{model}: {output.upper()}", fontsize=9)
            ax.set_xlabel("mu* (percentage points)")
            ax.set_ylabel("sigma (percentage points)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
