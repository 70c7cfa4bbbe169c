"""Numba kernels: one call per frame steps every robot's vision system.

Layout: images are float32 (n, H, W), C-contiguous; the per-robot loop is
inside the kernel, and every stage is a plain loop over rows with a
contiguous inner loop over x so that LLVM vectorises it.  Scalars arrive
packed in one float64 array (``pack_coefficients``) to keep the call cheap.
"""

from __future__ import annotations

import math

import numpy as np

from neural._jit import kernel, ordered_kernel
from neural.params import COMPARISONS, VisionParams

__all__ = [
    "FLUSH",
    "LAYER_NAMES",
    "gaussian_kernel_1d",
    "check_lateral_kernel",
    "pack_coefficients",
    "vision_step",
]

#: Decaying state below this magnitude (gray levels) is set to zero, so
#: that it never becomes subnormal (subnormal arithmetic is 3-4x slower).
FLUSH = 1e-6

#: Maps recorded for one robot when asked (``VisionSystem.step(record=i)``).
LAYER_NAMES = ("on", "off", "s_lgmd1", "s_lgmd2", "dsn")

# Indices into the packed coefficient vector.
C_W_INH, C_A_RISE, C_A_DECAY, C_A_DELAY, C_W1, C_W2 = range(6)
C_L1 = 6  # theta_on, theta_off, theta_on_off, k_sig, delta_c, k_sp, threshold
C_L2 = 13
C_DSN = 20  # scale, k_sig, delta_c, k_sp, threshold
C_N_SP, C_TURN_GAIN, C_A_TURN, C_MODEL = 25, 26, 27, 28
C_COMPARE = 29  # index into COMPARISONS
C_CEIL = 30  # spike ceilings a frame: LGMD1, LGMD2, DSN
N_COEF = 33

# Scratch planes.
# P (Eq. 1) and the horizontal W_e / W_i passes (the general lamina only),
# F_on, F_off, the horizontal halves of W_l * D'_on and * D'_off, the two S
# maps (Eq. 8) and the DSN map (Eq. 9) (a recorded robot's only).
S_P, S_HE, S_HI, S_FON, S_FOFF, S_LON, S_LOFF, S_S1, S_S2, S_DSN = range(10)
N_SCRATCH = 10

#: Radii of W_e and W_i (the defaults, 5 x 5 and 9 x 9) up to which the lamina
#: runs its fused one-pass loops; larger kernels take the tap-by-tap loops.
FAST_RE, FAST_RI = 2, 4

# Padded planes of the fused lamina, (3, H + 2 FAST_RI, W + 2 FAST_RI), zero
# borders: P (Eq. 1), and P * the vertical halves of W_e, W_i (Eq. 2).
PP_P, PP_E, PP_I = range(3)
N_PADDED = 3

ONE_BELOW = math.nextafter(1.0, 0.0)
MAX_SPIKES = 10_000


def gaussian_kernel_1d(size: int, sigma: float) -> np.ndarray:
    """1-D factor of a normalised separable Gaussian (Eq. 2's W_e / W_i)."""
    x = np.arange(size) - size // 2
    g = np.exp(-(x**2) / (2.0 * sigma**2))
    return (g / g.sum()).astype(np.float32)


def check_lateral_kernel(params: VisionParams) -> None:
    """The kernel applies W_l as g (0.5 v v^T - 0.5 delta), v = (0.5, 1, 0.5),
    g = ``medulla.lateral_scale``."""
    v = np.array([0.5, 1.0, 0.5])
    rebuilt = 0.5 * np.outer(v, v)
    rebuilt[1, 1] -= 0.5
    rebuilt *= params.medulla.lateral_scale
    if not np.allclose(rebuilt, np.array(params.medulla.lateral_kernel)):
        raise ValueError("medulla.lateral_kernel is not g (0.5 v v^T - 0.5 delta)")


def _neuron(p, g) -> list[float]:
    # S_off = max(g L - w2 F, 0) = g max(L - (w2 / g) F, 0): the scale g of
    # W_l moves into the weights of S_off (Eq. 8), exact when g = 1
    return [p.theta_on, p.theta_off * g, p.theta_on_off * g, p.k_sig, p.delta_c, p.k_sp,
            p.threshold]


