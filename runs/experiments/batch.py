"""Many closed-loop trials in lockstep, in one process.

A :class:`Batch` steps K independent trials (each its own pymunk space,
seed, robots and event counts) frame by frame together: one render call
for every robot of every trial, one vision call for the robots of all
trials that share vision parameters, one controller call for those that
share behaviour parameters, one wheel conversion. The per-frame Python of
a trial is then paid once a batch, not once a trial.

Every robot's vision and control is computed robot by robot inside those
calls, and each trial draws from its own generators, so a trial's result
is bit-identical whether it runs alone (:func:`runs.experiments.trial.run_trial`)
or in a batch of any size and company (tests/test_batch.py).
"""

from __future__ import annotations

import itertools
import time

import numpy as np

import arena
import neural
import render
from runs.experiments.onsets import OnsetLog
from runs.experiments.trial import TrialResult, new_recorder, result_of
from runs.experiments.trial_config import TrialConfig

__all__ = ["BATCH_TRIALS", "Batch", "batch_key", "run_batch"]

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


class _Group:
    """Consecutive robots of the batch that one vision or one controller call serves."""

    def __init__(self, start, stop, part):
        self.start, self.stop, self.part = start, stop, part


def _groups(keys, starts, make):
    """Runs of equal keys over consecutive trials -> [_Group], ``make(trials)`` its part."""
    groups, k = [], 0
    for _, run in itertools.groupby(keys):
        size = len(list(run))
        groups.append(_Group(int(starts[k]), int(starts[k + size]), make(range(k, k + size))))
        k += size
    return groups


