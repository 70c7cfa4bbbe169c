"""Parameters of the synthetic neural vision system (paper Table 1).

One frozen dataclass per layer or neuron.  Every field carries the paper's
symbol and equation; where Table 1 gives only a range, the docstring says
which value was chosen and why.  Time constants are in milliseconds and are
turned into per-frame coefficients from the frame interval
(``VisionParams.fps``).  Units of the signal: gray levels (0-255) from the
retina to the medulla; the Reichardt products are rescaled once (see
``DsnParams.correlator_scale``).  Each field declares its bounds and type
beside it (:mod:`neural._fields`), checked when the dataclass is made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from neural._fields import check_fields, choice, integer, layer, number, with_overrides

__all__ = [
    "COMPARISONS",
    "MODELS",
    "DsnParams",
    "LaminaParams",
    "LgmdParams",
    "MedullaParams",
    "RecognitionParams",
    "RetinaParams",
    "VisionParams",
    "lowpass_coefficient",
    "with_overrides",
]

#: The three model variants compared in the paper's Table II.
MODELS = ("lgmds+dsns", "lgmd1+lgmd2", "lgmd2")

#: How the switch compares the LGMD and DSN sides (``RecognitionParams.comparison``).
COMPARISONS = ("raw", "capped", "normalised")


def lowpass_coefficient(tau_ms: float, dt_ms: float) -> float:
    """Per-frame gain of the first-order low-pass dY/dt = (X - Y)/tau.

    Backward-Euler discretisation, dt/(dt + tau): stable for any tau and
    equal to 1 (no memory) when tau is 0.
    """
    return dt_ms / (dt_ms + tau_ms)


@dataclass(frozen=True)
class RetinaParams:
    """Photoreceptors: temporal high-pass with persistence (Eq. 1)."""

    persistence_frames: int = integer(2, 0, 8)
    """N_i (Eq. 1): how many past frames of P leak into the present. Table 1: 2."""

    persistence_rate: float = number(1.0, 0.0, 10.0)
    """u (Eq. 1): a_i = (1 + e^{u i})^-1. Paper: u = 1."""

    def __post_init__(self):
        check_fields(self, "retina")

    @property
    def persistence_weights(self) -> tuple[float, ...]:
        """a_1 .. a_{N_i} of Eq. 1."""
        return tuple(
            1.0 / (1.0 + math.exp(self.persistence_rate * i))
            for i in range(1, self.persistence_frames + 1)
        )


@dataclass(frozen=True)
class LaminaParams:
    """Band-pass (Eq. 2-3), ON/OFF split (Eq. 4), adaptation (Eq. 5-6)."""

    excitatory_size_px: int = integer(5, 1, 31, odd=True)
    """Side of W_e (Eq. 2). The group's LGMD code uses 5 x 5."""

    excitatory_sigma_px: float = number(2.0, 0.1, 20.0)
    """Gaussian sigma of W_e (Eq. 2); sigma 2 on 5 x 5 as in the group's code.
    Normalised to sum 1, so its weights lie in Table 1's 1/(4~128)."""

    inhibitory_size_px: int = integer(9, 1, 31, odd=True)
    """Side of W_i (Eq. 2): 'twice the size' of W_e, 9 x 9 (2 x 5 - 1 keeps
    a centre pixel)."""

    inhibitory_sigma_px: float = number(4.0, 0.1, 40.0)
    """Gaussian sigma of W_i (Eq. 2): twice that of W_e."""

    inhibitory_weight: float = number(0.25, 0.0, 1.0)
    """Gain of P_i in P' = P_e - w P_i (Eq. 3); the paper writes w = 1.
    A balanced band-pass puts opposite-polarity flanks beside every fast
    edge, so OFF leaks into ON and LGMD2 loses its dark selectivity; 0.25
    keeps the edge enhancement and the polarity (README, Modelling choices)."""

    tau_rise_ms: float = number(1.0, 0.0, 1000.0)
    """tau_1 (Eq. 5), fast onset of the adaptation state. Table 1: 1 ms."""

    tau_decay_ms: float = number(100.0, 0.0, 10000.0)
    """tau_2 (Eq. 5), slow decay of the adaptation state. Table 1: 100 ms."""

    def __post_init__(self):
        check_fields(self, "lamina")
        if self.tau_rise_ms >= self.tau_decay_ms:
            raise ValueError(
                f"lamina.tau_rise_ms must be < lamina.tau_decay_ms (tau_1 < tau_2), "
                f"got {self.tau_rise_ms!r} >= {self.tau_decay_ms!r}"
            )


