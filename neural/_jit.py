"""The one place where the project's numba compilation flags live."""

from numba import njit

__all__ = ["FASTMATH", "ORDERED_FASTMATH", "kernel", "ordered_kernel"]

# Reassociation and contraction let LLVM vectorise the convolutions and the
# lobula sums (about 3x); 'nnan' and 'ninf' are left out so that a NaN or an
# infinity in the input stays visible instead of being optimised away.
FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})

# The same without 'reassoc', for loops with no reduction to vectorise. With
# 'reassoc', the fused lamina's sums came out in one order when vision_step
# was compiled in the running process and in another when it was loaded from
# the disk cache: the first run after a fresh install gave other trials than
# every later run. tests/test_neural_kernels.py compares the two.
ORDERED_FASTMATH = FASTMATH - {"reassoc"}


def kernel(function):
    """Compile a hot-path function: cached on disk, fastmath as above."""
    return njit(cache=True, fastmath=set(FASTMATH), nogil=True)(function)


def ordered_kernel(function):
    """:func:`kernel` for a function whose sums must keep their written order."""
    return njit(cache=True, fastmath=set(ORDERED_FASTMATH), nogil=True)(function)
