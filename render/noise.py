"""Sensor noise: one fixed table of unit-variance values, read at keyed offsets.

Each row of a view reads ``width`` consecutive entries of the table, from an
offset hashed from (noise key, observer index, row); so a pixel's noise
depends only on (noise key, observer index, pixel index), and a frame costs
one hash a row instead of one a pixel (a 64-bit hash a pixel would be half
the time of a noisy 4-robot frame). Entries are Irwin-Hall(4) variates from the
bytes of a hash of their index, in int8 steps of 1 / NOISE_STEPS.
"""

import numpy as np
from numba import njit

from render.hashing import _splitmix

__all__ = ["DEPENDENCIES", "DEPENDENCY_DIGEST", "NOISE_STEPS", "TABLE_BITS", "noise_table",
           "row_offset"]

#: The modules whose code or constants the disk cache of :func:`_fill` holds:
#: numba keys that cache on this file alone (numba issue 1833), so this file
#: carries their digest, and an edit to one of them changes it too
#: (tests/test_kernel_caches.py fails until DEPENDENCY_DIGEST is set anew).
DEPENDENCIES = ("hashing",)
DEPENDENCY_DIGEST = "d50ffb1319654db0"

#: log2 of the number of row offsets: two rows of noise share a run of
#: entries for a given shift with probability 2**-TABLE_BITS.
TABLE_BITS = 18
#: Table entries are round(NOISE_STEPS * z), z unit-variance, |z| <= 3.45.
NOISE_STEPS = 32

_SHIFT = np.uint64(64 - TABLE_BITS)
_BYTE = np.uint64(0xFF)
_TABLE_SEED = np.uint64(0x5EED5EED5EED5EED)
_BYTES_MEAN = 510.0  # of the sum of four uniform bytes
_BYTES_STD = (4.0 * (256.0**2 - 1.0) / 12.0) ** 0.5


def noise_table(width: int) -> np.ndarray:
    """The int8 table, long enough for a row of ``width`` pixels at any offset."""
    table = np.empty((1 << TABLE_BITS) + int(width), dtype=np.int8)
    _fill(table)
    return table


@njit(cache=True)
def _fill(table):
    for entry in range(table.shape[0]):
        hashed = _splitmix(_TABLE_SEED ^ np.uint64(entry))
        total = (
            (hashed & _BYTE) + ((hashed >> np.uint64(8)) & _BYTE)
            + ((hashed >> np.uint64(16)) & _BYTE) + ((hashed >> np.uint64(24)) & _BYTE)
        )  # fmt: skip
        variate = (float(total) - _BYTES_MEAN) / _BYTES_STD  # unit variance
        table[entry] = np.int8(np.floor(NOISE_STEPS * variate + 0.5))


@njit(cache=True)
def row_offset(view_key, row):
    """Where in the table a row's noise starts (view_key: hash of noise key and observer)."""
    return np.int64(_splitmix(view_key ^ np.uint64(row)) >> _SHIFT)