class Batch:
    """``configs`` stepped in lockstep; :meth:`step` advances every trial a frame."""

    def __init__(self, configs, event_lag: int = EVENT_LAG):
        self.configs = list(configs)
        self.event_lag = int(event_lag)
        if self.event_lag < 0:
            raise ValueError(f"event_lag must be >= 0 frames, got {event_lag!r}")
        if not self.configs or not all(isinstance(c, TrialConfig) for c in self.configs):
            raise ValueError("a batch needs one or more TrialConfig")
        if len({batch_key(c) for c in self.configs}) > 1:
            raise ValueError(f"trials of one batch must share {', '.join(SHARED)}")
        # trials sharing vision (then behaviour) parameters next to each other, so that
        # each call serves consecutive rows; results come back in the configs' order
        params = [(c.vision_params(), c.behaviour_params()) for c in self.configs]
        self.order = sorted(range(len(self.configs)), key=lambda k: tuple(map(repr, params[k])))
        trials = [self.configs[k] for k in self.order]
        self._params = [params[k] for k in self.order]
        self.arena_configs = [c.arena_config() for c in trials]
        self.worlds = arena.Worlds(arena.World(a, seed=c.seed)
                                   for a, c in zip(self.arena_configs, trials))
        starts = self.worlds.starts
        self.recorders = [new_recorder(a) for a in self.arena_configs]
        first = trials[0]
        self.camera = first.camera()
        self.shading = first.shading()
        self.walls = np.ascontiguousarray(self.worlds.worlds[0].walls, dtype=np.float64)
        for world in self.worlds.worlds:
            if not np.array_equal(world.walls, self.walls):
                raise ValueError("trials of one batch must share the arena's walls")
        self._texture_seeds = np.array([render.as_key(c.seed) for c in trials], np.uint64)
        # TrialConfig.noise_key(frame) is (seed << 32) | frame, frames below 2**32
        self._noise_keys = np.array([render.as_key(c.noise_key(0)) for c in trials], np.uint64)
        self._bodies = np.concatenate([
            np.column_stack([np.zeros((c.robots, 2)), np.full(c.robots, a.robot_radius_m),
                             np.full(c.robots, c.robot_gray)])
            for a, c in zip(self.arena_configs, trials)])
        self._own = np.concatenate([np.arange(c.robots, dtype=np.int64) for c in trials])
        self._trials = trials
        self.vision = _groups([v for v, _ in self._params], starts, self._vision_part)
        # runs of equal behaviour within runs of equal vision: each lies inside one vision call
        self.control_groups = _groups(self._params, starts, self._control_part)
        self.explanations = [[] for _ in trials]
        self._observed = []  # (trial, EventRecorder.observe's) not yet recorded
        self.frame = 0
        self.views = self.outs = self.wheels = self._onsets = None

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
        """Every robot's view of every trial, in one call."""
        poses = self.worlds.poses()
        discs = self._bodies.copy()
        discs[:, :2] = poses[:, :2]
        starts = self.worlds.starts
        self.views = render.render_scenes(
            self.camera, poses, discs, self.walls, self._own, starts, starts,
            shading=self.shading, noise_keys=self._noise_keys | np.uint64(self.frame),
            texture_seeds=self._texture_seeds)

    def see(self) -> None:
        """The vision systems: one call for each run of trials sharing vision
        parameters, their outputs gathered in one neural.VisionOutput (``outs``)."""
        views, n = self.views, self.worlds.n_robots
        potentials, spikes = np.empty((n, 4)), np.empty((n, 4), np.int64)
        pattern, collision = np.empty(n, np.int64), np.empty(n, np.bool_)
        turning = np.empty(n)
        for group in self.vision:
            a, b, vision = group.start, group.stop, group.part[0]
            vision.step_into(views[a:b], potentials[a:b], spikes[a:b], pattern[a:b],
                             collision[a:b])
            turning[a:b] = vision.state.turning
        self.outs = neural.VisionOutput(potentials, spikes, pattern, collision, turning)

    def control(self) -> None:
        """Behaviours to wheel speeds: one call a run of trials sharing behaviour parameters."""
        out = self.outs
        pattern, collision, turning = out.pattern, out.collision, out.turning
        stuck = self.worlds.stuck()
        groups = self.control_groups
        if len(groups) == 1:
            ctrl = groups[0].part
            left, right = ctrl.step(pattern, collision, turning, stuck)
            state, avoid, reflex = ctrl.state, ctrl.avoid_onset, ctrl.reflex_onset
        else:
            n = self.worlds.n_robots
            left, right = np.empty(n), np.empty(n)
            state, avoid, reflex = (np.empty(n, np.int64), np.empty(n, bool), np.empty(n, bool))
            for group in groups:
                a, b, ctrl = group.start, group.stop, group.part
                left[a:b], right[a:b] = ctrl.step(pattern[a:b], collision[a:b], turning[a:b],
                                                  stuck[a:b])
                state[a:b], avoid[a:b], reflex[a:b] = (ctrl.state, ctrl.avoid_onset,
                                                       ctrl.reflex_onset)
        self.worlds.set_wheels(left, right)
        self.wheels = (left, right)  # m/s; an environment may replace some and set them again
        for group in self.vision:
            a, b = group.start, group.stop
            group.part[1].push(out.spikes[a:b], out.pattern[a:b], state[a:b], left[a:b],
                               right[a:b])
        self._onsets = (avoid, reflex)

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
        starts = self.worlds.starts
        onset = np.flatnonzero(avoid | reflex)
        # the trials with an onset this frame; the others only look for new contacts
        flagged = set((np.searchsorted(starts, onset, side="right") - 1).tolist())
        for k, (world, recorder) in enumerate(zip(self.worlds.worlds, self.recorders)):
            if k in flagged:
                a, b = int(starts[k]), int(starts[k + 1])
                observed = recorder.observe(world, avoid[a:b], reflex[a:b])
            else:
                observed = recorder.observe(world, None, None)
            if observed is not None:
                self._observed.append((k, observed))
        self.frame += 1
        if self._observed and (self.event_lag == 0 or self.frame % self.event_lag == 0):
            self.record_events()

    def record_events(self) -> None:
        """Label, count and explain every event noted so far (see :meth:`count`)."""
        for k, observed in self._observed:
            for event in self.recorders[k].record(observed):
                self.explanations[k].append(self._explain(k, event, observed)
                                            if event.event == "avoid" else None)
        self._observed = []

    #: The parts of a frame, in order, as runs.experiments.trial.Trial.PARTS.
    PARTS = ("render", "see", "control", "physics", "count")

    def step(self) -> None:
        """One frame of every trial: render, see, decide, drive, step, count."""
        self.render()
        self.see()
        self.control()
        self.physics()
        self.count()

    def _explain(self, k, event, observed):
        robot = int(self.worlds.starts[k]) + event.robot
        group = next(g for g in self.vision if g.start <= robot < g.stop)
        world = _Before(observed, self.arena_configs[k])
        return group.part[1].describe(event.robot, event.frame, world, slot=robot - group.start)

    def results(self, wall_seconds: float) -> list[TrialResult]:
        """Each trial's result, in the order of ``configs``; ``wall_seconds``
        (the batch's) is shared among them by their robot-frames."""
        self.record_events()
        total = sum(c.robots for c in self._trials)
        by_position = [result_of(c, wall_seconds * c.robots / total, recorder, explained)
                       for c, recorder, explained in zip(self._trials, self.recorders,
                                                         self.explanations)]
        out = [None] * len(self.configs)
        for position, k in enumerate(self.order):
            out[k] = by_position[position]
        return out


class _Before:
    """A world as OnsetLog.describe reads it, at an observed frame."""

    def __init__(self, observed, config):
        self._observed, self.config = observed, config

    def previous_poses(self):
        return self._observed.poses_before

    def previous_velocities(self):
        return self._observed.velocities_before


def run_batch(configs, progress=None) -> list[TrialResult]:
    """Run ``configs`` (sharing :func:`batch_key`) to their end in lockstep.

    ``progress(frames_done)``, when given, is called every few seconds of
    simulated time."""
    batch = Batch(configs)
    frames = batch.configs[0].frames
    t0 = time.perf_counter()
    for f in range(frames):
        batch.step()
        if progress is not None and f % 300 == 299:
            progress(f + 1)
    return batch.results(time.perf_counter() - t0)
