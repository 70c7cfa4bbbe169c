"""The one place where the project's numba compilation flags live."""

from numba import njit

__all__ = ["FASTMATH", "kernel"]

# Reassociation and contraction let LLVM vectorise the convolutions and the
# lobula sums (about 3x); 'nnan' and 'ninf' are left out so that a NaN or an
# infinity in the input stays visible instead of being optimised away.
FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})


def kernel(function):
    """Compile a hot-path function: cached on disk, fastmath as above."""
    return njit(cache=True, fastmath=set(FASTMATH), nogil=True)(function)
