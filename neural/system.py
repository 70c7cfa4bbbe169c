"""The batched vision system: state, outputs, and the per-frame step."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from neural import kernels
from neural.params import VisionParams

__all__ = ["NEURONS", "Pattern", "VisionOutput", "VisionState", "VisionSystem"]

#: Column order of ``VisionOutput.potentials`` and ``.spikes``.
NEURONS = ("LGMD1", "LGMD2", "DSN-R", "DSN-L")


class Pattern(enum.IntEnum):
    """Outcome of the switch (Section II.B)."""

    IRRELEVANT = 0
    RECESSION = 1
    LOOMING = 2
    TRANSLATION_RIGHT = 3
    TRANSLATION_LEFT = 4


@dataclass(frozen=True)
class VisionOutput:
    """What one frame gives, per robot."""

    potentials: np.ndarray  # (n, 4) float64, columns as NEURONS
    spikes: np.ndarray  # (n, 4) int64, spikes this frame (Eq. 10)
    pattern: np.ndarray  # (n,) int64, values of Pattern
    collision: np.ndarray  # (n,) bool, Eq. 11 confirmed this frame
    turning: np.ndarray  # (n,) float64, TR' of Eq. 12
    layers: dict | None = None  # maps of the recorded robot, keys kernels.LAYER_NAMES


@dataclass
class VisionState:
    """Everything that carries over between frames, batched over robots."""

    lum: np.ndarray  # (n, H, W) L(t-1)
    retina: np.ndarray  # (n, N_i, H, W) P(t-1) .. P(t-N_i)
    adapt: np.ndarray  # (n, 3, H, W) B(t-1) (X_on, X_off are its halves), D_on, D_off
    delay: np.ndarray  # (n, 2, H, W) D'_on, D'_off
    primed: np.ndarray  # (n,) bool, a frame has been seen
    spike_history: np.ndarray  # (n, N_t, 4) spikes of the last N_t frames
    history_pos: np.ndarray  # (1,) ring position in spike_history
    turning: np.ndarray  # (n,) TR'

    @classmethod
    def zeros(cls, params: VisionParams, n: int, height: int, width: int) -> "VisionState":
        f32 = np.float32
        return cls(
            lum=np.zeros((n, height, width), f32),
            retina=np.zeros((n, params.retina.persistence_frames, height, width), f32),
            adapt=np.zeros((n, 3, height, width), f32),
            delay=np.zeros((n, 2, height, width), f32),
            primed=np.zeros(n, np.bool_),
            spike_history=np.zeros((n, params.recognition.window_frames, 4), np.int64),
            history_pos=np.zeros(1, np.int64),
            turning=np.zeros(n, np.float64),
        )

    def clear(self, robots=slice(None)) -> None:
        for array in (self.lum, self.retina, self.adapt, self.delay, self.primed,
                      self.spike_history, self.turning):
            array[robots] = 0


def _positive_int(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive int, got {value!r}")
    return int(value)


class VisionSystem:
    """LGMD1, LGMD2, DSN-R and DSN-L plus the switch, for ``n_robots`` at once.

    >>> vision = VisionSystem(VisionParams(), n_robots=3)
    >>> out = vision.step(frames)   # frames (3, 72, 99) uint8
    """

    def __init__(self, params: VisionParams | None = None, n_robots: int = 1,
                 height: int = 72, width: int = 99):
        if params is None:
            params = VisionParams()
        if not isinstance(params, VisionParams):
            raise ValueError(f"params must be a VisionParams, got {type(params).__name__}")
        self.params = params
        self.n_robots = _positive_int("n_robots", n_robots)
        self.height = _positive_int("height", height)
        self.width = _positive_int("width", width)
        lam = params.lamina
        self._ke = kernels.gaussian_kernel_1d(lam.excitatory_size_px, lam.excitatory_sigma_px)
        self._ki = kernels.gaussian_kernel_1d(lam.inhibitory_size_px, lam.inhibitory_sigma_px)
        kernels.check_lateral_kernel(params)
        self._a = np.array(params.retina.persistence_weights, np.float32)
        self._offsets = np.array(params.medulla.correlator_offsets, np.int64)
        self._coef = kernels.pack_coefficients(params)
        self._scratch = np.zeros((kernels.N_SCRATCH, self.height, self.width), np.float32)
        border = 2 * kernels.FAST_RI
        self._padded = np.zeros((kernels.N_PADDED, self.height + border, self.width + border),
                                np.float32)
        self.state = VisionState.zeros(params, self.n_robots, self.height, self.width)

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.n_robots, self.height, self.width)

    def reset(self, robots=None) -> None:
        """Forget the past: of every robot, or of the robots indexed by ``robots``."""
        self.state.clear(slice(None) if robots is None else robots)
        if robots is None:
            self.state.history_pos[0] = 0

    def _frames(self, frames) -> np.ndarray:
        frames = np.asarray(frames)
        if frames.shape != self.shape:
            raise ValueError(f"frames must have shape {self.shape}, got {frames.shape}")
        if frames.dtype == np.uint8:
            return np.ascontiguousarray(frames)
        if frames.dtype.kind != "f":
            raise ValueError(f"frames must be uint8 or float in [0, 255], got dtype {frames.dtype}")
        low, high = float(frames.min(initial=0.0)), float(frames.max(initial=0.0))
        if not (0.0 <= low and high <= 255.0):  # NaN fails here too
            raise ValueError(f"frames must be finite, uint8 or float in [0, 255], got values "
                             f"in [{low:g}, {high:g}]")
        return np.ascontiguousarray(frames, dtype=np.float32)

    def step(self, frames, record: int | None = None) -> VisionOutput:
        """Advance one frame. ``record``: a robot index whose layer maps to return."""
        frames = self._frames(frames)
        if record is not None and not (0 <= record < self.n_robots):
            raise ValueError(f"record must be a robot index in [0, {self.n_robots}), got {record!r}")
        n = self.n_robots
        potentials = np.zeros((n, 4), np.float64)
        spikes = np.zeros((n, 4), np.int64)
        pattern = np.zeros(n, np.int64)
        collision = np.zeros(n, np.bool_)
        layers = np.zeros((len(kernels.LAYER_NAMES), self.height, self.width), np.float32) \
            if record is not None else np.zeros((len(kernels.LAYER_NAMES), 1, 1), np.float32)
        s = self.state
        kernels.vision_step(
            frames, s.lum, s.retina, s.adapt, s.delay, s.primed, s.spike_history,
            s.history_pos, s.turning, self._scratch, self._padded, self._ke, self._ki,
            self._a, self._offsets, self._coef, -1 if record is None else record, layers,
            potentials, spikes, pattern, collision,
        )
        return VisionOutput(
            potentials=potentials,
            spikes=spikes,
            pattern=pattern,
            collision=collision,
            turning=s.turning.copy(),
            layers=None if record is None else dict(zip(kernels.LAYER_NAMES, layers)),
        )
