"""One module per QP solver behind :func:`humanoid_rmpc.control.qp.make_backend`."""
