"""Dynamic gait: the DCM law, whose output is the desired ground applied force f_P of (1b).

With the measured DCM xi = x + xd / omega (x the estimated CoM, xd its velocity relative to
the loaded corners, so the trunk's unmeasured velocity cancels) and the reference xi_ref,
xi_dot_ref of :mod:`compliant_walk.controller.dcm.dcm_plan`:

    e     = xi - xi_ref,   I += dt (e - I / leak)                        (I bounded, leaky)
    p_cmd = xi + (k e + k_i I - xi_dot_ref) / omega                      (the commanded CoP)
    f_z   = m (g + Kp_z (z_d - z) - Kd_z zd)                            (height control)
    f_xy  = f_z (x - p_cmd) / h                                         (h: CoM height over the CoP)

which is f_P = m omega^2 (x - p_cmd) + m g e_z at h = z_c. With xi_dot = omega (xi - p) the
DCM error then obeys e' = -k e - k_i I (k_i = 0: it decays as exp(-k t)); the integral takes
out the steady lag the LIP model leaves (docs/design.md, "Dynamic walking (DCM)"). f_P passes the
regulator's low-pass (``force_filter_s``) and the weight estimate's vertical correction
(controller/estimation/model_error.py; its horizontal integral is not used here), and the CoP it
implies is clipped to the support polygon (the hull of the supporting corners, shrunk by
``CLIP_MARGIN_M``): the force distribution (1c) and the torques (1d) then run unchanged.

The swing leg's moment: a swing leg accelerating below the CoM needs a moment k_dot about it
(controller/swing/swing_momentum.py) that the pendulum's CoP does not give. The CoP handed to the
distribution is shifted by s = (-k_dot_y, k_dot_x) / f_z, so the ground gives that moment, while
f_xy still follows the law's CoP: f_xy = f_z (x - (p - s)) / h. The clip applies to the shifted
CoP, the one the ground must realise (a swing's moment takes part of the sole from the law).

A known external force F on the robot (:meth:`DcmRegulator.known_force`: a tether's load cell, a
payload; the push-limit experiment's oracle) is taken from the ground force after the low-pass,
f_P - F, so the CoM accelerates as the law asks (its CoP moves by F / (m omega^2) at once).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import DCM_REFERENCE
from compliant_walk.controller.dcm.support_velocity import standing_support_motion
from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE, KinematicState
from compliant_walk.controller.estimation.model_error import MODEL_ERROR, ModelErrorEstimate, correct_f_p
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype

CLIP_MARGIN_M = 0.01  # the commanded CoP stays this far inside the support polygon [m]
# the law's record (kernels/records.py): its gains, fixed at construction, then its state across
# cycles and what it computed last cycle
DCM_LAW = record_dtype(
    ("gain", "f8"),            # k, the DCM error's decay rate [1/s]
    ("omega", "f8"),           # the pendulum's sqrt(g / z_c) [1/s]
    ("com_height", "f8"),      # z_c [m]
    ("mass", "f8"),            # [kg]
    ("gravity", "f8"),         # [m/s^2]
    ("kp_z", "f8"),            # the height gains [1/s^2]
    ("kd_z", "f8"),            # [1/s]
    ("alpha", "f8"),           # the low-pass's gain per cycle (1: none)
    ("margin", "f8"),          # the CoP's clip margin inside the support polygon [m]
    ("min_fraction", "f8"),    # f_zP kept in [min_fraction, max_fraction] m g
    ("max_fraction", "f8"),
    ("ki", "f8"),              # the integral gain k_i [1/s^2]
    ("leak", "f8"),            # 1 / the integral's leak time [1/s] (0: no leak)
    ("integral_limit", "f8"),  # the integral's bound [m s]
    ("period", "f8"),          # the control period [s]
    ("filtered", "f8", 3),     # last cycle's f_P before the clip [N] (the low-pass's state; f_zP = 0: none yet)
    ("integral", "f8", 3),     # the DCM error's integral [m s] (x, y)
    ("desired", "f8", 3),      # this cycle's CoM for the weight estimate's correction (x, y: the CoM's) [m]
    ("xi", "f8", 3),           # the measured DCM in G [m] (z: the CoM's height)
    ("p_cmd", "f8", 3),        # the commanded CoP before the clip [m] (z: the ground's)
    ("p_clipped", "f8", 3),    # ... and after it [m]
    ("f_p", "f8", 3),          # this cycle's f_P [N]
    ("cop", "f8", 3),          # its CoP from the CoM [m] (z: the ground's depth)
    ("touchdown", "f8", 2),    # the DCM error predicted at touchdown (step_recovery.touchdown_dcm_error) [m, G]
    ("ahead", "f8"),           # exp(omega T) - 1: the measured DCM is taken the loop delay T ahead (0: T = 0)
    ("moment", "f8", 3),       # the swing leg's k_dot about the CoM in G [N m] (SwingLeg writes it; 0: none)
    ("shift", "f8", 2),        # this cycle's CoP shift for that moment (x, y) [m] (below)
    ("known_force", "f8", 3),  # a known external force on the robot in G [N] (known_force; 0: none)
    ("support_vel", "f8", 3),  # last cycle's support velocity in G [m/s] (support_velocity.py; nan: none yet)
    ("agreement", "f8"),       # the support corners' agreement tolerance [m/s] (0: the loads alone weigh)
)
N_CORNERS = 8


class DcmRegulator:
    """The DCM law with its state: last cycle's f_P (the low-pass's) and corner loads."""

    def __init__(self, *, mass_kg: float, gravity_m_s2: float, com_height_m: float, gain_per_s: float,
                 height_gains: tuple[float, float], filter_s: float, period_s: float,
                 integral: tuple[float, float, float] = (0.0, 0.0, 0.1),
                 vertical_fraction: tuple[float, float] = (0.3, 2.5), loop_delay_s: float = 0.0):
        """``com_height_m``: z_c, whence the pendulum's omega = sqrt(g / z_c) [1/s]; ``gain_per_s``: k,
        the DCM error's decay rate [1/s]; ``height_gains``: Kp_z, Kd_z [1/s^2, 1/s];
        ``filter_s``: the low-pass's time constant [s] (0: none); ``integral``: k_i [1/s^2], the
        leak's time constant [s] (0: none) and the bound [m s] of the DCM error's integral;
        ``vertical_fraction``: f_zP's bounds (min, max) in m g; ``loop_delay_s``: the delay [s] of an
        assumed slow actuator (params/loop_budget.loop_delay_s) the DCM is measured that far ahead
        (0: as measured). The support's velocity weighs the loaded corners by their loads alone until
        :meth:`weigh_support_by_agreement` is called."""
        if min(mass_kg, gravity_m_s2, com_height_m, period_s) <= 0.0 or min(gain_per_s, filter_s, loop_delay_s) < 0.0:
            raise ValueError("mass, gravity, CoM height and period must be > 0, gain, filter and loop delay >= 0")
        ki_per_s2, leak_s, integral_limit_m = integral
        self.omega_per_s = math.sqrt(gravity_m_s2 / com_height_m)
        self.law = new_record(DCM_LAW)  # the kernel's gains and state, :data:`DCM_LAW` (f_zP = 0: no f_P yet)
        w = self.law[0]
        w.gain, w.omega, w.com_height, w.mass, w.gravity = gain_per_s, self.omega_per_s, com_height_m, mass_kg, gravity_m_s2
        w.kp_z, w.kd_z = height_gains
        w.alpha = period_s / (filter_s + period_s)
        w.margin = CLIP_MARGIN_M
        w.min_fraction, w.max_fraction = vertical_fraction
        w.ki, w.leak = ki_per_s2, 1.0 / leak_s if leak_s > 0.0 else 0.0
        w.integral_limit, w.period = integral_limit_m, period_s
        w.ahead = math.expm1(self.omega_per_s * loop_delay_s)
        w.support_vel[:] = np.nan  # last cycle's support velocity: none yet
        self.corner_loads = np.ones(N_CORNERS)  # last cycle's vertical corner forces [N]
        self._alpha = float(w.alpha)  # the low-pass's gain as configured (unfiltered restores it)

    def weigh_support_by_agreement(self, tolerance_m_s: float) -> None:
        """From the next cycle, each loaded corner counts in the support's velocity by its load over
        1 + (its horizontal velocity's distance from last cycle's support velocity / ``tolerance_m_s``)^4,
        so a sliding or airborne corner drops out (support_velocity.py); 0: by the loads alone."""
        if not (math.isfinite(tolerance_m_s) and tolerance_m_s >= 0.0):
            raise ValueError(f"the support agreement tolerance must be finite and >= 0 [m/s], got {tolerance_m_s!r}")
        self.law[0].agreement = tolerance_m_s

    def unfiltered(self, on: bool) -> None:
        """``on``: f_P as the law asks for it, without the low-pass (a walk stopped at rest under a
        push, double_support_rest.py: the filter, there for the walk's smooth torques, delays the CoP's
        reaching the sole's edge by about 20 ms); off: the low-pass as configured."""
        self.law[0].alpha = 1.0 if on else self._alpha

    def known_force(self, force_n) -> None:
        """A known external force (3,) [N] on the robot, in G's axes (x, y horizontal, z up), from
        the next cycle until changed; zeros: none. The ground is asked for f_P less it (module doc)."""
        force = np.asarray(force_n, dtype=float)
        if force.shape != (3,) or not np.isfinite(force).all():
            raise ValueError(f"a known force must be 3 finite numbers [N], got {force_n!r}")
        self.law[0].known_force[:] = force

    def update(self, reference: np.ndarray, state: KinematicState, supporting: np.ndarray,
               estimate: ModelErrorEstimate) -> tuple[np.ndarray, np.ndarray]:
        """This cycle's f_P (3,) [N] and CoP (3,) [m, from the CoM] (fresh arrays) from the
        reference of ``dcm_plan.dcm_reference`` (a DCM_REFERENCE record), the estimator's ``state``
        and the model-error estimate; call :meth:`loads_applied` once the corner forces are known."""
        dcm_force(self.law, estimate.record, reference, state.record, self.corner_loads, supporting)
        w = self.law[0]
        return w.f_p.copy(), w.cop.copy()

    @property
    def points(self) -> np.ndarray:
        """(3, 3) last cycle's measured DCM, commanded CoP and clipped CoP, in G [m] (a copy)."""
        w = self.law[0]
        return np.array([w.xi, w.p_cmd, w.p_clipped])

    def loads_applied(self, corner_fz: np.ndarray) -> None:
        """This cycle's (8,) vertical corner forces [N] (kept, not copied)."""
        if corner_fz.shape != (N_CORNERS,):
            raise ValueError(f"corner loads must have shape ({N_CORNERS},), got {corner_fz.shape}")
        self.corner_loads = corner_fz


@kernel("f8(f8[:], f8[:], f8[:])")
def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


@kernel("UniTuple(f8, 2)(f8, f8, f8[:, :], b1[:], f8)")
def clip_to_support(x, y, corners, supporting, margin):
    """The point of the support polygon (the convex hull of the supporting corners' x, y,
    shrunk by ``margin`` [m]) nearest to (x, y) [m]: (x, y) itself when inside."""
    pts = np.empty((N_CORNERS, 2))
    n = 0
    for k in range(N_CORNERS):
        if supporting[k]:
            pts[n, 0], pts[n, 1] = corners[k, 0], corners[k, 1]
            n += 1
    if n < 3:
        return x, y
    for a in range(1, n):  # sort by x, then y (insertion sort: at most 8 points)
        px, py = pts[a, 0], pts[a, 1]
        b = a - 1
        while b >= 0 and (pts[b, 0] > px or (pts[b, 0] == px and pts[b, 1] > py)):
            pts[b + 1, 0], pts[b + 1, 1] = pts[b, 0], pts[b, 1]
            b -= 1
        pts[b + 1, 0], pts[b + 1, 1] = px, py
    hull = np.empty((2 * N_CORNERS, 2))  # Andrew's monotone chain, counter-clockwise
    h = 0
    for a in range(n):
        while h >= 2 and _cross(hull[h - 2], hull[h - 1], pts[a]) <= 1e-12:
            h -= 1
        hull[h, 0], hull[h, 1] = pts[a, 0], pts[a, 1]
        h += 1
    lower = h + 1
    for a in range(n - 2, -1, -1):
        while h >= lower and _cross(hull[h - 2], hull[h - 1], pts[a]) <= 1e-12:
            h -= 1
        hull[h, 0], hull[h, 1] = pts[a, 0], pts[a, 1]
        h += 1
    h -= 1  # the last point repeats the first
    if h < 3:
        return x, y
    normals = np.empty((h, 3))  # inward unit normal and offset of each edge, shrunk by the margin
    for e in range(h):
        dx, dy = hull[(e + 1) % h, 0] - hull[e, 0], hull[(e + 1) % h, 1] - hull[e, 1]
        length = math.hypot(dx, dy)
        nx, ny = -dy / length, dx / length
        normals[e, 0], normals[e, 1], normals[e, 2] = nx, ny, nx * hull[e, 0] + ny * hull[e, 1] + margin
    inside = True
    for e in range(h):
        if normals[e, 0] * x + normals[e, 1] * y < normals[e, 2]:
            inside = False
    if inside:
        return x, y
    shrunk = np.empty((h, 2))  # vertex e: where the shrunk edges e - 1 and e meet
    for e in range(h):
        a1, b1, c1 = normals[e - 1, 0], normals[e - 1, 1], normals[e - 1, 2]
        a2, b2, c2 = normals[e, 0], normals[e, 1], normals[e, 2]
        det = a1 * b2 - a2 * b1
        if abs(det) < 1e-12:
            shrunk[e, 0], shrunk[e, 1] = hull[e, 0], hull[e, 1]
        else:
            shrunk[e, 0], shrunk[e, 1] = (c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det
    best, bx, by = 1e300, x, y
    for e in range(h):
        ax, ay = shrunk[e, 0], shrunk[e, 1]
        ex, ey = shrunk[(e + 1) % h, 0] - ax, shrunk[(e + 1) % h, 1] - ay
        span = ex * ex + ey * ey
        u = 0.0 if span <= 1e-18 else min(max(((x - ax) * ex + (y - ay) * ey) / span, 0.0), 1.0)
        qx, qy = ax + u * ex, ay + u * ey
        d = (qx - x) ** 2 + (qy - y) ** 2
        if d < best:
            best, bx, by = d, qx, qy
    return bx, by


@kernel("void(law, estimate, reference, kinematics, f8[:], b1[:])", writes=("law", "estimate"),
        records={"law": DCM_LAW, "estimate": MODEL_ERROR, "reference": DCM_REFERENCE, "kinematics": KINEMATIC_STATE})
def dcm_force(law, estimate, reference, kinematics, last_fz, supporting):
    """One cycle of :class:`DcmRegulator` (a kernel): ``law`` its gains and state (:data:`DCM_LAW`:
    the low-pass's f_P and the integral kept across cycles; f_P [N] into ``f_p``, its CoP from the
    CoM [m] into ``cop``), ``estimate`` the model-error estimate's record (its own kernel,
    correct_f_p, corrects f_P), ``reference`` this cycle's (dcm_plan.DCM_REFERENCE), ``kinematics``
    the estimator's record; the law's ``moment``, the swing leg's k_dot, shifts the CoP (module doc)."""
    w, k, ref = law[0], kinematics[0], reference[0]
    com, com_vel, corners, corner_vel = k.com, k.com_vel, k.corners, k.corner_vel
    f_p, integral, desired, out, cop = w.filtered, w.integral, w.desired, w.f_p, w.cop
    xi_measured, p_cmd_out, p_clipped = w.xi, w.p_cmd, w.p_clipped
    gain, omega, mass, gravity = w.gain, w.omega, w.mass, w.gravity
    support_vel = np.zeros(3)
    ground = standing_support_motion(corners, corner_vel, last_fz, supporting, w.support_vel, w.agreement, support_vel)
    height = max(com[2] - ground, 0.1)
    weight = mass * gravity
    vz = com_vel[2] - support_vel[2]
    fz = mass * (gravity + w.kp_z * (ref.com[2] - com[2]) - w.kd_z * vz)
    fz = min(max(fz, w.min_fraction * weight), w.max_fraction * weight)
    new = np.empty(3)
    for i in range(2):
        xi = com[i] + (com_vel[i] - support_vel[i]) / omega
        # xi_dot = omega (xi - p): the DCM a loop delay on, about last cycle's clipped CoP (in last cycle's G,
        # which the trunk has moved by v dt since: 1 mm at 0.5 m/s, against the 7 % it corrects)
        if w.ahead != 0.0 and f_p[2] > 0.0:
            xi += w.ahead * (xi - (p_clipped[i] - w.shift[i]))
        error = xi - ref.xi[i]
        integral[i] += w.period * (error - w.leak * integral[i])
        bound = w.integral_limit
        integral[i] = min(max(integral[i], -bound), bound)
        p_cmd = xi + (gain * error + w.ki * integral[i] - ref.xi_dot[i]) / omega
        xi_measured[i], p_cmd_out[i] = xi, p_cmd
        new[i] = fz * (com[i] - p_cmd) / height
    new[2] = fz
    xi_measured[2], p_cmd_out[2] = com[2], ground
    alpha = w.alpha if f_p[2] > 0.0 else 1.0
    for i in range(3):
        f_p[i] += alpha * (new[i] - f_p[i])
    desired[0], desired[1], desired[2] = com[0], com[1], ref.com[2]  # the weight only
    cop[2] = ground - com[2]
    correct_f_p(estimate, desired, com, f_p, out, cop)
    known = w.known_force
    if known[0] != 0.0 or known[1] != 0.0 or known[2] != 0.0:  # the ground gives f_P less it
        out[2] = min(max(out[2] - known[2], w.min_fraction * weight), w.max_fraction * weight)
        out[0], out[1] = out[0] - known[0], out[1] - known[1]
        cop[0], cop[1] = cop[2] * out[0] / out[2], cop[2] * out[1] / out[2]
    shift = w.shift
    shift[0], shift[1] = 0.0, 0.0
    if out[2] > 0.0:
        shift[0], shift[1] = -w.moment[1] / out[2], w.moment[0] / out[2]
    px, py = clip_to_support(com[0] + cop[0] + shift[0], com[1] + cop[1] + shift[1], corners, supporting, w.margin)
    p_clipped[0], p_clipped[1], p_clipped[2] = px, py, ground
    cop[0], cop[1] = px - com[0], py - com[1]
    out[0], out[1] = out[2] * (cop[0] - shift[0]) / cop[2], out[2] * (cop[1] - shift[1]) / cop[2]
