"""The contact schedule and the force distribution (1c): corner bounds, the QP, its kernels."""