def pack_coefficients(params: VisionParams) -> np.ndarray:
    """Every scalar the kernel needs, in the order of the C_* indices.

    The scale g of W_l (Eq. 7) is folded in: w_1 g multiplies the unscaled
    W_l * D'_on, w_2 / g the local OFF term, and theta_2, theta_3 take g.
    """
    d, m = params.dsn, params.medulla
    g = m.lateral_scale
    values = [
        params.lamina.inhibitory_weight,
        params.rise_coefficient,
        params.decay_coefficient,
        params.delay_coefficient,
        m.on_inhibition_bias * g,
        m.off_local_bias / g,
        *_neuron(params.lgmd1, g),
        *_neuron(params.lgmd2, g),
        d.correlator_scale, d.k_sig, d.delta_c, d.k_sp, d.threshold,
        params.recognition.collision_spikes,
        params.recognition.turning_gain,
        params.turning_coefficient,
        params.model_index,
        COMPARISONS.index(params.recognition.comparison),
        *params.spike_ceilings,
    ]
    coef = np.array(values, dtype=np.float64)
    assert coef.shape == (N_COEF,)
    return coef


@kernel
def _flush(v):
    return v if abs(v) >= FLUSH else np.float32(0.0)


# The row loops below index whole arrays (a[y, x]) instead of taking row
# slices: every numba slice costs an atomic reference-count pair, which at
# 72 rows x a dozen slices was half the frame. Offsets are kept provably
# non-negative so that LLVM drops the negative-index wraparound and
# vectorises the inner loops.