@dataclass(frozen=True)
class MedullaParams:
    """Shared medulla stages: delayed signal D' (Eq. 7), W_l, DSN sampling (Eq. 9)."""

    tau_delay_ms: float = number(30.0, 0.0, 1000.0)
    """tau_s (Eq. 7): time constant of D', the delayed F. Table 1: 10~200 ms;
    30 ms (about one frame at 30 fps) keeps D' one step behind F, which the
    Reichardt correlators of Eq. 9 need."""

    on_inhibition_bias: float = number(0.3, 0.0, 10.0)
    """w_1 (Eq. 7): weight of the lateral inhibition in S_on. Table 1: 0.3."""

    off_local_bias: float = number(0.6, 0.0, 10.0)
    """w_2 (Eq. 7): weight of the local OFF signal in S_off. Table 1: 0.6."""

    correlator_spacing_px: int = integer(2, 1, 16)
    """d (Eq. 9): distance between the paired Reichardt cells. Table 1: 2~4."""

    correlator_count: int = integer(3, 1, 16)
    """N_c (Eq. 9): correlators per cell at d, 2d, .., N_c d. Table 1: 2~4."""

    lateral_scale: float = number(1.0, 0.1, 2.0)
    """Scale of W_l (Eq. 7): W_l = scale x the group's kernel (sides 1/4,
    corners 1/8). Table 1 gives W_l only as 1/(4~8); 0.5 puts the sides at 1/8."""

    def __post_init__(self):
        check_fields(self, "medulla")

    @property
    def lateral_kernel(self) -> tuple[tuple[float, ...], ...]:
        """W_l (Eq. 7): the group's published LGMD kernel times ``lateral_scale``."""
        scale = self.lateral_scale
        side, corner = scale / 4, scale / 8
        return ((corner, side, corner), (side, 0.0, side), (corner, side, corner))

    @property
    def correlator_offsets(self) -> tuple[int, ...]:
        """The offsets i = d, 2d, .., N_c d of Eq. 9."""
        spacing = self.correlator_spacing_px
        return tuple(spacing * k for k in range(1, self.correlator_count + 1))


@dataclass(frozen=True)
class LgmdParams:
    """One LGMD neuron: ON/OFF interaction (Eq. 8), lobula sigmoid, spiking (Eq. 10)."""

    theta_on: float = number(1.0, 0.0, 1.0)
    """theta_1 (Eq. 8), weight of S_on. Table 1: 0~1."""

    theta_off: float = number(1.0, 0.0, 1.0)
    """theta_2 (Eq. 8), weight of S_off. Table 1: 0~1."""

    theta_on_off: float = number(0.0, 0.0, 1.0)
    """theta_3 (Eq. 8), weight of S_on S_off. Table 1: 0."""

    k_sig: float = number(0.6, 1e-3, 100.0)
    """K_sig of the lobula sigmoid f(x) = (1 + e^{-|x|/(n K_sig)})^-1 - Delta_C.
    Table 1: 0.1~0.6; the top of the range leaves camera noise well below
    threshold on still scenes."""

    delta_c: float = number(0.0, 0.0, 1.0)
    """Delta_C of the sigmoid; 0 gives the LGMD output range [0.5, 1)."""

    k_sp: float = number(4.0, 0.0, 20.0)
    """K_sp (Eq. 10), spike gain. Table 1: 1~6."""

    threshold: float = number(0.7, 0.0, 1.0)
    """T_sp (Eq. 10), spiking threshold of the LGMDs. Table 1: 0.7."""

    def __post_init__(self):
        # 'lgmd': with_overrides names the one written, 'lgmd1' or 'lgmd2'
        check_fields(self, "lgmd")


def _lgmd2_default() -> LgmdParams:
    # LGMD2: ON excitation suppressed, selective to darker objects (Eq. 8).
    return LgmdParams(theta_on=0.0, theta_off=1.0)


@dataclass(frozen=True)
class DsnParams:
    """DSN-R / DSN-L: lobula integration of Eq. 9 and spiking (Eq. 10)."""

    correlator_scale: float = number(1.0 / 64.0, 1e-9, 1e3)
    """Unit of the Reichardt sum (Eq. 9): products of two gray-level signals
    divided by 64. Products of [0, 1] luminances never reach the DSN
    threshold with K_sig in 0.1~0.6; 1/64 puts a robot crossing the view at
    0.8-0.9 and keeps a centred looming below 0.03."""

    k_sig: float = number(0.2, 1e-3, 100.0)
    """K_sig of the DSN sigmoid. Table 1: 0.1~0.6."""

    delta_c: float = number(0.5, 0.0, 0.99)
    """Delta_C (Eq. 9-10): the DSN output is U = (f(|x|) - Delta_C) / (1 - Delta_C),
    clipped to [0, 1) and signed by the direction of x (f, the sigmoid, lies in
    [0.5, 1) for |x| >= 0), so DSN-R lies in [0, 1) and DSN-L in (-1, 0]. At the
    default 0.5 this is 2 f(|x|) - 1. At most 0.99: the mapping divides by
    1 - Delta_C."""

    k_sp: float = number(4.0, 0.0, 20.0)
    """K_sp (Eq. 10), spike gain. Table 1: 1~6."""

    threshold: float = number(0.2, 0.0, 1.0)
    """T_sp (Eq. 10), spiking threshold of the DSNs. Table 1: 0.2."""

    def __post_init__(self):
        check_fields(self, "dsn")


