"""One closed-loop arena trial: render, see, decide, drive, step the physics.

A trial is fully described by a frozen :class:`TrialConfig`; the same config
gives the same result, bit for bit, wherever it runs (every random draw
comes from generators seeded by ``config.seed``). It is a batch of one: the
frame loop of runs.experiments.batch, which a trial among others runs too.
"""

from __future__ import annotations

from runs.experiments.batch import EVENT_LAG, Batch, run_frames
from runs.experiments.results import TrialResult
from runs.experiments.trial_config import TrialConfig

# TrialConfig and TrialResult live in their own modules; named here because a trial
# is run from one
__all__ = ["Trial", "TrialConfig", "TrialResult", "run_trial"]


class Trial(Batch):
    """The composed closed loop of one trial; ``step()`` advances one frame.

    Besides the batch's per-frame attributes (``views``, ``discs``, ``frame``,
    ``record``: the robot whose layer maps ``out`` carries) it names the
    trial's parts (``world``, ``ctrl``, ``recorder``, ``vision``) and the last
    frame's ``out`` and ``events``, so that observers and environments can read
    them. Each frame's events are labelled at once unless ``event_lag`` says
    otherwise; ``records``, ``vision`` and ``controller`` as for Batch.
    """

    def __init__(self, config: TrialConfig, event_lag: int = 0, records: bool = False,
                 vision: bool = True, controller: bool = True):
        super().__init__([config], event_lag=event_lag, records=records, vision=vision,
                         controller=controller)
        self.config = config
        self.arena_config = self.arena_configs[0]
        self.world = self.worlds.worlds[0]
        self.recorder = self.recorders[0]
        self.ctrl = self.control_groups[0].part if controller else None
        self.vision = self.vision_groups[0].part[0] if vision else None

    @property
    def out(self):
        """The last frame's neural.VisionOutput."""
        return self.outs

    @property
    def events(self):
        """The events labelled on the last frame (with event_lag 0: its own)."""
        return self.frame_events[0]


def run_trial(config: TrialConfig, records: bool = False, observer=None,
              layers_of: int | None = None) -> TrialResult:
    """Run one trial to its end.

    ``observer(trial)`` is called after every frame (``trial.out``,
    ``trial.views``, ``trial.events`` hold that frame; it reads them and
    writes nothing back: runs.recording.observers). ``layers_of`` names a
    robot whose layer maps ``trial.out.layers`` carries on every frame,
    unless the observer's ``layers_for(frame)`` chooses frame by frame.
    Without an observer, events are labelled in bursts, as in a batch.
    """
    trial = Trial(config, event_lag=EVENT_LAG if observer is None else 0, records=records)
    trial.record = layers_of
    return run_frames(trial, observer=observer)[0]
