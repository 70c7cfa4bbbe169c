"""One frame loop for every caller: a trial, a batch and the environments all
step through runs.experiments.batch, and its parts have one source each."""

import dataclasses

import numpy as np

import render
from runs.experiments.batch import Batch
from runs.experiments.counterfactual import _eyes, _views
from runs.experiments.pipeline import Discs
from runs.experiments.trial import Trial, TrialConfig

BASE = TrialConfig(minutes=0.1, robots=3, speed_cm_s=10.0, seed=5)


def test_the_batch_renders_with_whatever_noise_key_the_config_gives(monkeypatch):
    """The loop takes each frame's key from TrialConfig.noise_key, not from its bits."""
    monkeypatch.setattr(TrialConfig, "noise_key", lambda self, frame: 7919 * frame + self.seed)
    configs = [BASE, dataclasses.replace(BASE, seed=6)]
    batch = Batch(configs)
    for _ in range(3):
        batch.step()
    poses = batch.worlds.poses()
    batch.render()
    starts = batch.worlds.starts
    for k, config in enumerate(configs):
        a, b = starts[k], starts[k + 1]
        alone = render.render_views(config.camera(), poses[a:b], Discs([config]).at(poses[a:b]),
                                    batch.walls, np.arange(config.robots),
                                    shading=config.shading(), noise_key=7919 * 3 + config.seed)
        np.testing.assert_array_equal(batch.views[a:b], alone)


def test_the_replay_renders_the_discs_and_views_the_trial_rendered():
    trial = Trial(BASE)
    for _ in range(20):
        trial.step()
    poses = trial.world.poses()
    trial.render()
    np.testing.assert_array_equal(Discs([BASE]).at(poses), trial.discs)
    replayed = _views(_eyes(BASE), poses, Discs([BASE]).at(poses), 1, BASE.noise_key(20))[0]
    np.testing.assert_array_equal(replayed, trial.views[1])
