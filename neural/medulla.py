"""Kernels of the medulla: the LGMDs' ON/OFF summation (Eq. 7-8), the DSNs'
Reichardt correlators (Eq. 9), and the delayed signal D' (Eq. 7), one robot
at a time. Layout as in :mod:`neural.lamina`.
"""

from __future__ import annotations

import numpy as np

from neural._jit import kernel, ordered_kernel
from neural.lamina import flush
from neural.state import DSN_MAP, F_OFF, F_ON, S_LGMD1, S_LGMD2

__all__ = ["dsn_map", "dsn_sum", "lateral_rows", "lgmd_rows"]


@kernel
def lateral_rows(delayed, lateral):
    """The horizontal half of D' * W_l, W_l = 0.5 v v^T - 0.5 delta, v = (0.5, 1, 0.5)
    (Eq. 7, unscaled), for D'_on and D'_off into rows 1 .. H of ``lateral``.
    The vertical half and the centre term are folded into :func:`lgmd_rows`.

    A plane is one flat loop: the zero columns that end the rows of D' are
    the zero padding at both ends of a row, except before the first value
    (0.5 a is exact, so a + 0.5 b rounds there as 0.5 (0 + b) + a does).
    """
    h, s = delayed.shape[1], delayed.shape[2]
    n = h * s
    half = np.float32(0.5)
    for p in range(2):
        src = delayed[p].reshape(n)
        out = lateral[p].reshape((h + 2) * s)[s:]
        for j in range(1, n - 1):
            out[j] = half * src[j - 1] + src[j] + half * src[j + 1]
        if n > 1:
            out[0] = src[0] + half * src[1]


@ordered_kernel
def dsn_sum(planes, delayed_on, delayed_off, offsets, w):
    """The spatial sum of Eq. 9 (ON + OFF Reichardt correlators along x;
    rightward is positive) over the image's ``w`` columns, offset by offset:
    loads only, so LLVM vectorises each loop without runtime alias checks.

    A row's float32 sum is one chain of dependent additions. For the default
    offsets the loops take two rows at once, so that two chains overlap, and
    the offsets as constants, so that each plane needs one base register;
    each row keeps the summation order of the one-row loops below (its tails
    too, in loops of their own), and with it their bits.

    Compiled without 'reassoc' (neural._jit.ordered_kernel): with it LLVM
    vectorised the row sums in an order of its own choosing, which differed
    between this function compiled alone and its copy inside the vision
    step, so a fresh compile and a load from numba's disk cache gave
    different bits (tests/test_digest.py checks both).
    """
    h = planes.shape[1]
    f_on, f_off = planes[F_ON], planes[F_OFF]
    d_on, d_off = delayed_on, delayed_off
    n_c = offsets.shape[0]
    total = 0.0
    paired = 0  # rows summed two at a time
    if n_c == 3 and offsets[0] == 2 and offsets[1] == 4 and offsets[2] == 6 and w >= 6:
        paired = h - h % 2
        for y in range(0, paired, 2):
            z = y + 1
            row = np.float32(0.0)
            below = np.float32(0.0)
            for x in range(w - 6):
                don, doff, fon, foff = d_on[y, x], d_off[y, x], f_on[y, x], f_off[y, x]
                row += (don * (f_on[y, x + 2] + f_on[y, x + 4] + f_on[y, x + 6])
                        - fon * (d_on[y, x + 2] + d_on[y, x + 4] + d_on[y, x + 6])
                        + doff * (f_off[y, x + 2] + f_off[y, x + 4] + f_off[y, x + 6])
                        - foff * (d_off[y, x + 2] + d_off[y, x + 4] + d_off[y, x + 6]))  # Eq. 9
                don, doff, fon, foff = d_on[z, x], d_off[z, x], f_on[z, x], f_off[z, x]
                below += (don * (f_on[z, x + 2] + f_on[z, x + 4] + f_on[z, x + 6])
                          - fon * (d_on[z, x + 2] + d_on[z, x + 4] + d_on[z, x + 6])
                          + doff * (f_off[z, x + 2] + f_off[z, x + 4] + f_off[z, x + 6])
                          - foff * (d_off[z, x + 2] + d_off[z, x + 4] + d_off[z, x + 6]))  # Eq. 9
            for k in range(n_c):
                i = max(offsets[k], 0)
                for x in range(w - 6, w - i):
                    row += (d_on[y, x] * f_on[y, x + i] - d_on[y, x + i] * f_on[y, x]
                            + d_off[y, x] * f_off[y, x + i] - d_off[y, x + i] * f_off[y, x])
            for k in range(n_c):
                i = max(offsets[k], 0)
                for x in range(w - 6, w - i):
                    below += (d_on[z, x] * f_on[z, x + i] - d_on[z, x + i] * f_on[z, x]
                              + d_off[z, x] * f_off[z, x + i] - d_off[z, x + i] * f_off[z, x])
            total += row
            total += below
    for y in range(paired, h):
        row = np.float32(0.0)
        first = 0
        if n_c == 3:
            # the default N_c: one loop takes all three offsets where they all
            # fit (each F and D' value loaded once for the three), then each
            # offset's own tail
            i0, i1, i2 = max(offsets[0], 0), max(offsets[1], 0), max(offsets[2], 0)
            for x in range(w - max(i0, i1, i2)):
                don, doff, fon, foff = d_on[y, x], d_off[y, x], f_on[y, x], f_off[y, x]
                row += (don * (f_on[y, x + i0] + f_on[y, x + i1] + f_on[y, x + i2])
                        - fon * (d_on[y, x + i0] + d_on[y, x + i1] + d_on[y, x + i2])
                        + doff * (f_off[y, x + i0] + f_off[y, x + i1] + f_off[y, x + i2])
                        - foff * (d_off[y, x + i0] + d_off[y, x + i1] + d_off[y, x + i2]))  # Eq. 9
            first = max(w - max(i0, i1, i2), 0)
        for k in range(offsets.shape[0]):
            i = max(offsets[k], 0)
            for x in range(first, w - i):
                row += (d_on[y, x] * f_on[y, x + i] - d_on[y, x + i] * f_on[y, x]
                        + d_off[y, x] * f_off[y, x + i] - d_off[y, x + i] * f_off[y, x])  # Eq. 9
        total += row
    return total


