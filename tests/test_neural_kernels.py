"""The numba kernels against the slow NumPy reference, layer by layer; the
pure step, the state and the work space."""

import numpy as np
import pytest
from neural.reference import ReferenceVision

import neural
from neural import kernels, lobula
from runs.experiments.synthetic import make_clip


def _random_sequence(rng, n_frames, h, w):
    """Moving blobs plus noise: activity in every layer, ON and OFF, both directions."""
    yy, xx = np.mgrid[0:h, 0:w]
    frames = []
    for t in range(n_frames):
        img = 120 + 40 * np.sin(0.3 * xx + 0.5 * t) * np.cos(0.2 * yy - 0.3 * t)
        cx, cy = (5 + 2.5 * t) % w, h / 2 + 10 * np.sin(0.2 * t)
        img -= 90 * (np.hypot(xx - cx, yy - cy) < 4 + 0.5 * t)
        frames.append(img + rng.normal(0, 3, (h, w)))
    return np.clip(np.array(frames), 0, 255)


def _compare(params, clip, record=0):
    n_frames, h, w = clip.shape
    vision = neural.VisionSystem(params, n_robots=1, height=h, width=w)
    ref = ReferenceVision(params, h, w)
    for t in range(n_frames):
        out = vision.step(clip[t][None], record=record)
        pot, spk, pattern, col, turning, layers = ref.step(clip[t])
        for name, expected in layers.items():
            scale = max(1.0, np.abs(expected).max())
            np.testing.assert_allclose(out.layers[name], expected, rtol=0, atol=2e-4 * scale,
                                       err_msg=f"layer {name} frame {t}")
        np.testing.assert_allclose(out.potentials[0], pot, rtol=1e-4, atol=1e-5,
                                   err_msg=f"potentials frame {t}")
        np.testing.assert_array_equal(out.spikes[0], spk, err_msg=f"spikes frame {t}")
        assert out.pattern[0] == pattern, t
        assert out.collision[0] == col, t
        np.testing.assert_allclose(out.turning[0], turning, rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("model", neural.MODELS)
def test_kernels_match_reference_on_random_sequences(model):
    rng = np.random.default_rng(1)
    clip = _random_sequence(rng, 30, 72, 99).astype(np.float32)
    _compare(neural.VisionParams(model=model), clip)


def test_kernels_match_reference_on_uint8_translation_and_odd_size():
    clip = make_clip("right", 20.0, seed=3)[:40]
    _compare(neural.VisionParams(), clip)
    rng = np.random.default_rng(2)
    odd = np.rint(_random_sequence(rng, 15, 37, 53)).astype(np.uint8)
    _compare(neural.VisionParams(), odd)


def test_batched_equals_unbatched():
    rng = np.random.default_rng(4)
    clips = [_random_sequence(rng, 20, 72, 99).astype(np.float32) for _ in range(3)]
    batch = neural.VisionSystem(neural.VisionParams(), n_robots=3)
    singles = [neural.VisionSystem(neural.VisionParams(), n_robots=1) for _ in range(3)]
    for t in range(20):
        out = batch.step(np.stack([c[t] for c in clips]))
        for i, single in enumerate(singles):
            one = single.step(clips[i][t][None])
            np.testing.assert_array_equal(out.potentials[i], one.potentials[0])
            np.testing.assert_array_equal(out.spikes[i], one.spikes[0])
            assert out.pattern[i] == one.pattern[0]


def test_robots_are_independent():
    """Robot 0's outputs do not change when the others' frames do."""
    rng = np.random.default_rng(5)
    clip = _random_sequence(rng, 20, 72, 99).astype(np.float32)
    a = neural.VisionSystem(neural.VisionParams(), n_robots=3)
    b = neural.VisionSystem(neural.VisionParams(), n_robots=3)
    for t in range(20):
        others_a = rng.uniform(0, 255, (2, 72, 99)).astype(np.float32)
        others_b = np.zeros((2, 72, 99), np.float32)
        oa = a.step(np.concatenate([clip[t][None], others_a]))
        ob = b.step(np.concatenate([clip[t][None], others_b]))
        np.testing.assert_array_equal(oa.potentials[0], ob.potentials[0])
        np.testing.assert_array_equal(oa.spikes[0], ob.spikes[0])
        assert oa.turning[0] == ob.turning[0]


def test_same_input_same_output_bit_for_bit():
    clip = make_clip("looming", 20.0, seed=7)
    runs = []
    for _ in range(2):
        vision = neural.VisionSystem(neural.VisionParams(), n_robots=1)
        runs.append(np.array([vision.step(f[None]).potentials[0] for f in clip]))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_reset_forgets_the_past():
    clip = make_clip("looming", 20.0, seed=8)
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=1)
    first = [vision.step(f[None]).potentials[0] for f in clip]
    vision.reset()
    second = [vision.step(f[None]).potentials[0] for f in clip]
    np.testing.assert_array_equal(np.array(first), np.array(second))


