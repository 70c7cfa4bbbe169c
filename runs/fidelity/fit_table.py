"""``synvis fit-table``: a closed-loop search for the points that reproduce Table II.

This is a fit to Table II, on training seeds (runs.fidelity.fit_table_space):
it never becomes a default or a shipped profile. Each candidate is a point of
the space that the three models share; its objectives and constraints are
runs.fidelity.fit_table_objectives'.

Candidates are asked in rounds from a seeded multi-objective TPE sampler
and judged by successive halving over trial length: every candidate of a
round that passes the open-loop looming check runs the first rung's short
trials, the best third of them the next rung's longer ones, and so on
(``Schedule``). A rung runs as a table does (runs.execution.parallel.run_trials:
lockstep batches on the pool or Dask, each trial kept in OUT/trials/); a
candidate is told from the longest rung it reached, as soon as it goes no
further. The study lives in an Optuna RDB storage: a run that stops keeps
what it told and asks its unfinished candidates again first next time, the
next run continues the study, and two processes may share it.
"""

from __future__ import annotations

import dataclasses
import os
import socket

import numpy as np

from runs.execution.parallel import run_trials
from runs.execution.stopping import Interrupted, RunFailed
from runs.fidelity import fit_table_objectives as objectives
from runs.fidelity import fit_table_space as space
from runs.fidelity.table import table_configs

__all__ = ["Schedule", "open_study", "reclaim", "record_run", "search", "storage"]


@dataclasses.dataclass(frozen=True)
class Schedule:
    """The search's budget: rungs of ``minutes`` a trial with ``seeds`` seeds
    each (a rung's own block of training seeds), the best 1/``eta`` of a rung
    going on to the next, ``round`` candidates asked together."""

    minutes: tuple = (2.0, 6.0, 20.0)
    seeds: int = 1
    eta: int = 3
    round: int = 24

    def as_attrs(self) -> dict:
        return {"minutes": list(self.minutes), "seeds": self.seeds, "eta": self.eta,
                "round": self.round}


def open_study(url: str, name: str, seed: int, schedule: Schedule):
    """The study ``name`` in the storage at ``url``, made if new (directions, metric names, the
    schedule, the starting points), with a sampler seeded by ``seed`` and the study's
    size (a continued study must not be asked the points its first run was)."""
    import warnings

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rules = len(objectives.RULES)
    study = optuna.create_study(storage=storage(url), study_name=name, load_if_exists=True,
                                directions=["maximize"] * rules + ["minimize"] * rules)
    if not study.user_attrs.get("schedule"):
        study.set_user_attr("schedule", schedule.as_attrs())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # set_metric_names is 'experimental'
            study.set_metric_names(objectives.objective_names())
        for label, values in space.starting_points():
            study.enqueue_trial(values, user_attrs={"label": label}, skip_if_exists=True)
    study.sampler = optuna.samplers.TPESampler(
        seed=int(np.random.SeedSequence([seed, len(study.trials)]).generate_state(1)[0]),
        n_startup_trials=32, multivariate=True, constant_liar=True,
        **({} if hasattr(optuna.trial.Trial, "set_constraint")
           else {"constraints_func": _constraints_of}))
    return study


def storage(url: str):
    """The Optuna RDB storage at ``url``."""
    import optuna

    # a second process waits for sqlite's lock instead of failing at once
    kwargs = {"connect_args": {"timeout": 60}} if url.startswith("sqlite") else {}
    return optuna.storages.RDBStorage(url, engine_kwargs=kwargs)


def record_run(study, candidates: int, wall_seconds: float, workers, scheduler) -> None:
    """What one run added and how long it took, under a key of its own (two processes
    sharing the study never write the same attribute)."""
    import datetime

    started = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    study.set_user_attr(f"run {_owner()} {started}", {
        "candidates": candidates, "wall_seconds": round(wall_seconds, 1),
        "workers": workers or os.cpu_count(), "scheduler": scheduler or ""})


def _constraints_of(frozen) -> list[float]:
    """Optuna 4's way to the constraints (5 reads Trial.set_constraint's)."""
    return list(frozen.user_attrs.get("constraints", {"all": 1.0}).values())


