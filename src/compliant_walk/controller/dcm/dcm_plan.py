"""Dynamic gait: the DCM (capture point) reference planned from the footsteps.

Linear inverted pendulum at constant height z_c, omega = sqrt(g / z_c). The divergent
component of motion xi = x + xd / omega obeys xi_dot = omega (xi - p), p the VRP (here the
CoP of the point-mass model). Planned offline from the gait sequencer's footholds, as in
Englsberger, Ott and Albu-Schaeffer, T-RO 2015 (docs/design.md, "Dynamic walking (DCM)"):

* VRP waypoints r_0 (between the starting feet), r_1 ... r_N (the stance foot of each
  swing, its sole centre), r_{N+1} (between the last two footholds, where the walk ends).
* Backward recursion from the final rest xi = r_{N+1}: step i holds its VRP r_i for one step
  time T = T_ss + T_ds (from the middle of one double support to the middle of the next),
  xi_ini_i = r_i + exp(-omega T) (xi_eos_i - r_i), xi_eos_i = xi_ini_{i+1}.
* Single support on r_i: xi(t) = r_i + exp(omega t) (xi_ss_ini - r_i), the virtual
  trajectory itself.
* Double support (continuous): a cubic Hermite polynomial in time from the DCM and its
  velocity omega (xi - r_i) at the end of the single support to those of the next single
  support's start on r_{i+1}; its VRP p = xi - xi_dot / omega moves from r_i to r_{i+1}.
  The first double support starts at rest on r_0, the last one ends at rest on r_{N+1}.

The CoM reference follows from x_dot = omega (xi - x), integrated in closed form from rest
on r_0 (for a polynomial xi the particular solution is xi - xi'/omega + xi''/omega^2 -
xi'''/omega^3). Positions are horizontal, in the plan frame; per cycle :func:`dcm_reference`
re-expresses them in G through the feet the robot stands on (the offset of each foot's
measured sole centre from its planned foothold, blended from one foot to the other over a
double support), so nothing is referred to the world.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.interface.enums import DOUBLE, LEFT, SINGLE
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.planning.gait_sequencer import FootstepPlan, Phase
from compliant_walk.controller.static_gait.com_trajectory import COM_REFERENCE

# kinds of a phase's piece of the reference
K_EXP, K_HERMITE, K_HOLD = 0, 1, 2
# a row of the plan table, one per phase of the gait sequencer (kernels/records.py); x, y in the plan frame
PHASE = record_dtype(
    ("kind", "i8"),          # K_EXP, K_HERMITE or K_HOLD
    ("duration", "f8"),      # [s] (0: a hold)
    ("vrp", "f8", 2),        # the VRP of a single support (at its start), the rest point of a hold [m]
    ("vrp_rate", "f8", 2),   # the single support's VRP velocity (heel-to-toe roll; 0: fixed) [m/s]
    ("xi0", "f8", 2),        # DCM at the phase's start [m]
    ("v0", "f8", 2),         # its velocity [m/s]
    ("xi1", "f8", 2),        # DCM at the end (Hermite only) [m]
    ("v1", "f8", 2),         # its velocity [m/s]
    ("com0", "f8", 2),       # CoM at the phase's start [m]
    ("feet", "f8", (2, 2)),  # planned footholds of the left and right foot during the phase [m]
    ("weight0", "f8"),       # the left foot's share of the plan-to-G offset at the start ...
    ("weight1", "f8"),       # ... and at the end
)
# the reference dcm_reference fills, in G (kernels/records.py)
DCM_REFERENCE = record_dtype(
    ("xi", "f8", 3),       # the DCM [m]
    ("xi_dot", "f8", 3),   # its velocity [m/s]
    ("com", "f8", 3),      # the CoM [m]
    ("com_vel", "f8", 3),  # its velocity [m/s]
    ("vrp", "f8", 3),      # the VRP [m]
    ("offset", "f8", 3),   # the plan-to-G offset [m]
)
MIDPOINT = 0.5  # the left foot's share of the offset between two feet


def new_dcm_reference() -> np.recarray:
    """A zero :data:`DCM_REFERENCE`."""
    return new_record(DCM_REFERENCE)


def build_plan(plan: FootstepPlan, phases: list[Phase], omega: float, start=None,
               double_support_s: float | None = None, roll_m: float = 0.0) -> np.recarray:
    """The table of the reference: a :data:`PHASE` record array, one element per phase of
    ``phases`` (a gait sequencer's plan; without a step, one hold between the feet).

    ``start`` (a commanded walk's replanning, dcm/commanded_walk.py): the first phase, a
    double support, starts from this (DCM (2,) [m], its velocity (2,) [m/s], CoM (2,) [m],
    the left foot's share of the offset) instead of at rest between the feet, and
    ``double_support_s`` [s] is the double support of the recursion's step time (None: the
    first double support after a swing). ``roll_m`` [m]: each single support's VRP rolls from
    this far behind its sole centre to as far ahead of it, along the stance foot, in the
    direction the walk goes (:func:`rolling_waypoints`; 0: it stays on the sole centre)."""
    pos = plan.positions[:, :2]
    swings = [p for p in phases if p.kind == SINGLE]
    if not swings:
        if len(phases) != 1 or math.isfinite(phases[0].duration_s):
            raise ValueError("the DCM plan of no step is one final stance")
        table = np.zeros(1, PHASE).view(np.recarray)
        table[0].kind, table[0].feet = K_HOLD, pos[:2]
        table[0].vrp = table[0].xi0 = table[0].com0 = 0.5 * (pos[0] + pos[1])
        table[0].weight0 = table[0].weight1 = MIDPOINT
        return table
    n = len(swings)
    # VRP waypoints: r_0 between the starting feet, r_i the stance foot of swing i - 1, r_{N+1} the end
    stance_foothold = _stance_footholds(plan, swings)
    r = np.zeros((n + 2, 2))
    r[0] = 0.5 * (pos[0] + pos[1])
    for i, k in enumerate(stance_foothold):
        r[i + 1] = pos[k]
    r[n + 1] = 0.5 * (pos[swings[-1].foothold] + pos[stance_foothold[-1]])
    t_ss = swings[0].duration_s
    t_ds = double_support_s if double_support_s is not None else next(p.duration_s for p in phases[1:]
                                                                       if p.kind == DOUBLE)
    step = t_ss + t_ds
    decay = math.exp(-omega * step)
    if roll_m == 0.0:
        eos = np.zeros((n + 2, 2))  # eos[i]: DCM at the end of step i's virtual trajectory
        eos[n] = r[n + 1]
        for i in range(n, 1, -1):
            eos[i - 1] = r[i] + decay * (eos[i] - r[i])
        half = math.exp(-omega * 0.5 * t_ds)
        ss_end = np.array([r[i + 1] + half * (eos[i + 1] - r[i + 1]) for i in range(n)])
        ss_ini = np.array([r[i + 1] + math.exp(-omega * t_ss) * (ss_end[i] - r[i + 1]) for i in range(n)])
        p_start = p_end = r[1:n + 1]
        rate = np.zeros((n, 2))
    else:
        yaws = [0.0 if plan.yaws is None else float(plan.yaws[k]) for k in stance_foothold]
        p_start, p_end, rate, ss_ini, ss_end = rolling_waypoints(r, yaws, roll_m, omega, t_ss, t_ds)
    rows = np.zeros(len(phases), PHASE)  # filled as numpy.void rows (a recarray's fields cost more to set)
    table = rows.view(np.recarray)
    feet = np.array([pos[0], pos[1]])  # current foothold of each foot
    swing_i = 0
    com = r[0].copy()
    for j, phase in enumerate(phases):
        row = rows[j]
        row["feet"] = feet
        if phase.kind == SINGLE:
            row["kind"], row["duration"] = K_EXP, phase.duration_s
            row["vrp"], row["vrp_rate"] = p_start[swing_i], rate[swing_i]
            row["xi0"] = ss_ini[swing_i]
            row["v0"] = omega * (ss_ini[swing_i] - p_start[swing_i])
            row["weight0"] = row["weight1"] = 1.0 if phase.stance == LEFT else 0.0
            feet[int(phase.other)] = pos[phase.foothold]
            swing_i += 1
        elif not math.isfinite(phase.duration_s):
            row["kind"], row["duration"] = K_HOLD, 0.0
            row["vrp"] = row["xi0"] = r[n + 1]
            row["weight0"] = row["weight1"] = MIDPOINT
        else:
            row["kind"], row["duration"] = K_HERMITE, phase.duration_s
            first, last = swing_i == 0, swing_i == n
            xi0 = r[0] if first else ss_end[swing_i - 1]
            v0 = np.zeros(2) if first else omega * (xi0 - p_end[swing_i - 1])
            xi1 = r[n + 1] if last else ss_ini[swing_i]
            v1 = np.zeros(2) if last else omega * (xi1 - p_start[swing_i])
            row["xi0"], row["v0"] = xi0, v0
            row["xi1"], row["v1"] = xi1, v1
            before = MIDPOINT if first else (1.0 if swings[swing_i - 1].stance == LEFT else 0.0)
            after = MIDPOINT if last else (1.0 if swings[swing_i].stance == LEFT else 0.0)
            row["weight0"], row["weight1"] = before, after
            if first and start is not None:
                row["xi0"], row["v0"], com, row["weight0"] = start
        row["com0"] = com
        if math.isfinite(phase.duration_s):
            out = new_dcm_reference()
            plan_reference(table, j, phase.duration_s, omega, out)
            com = out[0].com[:2].copy()
    return table


def rolling_waypoints(r: np.ndarray, yaws: list[float], roll_m: float, omega: float, t_ss: float,
                      t_ds: float) -> tuple[np.ndarray, ...]:
    """The single supports' VRPs rolling heel to toe, and the DCM at their starts and ends.

    ``r`` (N + 2, 2): the waypoints of :func:`build_plan` (r_1 ... r_N the stance sole centres);
    ``yaws`` (N,) [rad]: each stance foot's yaw. Swing i's VRP moves at constant speed from
    r_{i+1} - d_i to r_{i+1} + d_i over its single support, d_i = ``roll_m`` along the stance foot,
    pointing where the walk goes (toward the next stance foot; no roll in a step in place). The
    double support after it moves the VRP from r_{i+1} + d_i to r_{i+2} - d_{i+1}. Backward from rest
    at r_{N+1} in the middle of the last double support, with the VRP held at each end of a
    single support over the half double supports either side of it:
    end_i = (r + d)_i + e^(-omega T_ds / 2) (mid_i - (r + d)_i),
    ini_i = (r - d)_i + v_i / omega + e^(-omega T_ss) (end_i - (r + d)_i - v_i / omega),
    mid_{i-1} = (r - d)_i + e^(-omega T_ds / 2) (ini_i - (r - d)_i), v_i = 2 d_i / T_ss.

    Returns (N, 2) arrays: VRP at the start and end of each single support [m], its velocity
    [m/s], the DCM at the start and end of each single support [m]."""
    n = len(yaws)
    d = np.zeros((n, 2))
    for i, yaw in enumerate(yaws):
        axis = np.array([math.cos(yaw), math.sin(yaw)])
        progress = float(axis @ (r[i + 2] - r[i]))
        d[i] = (roll_m if progress > 0.0 else -roll_m if progress < 0.0 else 0.0) * axis
    p_start, p_end = r[1:n + 1] - d, r[1:n + 1] + d
    rate = 2.0 * d / t_ss
    lead = rate / omega
    half, ss_decay = math.exp(-omega * 0.5 * t_ds), math.exp(-omega * t_ss)
    ss_ini, ss_end = np.zeros((n, 2)), np.zeros((n, 2))
    mid = r[n + 1].copy()
    for i in range(n - 1, -1, -1):
        ss_end[i] = p_end[i] + half * (mid - p_end[i])
        ss_ini[i] = p_start[i] + lead[i] + ss_decay * (ss_end[i] - p_end[i] - lead[i])
        mid = p_start[i] + half * (ss_ini[i] - p_start[i])
    return p_start, p_end, rate, ss_ini, ss_end


def _stance_footholds(plan: FootstepPlan, swings: list[Phase]) -> list[int]:
    """For each swing, the index in the plan of its stance foot's foothold."""
    return [int(np.flatnonzero(plan.sides[:p.foothold] == p.stance)[-1]) for p in swings]


@kernel("void(table, i8, f8, f8, reference)", writes=("out",), records={"table": PHASE, "reference": DCM_REFERENCE})
def plan_reference(table, index, elapsed_s, omega, out):
    """The DCM, its velocity, the CoM, its velocity and the VRP of ``out`` (x, y only) in the plan
    frame, ``elapsed_s`` [s] into the phase ``index`` of ``table`` (clamped to its duration);
    positions [m], velocities [m/s]."""
    row, o = table[index], out[0]
    kind, duration = row.kind, row.duration
    t = min(max(elapsed_s, 0.0), duration)
    for i in range(2):
        x0 = row.com0[i]
        if kind == K_EXP:  # the VRP p = r + rate t: xi = p + rate / omega + exp(omega t) a, the CoM's particular part p
            r, rate = row.vrp[i], row.vrp_rate[i]
            p, lead = r + rate * t, rate / omega
            a = row.xi0[i] - r - lead
            grow, fade = math.exp(omega * t), math.exp(-omega * t)
            xi, xi_dot, vrp = p + lead + grow * a, rate + omega * grow * a, p
            b = x0 - r - 0.5 * a
            com = p + 0.5 * a * grow + b * fade
            com_vel = rate + 0.5 * omega * a * grow - omega * b * fade
        elif kind == K_HERMITE:
            p0, v0, p1, v1 = row.xi0[i], row.v0[i], row.xi1[i], row.v1[i]
            d = duration
            c2 = (3.0 * (p1 - p0) - (2.0 * v0 + v1) * d) / (d * d)
            c3 = (2.0 * (p0 - p1) + (v0 + v1) * d) / (d * d * d)
            xi = p0 + t * (v0 + t * (c2 + t * c3))
            xi_dot = v0 + t * (2.0 * c2 + 3.0 * t * c3)
            xi_dd = 2.0 * c2 + 6.0 * t * c3
            vrp = xi - xi_dot / omega
            # particular solution q = xi - xi'/w + xi''/w^2 - xi'''/w^3, and q at t = 0
            q = xi - xi_dot / omega + xi_dd / omega ** 2 - 6.0 * c3 / omega ** 3
            q_dot = xi_dot - xi_dd / omega + 6.0 * c3 / omega ** 2
            q0 = p0 - v0 / omega + 2.0 * c2 / omega ** 2 - 6.0 * c3 / omega ** 3
            fade = math.exp(-omega * t)
            com = q + (x0 - q0) * fade
            com_vel = q_dot - omega * (x0 - q0) * fade
        else:
            xi, xi_dot, vrp = row.xi0[i], 0.0, row.xi0[i]
            fade = math.exp(-omega * max(elapsed_s, 0.0))
            com = xi + (x0 - xi) * fade
            com_vel = -omega * (x0 - xi) * fade
        o.xi[i], o.xi_dot[i], o.com[i] = xi, xi_dot, com
        o.com_vel[i], o.vrp[i] = com_vel, vrp


@kernel("void(table, i8, f8, f8, f8, f8[:, :], reference, com_reference)", writes=("out", "com_reference"),
        records={"table": PHASE, "reference": DCM_REFERENCE, "com_reference": COM_REFERENCE})
def dcm_reference(table, index, elapsed_s, omega, com_height, sole_centres, out, com_reference):
    """This cycle's reference in G into ``out`` (:data:`DCM_REFERENCE`): DCM [m], its velocity
    [m/s], CoM [m] (z: ``com_height`` above the feet) and its velocity, VRP [m] (z: the
    feet's height), and the plan-to-G offset [m]. ``index``: the phase of ``table``, ``elapsed_s`` [s]
    into it; ``sole_centres`` (2, 3): the measured sole centres in G. ``com_reference``
    (com_trajectory.COM_REFERENCE) receives the CoM reference: ``pos`` the CoM in G, ``vel`` its
    velocity, ``rel`` and ``acc`` zero."""
    plan_reference(table, index, elapsed_s, omega, out)
    row, o, c = table[index], out[0], com_reference[0]
    duration = row.duration
    s = 1.0
    if duration > 0.0:
        u = min(max(elapsed_s / duration, 0.0), 1.0)
        s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)  # a quintic blend of the offset over the phase
    w_left = row.weight0 + s * (row.weight1 - row.weight0)
    offset = o.offset
    for i in range(3):
        plan_left = row.feet[0, i] if i < 2 else 0.0
        plan_right = row.feet[1, i] if i < 2 else 0.0
        offset[i] = (w_left * (sole_centres[0, i] - plan_left)
                     + (1.0 - w_left) * (sole_centres[1, i] - plan_right))
    ground = offset[2]
    for point in (o.xi, o.com, o.vrp):
        point[0] += offset[0]
        point[1] += offset[1]
    o.xi[2] = o.com[2] = ground + com_height
    o.vrp[2] = ground
    o.xi_dot[2] = o.com_vel[2] = 0.0
    for i in range(3):
        c.pos[i], c.vel[i] = o.com[i], o.com_vel[i]
        c.rel[i] = c.acc[i] = 0.0
