"""Dynamic gait: the CoP's range on the support about the VRP, per axis, for the predictions of
stepping to recover (step_recovery.touchdown_dcm_error) and step timing (step_timing.touchdown_timing)."""

from __future__ import annotations

from compliant_walk.controller.kernels.jit import kernel

N_CORNERS = 8


@kernel("UniTuple(f8, 2)(f8[:, :], b1[:], i8, f8, f8)")
def support_clip(corners, supporting, axis, vrp_m, margin_m):
    """The CoP's range along ``axis`` (0: x, 1: y of G) about the VRP at ``vrp_m`` [m] that the
    ``supporting`` corners of ``corners`` (8, 3) [m, G] allow, shrunk by ``margin_m`` at each
    end: (lo, hi) [m] from the VRP; (0, 0) with no support, the middle where the margin leaves none."""
    lo, hi = 1e300, -1e300
    for k in range(N_CORNERS):
        if supporting[k]:
            lo, hi = min(lo, corners[k, axis]), max(hi, corners[k, axis])
    if hi < lo:  # no support: nothing to clip to
        lo, hi = vrp_m, vrp_m
    lo, hi = lo - vrp_m + margin_m, hi - vrp_m - margin_m
    if hi < lo:
        lo = hi = 0.5 * (lo + hi)
    return lo, hi
