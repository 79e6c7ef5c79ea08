"""Arrays on a fixed memory alignment, for the buffers handed to the compiled libraries.

Eigen (inside Pinocchio and ProxSuite) vectorises a reduction from the first address aligned to
its packet size and treats the elements before it one by one, so the order of its additions,
and with it the last bit of a sum, follows where numpy happened to place the array. Buffers
allocated here start on a 64-byte boundary, so a run is the same to the bit from one process to
the next.
"""

from __future__ import annotations

import numpy as np

ALIGNMENT = 64  # [bytes] a cache line, a multiple of every SIMD width in use


def aligned_zeros(shape, dtype=float) -> np.ndarray:
    """``np.zeros(shape, dtype)`` whose data starts on an ``ALIGNMENT``-byte boundary."""
    dtype = np.dtype(dtype)
    count = int(np.prod(shape, dtype=np.int64))
    raw = np.zeros(count * dtype.itemsize + ALIGNMENT, dtype=np.uint8)
    offset = -raw.ctypes.data % ALIGNMENT
    return raw[offset : offset + count * dtype.itemsize].view(dtype).reshape(shape)


def aligned_full(shape, value: float, dtype=float) -> np.ndarray:
    out = aligned_zeros(shape, dtype)
    out[...] = value
    return out
