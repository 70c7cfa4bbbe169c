"""The batched vision system: the per-frame step, as a function and as a class."""

from __future__ import annotations

import enum
import threading
from typing import NamedTuple

import numpy as np

from neural import kernels, lobula
from neural.coefficients import Coefficients
from neural.params import VisionParams
from neural.state import Scratch, VisionState

__all__ = ["NEURONS", "Pattern", "VisionOutput", "VisionSystem", "step"]

#: Column order of ``VisionOutput.potentials`` and ``.spikes``.
NEURONS = ("LGMD1", "LGMD2", "DSN-R", "DSN-L")


class Pattern(enum.IntEnum):
    """Outcome of the switch (Section II.B)."""

    IRRELEVANT = lobula.IRRELEVANT
    RECESSION = lobula.RECESSION
    LOOMING = lobula.LOOMING
    TRANSLATION_RIGHT = lobula.TRANSLATION_RIGHT
    TRANSLATION_LEFT = lobula.TRANSLATION_LEFT


class VisionOutput(NamedTuple):
    """What one frame gives, per robot; fresh arrays every frame."""

    potentials: np.ndarray  # (n, 4) float64, columns as NEURONS
    spikes: np.ndarray  # (n, 4) int64, spikes this frame (Eq. 10)
    pattern: np.ndarray  # (n,) int64, values of Pattern
    collision: np.ndarray  # (n,) bool, Eq. 11 confirmed this frame
    turning: np.ndarray  # (n,) float64, TR' of Eq. 12
    layers: dict | None = None  # maps of the recorded robot, keys kernels.LAYER_NAMES


# The kernel arguments of recently used params, by identity: a VisionParams
# is frozen, and building its coefficients takes longer than a frame's step.
_KERNEL_COEFFICIENTS: dict[int, tuple[VisionParams, tuple]] = {}
_REMEMBERED = 64

_F64, _I64, _BOOL = np.dtype(np.float64), np.dtype(np.int64), np.dtype(np.bool_)

# The layers argument when no robot is recorded: never written.
_NO_LAYERS = np.zeros((len(kernels.LAYER_NAMES), 1, 1), np.float32)


def _kernel_coefficients(params: VisionParams) -> tuple:
    entry = _KERNEL_COEFFICIENTS.get(id(params))
    if entry is None or entry[0] is not params:
        if not isinstance(params, VisionParams):
            raise ValueError(f"params must be a VisionParams, got {type(params).__name__}")
        entry = (params, tuple(Coefficients.of(params)))
        if len(_KERNEL_COEFFICIENTS) >= _REMEMBERED:
            del _KERNEL_COEFFICIENTS[next(iter(_KERNEL_COEFFICIENTS))]
        _KERNEL_COEFFICIENTS[id(params)] = entry
    return entry[1]


# A work space for each frame size, per thread: nothing in it carries over
# between calls, and threads run the kernel at once (it releases the GIL).
_SCRATCH = threading.local()


def _kernel_scratch(height: int, width: int) -> tuple:
    try:
        spaces = _SCRATCH.by_size
    except AttributeError:
        spaces = _SCRATCH.by_size = {}
    scratch = spaces.get((height, width))
    if scratch is None:
        scratch = spaces[(height, width)] = tuple(Scratch.zeros(height, width))
    return scratch


def _checked_frames(frames, shape) -> np.ndarray:
    frames = np.asarray(frames)
    if frames.shape != shape:
        raise ValueError(f"frames must have shape {shape}, got {frames.shape}")
    if frames.dtype == np.uint8:
        return np.ascontiguousarray(frames)
    if frames.dtype.kind != "f":
        raise ValueError(f"frames must be uint8 or float in [0, 255], got dtype {frames.dtype}")
    low, high = float(frames.min(initial=0.0)), float(frames.max(initial=0.0))
    if not (0.0 <= low and high <= 255.0):  # NaN fails here too
        raise ValueError(f"frames must be finite, uint8 or float in [0, 255], got values "
                         f"in [{low:g}, {high:g}]")
    return np.ascontiguousarray(frames, dtype=np.float32)


