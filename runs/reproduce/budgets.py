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

__all__ = ["BUDGETS", "Budget", "EXPLAIN_SEED", "HELD_OUT_FIRST_SEED", "PAPER", "QUICK",
           "estimate_seconds"]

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
        return f"{self.name} budget: {self.lengths()}"

    def lengths(self) -> str:
        seeds = self.seeds
        shown = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}-{seeds[-1]}"
        parts = [f"{self.table_minutes:g}-minute Table II trials on {shown} "
                 f"({' and '.join(str(r) for r in self.table_robots)} robots at "
                 f"{' and '.join(f'{v:g}' for v in self.table_speeds)} cm/s)",
                 f"{self.openloop_repeats} / {self.angular_repeats} / {self.claims_repeats} "
                 f"repeats a course in the open-loop grid / the angular sweep / the claims' bank",
                 f"a {self.explain_minutes:g}-minute explanation trial"]
        if not self.sensitivity_trajectories:
            parts.append("no sensitivity screening")
        if not self.confirm_minutes:
            parts.append("no confirmation points")
        return ", ".join(parts)


PAPER = Budget("paper")
QUICK = Budget("quick", openloop_repeats=3, angular_repeats=3, claims_repeats=3,
               table_minutes=2.0, table_seeds=1, explain_minutes=1.0,
               sensitivity_trajectories=None, confirm_minutes=None)
BUDGETS = {b.name: b for b in (QUICK, PAPER)}

# What the estimate assumes, on idle cores like the project's (AMD EPYC): worker-seconds
# a robot-minute of closed-loop trial (the portable kernels on 2 workers: a 10-minute
# Table II on 4 seeds, 2,640 robot-minutes, in 216 s on idle cores, 0.16; the paper
# budget's departure, 6,600 in 713 s beside two niced searches, 0.22),
# the start of a pool and its kernels, a course-repeat of the grid or the sweep
# (openloop --all --repeats 10: 160 in 5 s), a profile's bank at one repeat, a replayed
# avoidance onset and the onsets a robot-minute (the README's seed 21: 974 in 40), a figure.
_S_ROBOT_MINUTE = 0.18
_S_POOL = 10.0
_S_COURSE_REPEAT = 0.03
_S_BANK_REPEAT = 1.0
_S_ONSET = 0.1
_ONSETS_A_ROBOT_MINUTE = 24.0
_S_FIGURE = 2.0
_SENSITIVITY_POINTS = 384  # 8 trajectories of the three models' designs
_TABLE_SPEEDS = 2  # a confirmation point's table: the paper's 6 and 10 cm/s


def _robot_minutes(budget: Budget, models: int, speeds: int, seeds: int, minutes: float):
    return models * speeds * seeds * sum(budget.table_robots) * minutes


def estimate_seconds(budget: Budget, workers: int, confirm_points: int = 0) -> float:
    """Wall seconds the budget takes on ``workers`` idle cores (shared ones take longer)."""
    table = _robot_minutes(budget, 3, len(budget.table_speeds), budget.table_seeds,
                           budget.table_minutes)
    trials = 2 * table + table / 3  # both profiles, and the departure's own model
    pools = 3
    if budget.sensitivity_trajectories:
        trials += (_SENSITIVITY_POINTS * budget.sensitivity_trajectories / 8 * 4
                   * budget.sensitivity_minutes)
        pools += 1
    if budget.confirm_minutes:
        trials += confirm_points * _robot_minutes(budget, 3, _TABLE_SPEEDS, budget.confirm_seeds,
                                                  budget.confirm_minutes)
        pools += confirm_points
    seconds = trials * _S_ROBOT_MINUTE / max(1, workers) + pools * _S_POOL
    courses = 2 * (4 * len(budget.openloop_speeds) * budget.openloop_repeats
                   + len(budget.angles_deg) * budget.angular_repeats)
    seconds += courses * _S_COURSE_REPEAT + _S_POOL + 12 * _S_FIGURE
    seconds += (2 + confirm_points) * budget.claims_repeats * _S_BANK_REPEAT
    robot_minutes = 4 * budget.explain_minutes
    return seconds + robot_minutes * (_S_ROBOT_MINUTE + _ONSETS_A_ROBOT_MINUTE * _S_ONSET)
