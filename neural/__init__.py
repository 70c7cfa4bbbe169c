"""The synthetic neural vision system: LGMD1, LGMD2, DSN-R, DSN-L and the switch.

Fu, Hu, Liu & Yue, Section II. Imports numpy and numba only.

``step(params, state, frames) -> (state, output)`` advances a ``VisionState``
by one frame; ``VisionSystem`` holds the params and the state and calls it.
"""

from neural._target import configure as _configure

_configure()  # the kernels' CPU target, before any kernel module is imported

from neural.coefficients import Coefficients
from neural.params import (
    COMPARISONS,
    MODELS,
    DsnParams,
    LaminaParams,
    LgmdParams,
    MedullaParams,
    RecognitionParams,
    RetinaParams,
    VisionParams,
    with_overrides,
)
from neural.state import Scratch, VisionState
from neural.system import NEURONS, Pattern, VisionOutput, VisionSystem, step

__all__ = [
    "COMPARISONS",
    "MODELS",
    "NEURONS",
    "Coefficients",
    "DsnParams",
    "LaminaParams",
    "LgmdParams",
    "MedullaParams",
    "Pattern",
    "RecognitionParams",
    "RetinaParams",
    "Scratch",
    "VisionOutput",
    "VisionParams",
    "VisionState",
    "VisionSystem",
    "step",
    "with_overrides",
]