def step(params: VisionParams, state: VisionState, frames,
         record: int | None = None) -> tuple[VisionState, VisionOutput]:
    """Advance ``state`` (``VisionState.zeros(params, n, H, W)``) by one frame.

    frames: (n, H, W), uint8 or float in [0, 255]. ``record``: a robot index
    whose layer maps (kernels.LAYER_NAMES) the output carries.

    The state is advanced in place: the returned state is ``state`` itself,
    its arrays moved on by one frame (``state.copy()`` first keeps the old
    one). The output's arrays are new. ``VisionSystem.step`` is this call.
    """
    shape = state.luminance.shape
    frames = _checked_frames(frames, shape)
    n, height, width = shape
    if record is not None and not (0 <= record < n):
        raise ValueError(f"record must be a robot index in [0, {n}), got {record!r}")
    potentials = np.zeros((n, 4), np.float64)
    spikes = np.zeros((n, 4), np.int64)
    pattern = np.zeros(n, np.int64)
    collision = np.zeros(n, np.bool_)
    layers = (np.zeros((len(kernels.LAYER_NAMES), height, width), np.float32)
              if record is not None else _NO_LAYERS)
    _run_kernel(params, state, frames, -1 if record is None else record, layers,
                (potentials, spikes, pattern, collision), _STATE_MISFIT)
    output = VisionOutput(
        potentials=potentials,
        spikes=spikes,
        pattern=pattern,
        collision=collision,
        turning=state.turning.copy(),
        layers=None if record is None else dict(zip(kernels.LAYER_NAMES, layers)),
    )
    return state, output


_STATE_MISFIT = ("state does not fit params: make it with VisionState.zeros(params, n, height, "
                 "width)")
_OUTPUTS_MISFIT = ("the outputs must fit {n} robots: potentials and spikes ({n}, 4), pattern and "
                   "collision ({n},)")


def _luminance(state, frames):
    """-> the frames as the kernel takes them, and the L(t-1) they go with.

    A float frame moves L(t-1) to ``luminance_float`` (exactly: it holds
    gray levels 0-255), where it stays until every robot is reset, as it may
    then hold levels between the integers: later uint8 frames go in as
    float32 (exactly too)."""
    if frames.dtype == np.uint8:
        if state.takes_float[0]:
            return frames.astype(np.float32), state.luminance_float
        return frames, state.luminance
    if not state.takes_float[0]:
        np.copyto(state.luminance_float, state.luminance)
        state.takes_float[0] = True
    return frames, state.luminance_float


def _run_kernel(params, state, frames, record, layers, outputs, misfit):
    """kernels.vision_step on plain tuples (see there); ``misfit``: the one-line
    error for arguments whose shapes disagree, ``{n}`` the robots."""
    n, height, width = state.luminance.shape
    frames, luminance = _luminance(state, frames)
    try:
        kernels.vision_step(_kernel_coefficients(params), state[:], luminance,
                            _kernel_scratch(height, width), frames, record, layers, *outputs)
    except ValueError:
        raise ValueError(misfit.format(n=n)) from None


def _positive_int(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive int, got {value!r}")
    return int(value)


class VisionSystem:
    """LGMD1, LGMD2, DSN-R and DSN-L plus the switch, for ``n_robots`` at once:
    a VisionParams and the VisionState it advances with :func:`step`.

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
        _kernel_coefficients(params)  # a params the kernels cannot take fails here
        _kernel_scratch(self.height, self.width)  # made now, not on the first frame
        self.state = VisionState.zeros(params, self.n_robots, self.height, self.width)

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.n_robots, self.height, self.width)

    def reset(self, robots=None) -> None:
        """Forget the past: of every robot, or of the robots indexed by ``robots``."""
        self.state.clear(slice(None) if robots is None else robots)
        if robots is None:
            self.state.history_position[0] = 0
            self.state.persistence_slot[0] = 0
            self.state.takes_float[0] = False

    def step(self, frames, record: int | None = None) -> VisionOutput:
        """Advance one frame. ``record``: a robot index whose layer maps to return."""
        self.state, output = step(self.params, self.state, frames, record)
        return output

    def step_into(self, frames, potentials, spikes, pattern, collision) -> None:
        """:meth:`step` with the outputs written into the caller's arrays:
        potentials (n, 4) float64, spikes (n, 4) int64, pattern (n,) int64,
        collision (n,) bool, C-contiguous (rows of larger arrays will do);
        TR' is ``state.turning``. For a loop that gathers many systems' outputs
        in one place; frames as :meth:`step` takes them."""
        frames = _checked_frames(frames, self.state.luminance.shape)
        for name, array, dtype in (("potentials", potentials, _F64), ("spikes", spikes, _I64),
                                   ("pattern", pattern, _I64), ("collision", collision, _BOOL)):
            # another dtype would make numba compile the kernel afresh, not fail
            if not (isinstance(array, np.ndarray) and array.dtype == dtype
                    and array.flags.c_contiguous):
                raise ValueError(f"{name} must be a C-contiguous {dtype} array")
        _run_kernel(self.params, self.state, frames, -1, _NO_LAYERS,
                    (potentials, spikes, pattern, collision), _OUTPUTS_MISFIT)
