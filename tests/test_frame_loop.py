"""One frame loop for every caller: a trial, a batch and the environments all
step through runs.experiments.batch, and its parts have one source each."""

import ast
import dataclasses
import pathlib

import numpy as np
import pytest

import render
from runs.experiments import batch as batch_module
from runs.experiments.batch import Batch, run_batch
from runs.experiments.counterfactual import _eyes, _views
from runs.experiments.pipeline import Discs
from runs.experiments.trial import Trial, TrialConfig, run_trial

ROOT = pathlib.Path(__file__).resolve().parents[1]
BASE = TrialConfig(minutes=0.1, robots=3, speed_cm_s=10.0, seed=5)

#: The parts of a frame (Batch.PARTS); only the loop calls them, in its order.
PARTS = set(Batch.PARTS)


def _hand_sequenced(path, root=ROOT):
    """Calls ``x.part()`` of a frame's part on a trial or a batch, outside the loop."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr in PARTS):
            owner = ast.unparse(node.func.value)
            if owner.split(".")[-1] in ("trial", "batch"):
                yield f"{path.relative_to(root)}:{node.lineno}: {ast.unparse(node)}"


def test_no_module_but_the_loop_sequences_a_frame_by_hand():
    loop = ROOT / "runs" / "experiments" / "batch.py"
    found = [call for path in sorted((ROOT / "runs").rglob("*.py")) if path != loop
             for call in _hand_sequenced(path)]
    assert found == []


def test_the_check_sees_an_env_stepping_the_parts_itself(tmp_path):
    bad = tmp_path / "env.py"
    bad.write_text("def step(self):\n    self.trial.physics()\n    events = self.trial.count()\n")
    assert len(list(_hand_sequenced(bad, tmp_path))) == 2


def test_the_single_env_explains_its_avoidances_as_the_vector_env():
    """The single env steps the loop too: its onset log is fed, so an avoidance's
    window shows the spikes that fired it, as in the vector env."""
    pytest.importorskip("gymnasium")
    from runs.envs import ArenaEnv, ArenaVectorEnv

    config = TrialConfig(robots=3, minutes=0.2, speed_cm_s=10.0)
    single, vector = ArenaEnv(config), ArenaVectorEnv(1, config)
    single.reset(seed=11)
    vector.reset(seed=11)
    rng = np.random.default_rng(2)
    for _ in range(config.frames - 1):
        action = rng.uniform(0, 35, 2).astype(np.float32)
        single.step(action)
        vector.step(action[None])
    explained = [e for e in single.trial.explanations[0] if e is not None]
    assert explained and any(e["window_LGMD1"] + e["window_LGMD2"] > 0 for e in explained)
    assert single.trial.explanations == vector.batch.explanations


def test_a_trial_is_a_batch_of_one():
    trial = Trial(BASE)
    assert isinstance(trial, Batch) and trial.configs == [BASE]
    assert trial.world is trial.worlds.worlds[0] and trial.vision is trial.vision_groups[0].part[0]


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


def test_a_batch_keeps_each_trials_records_as_run_trial_does():
    configs = [BASE, dataclasses.replace(BASE, model="lgmd2", robots=2, seed=6)]
    batch = Batch(configs, records=True)
    results = batch_module.run_frames(batch)
    for config, result in zip(configs, results):
        alone = run_trial(config, records=True)
        assert result.events == alone.events
        for key, array in alone.records.items():
            assert result.records[key].dtype == array.dtype
            np.testing.assert_array_equal(result.records[key], array)


def test_a_batch_without_the_controller_needs_the_wheels():
    with pytest.raises(ValueError, match="controller needs the vision"):
        Batch([BASE], vision=False)
    batch = Batch([BASE], controller=False, vision=False)
    batch.sense()
    assert batch.outs is None
    with pytest.raises(ValueError, match="every wheel speed must be given"):
        batch.act()
    batch.act(given=(slice(None), np.full(3, 0.1), np.full(3, 0.1)))
    assert batch.frame == 1


def test_run_batch_labels_in_bursts_and_an_observed_trial_at_once():
    seen = []
    run_trial(BASE, observer=lambda trial: seen.append(trial.event_lag))
    assert set(seen) == {0}
    assert run_batch([BASE])[0].events == run_trial(BASE).events