@dataclass(frozen=True)
class RecognitionParams:
    """The switch (Section II.B), collision confirmation (Eq. 11), turning (Eq. 12)."""

    collision_spikes: int = integer(6, 1, 10_000)
    """N_sp (Eq. 11): LGMD spikes needed within the window. Table 1: 6."""

    window_frames: int = integer(4, 1, 1000)
    """N_t (Eq. 11): frames of the window, the present one included. Table 1: 4.
    The same window holds the spike counts the switch compares."""

    turning_gain: float = number(15.0, 0.0, 1000.0)
    """sigma_1 (Eq. 12): TR = sigma_1 U_dsn. Table 1: 15."""

    tau_turning_ms: float = number(10.0, 0.0, 100_000.0)
    """tau_3 (Eq. 12), low-pass of TR. Table 1: 10 (unit not given; ms like
    the other time constants)."""

    comparison: str = choice("raw", COMPARISONS)
    """How the switch (Section II.B) weighs the two sides' spikes over the
    window; the paper says only that the side 'with higher spiking rate' wins.
    'raw': LGMD1 + LGMD2 against DSN-R + DSN-L, counted as they are (the
    literal reading; a DSN can fire 8 times as often as an LGMD in a frame).
    'capped': each side's spikes in a frame counted up to one common ceiling,
    the LGMD side's largest count a frame (Eq. 10 at U -> 1).
    'normalised': each neuron's count divided by its own largest count a
    frame, the LGMD side averaged over its neurons: both sides in frames' worth
    of their top rate. Ties go to the LGMDs in every case."""

    def __post_init__(self):
        check_fields(self, "recognition")


@dataclass(frozen=True)
class VisionParams:
    """The whole vision system: one model variant and its layers."""

    model: str = choice("lgmds+dsns", MODELS)
    """'lgmds+dsns' (the paper's system), 'lgmd1+lgmd2' (hybrid, no DSNs) or
    'lgmd2' (LGMD2 alone)."""

    fps: float = number(30.0, 1.0, 10_000.0)
    """Frame rate; the Colias camera runs at 30 fps (paper Section III)."""

    retina: RetinaParams = layer(RetinaParams)
    lamina: LaminaParams = layer(LaminaParams)
    medulla: MedullaParams = layer(MedullaParams)
    lgmd1: LgmdParams = layer(LgmdParams)
    lgmd2: LgmdParams = layer(LgmdParams, _lgmd2_default)
    dsn: DsnParams = layer(DsnParams)
    recognition: RecognitionParams = layer(RecognitionParams)

    def __post_init__(self):
        check_fields(self, "")

    @property
    def spike_thresholds(self) -> tuple[float, float, float, float]:
        """T_sp on each potential's own axis, columns as NEURONS: DSN-L fires below -T."""
        return (self.lgmd1.threshold, self.lgmd2.threshold,
                self.dsn.threshold, -self.dsn.threshold)

    @property
    def spike_ceilings(self) -> tuple[int, int, int]:
        """The most spikes a frame (Eq. 10 as U -> 1) of LGMD1, LGMD2 and a DSN."""
        def ceiling(top, neuron):
            return int(min(math.floor(math.exp(neuron.k_sp * (top - neuron.threshold))), 10_000))

        return (ceiling(1.0 - self.lgmd1.delta_c, self.lgmd1),
                ceiling(1.0 - self.lgmd2.delta_c, self.lgmd2), ceiling(1.0, self.dsn))

    @property
    def frame_interval_ms(self) -> float:
        return 1000.0 / self.fps

    @property
    def uses_lgmd1(self) -> bool:
        return self.model != "lgmd2"

    @property
    def uses_dsns(self) -> bool:
        return self.model == "lgmds+dsns"

    @property
    def rise_coefficient(self) -> float:
        """Per-frame gain of the adaptation state while X rises (tau_1)."""
        return lowpass_coefficient(self.lamina.tau_rise_ms, self.frame_interval_ms)

    @property
    def decay_coefficient(self) -> float:
        """Per-frame gain of the adaptation state while X falls (tau_2)."""
        return lowpass_coefficient(self.lamina.tau_decay_ms, self.frame_interval_ms)

    @property
    def delay_coefficient(self) -> float:
        """Per-frame gain of D' (tau_s)."""
        return lowpass_coefficient(self.medulla.tau_delay_ms, self.frame_interval_ms)

    @property
    def turning_coefficient(self) -> float:
        """Per-frame gain of TR' (tau_3)."""
        return lowpass_coefficient(self.recognition.tau_turning_ms, self.frame_interval_ms)
