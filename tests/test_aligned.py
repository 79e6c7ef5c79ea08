"""Buffers handed to Eigen start on a 64-byte boundary, whatever numpy's allocator returns."""

import numpy as np
import pytest

from humanoid_rmpc.aligned import ALIGNMENT, aligned_full, aligned_zeros


@pytest.mark.parametrize("shape", [1, 7, 36, (5, 3), (67, 36)])
@pytest.mark.parametrize("dtype", [float, np.float32, np.intc])
def test_aligned_zeros_is_zeros_on_the_boundary(shape, dtype):
    for _ in range(8):  # successive allocations land at different addresses
        a = aligned_zeros(shape, dtype)
        assert a.ctypes.data % ALIGNMENT == 0
        assert a.shape == np.zeros(shape).shape and a.dtype == np.dtype(dtype)
        assert a.flags.c_contiguous and a.flags.writeable and not a.any()


def test_aligned_full_and_the_qp_buffers():
    from humanoid_rmpc.control.qp_proxsuite import NO_BOUND, DenseQp

    a = aligned_full((4, 3), -2.5)
    assert a.ctypes.data % ALIGNMENT == 0 and np.all(a == -2.5)
    qp = DenseQp(5, 2, 3)
    for buffer in (qp.H, qp.g, qp.rows, qp.lower, qp.upper):
        assert buffer.ctypes.data % ALIGNMENT == 0
    np.testing.assert_array_equal(qp.lower, [0, 0, -NO_BOUND, -NO_BOUND, -NO_BOUND])
    np.testing.assert_array_equal(qp.upper, [0, 0, NO_BOUND, NO_BOUND, NO_BOUND])