def test_decaying_state_never_goes_subnormal():
    clip = make_clip("looming", 20.0, seed=9)
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=1)
    for f in clip:
        vision.step(f[None])
    still = np.repeat(clip[-1:], 400, axis=0)  # long quiet tail: everything decays
    for f in still:
        vision.step(f[None])
    tiny = np.finfo(np.float32).tiny
    s = vision.state
    for name, array in (("persistence", s.persistence), ("adaptation", s.adaptation),
                        ("delayed", s.delayed)):
        nonzero = np.abs(array[array != 0])
        assert nonzero.size == 0 or nonzero.min() >= tiny, name


def test_the_padding_the_flat_loops_rely_on_stays_zero():
    """The rows of D' and of the lateral work space are longer than the image
    (state.row_stride), and medulla.lateral_rows reads their extra columns and
    rows as W_l's zero padding: nothing may ever write them."""
    from neural.system import _kernel_scratch

    rng = np.random.default_rng(16)
    h, w = 37, 53
    vision = neural.VisionSystem(neural.VisionParams(), n_robots=2, height=h, width=w)
    for frame in _random_sequence(rng, 12, h, w):
        vision.step(np.stack([frame, frame[::-1]]).astype(np.float32), record=1)
    delayed = vision.state.delayed
    assert delayed.shape[-1] == neural.state.row_stride(w) > w
    assert delayed[..., :w].any() and not delayed[..., w:].any()
    lateral = neural.Scratch(*_kernel_scratch(h, w)).lateral  # this thread's, just used
    assert lateral[:, 1:-1].any() and not lateral[:, [0, -1]].any()


@pytest.mark.parametrize("overrides", [
    # the general loops, beside the fused ones the defaults take
    {"lamina.excitatory_size_px": 7, "lamina.inhibitory_size_px": 13,
     "retina.persistence_frames": 3, "medulla.correlator_count": 2},
    {"lamina.excitatory_size_px": 3, "lamina.inhibitory_size_px": 5,
     "retina.persistence_frames": 1, "medulla.correlator_count": 4},
    {"retina.persistence_frames": 0},
])
def test_kernels_match_reference_off_the_default_sizes(overrides):
    rng = np.random.default_rng(5)
    clip = _random_sequence(rng, 20, 72, 99).astype(np.float32)
    _compare(neural.with_overrides(neural.VisionParams(), overrides), clip)


@pytest.mark.parametrize("comparison", neural.COMPARISONS)
@pytest.mark.parametrize("model", neural.MODELS)
def test_switch_comparisons_match_reference(comparison, model):
    # a sensitive DSN and LGMDs so that both sides spike and compete
    params = neural.with_overrides(neural.VisionParams(model=model), {
        "recognition.comparison": comparison, "dsn.k_sig": 0.1, "lgmd1.k_sig": 0.2,
        "lgmd2.k_sig": 0.2})
    rng = np.random.default_rng(11)
    _compare(params, _random_sequence(rng, 30, 72, 99).astype(np.float32))


def test_lateral_scale_matches_reference():
    params = neural.with_overrides(neural.VisionParams(), {"medulla.lateral_scale": 0.6,
                                                           "lgmd1.theta_on_off": 0.5})
    rng = np.random.default_rng(12)
    _compare(params, _random_sequence(rng, 25, 72, 99).astype(np.float32))


def test_comparisons_differ_where_they_should():
    """A DSN at 24 spikes a frame against LGMDs at 3: raw lets the DSN win,
    capped and normalised weigh it down to the LGMDs' scale."""
    from neural.lobula import sides

    params = neural.VisionParams()
    assert params.spike_ceilings == (3, 3, 24)
    hist = np.array([[3, 3, 8, 0]] * 4, np.int64)  # a DSN at a third of its top rate
    counts = hist.sum(axis=0)
    rates = {}
    for how in neural.COMPARISONS:
        changed = neural.with_overrides(params, {"recognition.comparison": how})
        rates[how] = sides(hist, counts, neural.Coefficients.of(changed))
    assert rates["raw"] == (24.0, 32.0)  # the DSN wins
    assert rates["capped"] == (24.0, 24.0)  # a tie: the LGMDs
    assert rates["normalised"] == pytest.approx((4.0, 4 / 3))  # frames at top rate


