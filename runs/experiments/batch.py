"""The closed-loop frame loop of every trial: K trials in lockstep, in one process.

A :class:`Batch` steps K independent trials (each its own pymunk space,
seed, robots and event counts) frame by frame together: one render call
for every robot of every trial, one vision call for the robots of all
trials that share vision parameters, one controller call for those that
share behaviour parameters, one wheel conversion, one compiled call that
steps every Chipmunk space (arena.Worlds). The per-frame Python of a trial
is then paid once a batch, not once a trial. A single trial is a batch of
one (runs.experiments.trial.Trial) and the environments (runs.envs) step
through the same frames, so there is one loop to keep right.

A frame is :meth:`sense` (the views, the vision output) then :meth:`act`
(the wheel speeds, the physics step, the events): an environment observes
between the two and may give the wheel speeds of the robots it drives.

Every robot's vision and control is computed robot by robot inside those
calls, and each trial draws from its own generators, so a trial's result
is bit-identical whether it runs alone or in a batch of any size and
company (tests/test_batch.py).
"""

from __future__ import annotations

import time

import numpy as np

import arena
import neural
import render
from runs.experiments.onsets import OnsetLog
from runs.experiments.pipeline import Discs, Eye
from runs.experiments.results import Records, TrialResult, new_recorder, result_of
from runs.experiments.rows import (Before, behaviour_output, groups, onset_trials,
                                   vision_output)
from runs.experiments.trial_config import TrialConfig

__all__ = ["BATCH_TRIALS", "EVENT_LAG", "SHARED", "Batch", "batch_key", "run_batch",
           "run_frames"]

#: The most trials a batch steps together (runs.execution.parallel deals them so):
#: Python's share of a frame, paid once a batch, is then spread over up to 84 robots;
#: from 8 to 12 trials a trial's frame costs some 4 % less, beyond that little.
BATCH_TRIALS = 12

#: Frames by which a batch may label its events late (Batch.count).
EVENT_LAG = 30

#: What trials stepped together must share: the frame count, and what one
#: render call takes for all of them (the camera and the arena's look but
#: for its texture seed). Everything else (model, robots, speed, seed,
#: vision overrides, tracking) may differ.
SHARED = ("minutes", "fps", "field_of_view_deg", "camera_noise", "texture", "texture_period_m",
          "wall_dark", "wall_light")


def batch_key(config: TrialConfig) -> tuple:
    """Trials with equal keys can be stepped in one :class:`Batch`."""
    return tuple(getattr(config, name) for name in SHARED)


