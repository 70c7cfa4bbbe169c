"""Kernels of the medulla: the LGMDs' ON/OFF summation (Eq. 7-8), the DSNs'
Reichardt correlators (Eq. 9), and the delayed signal D' (Eq. 7), one robot
at a time. Layout as in :mod:`neural.lamina`.
"""

from __future__ import annotations

import numpy as np

from neural._jit import kernel
from neural.lamina import flush
from neural.state import DSN_MAP, F_OFF, F_ON, LATERAL_OFF, LATERAL_ON, S_LGMD1, S_LGMD2

__all__ = ["dsn_map", "dsn_sum", "lateral_rows", "lgmd_rows"]


@kernel
def lateral_rows(src, rows, pad):
    """The horizontal half of src * W_l, W_l = 0.5 v v^T - 0.5 delta, v = (0.5, 1, 0.5)
    (Eq. 7, unscaled). The vertical half and the centre term are folded into
    :func:`lgmd_rows`."""
    h, w = src.shape
    half = np.float32(0.5)
    for y in range(h):
        for x in range(w):
            pad[x + 1] = src[y, x]
        for x in range(w):
            rows[y, x] = half * pad[x] + pad[x + 1] + half * pad[x + 2]


@kernel
def dsn_sum(planes, delayed_on, delayed_off, offsets):
    """The spatial sum of Eq. 9 (ON + OFF Reichardt correlators along x;
    rightward is positive), offset by offset: loads only, so LLVM
    vectorises each loop without runtime alias checks."""
    h, w = planes.shape[1], planes.shape[2]
    f_on, f_off = planes[F_ON], planes[F_OFF]
    d_on, d_off = delayed_on, delayed_off
    n_c = offsets.shape[0]
    total = 0.0
    for y in range(h):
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
def dsn_map(planes, delayed_on, delayed_off, offsets):
    """Eq. 9's map into DSN_MAP (for a recorded robot; the sum is :func:`dsn_sum`'s)."""
    h, w = planes.shape[1], planes.shape[2]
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
def _lgmd_pixel(planes, delayed, y, x, up, down, gain_up, gain_down, on_inhibition, off_local,
                lgmd1, lgmd2):
    """S of LGMD1 and LGMD2 (Eq. 8) at (y, x), from F(t) and D'(t) (Eq. 7);
    ``lgmd1``, ``lgmd2``: their (theta_1, theta_2, theta_3).

    W_l * D' is the horizontal pass in LATERAL_ON / LATERAL_OFF, the vertical
    half on it here (gain_up, gain_down: 0.5, or 0 at the image edge), minus
    half the centre.
    """
    zero = np.float32(0.0)
    half = np.float32(0.5)
    l_on = half * (planes[LATERAL_ON, y, x] + gain_up * planes[LATERAL_ON, up, x]
                   + gain_down * planes[LATERAL_ON, down, x] - delayed[0, y, x])
    l_off = half * (planes[LATERAL_OFF, y, x] + gain_up * planes[LATERAL_OFF, up, x]
                    + gain_down * planes[LATERAL_OFF, down, x] - delayed[1, y, x])
    s_on = max(planes[F_ON, y, x] - on_inhibition * l_on, zero)  # Eq. 7 (rectified)
    s_off = max(l_off - off_local * planes[F_OFF, y, x], zero)  # Eq. 7 (rectified)
    on1, off1, both1 = lgmd1
    on2, off2, both2 = lgmd2
    return (on1 * s_on + off1 * s_off + both1 * s_on * s_off,  # Eq. 8
            on2 * s_on + off2 * s_off + both2 * s_on * s_off)  # Eq. 8


@kernel
def lgmd_rows(planes, delayed, on_inhibition, off_local, lgmd1, lgmd2, delay_gain, maps):
    """Eq. 7-8 for both LGMDs; returns the two spatial sums (lobula input).

    Also lets D' (Eq. 7) take in F(t), after every reader of D'(t) is done:
    the medulla sees F up to t-1 through D'. With ``maps`` (a recorded
    robot) the S maps go to S_LGMD1 / S_LGMD2 first, in a loop of their own,
    which keeps a conditional store out of the summing loop.
    """
    h, w = planes.shape[1], planes.shape[2]
    zero = np.float32(0.0)
    half = np.float32(0.5)
    if maps:
        for y in range(h):
            up, down = max(y - 1, 0), min(y + 1, h - 1)
            gain_up = half if y > 0 else zero
            gain_down = half if y < h - 1 else zero
            for x in range(w):
                s1, s2 = _lgmd_pixel(planes, delayed, y, x, up, down, gain_up, gain_down,
                                     on_inhibition, off_local, lgmd1, lgmd2)
                planes[S_LGMD1, y, x] = s1
                planes[S_LGMD2, y, x] = s2
    sum1 = 0.0
    sum2 = 0.0
    for y in range(h):
        up, down = max(y - 1, 0), min(y + 1, h - 1)
        gain_up = half if y > 0 else zero
        gain_down = half if y < h - 1 else zero
        # float32 row sums (vectorised), float64 across rows
        row1 = np.float32(0.0)
        row2 = np.float32(0.0)
        for x in range(w):
            s1, s2 = _lgmd_pixel(planes, delayed, y, x, up, down, gain_up, gain_down,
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