def test_pure_step_is_the_system_step_and_advances_the_state_in_place():
    rng = np.random.default_rng(13)
    clip = _random_sequence(rng, 12, 72, 99).astype(np.float32)
    params = neural.VisionParams()
    vision = neural.VisionSystem(params, n_robots=2)
    state = neural.VisionState.zeros(params, 2, 72, 99)
    for t in range(12):
        frames = np.stack([clip[t], clip[-1 - t]])
        before = state.luminance_float.copy()  # L(t-1) of float frames
        returned, out = neural.step(params, state, frames, record=1)
        assert returned is state
        assert not np.array_equal(state.luminance_float, before)  # moved on, in place
        expected = vision.step(frames, record=1)
        for name in ("potentials", "spikes", "pattern", "collision", "turning"):
            np.testing.assert_array_equal(getattr(out, name), getattr(expected, name))
        for name in kernels.LAYER_NAMES:
            np.testing.assert_array_equal(out.layers[name], expected.layers[name])


def test_a_copied_state_goes_on_as_the_original():
    rng = np.random.default_rng(14)
    clip = _random_sequence(rng, 16, 72, 99).astype(np.float32)
    params = neural.VisionParams()
    state = neural.VisionState.zeros(params, 1, 72, 99)
    for t in range(8):
        neural.step(params, state, clip[t][None])
    copy = state.copy()
    assert all(a is not b for a, b in zip(copy, state))
    for t in range(8, 16):
        _, one = neural.step(params, state, clip[t][None])
        _, other = neural.step(params, copy, clip[t][None])
        np.testing.assert_array_equal(one.potentials, other.potentials)
        assert one.turning[0] == other.turning[0]


def test_systems_of_one_size_share_a_work_space_but_nothing_else():
    """The work space of a frame size is shared in a thread: a model without DSNs
    recorded after one with them still shows an empty DSN map."""
    rng = np.random.default_rng(15)
    clip = _random_sequence(rng, 10, 72, 99).astype(np.float32)
    models = ("lgmds+dsns", "lgmd1+lgmd2")
    alone = {}
    for model in models:
        vision = neural.VisionSystem(neural.VisionParams(model=model))
        alone[model] = [vision.step(f[None], record=0) for f in clip]
    together = {model: neural.VisionSystem(neural.VisionParams(model=model)) for model in models}
    for t, f in enumerate(clip):
        for model in models:
            out = together[model].step(f[None], record=0)
            np.testing.assert_array_equal(out.potentials, alone[model][t].potentials)
            for name in kernels.LAYER_NAMES:
                np.testing.assert_array_equal(out.layers[name], alone[model][t].layers[name])
    assert not out.layers["dsn"].any()


def test_a_state_made_for_other_params_is_refused():
    params = neural.VisionParams()
    longer = neural.with_overrides(params, {"recognition.window_frames": 6})
    frames = np.zeros((1, 72, 99), np.uint8)
    with pytest.raises(ValueError, match="state does not fit"):
        neural.step(params, neural.VisionState.zeros(longer, 1, 72, 99), frames)
    with pytest.raises(ValueError, match="frames must have shape"):
        neural.step(params, neural.VisionState.zeros(params, 2, 72, 99), frames)


def test_pattern_and_comparison_values_are_the_kernels():
    assert [int(p) for p in neural.Pattern] == [lobula.IRRELEVANT, lobula.RECESSION,
                                                lobula.LOOMING, lobula.TRANSLATION_RIGHT,
                                                lobula.TRANSLATION_LEFT]
    assert [neural.COMPARISONS.index(c) for c in ("raw", "capped", "normalised")] == [
        lobula.RAW, lobula.CAPPED, lobula.NORMALISED]


def test_step_into_writes_what_step_returns_and_refuses_outputs_that_do_not_fit():
    clip = make_clip("looming")[::4]
    frames = [np.ascontiguousarray(np.repeat(f[None], 3, axis=0)) for f in clip]
    whole, into = neural.VisionSystem(n_robots=3), neural.VisionSystem(n_robots=3)
    potentials, spikes = np.empty((5, 4)), np.empty((5, 4), np.int64)
    pattern, collision = np.empty(5, np.int64), np.empty(5, np.bool_)
    for frame in frames:
        out = whole.step(frame)
        into.step_into(frame, potentials[1:4], spikes[1:4], pattern[1:4], collision[1:4])
        assert np.array_equal(out.potentials, potentials[1:4])
        assert np.array_equal(out.spikes, spikes[1:4])
        assert np.array_equal(out.pattern, pattern[1:4])
        assert np.array_equal(out.collision, collision[1:4])
        assert np.array_equal(out.turning, into.state.turning)
    with pytest.raises(ValueError, match="potentials must be a C-contiguous float64"):
        into.step_into(frames[0], potentials[1:4].astype(np.float32), spikes[1:4],
                       pattern[1:4], collision[1:4])
    with pytest.raises(ValueError, match="the outputs must fit 3 robots"):
        into.step_into(frames[0], potentials, spikes, pattern, collision)
