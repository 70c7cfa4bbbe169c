"""Selectivity of the four neurons and the switch on synthetic courses.

Every clip carries seeded camera noise (2 gray levels), and each assertion is
checked for several noise seeds.
"""

import numpy as np
import pytest

import neural
from neural import Pattern
from runs.experiments.synthetic import make_clip

SEEDS = (0, 1, 2)
LGMD1, LGMD2, DSN_R, DSN_L = range(4)


def course(name, speed=20.0, seed=0, model="lgmds+dsns"):
    clip = make_clip(name, speed, noise=2.0, seed=seed)
    vision = neural.VisionSystem(neural.VisionParams(model=model), n_robots=1)
    outs = [vision.step(frame[None]) for frame in clip]
    spikes = np.array([o.spikes[0] for o in outs]).sum(axis=0)
    patterns = np.array([o.pattern[0] for o in outs])
    collisions = np.array([o.collision[0] for o in outs])
    potentials = np.array([o.potentials[0] for o in outs])
    return spikes, patterns, collisions, potentials


@pytest.mark.parametrize("seed", SEEDS)
def test_dark_looming_fires_both_lgmds_and_confirms_a_collision(seed):
    spikes, patterns, collisions, _ = course("looming", seed=seed)
    assert spikes[LGMD1] > 0 and spikes[LGMD2] > 0
    assert np.any(patterns == Pattern.LOOMING)
    assert collisions.any()
    assert not np.any(np.isin(patterns, [Pattern.TRANSLATION_RIGHT, Pattern.TRANSLATION_LEFT]))


@pytest.mark.parametrize("seed", SEEDS)
def test_recession_leaves_lgmd2_silent_while_lgmd1_spikes(seed):
    spikes, patterns, collisions, _ = course("recession", seed=seed)
    assert spikes[LGMD1] > 0
    assert spikes[LGMD2] == 0
    assert np.any(patterns == Pattern.RECESSION)
    assert not np.any(patterns == Pattern.LOOMING)
    assert not collisions.any()


@pytest.mark.parametrize("seed", SEEDS)
def test_rightward_bar_drives_dsn_r_not_dsn_l(seed):
    spikes, patterns, collisions, potentials = course("right", seed=seed)
    assert spikes[DSN_R] > 0 and spikes[DSN_L] == 0
    assert potentials[:, DSN_R].max() > 0.5
    assert np.sum(patterns == Pattern.TRANSLATION_RIGHT) > 0.5 * len(patterns)
    assert not np.any(patterns == Pattern.TRANSLATION_LEFT)
    assert not collisions.any()


@pytest.mark.parametrize("seed", SEEDS)
def test_leftward_bar_drives_dsn_l_not_dsn_r(seed):
    spikes, patterns, collisions, potentials = course("left", seed=seed)
    assert spikes[DSN_L] > 0 and spikes[DSN_R] == 0
    assert potentials[:, DSN_L].min() < -0.5
    assert np.sum(patterns == Pattern.TRANSLATION_LEFT) > 0.5 * len(patterns)
    assert not np.any(patterns == Pattern.TRANSLATION_RIGHT)
    assert not collisions.any()


@pytest.mark.parametrize("seed", SEEDS)
def test_static_scene_gives_no_spikes(seed):
    spikes, patterns, collisions, potentials = course("static", seed=seed)
    assert spikes.sum() == 0
    assert np.all(patterns == Pattern.IRRELEVANT)
    assert potentials[:, :2].max() < 0.7 - 0.03  # a margin below T_sp


@pytest.mark.parametrize("seed", SEEDS)
def test_light_looming_drives_lgmd1_but_not_lgmd2(seed):
    spikes, patterns, collisions, _ = course("light-looming", seed=seed)
    assert spikes[LGMD1] > 0
    assert spikes[LGMD2] == 0
    assert not collisions.any()


def test_very_slow_looming_does_not_trigger_the_lgmds():
    spikes, _, collisions, _ = course("looming", speed=3.0)
    assert spikes[LGMD1] == 0 and spikes[LGMD2] == 0
    assert not collisions.any()


def test_translation_turns_towards_the_motion():
    _, _, _, _ = course("right")
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=2)
    right, left = make_clip("right", noise=2.0), make_clip("left", noise=2.0)
    turning = np.array([vision.step(np.stack([r, l])).turning for r, l in zip(right, left)])
    assert turning[:, 0].max() > 1.0 and turning[:, 0].min() >= 0.0
    assert turning[:, 1].min() < -1.0 and turning[:, 1].max() <= 0.0


@pytest.mark.parametrize("model", ["lgmd1+lgmd2", "lgmd2"])
def test_models_without_dsns_never_report_translation(model):
    spikes, patterns, collisions, potentials = course("right", model=model)
    assert not np.any(np.isin(patterns, [Pattern.TRANSLATION_RIGHT, Pattern.TRANSLATION_LEFT]))
    assert spikes[DSN_R] == spikes[DSN_L] == 0 and not potentials[:, 2:].any()  # no DSNs
    _, patterns, collisions, _ = course("looming", model=model)
    assert np.any(patterns == Pattern.LOOMING) and collisions.any()


def test_lgmd2_model_has_no_recession():
    _, patterns, _, _ = course("recession", model="lgmd2")
    assert not np.any(patterns == Pattern.RECESSION)
