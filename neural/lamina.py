"""Kernels of the retina (Eq. 1) and the lamina (Eq. 2-6), one robot at a time.

Images are float32 (H, W), C-contiguous; every stage is a plain loop over
rows with a contiguous inner loop over x, so that LLVM vectorises it. The
row loops index whole arrays (a[y, x]) rather than taking row slices, as
every numba slice costs an atomic reference-count pair; offsets are kept
provably non-negative so that LLVM drops the negative-index wraparound.
"""

from __future__ import annotations

import numpy as np

from neural._jit import kernel, ordered_kernel
from neural.state import (
    F_OFF,
    F_ON,
    FAST_RI,
    PADDED_E,
    PADDED_I,
    PADDED_P,
    ROWS_E,
    ROWS_I,
)

__all__ = [
    "FLUSH",
    "by_distance",
    "flush",
    "horizontal_pass",
    "lamina_fast",
    "lamina_rows",
    "retina",
    "vertical_fast",
]

#: Decaying state below this magnitude (gray levels) is set to zero, so
#: that it never becomes subnormal (subnormal arithmetic is 3-4x slower).
FLUSH = 1e-6

# The least float32 >= FLUSH: float32 state compared with it flushes exactly
# what a comparison with the float64 FLUSH would, without widening every value.
_FLUSH32 = np.nextafter(np.float32(FLUSH), np.float32(np.inf))
assert np.float64(_FLUSH32) >= FLUSH > np.float64(np.nextafter(_FLUSH32, np.float32(0.0)))


@kernel
def flush(value):
    return value if abs(value) >= _FLUSH32 else np.float32(0.0)


