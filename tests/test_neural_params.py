"""Parameters, API contract and bad input of the vision system."""

import dataclasses
import math

import numpy as np
import pytest

import neural


def test_public_names():
    assert neural.NEURONS == ("LGMD1", "LGMD2", "DSN-R", "DSN-L")
    assert [p.name for p in neural.Pattern] == [
        "IRRELEVANT", "RECESSION", "LOOMING", "TRANSLATION_RIGHT", "TRANSLATION_LEFT"]
    assert neural.MODELS == ("lgmds+dsns", "lgmd1+lgmd2", "lgmd2")
    assert neural.VisionParams().model == "lgmds+dsns"


def test_table1_values():
    p = neural.VisionParams()
    assert p.retina.persistence_frames == 2
    a1, a2 = p.retina.persistence_weights
    assert a1 == pytest.approx(1 / (1 + math.e)) and a2 == pytest.approx(1 / (1 + math.e**2))
    assert p.lamina.tau_rise_ms == 1 and p.lamina.tau_decay_ms == 100
    assert p.lamina.inhibitory_size_px == 2 * p.lamina.excitatory_size_px - 1
    assert p.medulla.on_inhibition_bias == 0.3 and p.medulla.off_local_bias == 0.6
    assert 10 <= p.medulla.tau_delay_ms <= 200
    assert 2 <= p.medulla.correlator_spacing_px <= 4 and 2 <= p.medulla.correlator_count <= 4
    assert p.lgmd1.threshold == 0.7 and p.lgmd2.threshold == 0.7 and p.dsn.threshold == 0.2
    for neuron in (p.lgmd1, p.lgmd2, p.dsn):
        assert 0.1 <= neuron.k_sig <= 0.6 and 1 <= neuron.k_sp <= 6
    assert p.lgmd1.theta_on_off == 0 and p.lgmd2.theta_on_off == 0
    assert p.lgmd2.theta_on < p.lgmd1.theta_on  # LGMD2's ON excitation suppressed
    assert p.recognition.collision_spikes == 6 and p.recognition.window_frames == 4
    assert p.recognition.turning_gain == 15 and p.recognition.tau_turning_ms == 10
    w_l = np.array(p.medulla.lateral_kernel)
    assert w_l[1, 1] == 0 and w_l[0, 0] == 1 / 8 and w_l[0, 1] == 1 / 4


def test_time_constants_follow_the_frame_rate():
    slow, fast = neural.VisionParams(fps=15.0), neural.VisionParams(fps=60.0)
    assert slow.decay_coefficient > fast.decay_coefficient
    assert neural.VisionParams().frame_interval_ms == pytest.approx(1000 / 30)


def test_potential_ranges_and_shapes():
    rng = np.random.default_rng(0)
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=3)
    for _ in range(10):
        out = vision.step(rng.integers(0, 256, (3, 72, 99), dtype=np.uint8))
        assert out.potentials.shape == (3, 4) and out.spikes.shape == (3, 4)
        assert out.pattern.shape == (3,) and out.collision.dtype == bool
        assert out.turning.shape == (3,)
        assert np.all((out.potentials[:, :2] >= 0.5) & (out.potentials[:, :2] < 1))
        assert np.all((out.potentials[:, 2] >= 0) & (out.potentials[:, 2] < 1))
        assert np.all((out.potentials[:, 3] > -1) & (out.potentials[:, 3] <= 0))
        assert np.all(out.spikes >= 0)


def test_any_frame_size():
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=2, height=120, width=160)
    out = vision.step(np.full((2, 120, 160), 100.0))
    assert out.potentials.shape == (2, 4)


@pytest.mark.parametrize("bad", [
    dict(model="lgmd3"), dict(fps=0.0), dict(fps=float("nan")),
])
def test_bad_vision_params(bad):
    with pytest.raises(ValueError, match=str(list(bad)[0])):
        neural.VisionParams(**bad)


def test_bad_layer_params_name_the_field():
    with pytest.raises(ValueError, match="k_sig"):
        neural.LgmdParams(k_sig=-1.0)
    with pytest.raises(ValueError, match="tau_rise_ms"):
        neural.LaminaParams(tau_rise_ms=200.0)
    with pytest.raises(ValueError, match="excitatory_size_px"):
        neural.LaminaParams(excitatory_size_px=4)
    with pytest.raises(ValueError, match="theta_on"):
        neural.LgmdParams(theta_on="1")


