"""Counter-based random numbers: a pure function of integer keys, no state.

A value depends only on its keys, so a pixel's noise or a texture cell's gray
level does not change when the batch or the draw order changes.
"""

import numpy as np
from numba import njit

__all__ = ["hash3", "unit_uniform", "as_key"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MUL1 = np.uint64(0xBF58476D1CE4E5B9)
_MUL2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_KEY_MASK = (1 << 64) - 1


def as_key(value) -> np.uint64:
    """Any Python int (negative or large) as a 64-bit key."""
    return np.uint64(int(value) & _KEY_MASK)


@njit(cache=True)
def _splitmix(z):
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _MUL1
    z = (z ^ (z >> _S27)) * _MUL2
    return z ^ (z >> _S31)


@njit(cache=True)
def hash3(a, b, c):
    """64-bit hash of three uint64 keys (splitmix64 chained)."""
    return _splitmix(_splitmix(_splitmix(a) ^ b) ^ c)


@njit(cache=True)
def unit_uniform(hashed):
    """Uniform in [0, 1) from the top 53 bits of a hash."""
    return float(hashed >> _S11) * (1.0 / 9007199254740992.0)
