"""The numba entry point: one call per frame steps every robot's vision system.

The per-robot loop is inside the kernel; the stages are the kernels of
:mod:`neural.lamina` (Eq. 1-6), :mod:`neural.medulla` (Eq. 7-9) and
:mod:`neural.lobula` (Eq. 10-11), and the turning response (Eq. 12) is here.

numba keys the disk cache of :func:`vision_step` on this file alone (on its
text; older numba releases on its mtime), while the machine code cached with
it holds the code of those modules and the constants and field orders of
:mod:`neural.state` and :mod:`neural.coefficients` (``DEPENDENCIES``): after
editing one of them, set ``DEPENDENCY_DIGEST`` to their new digest, which
changes this file (a test in tests/test_kernel_caches.py fails until then,
and gives the value).
"""

from __future__ import annotations

import numpy as np

from neural._jit import kernel
from neural.coefficients import Coefficients
from neural.lamina import (
    FLUSH,
    by_distance,
    horizontal_pass,
    lamina_fast,
    lamina_rows,
    retina,
    vertical_fast,
)
from neural.lobula import TRANSLATION_RIGHT, potentials_and_spikes, sides, switch
from neural.medulla import dsn_map, dsn_sum, lateral_rows, lgmd_rows
from neural.state import (
    DSN_CHAINS,
    DSN_MAP,
    F_OFF,
    F_ON,
    FAST_RE,
    FAST_RI,
    N_PADDED,
    N_PLANES,
    PADDED_P,
    RETINA_P,
    ROWS_E,
    ROWS_I,
    S_LGMD1,
    S_LGMD2,
    Scratch,
    VisionState,
    row_stride,
)

__all__ = ["DEPENDENCIES", "DEPENDENCY_DIGEST", "FLUSH", "LAYER_NAMES", "vision_step"]

#: Maps recorded for one robot when asked (``VisionSystem.step(record=i)``).
LAYER_NAMES = ("on", "off", "s_lgmd1", "s_lgmd2", "dsn")

#: The modules whose code or constants :func:`vision_step`'s disk cache holds.
DEPENDENCIES = ("_jit", "coefficients", "lamina", "lobula", "medulla", "state")

#: The digest of DEPENDENCIES' sources (tests/test_kernel_caches.py), here so
#: that no edit to them leaves this file, and so the cache's key, as it was.
DEPENDENCY_DIGEST = "1ff0c1e33c86cd82"

_LAYER_PLANES = (F_ON, F_OFF, S_LGMD1, S_LGMD2, DSN_MAP)


