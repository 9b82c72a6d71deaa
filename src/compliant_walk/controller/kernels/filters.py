"""First-order low-pass filters for the controller's noisy inputs (a kernel).

    y_k = y_{k-1} + alpha (x_k - y_{k-1}),   alpha = dt / (tau + dt)

tau = 0 gives alpha = 1 (no filtering). Used on the gyro, the swing leg's reference anchor
and the touchdown observer's force estimate.
"""

from __future__ import annotations

from compliant_walk.controller.kernels.jit import kernel


def alpha_of(time_constant_s: float, period_s: float) -> float:
    """The per-cycle gain of a first-order low-pass of time constant ``time_constant_s`` [s]."""
    return period_s / (time_constant_s + period_s)


@kernel("void(f8[:], f8[:], f8)", writes=("state",))
def low_pass(state, x, alpha):
    """``state += alpha (x - state)`` in place, element by element."""
    for i in range(state.shape[0]):
        state[i] += alpha * (x[i] - state[i])