def _owner() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def reclaim(study) -> int:
    """Candidates left running by a process of this host that is gone (killed):
    failed, and their points asked again first (their trial files are kept)."""
    from optuna.trial import TrialState

    host = socket.gethostname()
    gone = 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        owner_host, _, pid = t.user_attrs.get("owner", "").rpartition(":")
        if owner_host == host and pid.isdigit() and not _alive(int(pid)):
            _give_back(study, t.number, t.params, t.user_attrs)
            gone += 1
    return gone


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _give_back(study, number, params, attrs) -> None:
    from optuna.trial import TrialState

    try:
        study.tell(number, state=TrialState.FAIL)
    except (RuntimeError, ValueError):  # told already, as the stop came
        return
    label = {"label": attrs["label"]} if "label" in attrs else None
    study.enqueue_trial(params, user_attrs=label)


class _Round:
    """One round's candidates through the rungs: asked, checked open-loop, run,
    promoted or told."""

    def __init__(self, study, schedule, out_dir, runner, told):
        self.study, self.schedule, self.out_dir = study, schedule, out_dir
        self.runner, self.told = runner, told
        self.open = []

    def run(self, count: int) -> None:
        for _ in range(count):
            trial = self.study.ask()
            self.open.append({"trial": trial, "number": trial.number, "rung": -1,
                              "metrics": None})
            trial.set_user_attr("owner", _owner())
            self.open[-1]["values"] = space.suggest(trial)
        alive = []
        for c in self.open[:]:
            c["looming"] = objectives.looming_shares(c["values"])
            c["constraints"] = objectives.constraints(objectives.blind(c["looming"]), None)
            if objectives.feasible(c["constraints"]):
                alive.append(c)
            else:
                self._tell(c)
        for rung, minutes in enumerate(self.schedule.minutes):
            self._run_rung(alive, rung, minutes)
            last = rung == len(self.schedule.minutes) - 1
            going = [] if last else objectives.promote(alive, self.schedule.eta)
            for c in alive:
                if c not in going:
                    self._tell(c)
            alive = going

    def _run_rung(self, candidates, rung, minutes) -> None:
        if not candidates:
            return
        seeds = space.rung_seeds(rung, self.schedule.seeds)
        configs = {c["number"]: table_configs(minutes, len(seeds), base=space.base_config(
            c["values"]), first_seed=seeds[0]) for c in candidates}
        every = [config for c in candidates for config in configs[c["number"]]]
        summaries = dict(zip((config.key for config in every),
                             run_trials(every, self.out_dir, resume=True, **self.runner)))
        for c in candidates:
            mine = [summaries[config.key] for config in configs[c["number"]]]
            c["metrics"] = {r: objectives.metrics(mine, r) for r in objectives.RULES}
            c["rung"], c["minutes"] = rung, float(minutes)
            c.setdefault("history", []).append({"rung": rung, "minutes": float(minutes), **{
                r: {k: c["metrics"][r][k] for k in ("margin", "rmse")}
                for r in objectives.RULES}})
            c["constraints"] = objectives.constraints(objectives.blind(c["looming"]),
                                                      c["metrics"])

    def _tell(self, c) -> None:
        trial = c["trial"]
        for key in ("rung", "looming", "constraints", "metrics", "history"):
            trial.set_user_attr(key, objectives.plain(c.get(key)))
        trial.set_user_attr("minutes", c.get("minutes", 0.0))
        trial.set_user_attr("feasible", objectives.feasible(c["constraints"]))
        if hasattr(trial, "set_constraint"):
            for key, value in c["constraints"].items():
                trial.set_constraint(key, value)
        self.study.tell(trial, objectives.told(c["metrics"]))
        self.open.remove(c)
        self.told(c)

    def give_back(self) -> None:
        """The round's candidates not yet told: failed and asked again first."""
        for c in self.open:
            _give_back(self.study, c["number"], c["trial"].params, c["trial"].user_attrs)
        self.open = []


def search(study, n_candidates, schedule, out_dir, runner=None, told=None) -> int:
    """Add ``n_candidates`` candidates to ``study``; -> how many were told. ``runner``:
    run_trials' workers and scheduler; ``told(candidate)`` as each is told. Stopped
    or broken off, the candidates not yet told are asked again first next time."""
    runner, count = runner or {}, [0]

    def on_told(c):
        count[0] += 1
        if told is not None:
            told(c)

    while count[0] < n_candidates:
        batch = _Round(study, schedule, out_dir, runner, on_told)
        try:
            batch.run(min(schedule.round, n_candidates - count[0]))
        except (Interrupted, RunFailed) as stop:
            batch.give_back()
            kept = (f"{count[0]} of {n_candidates} candidates added; the study and the "
                    f"trials are kept; run again to continue")
            if isinstance(stop, Interrupted):
                raise stop.with_message(f"interrupted after {kept}") from None
            raise RunFailed(f"{str(stop).split(';')[0]}; {kept}") from None
    return count[0]