@kernel
def dsn_map(planes, delayed_on, delayed_off, offsets, w):
    """Eq. 9's map into DSN_MAP, ``w`` columns (for a recorded robot; the sum is
    :func:`dsn_sum`'s)."""
    h = planes.shape[1]
    f_on, f_off, out = planes[F_ON], planes[F_OFF], planes[DSN_MAP]
    d_on, d_off = delayed_on, delayed_off
    for y in range(h):
        for x in range(w):
            out[y, x] = 0.0
        for k in range(offsets.shape[0]):
            i = max(offsets[k], 0)
            for x in range(w - i):
                out[y, x] += (d_on[y, x] * f_on[y, x + i] - d_on[y, x + i] * f_on[y, x]
                              + d_off[y, x] * f_off[y, x + i] - d_off[y, x + i] * f_off[y, x])


@kernel
def _lgmd_pixel(planes, lateral, delayed, y, x, gain_up, gain_down, on_inhibition, off_local,
                lgmd1, lgmd2):
    """S of LGMD1 and LGMD2 (Eq. 8) at (y, x), from F(t) and D'(t) (Eq. 7);
    ``lgmd1``, ``lgmd2``: their (theta_1, theta_2, theta_3).

    W_l * D' is the horizontal pass in ``lateral`` (row y at y + 1), the
    vertical half on it here (gain_up, gain_down: 0.5, or 0 at the image
    edge, where the row beyond is a zero row), minus half the centre.
    """
    zero = np.float32(0.0)
    half = np.float32(0.5)
    l_on = half * (lateral[0, y + 1, x] + gain_up * lateral[0, y, x]
                   + gain_down * lateral[0, y + 2, x] - delayed[0, y, x])
    l_off = half * (lateral[1, y + 1, x] + gain_up * lateral[1, y, x]
                    + gain_down * lateral[1, y + 2, x] - delayed[1, y, x])
    s_on = max(planes[F_ON, y, x] - on_inhibition * l_on, zero)  # Eq. 7 (rectified)
    s_off = max(l_off - off_local * planes[F_OFF, y, x], zero)  # Eq. 7 (rectified)
    on1, off1, both1 = lgmd1
    on2, off2, both2 = lgmd2
    return (on1 * s_on + off1 * s_off + both1 * s_on * s_off,  # Eq. 8
            on2 * s_on + off2 * s_off + both2 * s_on * s_off)  # Eq. 8


@kernel
def lgmd_rows(planes, lateral, delayed, on_inhibition, off_local, lgmd1, lgmd2, delay_gain, maps,
              w):
    """Eq. 7-8 for both LGMDs over the image's ``w`` columns; returns the two
    spatial sums (lobula input).

    Also lets D' (Eq. 7) take in F(t), after every reader of D'(t) is done:
    the medulla sees F up to t-1 through D'. With ``maps`` (a recorded
    robot) the S maps go to S_LGMD1 / S_LGMD2 first, in a loop of their own,
    which keeps a conditional store out of the summing loop.
    """
    h = planes.shape[1]
    zero = np.float32(0.0)
    half = np.float32(0.5)
    if maps:
        for y in range(h):
            gain_up = half if y > 0 else zero
            gain_down = half if y < h - 1 else zero
            for x in range(w):
                s1, s2 = _lgmd_pixel(planes, lateral, delayed, y, x, gain_up, gain_down,
                                     on_inhibition, off_local, lgmd1, lgmd2)
                planes[S_LGMD1, y, x] = s1
                planes[S_LGMD2, y, x] = s2
    sum1 = 0.0
    sum2 = 0.0
    for y in range(h):
        gain_up = half if y > 0 else zero
        gain_down = half if y < h - 1 else zero
        # float32 row sums (vectorised), float64 across rows
        row1 = np.float32(0.0)
        row2 = np.float32(0.0)
        for x in range(w):
            s1, s2 = _lgmd_pixel(planes, lateral, delayed, y, x, gain_up, gain_down,
                                 on_inhibition, off_local, lgmd1, lgmd2)
            row1 += s1
            row2 += s2
            f_on = planes[F_ON, y, x]
            f_off = planes[F_OFF, y, x]
            # Eq. 7: D' low-passes F with tau_s, as D does X in Eq. 5
            delayed[0, y, x] = flush(delayed[0, y, x] + delay_gain * (f_on - delayed[0, y, x]))
            delayed[1, y, x] = flush(delayed[1, y, x] + delay_gain * (f_off - delayed[1, y, x]))
        sum1 += row1
        sum2 += row2
    return sum1, sum2
