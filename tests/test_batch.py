"""Trials in lockstep: a trial's result does not depend on its company."""

import dataclasses

import numpy as np
import pytest

from runs.experiments.batch import Batch, batch_key, run_batch
from runs.experiments.trial import Trial, TrialConfig, run_trial

BASE = TrialConfig(minutes=0.25, robots=3, seed=5)

# models, robot counts, speeds, seeds and a vision override all differ
MIXED = (
    BASE,
    dataclasses.replace(BASE, model="lgmd2", robots=2, seed=6),
    dataclasses.replace(BASE, speed_cm_s=10.0, seed=7),
    dataclasses.replace(BASE, robots=5, seed=8, tracking="rate_limit"),
    dataclasses.replace(BASE, seed=9, vision=(("lgmd1.k_sig", 0.6),)),
)


def _same(a, b):
    assert a.counts == b.counts
    assert a.counts_by_rules == b.counts_by_rules
    assert a.causes_by_rules == b.causes_by_rules
    assert a.events == b.events
    assert a.explanations == b.explanations
    assert {k: v.tolist() for k, v in a.counts_per_robot.items()} == \
        {k: v.tolist() for k, v in b.counts_per_robot.items()}


def test_a_batch_steps_every_trial_as_it_steps_alone_frame_by_frame():
    alone = [Trial(c) for c in MIXED]
    batch = Batch(MIXED)
    starts = batch.worlds.starts
    for _ in range(240):
        for trial in alone:
            trial.step()
        batch.step()
        poses = batch.worlds.poses()
        for position, k in enumerate(batch.order):
            a, b = starts[position], starts[position + 1]
            np.testing.assert_array_equal(poses[a:b], alone[k].world.poses())
    for position, k in enumerate(batch.order):
        assert batch.recorders[position].events == alone[k].recorder.events


def test_run_batch_gives_each_trial_the_result_it_gets_alone():
    results = run_batch(MIXED)
    assert [r.config for r in results] == list(MIXED)
    events = 0
    for config, result in zip(MIXED, results):
        _same(result, run_trial(config))
        events += len(result.events)
    assert events > 0  # the comparison saw events, not only empty lists


def test_a_batch_of_one_and_a_reordered_batch_agree():
    one = run_batch(MIXED[2:3])[0]
    reordered = run_batch(MIXED[::-1])
    _same(one, reordered[len(MIXED) - 3])


def test_trials_that_cannot_share_a_render_call_are_refused():
    other = dataclasses.replace(BASE, minutes=0.5)
    assert batch_key(other) != batch_key(BASE)
    with pytest.raises(ValueError, match="must share"):
        Batch([BASE, other])
    with pytest.raises(ValueError, match="TrialConfig"):
        Batch([])
    with pytest.raises(ValueError, match="event_lag"):
        Batch([BASE], event_lag=-1)


def test_events_labelled_late_or_at_once_are_the_same():
    """Batch.count labels its events in bursts up to event_lag frames late."""
    late, now = Batch(MIXED[:3]), Batch(MIXED[:3], event_lag=0)
    for _ in range(200):
        late.step()
        now.step()
    assert late._observed  # some are waiting
    late.record_events()
    assert [r.events for r in late.recorders] == [r.events for r in now.recorders]
    assert late.explanations == now.explanations and any(late.explanations)
