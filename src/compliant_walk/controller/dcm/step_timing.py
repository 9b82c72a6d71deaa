"""Dynamic gait: step-timing adaptation, when to touch down so the capture foothold is reachable.

Stepping to recover (step_recovery.py) lands the swing foot e_td off its planned foothold,
e_td the DCM error predicted at the planned touchdown. With the stance ankle's CoP clipped
to the sole the error grows like e^(omega t) (e' = omega (e - c(e))), so the longer the swing
lasts the farther the foot must go; past the leg's limits (recovery_max_step_m, the widths)
the foothold is clipped and the error the next double support inherits keeps growing. An
earlier touchdown, at T' < T, needs only e(T'): the timing and the foothold are chosen
together, as in step-timing adaptation (Khadiv et al., IEEE T-RO 2020, with the DCM offset
at touchdown taken as the plan's own), here by a scan of the touchdown time instead of a QP:

    e(t) integrated from now on the prediction's Euler grid; at each grid time t in
    [earliest, T] the foothold's shift from the planned one, e(t) less a deadband per axis,
    is compared with the box the kinematic limits allow (in the heading frame); the chosen
    touchdown is the latest t whose shift fits, else the t where it leaves the box least.

:func:`touchdown_timing` is the scan, one kernel call, made only when the foothold the planned
touchdown needs is out of reach (StepRecovery.update). The swing then lands by the chosen
time (swing/retarget.py, ``land_by``) and the sequencer's clock is advanced to it (a negative
:class:`~compliant_walk.controller.interface.gait.Hold`, HoldReason.STEP_TIMING).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import DCM_REFERENCE
from compliant_walk.controller.dcm.dcm_regulator import DCM_LAW
from compliant_walk.controller.dcm.support_extent import support_clip
from compliant_walk.controller.kernels.jit import kernel

EULER_STEP_S = 0.005  # the prediction's integration step [s] (step_recovery's)


@kernel("f8(law, reference, f8[:, :], b1[:], f8, f8, f8[:, :], f8, f8, f8[:])", writes=("out",),
        records={"law": DCM_LAW, "reference": DCM_REFERENCE})
def touchdown_timing(law, reference, corners, supporting, remaining_s, earliest_s, box, heading_rad, band_m, out):
    """Scan the touchdown time: ``remaining_s`` [s] the planned time to touchdown, ``earliest_s``
    [s] the earliest (both from now); ``box`` (2, 2): rows lo and hi, the foothold's shift from the
    planned one the limits allow [m, in the heading frame of yaw ``heading_rad`` in G]; ``band_m`` the deadband
    per axis. ``law``, ``reference``, ``corners`` and ``supporting``: as step_recovery.touchdown_dcm_error.
    Writes ``out`` (3,): the chosen time to touchdown [s] and the DCM error predicted then (x, y
    [m, G]); returns how far its shift lies outside the box [m] (0: it fits)."""
    w, ref = law[0], reference[0]
    omega, gain, ki, margin = w.omega, w.gain, w.ki, w.margin
    n = max(1, int(math.ceil(remaining_s / EULER_STEP_S)))
    h = max(remaining_s, 0.0) / n
    clip_lo = np.empty(2)
    clip_hi = np.empty(2)
    e = np.empty(2)
    bias = np.empty(2)
    for i in range(2):
        clip_lo[i], clip_hi[i] = support_clip(corners, supporting, i, ref.vrp[i], margin)
        e[i] = w.xi[i] - ref.xi[i]
        bias[i] = ki * w.integral[i] / omega
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    best_k, best_excess, fits = -1, 1e300, False
    for k in range(n + 1):
        if k > 0:
            for i in range(2):
                cop = min(max(e[i] * (1.0 + gain / omega) + bias[i], clip_lo[i]), clip_hi[i])
                e[i] += h * omega * (e[i] - cop)
        if k * h < earliest_s - 1e-9:
            continue
        m0 = e[0] - min(max(e[0], -band_m), band_m)
        m1 = e[1] - min(max(e[1], -band_m), band_m)
        mx, my = c * m0 + s * m1, -s * m0 + c * m1
        dx = max(box[0, 0] - mx, 0.0, mx - box[1, 0])
        dy = max(box[0, 1] - my, 0.0, my - box[1, 1])
        excess = math.sqrt(dx * dx + dy * dy)
        if excess <= 1e-9:
            fits, best_k, best_excess = True, k, 0.0
            out[0], out[1], out[2] = k * h, e[0], e[1]
        elif not fits and excess < best_excess:
            best_k, best_excess = k, excess
            out[0], out[1], out[2] = k * h, e[0], e[1]
    if best_k < 0:  # earliest past the planned touchdown: the planned one
        out[0], out[1], out[2] = remaining_s, e[0], e[1]
        best_excess = 0.0
    return best_excess
