"""How much of the paper ``synvis reproduce`` runs: the ``quick`` and ``paper`` budgets.

``paper`` is the README's: the open-loop grid and the angular sweep with 10
repeats, the calibration's bank with 3, Table II as 60-minute trials on the
held-out seeds 16-20 at 4 and 7 robots and 6 and 10 cm/s, the avoidance
explanation on a 10-minute trial (seed 21), the Morris screening (8
trajectories of 10-minute trials) and the fit-table confirmation (60-minute
trials on seeds 2001-2005). ``quick`` keeps every part but the last two
(which only ``paper`` runs) and shortens the rest; every table it fills says so.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from runs.experiments.openloop import ANGLES_DEG, GRID_SPEEDS_CM_S

__all__ = ["BUDGETS", "Budget", "estimate_seconds", "PAPER", "QUICK"]

#: The first of Table II's held-out seeds (README, "Table II, the held-out test").
HELD_OUT_FIRST_SEED = 16
#: The seed of the avoidance explanation's trial (README, "Why the avoidances happen").
EXPLAIN_SEED = 21


@dataclass(frozen=True)
class Budget:
    """Every length and count a reproduction uses; ``None`` where a part is not run."""

    name: str
    openloop_repeats: int = 10
    openloop_speeds: tuple = GRID_SPEEDS_CM_S
    angular_repeats: int = 10
    angles_deg: tuple = ANGLES_DEG
    claims_repeats: int = 3
    table_minutes: float = 60.0
    table_seeds: int = 5
    table_robots: tuple = (4, 7)
    table_speeds: tuple = (6.0, 10.0)
    explain_minutes: float = 10.0
    sensitivity_trajectories: int | None = 8
    sensitivity_minutes: float = 10.0
    confirm_minutes: float | None = 60.0
    confirm_seeds: int = 5

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(range(HELD_OUT_FIRST_SEED, HELD_OUT_FIRST_SEED + self.table_seeds))

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def line(self) -> str:
        """The one line every table of this budget carries."""
        seeds = self.seeds
        shown = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}-{seeds[-1]}"
        text = (f"{self.name} budget: Table II {self.table_minutes:g}-minute trials, {shown}, "
                f"{' and '.join(str(r) for r in self.table_robots)} robots at "
                f"{' and '.join(f'{v:g}' for v in self.table_speeds)} cm/s; open-loop "
                f"{self.openloop_repeats} repeats, angular {self.angular_repeats}, "
                f"claims bank {self.claims_repeats}; explanation "
                f"{self.explain_minutes:g} minutes")
        if self.name != PAPER.name:
            text += (f" (the paper budget: {PAPER.table_minutes:g} minutes, seeds "
                     f"{PAPER.seeds[0]}-{PAPER.seeds[-1]}, 6 and 10 cm/s, 10 / 10 / 3 repeats)")
        return text


PAPER = Budget("paper")
QUICK = Budget("quick", openloop_repeats=3, angular_repeats=3, claims_repeats=1,
               table_minutes=2.0, table_seeds=1, table_speeds=(10.0,), explain_minutes=1.0,
               sensitivity_trajectories=None, confirm_minutes=None)
BUDGETS = {b.name: b for b in (QUICK, PAPER)}

# What the estimate assumes, measured on the project's 2 shared cores (load 3): CPU
# seconds a robot-minute of closed-loop trial (lockstep batches), a course-repeat of
# the open-loop grid or sweep, a profile's calibration bank at one repeat, a replayed
# onset of the explanation.
_CPU_S_ROBOT_MINUTE = 0.30
_CPU_S_COURSE_REPEAT = 0.15
_CPU_S_BANK_REPEAT = 25.0
_CPU_S_ONSET = 0.5
_ONSETS_A_ROBOT_MINUTE = 25.0
_SENSITIVITY_POINTS = 384  # 8 trajectories of the three models' designs
_MODELS = 3


def _trial_robot_minutes(budget: Budget, models: int) -> float:
    return (models * budget.table_seeds * len(budget.table_speeds)
            * sum(budget.table_robots) * budget.table_minutes)


def estimate_seconds(budget: Budget, workers: int, confirm_points: int = 0) -> float:
    """Wall seconds the budget takes on ``workers`` cores like the project's."""
    parallel = 2 * _trial_robot_minutes(budget, _MODELS) + _trial_robot_minutes(budget, 1)
    parallel += confirm_points * _trial_robot_minutes(
        dataclasses.replace(budget, table_minutes=budget.confirm_minutes or 0.0,
                            table_seeds=budget.confirm_seeds, table_speeds=(6.0, 10.0)),
        _MODELS)
    if budget.sensitivity_trajectories:
        parallel += (_SENSITIVITY_POINTS * budget.sensitivity_trajectories / 8
                     * 4 * budget.sensitivity_minutes)
    parallel *= _CPU_S_ROBOT_MINUTE
    courses = 2 * (4 * len(budget.openloop_speeds) * budget.openloop_repeats)
    serial = courses * _CPU_S_COURSE_REPEAT
    serial += 2 * len(budget.angles_deg) * budget.angular_repeats * _CPU_S_COURSE_REPEAT
    serial += (2 + confirm_points) * budget.claims_repeats * _CPU_S_BANK_REPEAT
    explain_robot_minutes = 4 * budget.explain_minutes
    serial += explain_robot_minutes * (_CPU_S_ROBOT_MINUTE
                                       + _ONSETS_A_ROBOT_MINUTE * _CPU_S_ONSET)
    return parallel / max(1, workers) + serial
