"""``synvis calibrate``: search Table 1's ranges for the open-loop claims (Optuna).

The objective is the paper's open-loop claims only (runs.fidelity.claims, on
the rendered bank of runs.fidelity.bank): each claim family weighs one (the
share of its checks that hold), plus a small term for how far the rest are
from holding. Table II is never looked at. Candidates are asked from a
seeded TPE sampler in rounds of fixed size and evaluated in jobs on the
local pool or a Dask cluster, so the same seed and number of trials give
the same result wherever it runs.
"""

from __future__ import annotations

import math
import signal

import numpy as np

from runs.fidelity import search_space
from runs.fidelity.bank import BankSpec, render_bank
from runs.fidelity.claims import (BASELINE_COURSES, claim_families, claim_names, evaluate, run_bank,
                         tracking_limit)
from runs.execution.stopping import Interrupted

__all__ = ["ROUND", "evaluate_candidates", "family_score", "score", "search"]

#: Candidates asked (and told) per round, whatever the number of workers.
ROUND = 32
#: Candidates a job evaluates on the bank it renders.
JOB = 8


def family_score(claims: dict, without=()) -> float:
    """Each claim family weighs one: the share of its checks that hold, summed
    (the checks named in ``without`` left out)."""
    claims = _kept(claims, without)
    return sum(np.mean([claims[n][0] for n in checks])
               for checks in claim_families(list(claims)).values())


def score(claims: dict, without=()) -> float:
    """The family score, plus less than a twelfth of a family for the mean
    margin (log-spikes), which only breaks ties; ``without``: checks left out."""
    claims = _kept(claims, without)
    margins = [max(min(m, 3.0), -3.0) for _, m in claims.values()]
    return float(family_score(claims) + 0.02 * (1.0 + math.tanh(float(np.mean(margins)) / 2.0)))


def _kept(claims: dict, without) -> dict:
    return {k: v for k, v in claims.items() if k not in without} if without else claims


def evaluate_candidates(spec: dict, candidates: list[dict], without=()) -> list[dict]:
    """The unit of work of a worker: render the bank, check every candidate
    under each tracking option (the option only moves the own-turn claims);
    ``without``: checks the objective leaves out (they are still reported).

    -> one a candidate: {"tracking": the option kept (the rate limit only if it
    meets more claims), "claims": {name: [holds, margin]} under it,
    "turn_limit": rad/s, "claims_by_tracking": {option: claims}}.
    """
    bank_spec = BankSpec(**spec)
    bank = render_bank(bank_spec)
    looming = [c for c in bank if c.name in BASELINE_COURSES]
    out = []
    for values in candidates:
        results = run_bank(bank, search_space.vision_params(values))
        baselines = {m: run_bank(looming, search_space.vision_params(values, m))
                     for m in ("lgmd1+lgmd2", "lgmd2")}
        by = {}
        for option in search_space.TRACKING:
            claims = evaluate(results, bank_spec, option, baselines)
            by[option] = {k: [bool(h), float(m)] for k, (h, m) in claims.items()}
        held = {option: family_score(c, without) for option, c in by.items()}
        kept = "rate_limit" if held["rate_limit"] > held["literal"] else "literal"
        out.append({"tracking": kept, "claims": by[kept],
                    "turn_limit": tracking_limit(results, bank_spec, kept),
                    "claims_by_tracking": by})
    return out


def _suggest(trial) -> dict:
    return search_space.suggest(trial)


def search(n_trials: int, seed: int, spec: BankSpec, pool, progress=None,
           without=()) -> list[dict]:
    """Run the search; -> one record a candidate, in order: {"number", "values",
    "tracking", "claims", "turn_limit", "claims_by_tracking", "score"}. Candidate 0
    has the literal profile's vision (its literal tracking: claims_by_tracking).
    ``without``: check names the objective leaves out (the records keep them).

    ``pool`` is a concurrent.futures executor; ``progress(k)`` is called as
    candidates finish. Stopped early, it raises runs.execution.stopping.Interrupted with the
    finished candidates in its ``records``.
    """
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=seed, multivariate=True, constant_liar=True,
                                         n_startup_trials=min(64, n_trials))
    study = optuna.create_study(direction="maximize", sampler=sampler)
    literal = search_space.literal_values()
    study.enqueue_trial({p.name: literal[p.name] for p in search_space.PARAMETERS})
    spec_dict = {f: getattr(spec, f) for f in spec.__dataclass_fields__}
    records = []
    try:
        while len(records) < n_trials:
            trials = [study.ask() for _ in range(min(ROUND, n_trials - len(records)))]
            values = [_suggest(t) for t in trials]
            jobs = [pool.submit(evaluate_candidates, spec_dict, values[k:k + JOB],
                                tuple(without))
                    for k in range(0, len(values), JOB)]
            results = []
            for job in jobs:
                results += job.result()
                if progress is not None:
                    progress(len(records) + len(results))
            for trial, v, r in zip(trials, values, results):
                s = score({k: tuple(x) for k, x in r["claims"].items()}, without)
                study.tell(trial, s)
                records.append({"number": trial.number, "values": {**v, "tracking": r["tracking"]},
                                **r, "score": s})
    except KeyboardInterrupt as stop:
        for job in locals().get("jobs", []):
            job.cancel()
        # the executor that owns ``pool`` ends its workers as this passes through
        interrupted = Interrupted(getattr(stop, "signum", signal.SIGINT),
                                  f"interrupted after {len(records)} of {n_trials} candidates")
        interrupted.records = records
        raise interrupted from None
    return records


def best(records) -> dict:
    """The candidate with the highest score (the earliest among equals)."""
    return max(records, key=lambda r: (r["score"], -r["number"]))


def claims_of(spec: BankSpec) -> list[str]:
    return claim_names(spec)
