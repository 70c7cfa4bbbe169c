"""The per-frame constants of the kernels, named, built once from a VisionParams."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from neural.params import COMPARISONS, LgmdParams, VisionParams

__all__ = ["Coefficients", "check_lateral_kernel", "gaussian_kernel_1d"]


class Coefficients(NamedTuple):
    """Every constant of one frame's step: ``Coefficients.of(params)``.

    Gains are per frame: the time constants of VisionParams turned into
    backward-Euler low-pass gains at its frame rate. The scale g of W_l
    (Eq. 7) is folded in: the kernel convolves D' with the unscaled W_l, so
    w_1 takes g, w_2 is divided by g, and the LGMDs' theta_2, theta_3 take g
    (S_off = max(g L - w_2 F, 0) = g max(L - (w_2 / g) F, 0); exact when g = 1).
    """

    # retina and lamina (Eq. 1-6)
    persistence_weights: np.ndarray  # a_1 .. a_{N_i} (Eq. 1), float32
    excitatory_kernel: np.ndarray  # 1-D factor of W_e (Eq. 2), float32, odd length
    inhibitory_kernel: np.ndarray  # 1-D factor of W_i (Eq. 2), float32, odd length
    inhibitory_weight: float  # w of P' = P_e - w P_i (Eq. 3)
    rise_gain: float  # gain of D while X rises (tau_1, Eq. 5)
    decay_gain: float  # gain of D while X falls (tau_2, Eq. 5)
    # medulla (Eq. 7-9)
    delay_gain: float  # gain of D' (tau_s, Eq. 7)
    on_inhibition: float  # w_1 g (Eq. 7)
    off_local: float  # w_2 / g (Eq. 7)
    correlator_offsets: np.ndarray  # i = d, 2d, .., N_c d (Eq. 9), int64
    # LGMD1: Eq. 8 weights, lobula sigmoid, Eq. 10
    lgmd1_theta_on: float  # theta_1
    lgmd1_theta_off: float  # theta_2 g
    lgmd1_theta_on_off: float  # theta_3 g
    lgmd1_k_sig: float
    lgmd1_delta_c: float
    lgmd1_k_sp: float
    lgmd1_threshold: float  # T_sp
    # LGMD2, the same
    lgmd2_theta_on: float
    lgmd2_theta_off: float
    lgmd2_theta_on_off: float
    lgmd2_k_sig: float
    lgmd2_delta_c: float
    lgmd2_k_sp: float
    lgmd2_threshold: float
    # DSN-R and DSN-L: Eq. 9 unit, lobula sigmoid, Eq. 10
    dsn_correlator_scale: float
    dsn_k_sig: float
    dsn_delta_c: float
    dsn_k_sp: float
    dsn_threshold: float
    # the switch (Section II.B), Eq. 11-12
    uses_lgmd1: bool  # model 'lgmd2' leaves LGMD1 out of the switch
    uses_dsns: bool  # only 'lgmds+dsns' computes the DSNs
    comparison: int  # index into COMPARISONS
    collision_spikes: int  # N_sp (Eq. 11)
    window_frames: int  # N_t (Eq. 11)
    turning_gain: float  # sigma_1 (Eq. 12)
    turning_lowpass_gain: float  # gain of TR' (tau_3, Eq. 12)
    lgmd1_ceiling: int  # the most spikes a frame (Eq. 10 as U -> 1)
    lgmd2_ceiling: int
    dsn_ceiling: int

    @classmethod
    def of(cls, params: VisionParams) -> Coefficients:
        """The kernels' constants for ``params``.

        Every float field is a Python float, whatever number the params hold,
        so that numba compiles one kernel for all params.
        """
        check_lateral_kernel(params)
        lamina, medulla, dsn = params.lamina, params.medulla, params.dsn
        recognition = params.recognition
        scale = medulla.lateral_scale
        lgmd1_ceiling, lgmd2_ceiling, dsn_ceiling = params.spike_ceilings
        return cls(
            persistence_weights=np.array(params.retina.persistence_weights, np.float32),
            excitatory_kernel=gaussian_kernel_1d(lamina.excitatory_size_px,
                                                 lamina.excitatory_sigma_px),
            inhibitory_kernel=gaussian_kernel_1d(lamina.inhibitory_size_px,
                                                 lamina.inhibitory_sigma_px),
            inhibitory_weight=float(lamina.inhibitory_weight),
            rise_gain=float(params.rise_coefficient),
            decay_gain=float(params.decay_coefficient),
            delay_gain=float(params.delay_coefficient),
            on_inhibition=float(medulla.on_inhibition_bias * scale),
            off_local=float(medulla.off_local_bias / scale),
            correlator_offsets=np.array(medulla.correlator_offsets, np.int64),
            **_lgmd("lgmd1", params.lgmd1, scale),
            **_lgmd("lgmd2", params.lgmd2, scale),
            dsn_correlator_scale=float(dsn.correlator_scale),
            dsn_k_sig=float(dsn.k_sig),
            dsn_delta_c=float(dsn.delta_c),
            dsn_k_sp=float(dsn.k_sp),
            dsn_threshold=float(dsn.threshold),
            uses_lgmd1=params.uses_lgmd1,
            uses_dsns=params.uses_dsns,
            comparison=COMPARISONS.index(recognition.comparison),
            collision_spikes=recognition.collision_spikes,
            window_frames=recognition.window_frames,
            turning_gain=float(recognition.turning_gain),
            turning_lowpass_gain=float(params.turning_coefficient),
            lgmd1_ceiling=lgmd1_ceiling,
            lgmd2_ceiling=lgmd2_ceiling,
            dsn_ceiling=dsn_ceiling,
        )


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


def _lgmd(prefix: str, neuron: LgmdParams, scale: float) -> dict:
    weights = {"theta_on": neuron.theta_on, "theta_off": neuron.theta_off * scale,
               "theta_on_off": neuron.theta_on_off * scale, "k_sig": neuron.k_sig,
               "delta_c": neuron.delta_c, "k_sp": neuron.k_sp, "threshold": neuron.threshold}
    return {f"{prefix}_{name}": float(value) for name, value in weights.items()}
