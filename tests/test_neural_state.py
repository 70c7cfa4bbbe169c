"""The vision state held narrow where that is exact: L(t-1) of uint8 frames as
uint8, float frames on a float history, and P(t-1) .. P(t-N_i) as a ring;
each gives, bit for bit, what the float32 state it replaces gave."""

import numpy as np
import pytest

import neural
from runs.experiments.synthetic import make_clip


def _outputs(vision, frames, record=0):
    """Every output of every frame, layer maps included, as arrays."""
    rows = []
    for frame in frames:
        out = vision.step(frame, record=record)
        rows.append([out.potentials, out.spikes, out.pattern, out.collision, out.turning]
                    + [out.layers[name] for name in neural.kernels.LAYER_NAMES])
    return rows


def _assert_same(first, second):
    assert len(first) == len(second)
    for t, (a, b) in enumerate(zip(first, second)):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y, err_msg=f"frame {t}")


def _clips(n_robots=2):
    """(frames, robots, H, W) uint8: a looming and a translating stimulus."""
    looming, right = make_clip("looming", 20.0, seed=21), make_clip("right", 20.0, seed=22)
    frames = min(len(looming), len(right), 40)
    return np.ascontiguousarray(np.stack([looming[:frames], right[:frames]], axis=1)[:, :n_robots])


def test_uint8_frames_keep_l_t_minus_1_as_uint8_and_leave_the_float_history_alone():
    clip = _clips()
    vision = neural.VisionSystem(n_robots=2)
    for frame in clip[:5]:
        vision.step(frame)
    state = vision.state
    assert state.luminance.dtype == np.uint8
    np.testing.assert_array_equal(state.luminance, clip[4])
    assert not state.takes_float[0] and not state.luminance_float.any()


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_float_frames_of_whole_gray_levels_give_what_uint8_frames_give(dtype):
    clip = _clips()
    as_uint8 = _outputs(neural.VisionSystem(n_robots=2), clip)
    as_float = _outputs(neural.VisionSystem(n_robots=2), clip.astype(dtype))
    _assert_same(as_uint8, as_float)


def test_frames_that_switch_dtype_give_what_float_frames_give():
    """uint8, then float frames between the gray levels, then uint8 again:
    the float history holds what the integers cannot, and stays until reset."""
    clip = _clips().astype(np.float32)
    clip[10:20] += 0.25  # between the integers
    mixed = [clip[t].astype(np.uint8) if not 10 <= t < 20 else clip[t] for t in range(len(clip))]
    expected = _outputs(neural.VisionSystem(n_robots=2), [f.astype(np.float32) for f in mixed])
    vision = neural.VisionSystem(n_robots=2)
    _assert_same(_outputs(vision, mixed), expected)
    assert vision.state.takes_float[0]
    vision.reset()
    assert not vision.state.takes_float[0]
    again = [f.astype(np.uint8) for f in mixed]
    _assert_same(_outputs(vision, again), _outputs(neural.VisionSystem(n_robots=2), again))


def test_resetting_some_robots_of_a_float_history_forgets_only_theirs():
    clip = _clips().astype(np.float32) + 0.5
    vision, fresh = neural.VisionSystem(n_robots=2), neural.VisionSystem(n_robots=2)
    for frame in clip[:12]:
        vision.step(frame)
    vision.reset([1])
    together = _outputs(vision, clip[12:], record=1)
    alone = _outputs(fresh, clip[12:], record=1)
    for a, b in zip(together, alone):
        np.testing.assert_array_equal(a[0][1], b[0][1])  # robot 1 starts afresh
        for layer_a, layer_b in zip(a[5:], b[5:]):
            np.testing.assert_array_equal(layer_a, layer_b)


@pytest.mark.parametrize("frames_kept", [0, 1, 2, 3])
def test_the_persistence_ring_goes_on_in_a_copy_and_starts_afresh_on_reset(frames_kept):
    """P(t-i) is kept i planes before P(t) in a ring: a copied state goes on
    as the original, and a reset of every robot gives what a fresh state does."""
    params = neural.with_overrides(neural.VisionParams(),
                                   {"retina.persistence_frames": frames_kept})
    clip = _clips()
    vision = neural.VisionSystem(params, n_robots=2)
    for frame in clip[:7]:  # the ring turned to an odd slot
        vision.step(frame)
    copied = vision.state.copy()
    going_on = _outputs(vision, clip[7:20])
    for t, frame in enumerate(clip[7:20]):
        _, out = neural.step(params, copied, frame)
        np.testing.assert_array_equal(out.potentials, going_on[t][0])
        np.testing.assert_array_equal(out.turning, going_on[t][4])
    vision.reset()
    _assert_same(_outputs(vision, clip), _outputs(neural.VisionSystem(params, n_robots=2), clip))


def test_ring_positions_out_of_range_are_taken_modulo_their_rings():
    """numba does not check bounds: a state whose spike-history row or
    persistence plane is past its ring (a state built or edited by hand)
    steps as the one with them in range, instead of writing past the arrays."""
    params = neural.VisionParams()
    n_t, n_i = params.recognition.window_frames, params.retina.persistence_frames
    clip = _clips()
    state = neural.VisionState.zeros(params, 2, 72, 99)
    for frame in clip[:10]:  # robot 1 is spiking from frame 7 on
        neural.step(params, state, frame)
    wrapped = state.copy()
    wrapped.history_position[0] += n_t
    wrapped.persistence_slot[0] += 3 * n_i
    for frame in clip[10:20]:
        _, out = neural.step(params, state, frame)
        _, out_wrapped = neural.step(params, wrapped, frame)
        assert out.spikes.any()
        for name in ("potentials", "spikes", "pattern", "collision", "turning"):
            np.testing.assert_array_equal(getattr(out_wrapped, name), getattr(out, name))
        np.testing.assert_array_equal(wrapped.spike_history, state.spike_history)
        np.testing.assert_array_equal(wrapped.persistence, state.persistence)
    assert wrapped.history_position[0] == state.history_position[0]
    assert wrapped.persistence_slot[0] == state.persistence_slot[0]
