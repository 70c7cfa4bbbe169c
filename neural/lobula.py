"""Kernels of the lobula (its sigmoid and Eq. 10's spikes) and of the switch
(Section II.B, Eq. 11), on one robot's scalars.

``coefficients`` is a :class:`neural.coefficients.Coefficients`.
"""

from __future__ import annotations

import math

from neural._jit import kernel

__all__ = ["CAPPED", "IRRELEVANT", "LOOMING", "MAX_SPIKES", "NORMALISED", "RAW", "RECESSION",
           "TRANSLATION_LEFT", "TRANSLATION_RIGHT", "potentials_and_spikes", "sides", "switch"]

#: Values of ``Coefficients.comparison``, in the order of ``params.COMPARISONS``.
RAW, CAPPED, NORMALISED = range(3)

#: The switch's outcomes, the values of ``neural.Pattern``.
IRRELEVANT, RECESSION, LOOMING, TRANSLATION_RIGHT, TRANSLATION_LEFT = range(5)

#: Spikes a frame are capped here so that they fit an int.
MAX_SPIKES = 10_000

ONE_BELOW = math.nextafter(1.0, 0.0)


@kernel
def _sigmoid(total, n_px, k_sig):
    """The lobula's f(x) = (1 + e^{-|x| / (n K_sig)})^-1, before Delta_C (Section II.A)."""
    return 1.0 / (1.0 + math.exp(-abs(total) / (n_px * k_sig)))


@kernel
def _spikes(excess, k_sp):
    """Eq. 10: floor(exp(K_sp (U - T_sp))), ``excess`` = U - T_sp."""
    return min(math.floor(math.exp(k_sp * excess)), MAX_SPIKES)


@kernel
def potentials_and_spikes(sum1, sum2, sum_dsn, n_px, coefficients, potentials, spikes):
    """The lobula sigmoids and Eq. 10 for one robot, columns as NEURONS.

    The LGMDs' U = f - Delta_C lies in [0.5, 1); the DSNs' U = (f - Delta_C) /
    (1 - Delta_C), clipped to [0, 1), goes to DSN-R when the correlator sum
    is rightward and to DSN-L, negated, when it is leftward.
    """
    lgmd1_k_sig, lgmd1_delta_c = coefficients.lgmd1_k_sig, coefficients.lgmd1_delta_c
    u1 = min(_sigmoid(sum1, n_px, lgmd1_k_sig) - lgmd1_delta_c, ONE_BELOW)
    potentials[0] = u1
    spikes[0] = _spikes(u1 - coefficients.lgmd1_threshold, coefficients.lgmd1_k_sp)  # Eq. 10
    lgmd2_k_sig, lgmd2_delta_c = coefficients.lgmd2_k_sig, coefficients.lgmd2_delta_c
    u2 = min(_sigmoid(sum2, n_px, lgmd2_k_sig) - lgmd2_delta_c, ONE_BELOW)
    potentials[1] = u2
    spikes[1] = _spikes(u2 - coefficients.lgmd2_threshold, coefficients.lgmd2_k_sp)  # Eq. 10
    delta_c = coefficients.dsn_delta_c
    x = sum_dsn * coefficients.dsn_correlator_scale
    f = _sigmoid(x, n_px, coefficients.dsn_k_sig)
    u = min(max((f - delta_c) / (1.0 - delta_c), 0.0), ONE_BELOW)
    potentials[2] = u if x > 0 else 0.0
    potentials[3] = -u if x < 0 else 0.0
    s = _spikes(u - coefficients.dsn_threshold, coefficients.dsn_k_sp)  # Eq. 10
    spikes[2] = s if x > 0 else 0
    spikes[3] = s if x < 0 else 0


@kernel
def sides(history, counts, coefficients):
    """The two sides' rates over the window (Section II.B), compared as
    ``coefficients.comparison`` says: -> (LGMD side, DSN side).

    history (N_t, 4): spikes a frame; counts (4,): their sums over the window.
    """
    use1 = coefficients.uses_lgmd1
    dsns = coefficients.uses_dsns
    compare = coefficients.comparison
    ceiling1 = float(coefficients.lgmd1_ceiling)
    ceiling2 = float(coefficients.lgmd2_ceiling)
    ceiling_dsn = float(coefficients.dsn_ceiling)
    if compare == CAPPED:
        # every frame's count of each side up to the LGMD side's ceiling
        cap = ceiling2 + (ceiling1 if use1 else 0.0)
        lgmd = 0.0
        dsn = 0.0
        for t in range(history.shape[0]):
            lgmd += min(history[t, 1] + (history[t, 0] if use1 else 0), cap)
            if dsns:
                dsn += min(history[t, 2] + history[t, 3], cap)
        return lgmd, dsn
    if compare == NORMALISED:
        c1, c2, cd = max(ceiling1, 1.0), max(ceiling2, 1.0), max(ceiling_dsn, 1.0)
        lgmd = 0.5 * (counts[0] / c1 + counts[1] / c2) if use1 else counts[1] / c2
        dsn = (counts[2] + counts[3]) / cd if dsns else 0.0
        return lgmd, dsn
    lgmd = float(counts[1] + (counts[0] if use1 else 0))
    dsn = float(counts[2] + counts[3]) if dsns else 0.0
    return lgmd, dsn


@kernel
def switch(counts, lgmd_rate, dsn_rate, coefficients):
    """Section II.B: competition, pattern, Eq. 11 collision -> (pattern, collision).

    counts: spikes of LGMD1, LGMD2, DSN-R, DSN-L over the window; lgmd_rate,
    dsn_rate: the two sides' rates (:func:`sides`). The side with the higher
    rate wins (ties: the LGMDs) and silences the other. Eq. 11 counts the
    LGMD side's spikes, LGMD1 + LGMD2 (LGMD2 alone for model 'lgmd2').
    """
    use1 = coefficients.uses_lgmd1
    lgmd = counts[1] + (counts[0] if use1 else 0)
    if dsn_rate > lgmd_rate:
        return (TRANSLATION_RIGHT if counts[2] >= counts[3] else TRANSLATION_LEFT), False
    if counts[1] > 0:
        return LOOMING, lgmd >= coefficients.collision_spikes  # Eq. 11
    if use1 and counts[0] > 0:
        return RECESSION, False
    return IRRELEVANT, False
