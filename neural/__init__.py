"""The synthetic neural vision system: LGMD1, LGMD2, DSN-R, DSN-L and the switch.

Fu, Hu, Liu & Yue, Section II. Imports numpy and numba only.
"""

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
from neural.system import NEURONS, Pattern, VisionOutput, VisionState, VisionSystem

__all__ = [
    "COMPARISONS",
    "MODELS",
    "NEURONS",
    "DsnParams",
    "LaminaParams",
    "LgmdParams",
    "MedullaParams",
    "Pattern",
    "RecognitionParams",
    "RetinaParams",
    "VisionOutput",
    "VisionParams",
    "VisionState",
    "VisionSystem",
    "with_overrides",
]
