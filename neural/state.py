"""What carries over between frames (``VisionState``), the work space of a
frame's step (``Scratch``), and the layout that the kernels index.

Both are NamedTuples of arrays, which numba takes as arguments: the tuples
are immutable, their arrays are what the kernels advance in place.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from neural._jit import kernel
from neural.params import VisionParams

__all__ = [
    "DSN_CHAINS",
    "DSN_MAP",
    "FAST_RE",
    "FAST_RI",
    "F_OFF",
    "F_ON",
    "N_PADDED",
    "N_PLANES",
    "PADDED_E",
    "PADDED_I",
    "PADDED_P",
    "RETINA_P",
    "ROWS_E",
    "ROWS_I",
    "S_LGMD1",
    "S_LGMD2",
    "Scratch",
    "VisionState",
    "row_stride",
]


@kernel
def row_stride(width):
    """S, the floats from one row to the next in ``Scratch.planes``,
    ``Scratch.lateral``, ``VisionState.adaptation`` and ``.delayed``: a
    multiple of 8 (LLVM's vector width for float32) with at least one column
    beyond the image.

    The fused lamina then runs over whole rows with no scalar remainder
    (which costs about as much a pixel as a vector does for 8), leaving in
    the extra columns values that nothing reads; D' never writes its extra
    columns, which stay the zero padding of W_l (Eq. 7) for medulla.lateral_rows.
    """
    return (width // 8 + 1) * 8


#: Radii of W_e and W_i (the defaults, 5 x 5 and 9 x 9) up to which the lamina
#: runs its fused one-pass loops; larger kernels take the tap-by-tap loops.
FAST_RE, FAST_RI = 2, 4

# Planes of Scratch.planes, (N_PLANES, H, row_stride(W)), one robot at a time:
# P (Eq. 1) and P * the horizontal halves of W_e, W_i (Eq. 2), for the
# general lamina only; F_on, F_off (Eq. 6); the two S maps (Eq. 8) and the
# DSN map (Eq. 9), for a recorded robot only.
RETINA_P, ROWS_E, ROWS_I, F_ON, F_OFF, S_LGMD1, S_LGMD2, DSN_MAP = range(8)
N_PLANES = 8

# Planes of Scratch.padded, (N_PADDED, H + 2 FAST_RI, W + 2 FAST_RI), for
# the fused lamina: P (Eq. 1), and P * the vertical halves of W_e, W_i
# (Eq. 2). The FAST_RI-wide borders of P are the convolutions' zero padding,
# never written; the other two planes' borders are the zeros they give.
PADDED_P, PADDED_E, PADDED_I = range(3)
N_PADDED = 3

#: Rows whose Eq. 9 sums medulla.dsn_sum runs side by side (Scratch.terms).
DSN_CHAINS = 8


class Scratch(NamedTuple):
    """Work space of one frame's step; nothing in it carries over, except the
    zero borders of ``padded`` and the zero rows of ``lateral``."""

    planes: np.ndarray  # (N_PLANES, H, row_stride(W)) float32
    # the horizontal halves of W_l * D'_on, W_l * D'_off (Eq. 7) in rows 1 .. H,
    # between zero rows: the rows above and below a row are then at fixed
    # offsets at the image's edges too, which lets LLVM check the planes for
    # overlap once for the image, not once a row (medulla.lgmd_rows)
    lateral: np.ndarray  # (2, H + 2, row_stride(W)) float32
    padded: np.ndarray  # (N_PADDED, H + 2 FAST_RI, W + 2 FAST_RI) float32
    terms: np.ndarray  # (DSN_CHAINS, row_stride(W)) float32, Eq. 9's terms of a few rows

    @classmethod
    def zeros(cls, height: int, width: int) -> Scratch:
        border = 2 * FAST_RI
        return cls(planes=np.zeros((N_PLANES, height, row_stride(width)), np.float32),
                   lateral=np.zeros((2, height + 2, row_stride(width)), np.float32),
                   padded=np.zeros((N_PADDED, height + border, width + border), np.float32),
                   terms=np.zeros((DSN_CHAINS, row_stride(width)), np.float32))


class VisionState(NamedTuple):
    """Everything that carries over between frames, batched over robots.

    L(t-1) of uint8 frames is kept as uint8 (a quarter of the bytes to move);
    once the state takes a float frame it keeps L(t-1) as float32 in
    ``luminance_float`` until every robot is reset (``takes_float``).
    """

    luminance: np.ndarray  # (n, H, W) uint8, L(t-1) (Eq. 1) of uint8 frames
    luminance_float: np.ndarray  # (n, H, W) float32, L(t-1) once takes_float
    takes_float: np.ndarray  # (1,) bool, L(t-1) is in luminance_float
    persistence: np.ndarray  # (n, N_i, H, W) float32, P(t-1) .. P(t-N_i) (Eq. 1), a ring
    # the next two: rows of S = row_stride(W) floats, the image in the first W
    adaptation: np.ndarray  # (n, 3, H, S) float32, B(t-1) (Eq. 3), D_on, D_off (Eq. 5)
    delayed: np.ndarray  # (n, 2, H, S) float32, D'_on, D'_off (Eq. 7)
    primed: np.ndarray  # (n,) bool, a frame has been seen
    spike_history: np.ndarray  # (n, N_t, 4) int64, spikes of the last N_t frames (Eq. 11)
    history_position: np.ndarray  # (1,) int64, the present frame's row in spike_history
    persistence_slot: np.ndarray  # (1,) int64, P(t)'s plane in persistence (lamina.retina)
    turning: np.ndarray  # (n,) float64, TR' (Eq. 12)

    @classmethod
    def zeros(cls, params: VisionParams, n: int, height: int, width: int) -> VisionState:
        """The state of ``n`` robots that have seen nothing yet."""
        f32 = np.float32
        return cls(
            luminance=np.zeros((n, height, width), np.uint8),
            luminance_float=np.zeros((n, height, width), f32),
            takes_float=np.zeros(1, np.bool_),
            persistence=np.zeros((n, params.retina.persistence_frames, height, width), f32),
            adaptation=np.zeros((n, 3, height, row_stride(width)), f32),
            delayed=np.zeros((n, 2, height, row_stride(width)), f32),
            primed=np.zeros(n, np.bool_),
            spike_history=np.zeros((n, params.recognition.window_frames, 4), np.int64),
            history_position=np.zeros(1, np.int64),
            persistence_slot=np.zeros(1, np.int64),
            turning=np.zeros(n, np.float64),
        )

    def copy(self) -> VisionState:
        """A state of its own, equal to this one."""
        return VisionState(*(array.copy() for array in self))

    def clear(self, robots=slice(None)) -> None:
        """Forget the past of the robots indexed by ``robots`` (the ring position
        and ``takes_float`` are shared: see ``VisionSystem.reset``)."""
        for array in (self.luminance, self.luminance_float, self.persistence, self.adaptation,
                      self.delayed, self.primed, self.spike_history, self.turning):
            array[robots] = 0