@kernel
def vision_step(coefficients, state, luminance, scratch, frames, record, layers, potentials,
                spikes, pattern, collision):
    """Step every robot's vision system by one frame (all arrays C-contiguous).

    coefficients: a Coefficients; state: a VisionState, its arrays advanced
    in place; scratch: a Scratch for the frame size. Each may also come as
    the plain tuple of its fields, which is how ``neural.step`` calls: numba
    types a NamedTuple argument field by field, name by name, at every call,
    a plain tuple several times faster, and naming the fields again here
    costs nothing.

    frames (n, H, W) uint8 or float32 in [0, 255]; luminance: L(t-1) of the
    frames' dtype, ``state.luminance`` or ``state.luminance_float`` (so that
    each dtype compiles one kernel); layers (5, H, W), filled
    with the maps of LAYER_NAMES for robot ``record`` (-1: none; then layers
    may be (5, 1, 1)). Outputs a frame: potentials (n, 4) float64 and spikes
    (n, 4) int64, columns as NEURONS; pattern (n,) int64; collision (n,) bool.
    """
    coefficients = Coefficients(*coefficients)
    state = VisionState(*state)
    scratch = Scratch(*scratch)
    planes, padded, lateral, terms = scratch.planes, scratch.padded, scratch.lateral, scratch.terms
    n, h, w = frames.shape
    stride = row_stride(w)
    # numba does not check bounds: arrays that do not fit would be read past their ends
    n_i, n_t = coefficients.persistence_weights.shape[0], coefficients.window_frames
    fits_state = (luminance.shape == (n, h, w) and state.luminance.shape == (n, h, w)
                  and state.luminance_float.shape == (n, h, w)
                  and state.persistence.shape == (n, n_i, h, w)
                  and state.adaptation.shape == (n, 3, h, stride)
                  and state.delayed.shape == (n, 2, h, stride) and state.primed.shape[0] == n
                  and state.spike_history.shape == (n, n_t, 4)
                  and state.history_position.shape[0] == 1 and state.turning.shape[0] == n
                  and state.persistence_slot.shape[0] == 1)
    fits_scratch = (planes.shape == (N_PLANES, h, stride) and lateral.shape == (2, h + 2, stride)
                    and padded.shape == (N_PADDED, h + 2 * FAST_RI, w + 2 * FAST_RI)
                    and terms.shape == (DSN_CHAINS, stride))
    fits_outputs = (potentials.shape == (n, 4) and spikes.shape == (n, 4)
                    and pattern.shape[0] == n and collision.shape[0] == n
                    and (record < 0 or (record < n and layers.shape == (len(_LAYER_PLANES), h, w))))
    if not (fits_state and fits_scratch and fits_outputs):
        raise ValueError("vision_step: the shapes of its arguments disagree")
    n_px = float(h * w)
    # the rings' positions taken modulo their lengths, so that no hand-made
    # state can make them index past their planes
    position = state.history_position[0] % max(n_t, 1)
    slot = state.persistence_slot[0] % max(n_i, 1)
    counts = np.zeros(4, dtype=np.int64)
    inhibitory_weight = np.float32(coefficients.inhibitory_weight)
    rise_gain, decay_gain = np.float32(coefficients.rise_gain), np.float32(coefficients.decay_gain)
    delay_gain = np.float32(coefficients.delay_gain)
    on_inhibition = np.float32(coefficients.on_inhibition)
    off_local = np.float32(coefficients.off_local)
    lgmd1 = (np.float32(coefficients.lgmd1_theta_on), np.float32(coefficients.lgmd1_theta_off),
             np.float32(coefficients.lgmd1_theta_on_off))
    lgmd2 = (np.float32(coefficients.lgmd2_theta_on), np.float32(coefficients.lgmd2_theta_off),
             np.float32(coefficients.lgmd2_theta_on_off))
    excitatory, inhibitory = coefficients.excitatory_kernel, coefficients.inhibitory_kernel
    weights, offsets = coefficients.persistence_weights, coefficients.correlator_offsets
    fast = excitatory.shape[0] // 2 <= FAST_RE and inhibitory.shape[0] // 2 <= FAST_RI
    w_e, w_i = by_distance(excitatory, FAST_RE), by_distance(inhibitory, FAST_RI)
    # the general lamina takes whole rows of the planes
    pad_e = np.zeros(stride + 2 * (excitatory.shape[0] // 2), np.float32)
    pad_i = np.zeros(stride + 2 * (inhibitory.shape[0] // 2), np.float32)
    column_e = np.zeros(stride, np.float32)
    column_i = np.zeros(stride, np.float32)
    uses_dsns = coefficients.uses_dsns
    for r in range(n):
        adaptation, delayed = state.adaptation[r], state.delayed[r]
        if fast:
            # separable, so the vertical half of Eq. 2 may go first: it is then
            # one flat loop, and the horizontal half feeds Eq. 3-6 in registers
            retina(frames[r], luminance[r], state.persistence[r], slot, weights, state.primed[r],
                   padded[PADDED_P], FAST_RI, FAST_RI)
            vertical_fast(padded, w_e, w_i)
            lamina_fast(planes, padded, w_e, w_i, inhibitory_weight, adaptation, rise_gain,
                        decay_gain)
        else:
            retina(frames[r], luminance[r], state.persistence[r], slot, weights, state.primed[r],
                   planes[RETINA_P], 0, 0)
            horizontal_pass(planes[RETINA_P], excitatory, inhibitory, pad_e, pad_i, planes[ROWS_E],
                            planes[ROWS_I])
            lamina_rows(planes, excitatory, inhibitory, inhibitory_weight, adaptation, rise_gain,
                        decay_gain, column_e, column_i)
        state.primed[r] = True
        lateral_rows(delayed, lateral)
        # the models without DSNs do not pay for them (their DSN outputs stay 0)
        sum_dsn = dsn_sum(planes, delayed[0], delayed[1], offsets, w, terms) if uses_dsns else 0.0
        if r == record:
            if uses_dsns:
                dsn_map(planes, delayed[0], delayed[1], offsets, w)
            else:
                planes[DSN_MAP] = 0.0
        sum1, sum2 = lgmd_rows(planes, lateral, delayed, on_inhibition, off_local, lgmd1,
                               lgmd2, delay_gain, r == record, w)
        if r == record:
            for k, plane in enumerate(_LAYER_PLANES):
                layers[k] = planes[plane, :, :w]
        # the lobula and the switch take the whole coefficients, arrays and all, so
        # that LLVM compiles them apart and their divisions by loop invariants
        # (n K_sig, 1 - Delta_C, the ceilings) stay divisions: inlined here, 'arcp'
        # would let it multiply by reciprocals hoisted out of this loop, which round
        # otherwise than the recorded results (tests/test_digest.py)
        potentials_and_spikes(sum1, sum2, sum_dsn, n_px, coefficients, potentials[r], spikes[r])

        history = state.spike_history[r]
        history[position] = spikes[r]
        for j in range(4):
            counts[j] = 0
            for t in range(n_t):
                counts[j] += history[t, j]  # Eq. 11: the spikes of the last N_t frames
        lgmd_rate, dsn_rate = sides(history, counts, coefficients)
        seen, confirmed = switch(counts, lgmd_rate, dsn_rate, coefficients)
        pattern[r] = seen
        collision[r] = confirmed
        # TR is sigma_1 U_dsn while a translation is seen, 0 otherwise
        u_dsn = potentials[r, 2] + potentials[r, 3]
        target = coefficients.turning_gain * u_dsn if seen >= TRANSLATION_RIGHT else 0.0  # Eq. 12
        gain = coefficients.turning_lowpass_gain
        turning = state.turning[r] + gain * (target - state.turning[r])  # Eq. 12: TR'
        state.turning[r] = turning if abs(turning) >= FLUSH else 0.0
    state.history_position[0] = (position + 1) % n_t
    state.persistence_slot[0] = (slot + 1) % max(n_i, 1)