@kernel
def _row_conv(pad, out, y, k):
    """out[y] = k * pad, pad being a row zero-padded by r = len(k) // 2 each side.

    k is symmetric, so mirrored taps share one multiply.
    """
    w = out.shape[1]
    r = max(k.shape[0] // 2, 0)
    kr = k[r]
    for x in range(w):
        out[y, x] = kr * pad[x + r]
    for t in range(r):
        wt = k[t]
        far = max(2 * r - t, 0)
        for x in range(w):
            out[y, x] += wt * (pad[x + t] + pad[x + far])


@kernel
def _retina(frame, lum, ret, a, primed, out, top, left):
    """Eq. 1 into out[top + y, left + x]; ret holds P(t-1) .. P(t-N_i).
    A robot's first frame gives P = 0."""
    h, w = frame.shape
    n_i = ret.shape[0]
    top, left = max(top, 0), max(left, 0)
    for y in range(h):
        if not primed:
            for x in range(w):
                lum[y, x] = frame[y, x]
        if n_i == 2:
            # the default N_i: every term in one pass, so each state row
            # streams through the cache once
            a0, a1 = a[0], a[1]
            for x in range(w):
                now = np.float32(frame[y, x])
                r0 = ret[0, y, x]
                p = _flush(now - lum[y, x] + a0 * r0 + a1 * ret[1, y, x])
                out[top + y, left + x] = p
                lum[y, x] = now
                ret[1, y, x] = r0
                ret[0, y, x] = p
            continue
        for x in range(w):
            now = np.float32(frame[y, x])
            out[top + y, left + x] = now - lum[y, x]
            lum[y, x] = now
        for i in range(n_i):
            ai = a[i]
            for x in range(w):
                out[top + y, left + x] += ai * ret[i, y, x]
        for x in range(w):
            out[top + y, left + x] = _flush(out[top + y, left + x])
        for i in range(n_i - 1, 0, -1):
            for x in range(w):
                ret[i, y, x] = ret[i - 1, y, x]
        if n_i > 0:
            for x in range(w):
                ret[0, y, x] = out[top + y, left + x]


@kernel
def _horizontal(src, ke, ki, pad_e, pad_i, tmp_e, tmp_i):
    """The horizontal half of Eq. 2 for W_e and W_i (zero padding)."""
    h, w = src.shape
    re, ri = max(ke.shape[0] // 2, 0), max(ki.shape[0] // 2, 0)
    for y in range(h):
        for x in range(w):
            pad_e[re + x] = src[y, x]
        for x in range(w):
            pad_i[ri + x] = src[y, x]
        _row_conv(pad_e, tmp_e, y, ke)
        _row_conv(pad_i, tmp_i, y, ki)


@kernel
def _col_conv(src, y, k, out):
    """out = sum_t k[t] src[y + t - r] (zero outside the image); k symmetric."""
    h, w = src.shape
    r = k.shape[0] // 2
    kr = k[r]
    for x in range(w):
        out[x] = kr * src[y, x]
    for t in range(r):
        wt = k[t]
        above, below = y - r + t, y + r - t
        if above >= 0 and below < h:
            for x in range(w):
                out[x] += wt * (src[above, x] + src[below, x])
        elif above >= 0:
            for x in range(w):
                out[x] += wt * src[above, x]
        elif below < h:
            for x in range(w):
                out[x] += wt * src[below, x]


@kernel
def _adapt(b, sc, adapt, y, x, a_rise, a_decay):
    """Eq. 4-6 at pixel (y, x) of the band-pass B (Eq. 3): F_on, F_off into
    S_FON, S_FOFF; B, D_on, D_off into adapt.

    X_on(t-1), X_off(t-1) are the halves of the one B(t-1) kept in adapt[0].
    """
    zero = np.float32(0.0)
    b_prev, d_on, d_off = adapt[0, y, x], adapt[1, y, x], adapt[2, y, x]
    x_on = max(b, zero)
    x_off = max(-b, zero)
    g_on = a_rise if x_on >= max(b_prev, zero) else a_decay
    g_off = a_rise if x_off >= max(-b_prev, zero) else a_decay
    sc[S_FON, y, x] = max(x_on - d_on, zero)
    sc[S_FOFF, y, x] = max(x_off - d_off, zero)
    adapt[0, y, x] = b
    adapt[1, y, x] = _flush(d_on + g_on * (x_on - d_on))
    adapt[2, y, x] = _flush(d_off + g_off * (x_off - d_off))


@kernel
def _lamina_rows(sc, ke, ki, w_inh, adapt, a_rise, a_decay, pe, pi):
    """Vertical half of Eq. 2, Eq. 3-4 (band-pass, ON/OFF) and Eq. 5-6.

    F = [X - D]+ with D read before it takes in X(t): D lags X by one frame,
    so the fast onset (tau_1) still leaves F its full size on the frame the
    signal arrives. Writes F_on, F_off into S_FON, S_FOFF.
    """
    h, w = sc.shape[1], sc.shape[2]
    tmp_e, tmp_i = sc[S_HE], sc[S_HI]
    for y in range(h):
        _col_conv(tmp_e, y, ke, pe)
        _col_conv(tmp_i, y, ki, pi)
        for x in range(w):
            b = pe[x] - w_inh * pi[x]
            _adapt(b, sc, adapt, y, x, a_rise, a_decay)


@kernel
def _by_distance(k, radius):
    """Weights of a symmetric kernel by distance 0..radius from its centre, zero beyond it."""
    r = k.shape[0] // 2
    out = np.zeros(radius + 1, np.float32)
    for d in range(min(r, radius) + 1):
        out[d] = k[r + d]
    return out


@kernel
def _vertical_fast(pp, we, wi):
    """The vertical halves of Eq. 2 for W_e and W_i (radius <= FAST_RE,
    FAST_RI) from PP_P into PP_E, PP_I.

    The padded planes have FAST_RI zero rows and columns on every side, so
    zero padding needs no edge cases: the whole image is one flat loop (row
    offsets are multiples of the padded width; the taps written out), which
    LLVM vectorises and which pays its setup and remainder once, not once a row.
    """
    hp, wp = pp.shape[1], pp.shape[2]
    h, wp = max(hp - 2 * FAST_RI, 0), max(wp, 0)
    p = pp[PP_P].reshape(hp * wp)
    out_e = pp[PP_E].reshape(hp * wp)
    out_i = pp[PP_I].reshape(hp * wp)
    e0, e1, e2 = we[0], we[1], we[2]
    i0, i1, i2, i3, i4 = wi[0], wi[1], wi[2], wi[3], wi[4]
    w1, w2, w3, w4 = wp, 2 * wp, 3 * wp, 4 * wp
    for j in range(h * wp):
        # j is the top tap's index; the pixel is 4 rows below it
        c = j + w4
        s1 = p[j + w3] + p[c + w1]
        s2 = p[j + w2] + p[c + w2]
        out_e[c] = e0 * p[c] + e1 * s1 + e2 * s2
        out_i[c] = (i0 * p[c] + i1 * s1 + i2 * s2 + i3 * (p[j + w1] + p[c + w3])
                    + i4 * (p[j] + p[c + w4]))


@ordered_kernel
def _lamina_fast(sc, pp, we, wi, w_inh, adapt, a_rise, a_decay):
    """The horizontal halves of Eq. 2 on PP_E, PP_I (radius <= FAST_RE,
    FAST_RI), then Eq. 3-6, a pixel at a time, into S_FON, S_FOFF.

    Each pixel's sums stay in registers (the taps written out, kernels
    zero-extended to the FAST radii; the zero columns of the padded planes
    are the zero padding), and the band-pass, split and adaptation follow in
    the same loop, so nothing between the passes and F goes back to memory.
    """
    h, w = sc.shape[1], sc.shape[2]
    e0, e1, e2 = we[0], we[1], we[2]
    i0, i1, i2, i3, i4 = wi[0], wi[1], wi[2], wi[3], wi[4]
    for y in range(h):
        yp = y + FAST_RI
        for x in range(w):
            # x is the leftmost tap's column in the padded planes; the pixel is at x + 4
            e = (e0 * pp[PP_E, yp, x + 4] + e1 * (pp[PP_E, yp, x + 3] + pp[PP_E, yp, x + 5])
                 + e2 * (pp[PP_E, yp, x + 2] + pp[PP_E, yp, x + 6]))
            i = (i0 * pp[PP_I, yp, x + 4] + i1 * (pp[PP_I, yp, x + 3] + pp[PP_I, yp, x + 5])
                 + i2 * (pp[PP_I, yp, x + 2] + pp[PP_I, yp, x + 6])
                 + i3 * (pp[PP_I, yp, x + 1] + pp[PP_I, yp, x + 7])
                 + i4 * (pp[PP_I, yp, x] + pp[PP_I, yp, x + 8]))
            b = e - w_inh * i
            _adapt(b, sc, adapt, y, x, a_rise, a_decay)


@kernel
def _lateral_rows(src, tmp, pad):
    """The horizontal half of src * W_l, W_l = 0.5 v v^T - 0.5 delta, v = (0.5, 1, 0.5).

    The vertical half and the centre term are folded into :func:`_lgmd_rows`.
    """
    h, w = src.shape
    half = np.float32(0.5)
    for y in range(h):
        for x in range(w):
            pad[x + 1] = src[y, x]
        for x in range(w):
            tmp[y, x] = half * pad[x] + pad[x + 1] + half * pad[x + 2]


@kernel
def _dsn_sum(sc, d_on, d_off, offsets):
    """The spatial sum of Eq. 9 (ON + OFF Reichardt correlators along x;
    rightward is positive), offset by offset: loads only, so LLVM
    vectorises each loop without runtime alias checks."""
    h, w = sc.shape[1], sc.shape[2]
    f_on, f_off = sc[S_FON], sc[S_FOFF]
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
                        - foff * (d_off[y, x + i0] + d_off[y, x + i1] + d_off[y, x + i2]))
            first = max(w - max(i0, i1, i2), 0)
        for k in range(offsets.shape[0]):
            i = max(offsets[k], 0)
            for x in range(first, w - i):
                row += (d_on[y, x] * f_on[y, x + i] - d_on[y, x + i] * f_on[y, x]
                        + d_off[y, x] * f_off[y, x + i] - d_off[y, x + i] * f_off[y, x])
        total += row
    return total


@kernel
def _dsn_map(sc, d_on, d_off, offsets):
    """Eq. 9's map into S_DSN (for a recorded robot; the sum is :func:`_dsn_sum`'s)."""
    h, w = sc.shape[1], sc.shape[2]
    f_on, f_off, acc = sc[S_FON], sc[S_FOFF], sc[S_DSN]
    for y in range(h):
        for x in range(w):
            acc[y, x] = 0.0
        for k in range(offsets.shape[0]):
            i = max(offsets[k], 0)
            for x in range(w - i):
                acc[y, x] += (d_on[y, x] * f_on[y, x + i] - d_on[y, x + i] * f_on[y, x]
                              + d_off[y, x] * f_off[y, x + i] - d_off[y, x + i] * f_off[y, x])



@kernel
def _lgmd_pixel(sc, delay, y, x, up, down, g_up, g_down, w1, w2, t1on, t1off, t1x, t2on,
                t2off, t2x):
    """S of LGMD1 and LGMD2 (Eq. 8) at (y, x), from F(t) and D'(t) (Eq. 7).

    W_l * D' is the horizontal pass in S_LON / S_LOFF, the vertical half on
    it here (g_up, g_down: 0.5, or 0 at the image edge), minus half the centre.
    """
    zero = np.float32(0.0)
    half = np.float32(0.5)
    l_on = half * (sc[S_LON, y, x] + g_up * sc[S_LON, up, x]
                   + g_down * sc[S_LON, down, x] - delay[0, y, x])
    l_off = half * (sc[S_LOFF, y, x] + g_up * sc[S_LOFF, up, x]
                    + g_down * sc[S_LOFF, down, x] - delay[1, y, x])
    s_on = max(sc[S_FON, y, x] - w1 * l_on, zero)
    s_off = max(l_off - w2 * sc[S_FOFF, y, x], zero)
    return (t1on * s_on + t1off * s_off + t1x * s_on * s_off,
            t2on * s_on + t2off * s_off + t2x * s_on * s_off)


@kernel
def _lgmd_rows(sc, delay, w1, w2, c, g_delay, maps):
    """Eq. 7-8 for both LGMDs; returns the two spatial sums (lobula input).

    Also lets D' (Eq. 7) take in F(t), after every reader of D'(t) is done:
    the medulla sees F up to t-1 through D'. With ``maps`` (a recorded
    robot) the S maps go to S_S1 / S_S2 first, in a loop of their own: a
    store under a flag inside the main loop cost a third of the frame.
    """
    h, w = sc.shape[1], sc.shape[2]
    t1on, t1off, t1x = c[C_L1], c[C_L1 + 1], c[C_L1 + 2]
    t2on, t2off, t2x = c[C_L2], c[C_L2 + 1], c[C_L2 + 2]
    zero = np.float32(0.0)
    half = np.float32(0.5)
    if maps:
        for y in range(h):
            up, down = max(y - 1, 0), min(y + 1, h - 1)
            g_up = half if y > 0 else zero
            g_down = half if y < h - 1 else zero
            for x in range(w):
                s1, s2 = _lgmd_pixel(sc, delay, y, x, up, down, g_up, g_down, w1, w2,
                                     t1on, t1off, t1x, t2on, t2off, t2x)
                sc[S_S1, y, x] = s1
                sc[S_S2, y, x] = s2
    sum1 = 0.0
    sum2 = 0.0
    for y in range(h):
        up, down = max(y - 1, 0), min(y + 1, h - 1)
        g_up = half if y > 0 else zero
        g_down = half if y < h - 1 else zero
        # float32 row sums (vectorised), float64 across rows
        row1 = np.float32(0.0)
        row2 = np.float32(0.0)
        for x in range(w):
            s1, s2 = _lgmd_pixel(sc, delay, y, x, up, down, g_up, g_down, w1, w2,
                                 t1on, t1off, t1x, t2on, t2off, t2x)
            row1 += s1
            row2 += s2
            f_on = sc[S_FON, y, x]
            f_off = sc[S_FOFF, y, x]
            delay[0, y, x] = _flush(delay[0, y, x] + g_delay * (f_on - delay[0, y, x]))
            delay[1, y, x] = _flush(delay[1, y, x] + g_delay * (f_off - delay[1, y, x]))
        sum1 += row1
        sum2 += row2
    return sum1, sum2


@kernel
def _sigmoid(total, n_px, k_sig):
    return 1.0 / (1.0 + math.exp(-abs(total) / (n_px * k_sig)))


@kernel
def _spikes(excess, k_sp):
    """Eq. 10: floor(exp(K_sp (U - T_sp))); capped so it fits an int."""
    return min(math.floor(math.exp(k_sp * excess)), MAX_SPIKES)


@kernel
def _lobula(sum1, sum2, sum_dsn, n_px, c, pot, spk):
    """Sigmoids, potentials in the four columns, and Eq. 10 spikes."""
    for j in range(2):
        base = C_L1 if j == 0 else C_L2
        u = min(_sigmoid(sum1 if j == 0 else sum2, n_px, c[base + 3]) - c[base + 4], ONE_BELOW)
        pot[j] = u
        spk[j] = _spikes(u - c[base + 6], c[base + 5])
    dc = c[C_DSN + 2]
    x = sum_dsn * c[C_DSN]
    u = min(max((_sigmoid(x, n_px, c[C_DSN + 1]) - dc) / (1.0 - dc), 0.0), ONE_BELOW)
    pot[2] = u if x > 0 else 0.0
    pot[3] = -u if x < 0 else 0.0
    s = _spikes(u - c[C_DSN + 4], c[C_DSN + 3])
    spk[2] = s if x > 0 else 0
    spk[3] = s if x < 0 else 0


@kernel
def _sides(hist, counts, model, c):
    """The two sides' rates over the window (Section II.B) for the comparison
    c[C_COMPARE] (COMPARISONS): -> (LGMD side, DSN side).

    hist (N_t, 4): spikes a frame; counts (4,): their sums over the window.
    """
    use1 = model != 2
    dsns = model == 0
    compare = int(c[C_COMPARE])
    if compare == 1:
        # every frame's count of each side up to the LGMD side's ceiling
        cap = c[C_CEIL + 1] + (c[C_CEIL] if use1 else 0.0)
        lg = 0.0
        ds = 0.0
        for t in range(hist.shape[0]):
            lg += min(hist[t, 1] + (hist[t, 0] if use1 else 0), cap)
            if dsns:
                ds += min(hist[t, 2] + hist[t, 3], cap)
        return lg, ds
    if compare == 2:
        c1, c2, cd = max(c[C_CEIL], 1.0), max(c[C_CEIL + 1], 1.0), max(c[C_CEIL + 2], 1.0)
        lg = 0.5 * (counts[0] / c1 + counts[1] / c2) if use1 else counts[1] / c2
        ds = (counts[2] + counts[3]) / cd if dsns else 0.0
        return lg, ds
    lg = float(counts[1] + (counts[0] if use1 else 0))
    ds = float(counts[2] + counts[3]) if dsns else 0.0
    return lg, ds


@kernel
def _switch(counts, lg_rate, ds_rate, model, n_sp):
    """Section II.B: competition, pattern, Eq. 11 collision. Returns (pattern, col).

    counts: spikes of LGMD1, LGMD2, DSN-R, DSN-L over the window; lg_rate,
    ds_rate: the two sides' rates (:func:`_sides`). The side with the higher
    rate wins (ties: the LGMDs) and silences the other. Eq. 11 counts the
    LGMD side's spikes, LGMD1 + LGMD2 (LGMD2 alone for model 'lgmd2').
    """
    lg = counts[1] + (counts[0] if model != 2 else 0)
    if ds_rate > lg_rate:
        return (3 if counts[2] >= counts[3] else 4), False
    if counts[1] > 0:
        return 2, lg >= n_sp
    if model != 2 and counts[0] > 0:
        return 1, False
    return 0, False


@kernel
def vision_step(frames, lum, ret, adapt, delay, primed, spike_hist, hist_pos, turning,
                sc, pp, ke, ki, a, offsets, c, layer_robot, layers,
                potentials, spikes, pattern, collision):
    """Step every robot's vision system by one frame (all arrays C-contiguous).

    frames (n, H, W) uint8 or float32 in [0, 255]; lum (n, H, W), ret (n, N_i,
    H, W), adapt (n, 3, H, W) = B(t-1) (Eq. 3; X_on, X_off are its halves),
    D_on, D_off; delay (n, 2, H, W) = D'_on, D'_off; primed (n,) bool;
    spike_hist (n, N_t, 4) int64; hist_pos (1,) int64; turning (n,) float64
    TR'; sc (N_SCRATCH, H, W) scratch; pp (N_PADDED, H + 2 FAST_RI, W + 2
    FAST_RI) zero-bordered scratch of the fused lamina (its borders are never
    written); layers (5, H, W) filled for robot ``layer_robot`` (-1: none).
    Outputs: potentials (n, 4), spikes (n, 4), pattern (n,), collision (n,).
    """
    n, h, w = frames.shape
    n_px = float(h * w)
    pos = hist_pos[0]
    n_t = spike_hist.shape[1]
    model = int(c[C_MODEL])
    counts = np.zeros(4, dtype=np.int64)
    c32 = c.astype(np.float32)
    w_inh = np.float32(c[C_W_INH])
    a_rise, a_decay = np.float32(c[C_A_RISE]), np.float32(c[C_A_DECAY])
    g_delay = np.float32(c[C_A_DELAY])
    fast = ke.shape[0] // 2 <= FAST_RE and ki.shape[0] // 2 <= FAST_RI
    we, wi = _by_distance(ke, FAST_RE), _by_distance(ki, FAST_RI)
    pad_e = np.zeros(w + 2 * (ke.shape[0] // 2), np.float32)
    pad_i = np.zeros(w + 2 * (ki.shape[0] // 2), np.float32)
    pad_l = np.zeros(w + 2, np.float32)
    pe = np.zeros(w, np.float32)
    pi = np.zeros(w, np.float32)
    for r in range(n):
        if fast:
            # separable, so the vertical half may go first: it is then one
            # flat loop, and the horizontal half feeds Eq. 3-6 in registers
            _retina(frames[r], lum[r], ret[r], a, primed[r], pp[PP_P], FAST_RI, FAST_RI)
            _vertical_fast(pp, we, wi)
            _lamina_fast(sc, pp, we, wi, w_inh, adapt[r], a_rise, a_decay)
        else:
            _retina(frames[r], lum[r], ret[r], a, primed[r], sc[S_P], 0, 0)
            _horizontal(sc[S_P], ke, ki, pad_e, pad_i, sc[S_HE], sc[S_HI])
            _lamina_rows(sc, ke, ki, w_inh, adapt[r], a_rise, a_decay, pe, pi)
        primed[r] = True
        _lateral_rows(delay[r, 0], sc[S_LON], pad_l)
        _lateral_rows(delay[r, 1], sc[S_LOFF], pad_l)
        # the models without DSNs do not pay for them (their DSN outputs stay 0)
        sum_dsn = _dsn_sum(sc, delay[r, 0], delay[r, 1], offsets) if model == 0 else 0.0
        if model == 0 and r == layer_robot:
            _dsn_map(sc, delay[r, 0], delay[r, 1], offsets)
        sum1, sum2 = _lgmd_rows(sc, delay[r], np.float32(c[C_W1]), np.float32(c[C_W2]),
                                c32, g_delay, r == layer_robot)
        if r == layer_robot:
            for k, plane in enumerate((S_FON, S_FOFF, S_S1, S_S2, S_DSN)):
                layers[k] = sc[plane]
        _lobula(sum1, sum2, sum_dsn, n_px, c, potentials[r], spikes[r])

        spike_hist[r, pos] = spikes[r]
        for j in range(4):
            counts[j] = 0
            for t in range(n_t):
                counts[j] += spike_hist[r, t, j]
        lg_rate, ds_rate = _sides(spike_hist[r], counts, model, c)
        p, col = _switch(counts, lg_rate, ds_rate, model, c[C_N_SP])
        pattern[r] = p
        collision[r] = col
        u_dsn = potentials[r, 2] + potentials[r, 3]
        target = c[C_TURN_GAIN] * u_dsn if p >= 3 else 0.0
        tr = turning[r] + c[C_A_TURN] * (target - turning[r])
        turning[r] = tr if abs(tr) >= FLUSH else 0.0
    hist_pos[0] = (pos + 1) % n_t