@kernel
def _row_conv(padded_row, out, y, taps):
    """out[y] = taps * padded_row, the row zero-padded by r = len(taps) // 2
    each side (Eq. 2, one direction). The taps are symmetric, so mirrored
    taps share one multiply."""
    w = out.shape[1]
    r = max(taps.shape[0] // 2, 0)
    centre = taps[r]
    for x in range(w):
        out[y, x] = centre * padded_row[x + r]
    for t in range(r):
        weight = taps[t]
        far = max(2 * r - t, 0)
        for x in range(w):
            out[y, x] += weight * (padded_row[x + t] + padded_row[x + far])


@kernel
def retina(frame, luminance, persistence, slot, weights, primed, out, top, left):
    """Eq. 1 into out[top + y, left + x]; ``luminance`` holds L(t-1), of the
    frame's dtype (uint8 or float32: L(t) - L(t-1) is exact in float32 for
    either), ``weights`` a_1 .. a_{N_i}. ``persistence`` is a ring of N_i
    planes: P(t-i) is in plane (slot - i) mod N_i, and P(t) takes the plane
    of P(t-N_i), ``slot``, so that only one plane is written. A robot's
    first frame gives P = 0."""
    h, w = frame.shape
    n_i = persistence.shape[0]
    top, left = max(top, 0), max(left, 0)
    slot = slot % max(n_i, 1)
    if n_i == 2:
        # the default N_i: every term in one pass, so each state row streams
        # through the cache once
        a1, a2 = weights[0], weights[1]
        last, oldest = persistence[1 - slot], persistence[slot]  # P(t-1), P(t-2)
        for y in range(h):
            if not primed:
                for x in range(w):
                    luminance[y, x] = frame[y, x]
            for x in range(w):
                now = np.float32(frame[y, x])
                before = np.float32(luminance[y, x])
                p = flush(now - before + a1 * last[y, x] + a2 * oldest[y, x])  # Eq. 1
                out[top + y, left + x] = p
                luminance[y, x] = frame[y, x]
                oldest[y, x] = p
        return
    for y in range(h):
        if not primed:
            for x in range(w):
                luminance[y, x] = frame[y, x]
        for x in range(w):
            out[top + y, left + x] = (np.float32(frame[y, x])
                                      - np.float32(luminance[y, x]))  # Eq. 1: L(t) - L(t-1)
            luminance[y, x] = frame[y, x]
        for i in range(n_i):
            a_i = weights[i]
            k = (slot - 1 - i) % n_i
            for x in range(w):
                out[top + y, left + x] += a_i * persistence[k, y, x]  # Eq. 1: + a_i P(t-1-i)
        for x in range(w):
            out[top + y, left + x] = flush(out[top + y, left + x])
        if n_i > 0:
            for x in range(w):
                persistence[slot, y, x] = out[top + y, left + x]


@kernel
def horizontal_pass(src, excitatory, inhibitory, pad_e, pad_i, rows_e, rows_i):
    """The horizontal half of Eq. 2 for W_e and W_i (zero padding)."""
    h, w = src.shape
    r_e, r_i = max(excitatory.shape[0] // 2, 0), max(inhibitory.shape[0] // 2, 0)
    for y in range(h):
        for x in range(w):
            pad_e[r_e + x] = src[y, x]
        for x in range(w):
            pad_i[r_i + x] = src[y, x]
        _row_conv(pad_e, rows_e, y, excitatory)
        _row_conv(pad_i, rows_i, y, inhibitory)


@kernel
def _col_conv(src, y, taps, out):
    """out = sum_t taps[t] src[y + t - r] (Eq. 2, the other direction; zero
    outside the image); the taps are symmetric."""
    h, w = src.shape
    r = taps.shape[0] // 2
    centre = taps[r]
    for x in range(w):
        out[x] = centre * src[y, x]
    for t in range(r):
        weight = taps[t]
        above, below = y - r + t, y + r - t
        if above >= 0 and below < h:
            for x in range(w):
                out[x] += weight * (src[above, x] + src[below, x])
        elif above >= 0:
            for x in range(w):
                out[x] += weight * src[above, x]
        elif below < h:
            for x in range(w):
                out[x] += weight * src[below, x]


@kernel
def _adapt(band, planes, adaptation, y, x, rise_gain, decay_gain):
    """Eq. 4-6 at pixel (y, x) of the band-pass B (Eq. 3): F_on, F_off into
    planes; B, D_on, D_off into adaptation.

    X_on(t-1), X_off(t-1) are the halves of the one B(t-1) kept in
    adaptation[0]. F = [X - D]+ with D read before it takes in X(t): D lags X
    by one frame, so the fast onset (tau_1) still leaves F its full size on
    the frame the signal arrives.
    """
    zero = np.float32(0.0)
    band_before, d_on, d_off = adaptation[0, y, x], adaptation[1, y, x], adaptation[2, y, x]
    x_on = max(band, zero)  # Eq. 4
    x_off = max(-band, zero)  # Eq. 4
    gain_on = rise_gain if x_on >= max(band_before, zero) else decay_gain  # Eq. 5: dX/dt >= 0
    gain_off = rise_gain if x_off >= max(-band_before, zero) else decay_gain
    planes[F_ON, y, x] = max(x_on - d_on, zero)  # Eq. 6
    planes[F_OFF, y, x] = max(x_off - d_off, zero)  # Eq. 6
    adaptation[0, y, x] = band
    adaptation[1, y, x] = flush(d_on + gain_on * (x_on - d_on))  # Eq. 5
    adaptation[2, y, x] = flush(d_off + gain_off * (x_off - d_off))  # Eq. 5


@kernel
def lamina_rows(planes, excitatory, inhibitory, inhibitory_weight, adaptation, rise_gain,
                decay_gain, column_e, column_i):
    """The vertical half of Eq. 2 on ROWS_E, ROWS_I, then Eq. 3-6 into F_ON, F_OFF."""
    h, w = planes.shape[1], planes.shape[2]
    rows_e, rows_i = planes[ROWS_E], planes[ROWS_I]
    for y in range(h):
        _col_conv(rows_e, y, excitatory, column_e)
        _col_conv(rows_i, y, inhibitory, column_i)
        for x in range(w):
            band = column_e[x] - inhibitory_weight * column_i[x]  # Eq. 3
            _adapt(band, planes, adaptation, y, x, rise_gain, decay_gain)


@kernel
def by_distance(taps, radius):
    """Weights of symmetric taps by distance 0..radius from the centre, zero beyond them."""
    r = taps.shape[0] // 2
    out = np.zeros(radius + 1, np.float32)
    for d in range(min(r, radius) + 1):
        out[d] = taps[r + d]
    return out


@kernel
def vertical_fast(padded, w_e, w_i):
    """The vertical halves of Eq. 2 for W_e and W_i, ``w_e``, ``w_i`` their
    weights by distance (radius FAST_RE, FAST_RI), from PADDED_P into
    PADDED_E, PADDED_I.

    The padded planes have FAST_RI zero rows and columns on every side, so
    zero padding needs no edge cases: the whole image is one flat loop (row
    offsets are multiples of the padded width; the taps written out), which
    LLVM vectorises and which pays its setup and remainder once, not once a row.
    """
    hp, wp = padded.shape[1], padded.shape[2]
    h, wp = max(hp - 2 * FAST_RI, 0), max(wp, 0)
    p = padded[PADDED_P].reshape(hp * wp)
    out_e = padded[PADDED_E].reshape(hp * wp)
    out_i = padded[PADDED_I].reshape(hp * wp)
    e0, e1, e2 = w_e[0], w_e[1], w_e[2]
    i0, i1, i2, i3, i4 = w_i[0], w_i[1], w_i[2], w_i[3], w_i[4]
    w1, w2, w3, w4 = wp, 2 * wp, 3 * wp, 4 * wp
    for j in range(h * wp):
        # j is the top tap's index; the pixel is 4 rows below it
        pixel = j + w4
        s1 = p[j + w3] + p[pixel + w1]
        s2 = p[j + w2] + p[pixel + w2]
        out_e[pixel] = e0 * p[pixel] + e1 * s1 + e2 * s2  # Eq. 2
        out_i[pixel] = (i0 * p[pixel] + i1 * s1 + i2 * s2 + i3 * (p[j + w1] + p[pixel + w3])
                        + i4 * (p[j] + p[pixel + w4]))  # Eq. 2


@ordered_kernel
def lamina_fast(planes, padded, w_e, w_i, inhibitory_weight, adaptation, rise_gain, decay_gain):
    """The horizontal halves of Eq. 2 on PADDED_E, PADDED_I (radius <= FAST_RE,
    FAST_RI), then Eq. 3-6, a pixel at a time, into F_ON, F_OFF.

    Each pixel's sums stay in registers (the taps written out, kernels
    zero-extended to the FAST radii; the zero columns of the padded planes
    are the zero padding), and the band-pass, split and adaptation follow in
    the same loop, so nothing between the passes and F goes back to memory.
    """
    # whole rows of the planes (state.row_stride: a multiple of 8 columns, so no
    # scalar remainder); past the image they read on into the padded row below
    h, w = planes.shape[1], planes.shape[2] & ~7
    e0, e1, e2 = w_e[0], w_e[1], w_e[2]
    i0, i1, i2, i3, i4 = w_i[0], w_i[1], w_i[2], w_i[3], w_i[4]
    for y in range(h):
        yp = y + FAST_RI
        for x in range(w):
            # x is the leftmost tap's column in the padded planes; the pixel is at x + 4
            e = (e0 * padded[PADDED_E, yp, x + 4]
                 + e1 * (padded[PADDED_E, yp, x + 3] + padded[PADDED_E, yp, x + 5])
                 + e2 * (padded[PADDED_E, yp, x + 2] + padded[PADDED_E, yp, x + 6]))  # Eq. 2
            i = (i0 * padded[PADDED_I, yp, x + 4]
                 + i1 * (padded[PADDED_I, yp, x + 3] + padded[PADDED_I, yp, x + 5])
                 + i2 * (padded[PADDED_I, yp, x + 2] + padded[PADDED_I, yp, x + 6])
                 + i3 * (padded[PADDED_I, yp, x + 1] + padded[PADDED_I, yp, x + 7])
                 + i4 * (padded[PADDED_I, yp, x] + padded[PADDED_I, yp, x + 8]))  # Eq. 2
            band = e - inhibitory_weight * i  # Eq. 3
            _adapt(band, planes, adaptation, y, x, rise_gain, decay_gain)