@pytest.mark.parametrize("layer, field, value", [
    ("retina", "persistence_frames", 2.5), ("medulla", "correlator_spacing_px", 1.5),
    ("medulla", "correlator_count", 3.0), ("recognition", "window_frames", 4.0),
    ("recognition", "collision_spikes", True), ("dsn", "delta_c", 1.0),
])
def test_integer_fields_and_delta_c_are_checked(layer, field, value):
    with pytest.raises(ValueError, match=f"{layer}.{field}"):
        neural.with_overrides(neural.VisionParams(), {f"{layer}.{field}": value})


def test_override_errors_name_the_path_written():
    with pytest.raises(ValueError, match=r"^lgmd1\.k_sig must"):
        neural.with_overrides(neural.VisionParams(), {"lgmd1.k_sig": -1.0})
    with pytest.raises(ValueError, match=r"^lgmd2\.k_sp must"):
        neural.with_overrides(neural.VisionParams(), {"lgmd2.k_sp": 99.0})


def test_overrides():
    p = neural.with_overrides(neural.VisionParams(), {"lgmd1.k_sig": 0.4, "model": "lgmd2"})
    assert p.lgmd1.k_sig == 0.4 and p.model == "lgmd2"
    with pytest.raises(ValueError, match="lgmd1.nope"):
        neural.with_overrides(p, {"lgmd1.nope": 1})
    with pytest.raises(ValueError, match="k_sig"):
        neural.with_overrides(p, {"dsn.k_sig": -2})


@pytest.mark.parametrize("frames, match", [
    (np.zeros((2, 72, 99), np.uint8), "shape"),
    (np.zeros((3, 72, 98), np.uint8), "shape"),
    (np.zeros((3, 72, 99), np.int32), "dtype"),
    (np.full((3, 72, 99), np.nan), "finite"),
    (np.full((3, 72, 99), 255.5), "255"),
    (np.full((3, 72, 99), -0.5, np.float32), "255"),
])
def test_bad_frames(frames, match):
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=3)
    with pytest.raises(ValueError, match=match):
        vision.step(frames)


def test_bad_system_arguments():
    with pytest.raises(ValueError, match="n_robots"):
        neural.VisionSystem(neural.VisionParams(), n_robots=0)
    with pytest.raises(ValueError, match="params"):
        neural.VisionSystem("lgmd2")
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=2)
    with pytest.raises(ValueError, match="record"):
        vision.step(np.zeros((2, 72, 99), np.uint8), record=5)



LAYERS = [neural.RetinaParams, neural.LaminaParams, neural.MedullaParams, neural.LgmdParams,
          neural.DsnParams, neural.RecognitionParams, neural.VisionParams]


def test_every_field_declares_what_it_takes():
    for layer in LAYERS:
        for spec in dataclasses.fields(layer):
            assert "kind" in spec.metadata, f"{layer.__name__}.{spec.name}"


@pytest.mark.parametrize("layer", LAYERS, ids=lambda layer: layer.__name__)
def test_declared_bounds_are_checked(layer):
    prefix = {neural.LgmdParams: "lgmd", neural.VisionParams: ""}.get(
        layer, layer.__name__.removesuffix("Params").lower())
    for spec in dataclasses.fields(layer):
        kind, name = spec.metadata["kind"], f"{prefix}.{spec.name}".lstrip(".")
        if kind is int:
            low, high = spec.metadata["range"]
            bad = [float(low), True, low - 1, high + 1]
            what = "an odd int" if spec.metadata["odd"] else "an int"
            message = f"{name} must be {what} in [{low}, {high}], got "
        elif kind is float:
            low, high = spec.metadata["range"]
            bad = [True, float("nan"), "1", low - 1.0, high + 1.0]
            message = f"{name} must be in [{low}, {high}], got "
        elif kind is str:
            bad, message = ["nope"], f"{name} must be one of "
        else:
            bad, message = [3], f"{name} must be a {kind.__name__}, got 3"
        for value in bad:
            with pytest.raises(ValueError) as error:
                layer(**{spec.name: value})
            assert str(error.value).startswith(message), (value, str(error.value))
