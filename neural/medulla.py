"""Kernels of the medulla: the LGMDs' ON/OFF summation (Eq. 7-8), the DSNs'
Reichardt correlators (Eq. 9), and the delayed signal D' (Eq. 7), one robot
at a time. Layout as in :mod:`neural.lamina`.
"""

from __future__ import annotations

import numpy as np

from neural._jit import kernel, ordered_kernel
from neural.lamina import flush
from neural.state import DSN_CHAINS, DSN_MAP, F_OFF, F_ON, S_LGMD1, S_LGMD2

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
def _correlate(d_x, f_xi, d_xi, f_x, e_x, g_xi, e_xi, g_x):
    """One offset's term of Eq. 9 at a pixel from its eight values: ON (D', F)
    then OFF (E', G), rightward positive; scalars, so that no call costs a
    reference count."""
    return d_x * f_xi - d_xi * f_x + e_x * g_xi - e_xi * g_x  # Eq. 9


@ordered_kernel
def _row_sums(terms, rows, w, total):
    """``total`` plus the float32 sums of rows 0 .. rows - 1 of ``terms``, each
    in x order, added one by one in row order in float64. A row's sum is one
    chain of dependent additions, which no vector unit may take apart (that
    would reorder it); DSN_CHAINS rows' chains are independent, and overlap."""
    if rows == DSN_CHAINS:
        r0 = r1 = r2 = r3 = r4 = r5 = r6 = r7 = np.float32(0.0)
        for x in range(w):
            r0 += terms[0, x]
            r1 += terms[1, x]
            r2 += terms[2, x]
            r3 += terms[3, x]
            r4 += terms[4, x]
            r5 += terms[5, x]
            r6 += terms[6, x]
            r7 += terms[7, x]
        for row in (r0, r1, r2, r3, r4, r5, r6, r7):
            total += row
        return total
    for y in range(rows):
        row = np.float32(0.0)
        for x in range(w):
            row += terms[y, x]
        total += row
    return total


@ordered_kernel
def _default_sum(planes, delayed_on, delayed_off, w, terms):
    """:func:`dsn_sum` for the default offsets (2, 4, 6; w >= 6), DSN_CHAINS
    rows at a time: their terms into ``terms`` (DSN_CHAINS rows of S floats,
    which stay in the L1 cache), each row's first w in the order the row
    sums them, then :func:`_row_sums`.

    Where all three offsets fit, one term a pixel for the three (each F and
    D' value loaded once), in one flat loop over the rows, which LLVM
    vectorises with one setup and remainder (its terms past a row's w - 6
    are overwritten or never read; in the image's last row it stops where
    its reads would leave the planes); then the tails of offsets 2 and 4.
    """
    # every index provably non-negative (max), so that LLVM drops the
    # negative-index wraparound, which keeps it from vectorising
    h, s, w = max(planes.shape[1], 0), max(planes.shape[2], 0), max(w, 6)
    f_on, f_off = planes[F_ON].reshape(h * s), planes[F_OFF].reshape(h * s)
    d_on, d_off = delayed_on.reshape(h * s), delayed_off.reshape(h * s)
    out = terms.reshape(DSN_CHAINS * s)
    last = (h - 1) * s + w - 6  # past the last row's terms of all three offsets
    total = 0.0
    for top in range(0, h, DSN_CHAINS):
        rows = min(DSN_CHAINS, h - top)
        first = max(top * s, 0)
        for k in range(min(rows * s, last - first)):
            j = first + k
            don, doff, fon, foff = d_on[j], d_off[j], f_on[j], f_off[j]
            out[k] = (don * (f_on[j + 2] + f_on[j + 4] + f_on[j + 6])
                      - fon * (d_on[j + 2] + d_on[j + 4] + d_on[j + 6])
                      + doff * (f_off[j + 2] + f_off[j + 4] + f_off[j + 6])
                      - foff * (d_off[j + 2] + d_off[j + 4] + d_off[j + 6]))  # Eq. 9
        for y in range(rows):
            k = max(y * s + w - 6, 0)
            for t in range(4):  # offset 2: x = w - 6 .. w - 3
                j = first + k + t
                out[k + t] = _correlate(d_on[j], f_on[j + 2], d_on[j + 2], f_on[j],
                                        d_off[j], f_off[j + 2], d_off[j + 2], f_off[j])
            for t in range(2):  # offset 4: x = w - 6, w - 5
                j = first + k + t
                out[k + 4 + t] = _correlate(d_on[j], f_on[j + 4], d_on[j + 4], f_on[j],
                                            d_off[j], f_off[j + 4], d_off[j + 4], f_off[j])
        total = _row_sums(terms, rows, w, total)
    return total


@ordered_kernel
def dsn_sum(planes, delayed_on, delayed_off, offsets, w, terms):
    """The spatial sum of Eq. 9 (ON + OFF Reichardt correlators along x;
    rightward is positive) over the image's ``w`` columns: each row's sum in
    float32, offset by offset, in x order; the rows' sums in float64.

    Compiled without 'reassoc' (neural._jit.ordered_kernel): with it LLVM
    vectorised the row sums in an order of its own choosing, which differed
    between this function compiled alone and its copy inside the vision
    step, so a fresh compile and a load from numba's disk cache gave
    different bits (tests/test_digest.py checks both). The default offsets
    take :func:`_default_sum`, which sums in this order, several rows at once,
    ``terms`` (DSN_CHAINS, S) its work space.
    """
    h = planes.shape[1]
    f_on, f_off = planes[F_ON], planes[F_OFF]
    d_on, d_off = delayed_on, delayed_off
    n_c = offsets.shape[0]
    if n_c == 3 and offsets[0] == 2 and offsets[1] == 4 and offsets[2] == 6 and w >= 6:
        return _default_sum(planes, d_on, d_off, w, terms)
    total = 0.0
    for y in range(h):
        row = np.float32(0.0)
        first = 0
        if n_c == 3:
            # N_c = 3: one loop takes all three offsets where they all fit,
            # then each offset's own tail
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
