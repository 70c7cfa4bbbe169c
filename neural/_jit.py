"""The one place where the project's numba compilation flags live."""

from numba import njit

__all__ = ["FASTMATH", "ORDERED_FASTMATH", "kernel", "ordered_kernel"]

# Reassociation and contraction let LLVM vectorise the convolutions and the
# lobula sums; 'nnan' and 'ninf' are left out so that a NaN or an infinity in
# the input stays visible instead of being optimised away.
FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})

# The same without 'reassoc', for loops whose sums must keep their written
# order: with 'reassoc' LLVM picks the order per compilation, and a kernel
# called from another exists twice, compiled alone and as a copy inside its
# caller; a fresh process runs the first, a process that loads the caller
# from numba's disk cache the second. Both must give the same bits
# (tests/test_runs_arena.py, ..._compiled_afresh_or_loaded_from_the_cache).
ORDERED_FASTMATH = FASTMATH - {"reassoc"}


def kernel(function):
    """Compile a hot-path function: cached on disk, fastmath as above."""
    return njit(cache=True, fastmath=set(FASTMATH), nogil=True)(function)


def ordered_kernel(function):
    """:func:`kernel` for a function whose sums must keep their written order."""
    return njit(cache=True, fastmath=set(ORDERED_FASTMATH), nogil=True)(function)
