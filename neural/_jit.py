"""The one place where the project's numba compilation flags live."""

from numba import njit

__all__ = ["FASTMATH", "ORDERED_FASTMATH", "kernel", "ordered_kernel"]

# Reassociation and contraction let LLVM vectorise the convolutions and the
# lobula sums; 'nnan' and 'ninf' are left out so that a NaN or an infinity in
# the input stays visible instead of being optimised away.
FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})

# The same without 'reassoc', for loops with no reduction to vectorise:
# there, 'reassoc' would let LLVM pick a summation order per compilation, and
# a fresh compile and a load from the disk cache must give the same bits
# (tests/test_runs_arena.py, ..._compiled_afresh_or_loaded_from_the_cache).
ORDERED_FASTMATH = FASTMATH - {"reassoc"}


def kernel(function):
    """Compile a hot-path function: cached on disk, fastmath as above."""
    return njit(cache=True, fastmath=set(FASTMATH), nogil=True)(function)


def ordered_kernel(function):
    """:func:`kernel` for a function whose sums must keep their written order."""
    return njit(cache=True, fastmath=set(ORDERED_FASTMATH), nogil=True)(function)