class Batch:
    """``configs`` stepped in lockstep; :meth:`step` advances every trial a frame.

    ``event_lag``: frames by which events may be labelled late (:meth:`count`);
    0 labels each frame's own, as observers and environments read them.
    ``records``: keep per-frame records (``TrialResult.records``).
    ``controller=False``: no robot follows the paper's controller, every wheel
    speed is given to :meth:`act`; then ``vision=False`` runs no vision system.

    Rows: the robots of the trials in ``order`` (trial k's are
    ``worlds.starts[k]:worlds.starts[k + 1]``). After each frame, for the
    observers (runs.recording.observers): ``poses`` and ``discs`` (what the
    frame was rendered from), ``views``, ``outs`` (one neural.VisionOutput of
    every row; the layer maps of row ``record``, when set), ``state`` and
    ``wheels`` (behaviour states, wheel speeds in m/s), ``frame_events``
    (each trial's events labelled this frame) and ``frame`` (frames done).
    """

    def __init__(self, configs, event_lag: int = EVENT_LAG, records: bool = False,
                 vision: bool = True, controller: bool = True):
        self.configs = list(configs)
        self.event_lag = int(event_lag)
        if self.event_lag < 0:
            raise ValueError(f"event_lag must be >= 0 frames, got {event_lag!r}")
        if not self.configs or not all(isinstance(c, TrialConfig) for c in self.configs):
            raise ValueError("a batch needs one or more TrialConfig")
        if len({batch_key(c) for c in self.configs}) > 1:
            raise ValueError(f"trials of one batch must share {', '.join(SHARED)}")
        if controller and not vision:
            raise ValueError("the paper's controller needs the vision system")
        if records and not controller:
            raise ValueError("records need the paper's controller")
        # trials sharing vision (then behaviour) parameters next to each other, so that
        # each call serves consecutive rows; results come back in the configs' order
        params = [(c.vision_params(), c.behaviour_params()) for c in self.configs]
        self.order = sorted(range(len(self.configs)), key=lambda k: tuple(map(repr, params[k])))
        trials = self._trials = [self.configs[k] for k in self.order]
        self._params = [params[k] for k in self.order]
        self.arena_configs = [c.arena_config() for c in trials]
        self.worlds = arena.Worlds(arena.World(a, seed=c.seed)
                                   for a, c in zip(self.arena_configs, trials))
        starts = self.worlds.starts
        self.recorders = [new_recorder(a) for a in self.arena_configs]
        self.camera = trials[0].camera()
        self.eye = Eye(self.camera, self.worlds.worlds[0].walls, trials[0].shading())
        self.walls = self.eye.walls
        for world in self.worlds.worlds:
            if not np.array_equal(world.walls, self.walls):
                raise ValueError("trials of one batch must share the arena's walls")
        self._texture_seeds = np.array([render.as_key(c.shading().texture_seed) for c in trials],
                                       np.uint64)
        self._discs = Discs(trials)
        self.own = np.concatenate([np.arange(c.robots, dtype=np.int64) for c in trials])
        self.scenes = self.eye.prepared(self.own, starts, self._texture_seeds)
        self.vision_groups = (groups([v for v, _ in self._params], starts, self._vision_part)
                              if vision else [])
        # runs of equal behaviour within runs of equal vision: each lies inside one vision call
        self.control_groups = (groups(self._params, starts, self._control_part)
                               if controller else [])
        self.explanations = [[] for _ in trials]
        self._records = Records(trials[0].frames, self.worlds.n_robots) if records else None
        self._observed = []  # (trial, EventRecorder.observe's) not yet recorded
        self._no_events = ((),) * len(trials)
        self.frame = 0
        self.record = None
        self.poses = self.discs = self.views = self.outs = self.state = self.wheels = None
        self.frame_events = self._no_events
        self._onsets = (None, None)

    def _vision_part(self, trials):
        c = self._trials[trials[0]]
        params = self._params[trials[0]][0]
        n = sum(self._trials[k].robots for k in trials)
        vision = neural.VisionSystem(params, n, self.camera.height, self.camera.width)
        log = OnsetLog(n, c.fps, params.recognition.window_frames,
                       self.arena_configs[trials[0]].wheel_base_m, lag=self.event_lag)
        return vision, log

    def _control_part(self, trials):
        members = [self._trials[k] for k in trials]
        return arena.Behaviour.of_trials(self._params[trials[0]][1],
                                         [c.robots for c in members],
                                         [c.behaviour_seed for c in members],
                                         config=self.arena_configs[trials[0]])

    def render(self) -> None:
        """Every robot's view of every trial from the present poses, in one call."""
        poses = self.poses = self.worlds.poses()
        self.discs = self._discs.at(poses)
        keys = np.array([render.as_key(c.noise_key(self.frame)) for c in self._trials],
                        np.uint64)
        self.views = self.scenes.render(poses, self.discs, keys)

    def see(self) -> None:
        """The vision systems: one call for each run of trials sharing vision
        parameters, their outputs gathered in one neural.VisionOutput (``outs``)."""
        if not self.vision_groups:
            return
        self.outs = vision_output(self.vision_groups, self.views, self.record)

    def control(self, given=None) -> None:
        """Behaviours to wheel speeds, one call a run of trials sharing behaviour
        parameters; ``given`` (rows, left, right) replaces those rows' (m/s)."""
        n = self.worlds.n_robots
        if self.control_groups:
            left, right, state, avoid, reflex = behaviour_output(
                self.control_groups, self.outs, self.worlds.stuck())
        elif given is None:
            raise ValueError("without the paper's controller every wheel speed must be given")
        else:
            left, right, state, avoid, reflex = np.zeros(n), np.zeros(n), None, None, None
        if given is not None:
            rows, mine_left, mine_right = given
            left, right = left.copy(), right.copy()
            left[rows], right[rows] = mine_left, mine_right
        self.worlds.set_wheels(left, right)
        self.wheels, self.state, self._onsets = (left, right), state, (avoid, reflex)
        if state is not None:
            out = self.outs
            for group in self.vision_groups:
                a, b = group.start, group.stop
                group.part[1].push(out.spikes[a:b], out.pattern[a:b], state[a:b], left[a:b],
                                   right[a:b])

    def physics(self) -> None:
        self.worlds.step()

    def count(self) -> None:
        """Every trial's ground-truth events of this frame; closes the frame.

        What happened is noted now and labelled (with its explanation) at
        most ``event_lag`` frames later, in one burst for every trial: the
        labelling is many small NumPy calls, several times cheaper in a row
        than each between the frame's kernels. Call :meth:`record_events`
        to have them now."""
        avoid, reflex = self._onsets
        flagged = onset_trials(avoid, reflex, self.worlds.starts)
        starts = self.worlds.starts
        for k, (world, recorder) in enumerate(zip(self.worlds.worlds, self.recorders)):
            if k in flagged:
                a, b = int(starts[k]), int(starts[k + 1])
                observed = recorder.observe(world, avoid[a:b], reflex[a:b])
            else:
                observed = recorder.observe(world, None, None)
            if observed is not None:
                self._observed.append((k, observed))
        if self._records is not None:
            self._records.keep(self.frame, self.poses, self.outs, self.state)
        self.frame += 1
        self.frame_events = self._no_events
        if self._observed and (self.event_lag == 0 or self.frame % self.event_lag == 0):
            self.record_events()

    def record_events(self) -> None:
        """Label, count and explain every event noted so far (see :meth:`count`);
        they become ``frame_events``."""
        events = [[] for _ in self._trials]
        for k, observed in self._observed:
            for event in self.recorders[k].record(observed):
                events[k].append(event)
                self.explanations[k].append(self._explain(k, event, observed)
                                            if event.event == "avoid" else None)
        self._observed = []
        self.frame_events = events

    #: The parts of a frame, in order (benchmarks time them one by one).
    PARTS = ("render", "see", "control", "physics", "count")

    def sense(self) -> None:
        """The first half of a frame: every view and the vision output."""
        self.render()
        self.see()

    def act(self, given=None) -> None:
        """The second half: wheel speeds (``given`` as :meth:`control` takes it),
        the physics step, the events."""
        self.control(given)
        self.physics()
        self.count()

    def step(self) -> None:
        """One frame of every trial: render, see, decide, drive, step, count."""
        self.sense()
        self.act()

    def rehearse_render(self) -> None:
        """The renderer's kernels run once on this batch's views, so that a cold
        first run compiles them (runs.execution.warmup); the batch is then thrown
        away."""
        self.render()

    def rehearse_rest(self) -> None:
        """The rest of a frame's kernels run once, on blank views of the
        renderer's type and shape, for the same reason as :meth:`rehearse_render`."""
        self.poses = self.worlds.poses()
        self.views = np.zeros((self.worlds.n_robots, self.camera.height, self.camera.width),
                              np.uint8)
        self.see()
        self.control()
        self.physics()

    def _explain(self, k, event, observed):
        robot = int(self.worlds.starts[k]) + event.robot
        group = next(g for g in self.vision_groups if g.start <= robot < g.stop)
        world = Before(observed, self.arena_configs[k])
        return group.part[1].describe(event.robot, event.frame, world, slot=robot - group.start)

    def results(self, wall_seconds: float) -> list[TrialResult]:
        """Each trial's result, in the order of ``configs``; ``wall_seconds``
        (the batch's) is shared among them by their robot-frames."""
        self.record_events()
        total = sum(c.robots for c in self._trials)
        starts = self.worlds.starts.tolist()
        by_position = [
            result_of(c, wall_seconds * c.robots / total, recorder, explained,
                      None if self._records is None else self._records.of(a, b))
            for c, recorder, explained, a, b in zip(self._trials, self.recorders,
                                                    self.explanations, starts, starts[1:])]
        out = [None] * len(self.configs)
        for position, k in enumerate(self.order):
            out[k] = by_position[position]
        return out


def run_frames(batch: Batch, observer=None, progress=None) -> list[TrialResult]:
    """Step ``batch`` to its trials' end; -> :meth:`Batch.results`.

    ``observer`` (runs.recording.observers) is asked before each frame whose
    layer maps it wants (``layers_for``, a row) and reads the batch after it;
    ``progress(frames_done)`` is called every 10 simulated seconds or so."""
    frames = batch.configs[0].frames
    layers_for = getattr(observer, "layers_for", None)
    t0 = time.perf_counter()
    for f in range(frames):
        if layers_for is not None:
            batch.record = layers_for(f)
        batch.step()
        if observer is not None:
            observer(batch)
        if progress is not None and f % 300 == 299:
            progress(f + 1)
    return batch.results(time.perf_counter() - t0)


def run_batch(configs, progress=None) -> list[TrialResult]:
    """Run ``configs`` (sharing :func:`batch_key`) to their end in lockstep."""
    return run_frames(Batch(configs), progress=progress)
