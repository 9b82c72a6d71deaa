"""The corner-force floor gives way while the desired CoP lies outside the support.

Every supporting corner keeps a least vertical force, ``corner_force_floor_n`` (10 N), so a
foot is never left unloaded. When a push asks for a CoP beyond the support's edge the
vertical QP puts the load on the corners at that edge and leaves the others at their floor:
standing, the six other corners' 60 N hold the realised CoP 1.5-2.5 cm behind the toes, and
in double support the rear foot's four and the front foot's two back corners hold it 3 cm
behind the front toes (docs/design.md, "Push limits"). A floor of 2 N everywhere moves it to
the edge but falls on ``rocker-along``, so here the floor is lowered only while the push
lasts: by how far the CoP the regulator asks for lies from the one last cycle's corner
forces realised,

    s = 1 - (1 - least) clip((d - start) / span, 0, 1),   floor = s corner_force_floor_n

(d [m] the horizontal distance; nominal walks stay below ``start``), moved toward its
target by at most ``rate`` per cycle so the bounds, and the torques with them, change
smoothly (the static and quasi-dynamic gaits; the dynamic gait's floor alone, in its double support
to rest and the stance after it, from its DCM law's CoP asked for against the one it clipped,
:meth:`FloorRelief.lower_bounds_at`: while it walks, the law's CoP sits on the support's edge by
design). While
both feet support, the trunk's roll/pitch PD of (1d) gives way with it (:func:`trunk_gains`;
in single support that cost backward pushes, so it is kept there).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.params.contact_params import FloorReliefParams
from compliant_walk.controller.torques.joint_torques import GAINS

N_CORNERS = 8


@kernel("f8(f8, f8, f8, f8, f8, f8)")
def scale_at_distance(distance_m, last_scale, start_m, span_m, least, rate):
    """The floor factor of :func:`floor_scale` from the distance [m] between the desired CoP and
    the one the support gives, ``distance_m`` (also the dynamic gait's: its DCM law clips the CoP
    itself, so it knows the distance)."""
    target = 1.0 - (1.0 - least) * min(max((distance_m - start_m) / span_m, 0.0), 1.0)
    return min(max(target, last_scale - rate), last_scale + rate)


@kernel("f8(f8[:], f8[:, :], f8[:], f8, f8, f8, f8, f8)")
def floor_scale(last_fz, corners_from_com, cop_from_com, last_scale, start_m, span_m, least, rate):
    """This cycle's floor factor in [least, 1]: ``last_fz`` (8,) last cycle's vertical corner
    forces [N], ``corners_from_com`` (8, 3) [m], ``cop_from_com`` (3,) the desired CoP from
    the CoM [m], ``last_scale`` last cycle's factor, ``start_m`` and ``span_m`` [m] where the
    factor starts to drop and over what distance it reaches ``least``, ``rate`` the most it
    changes in one cycle."""
    total = px = py = 0.0
    for j in range(N_CORNERS):
        f = max(last_fz[j], 0.0)
        total += f
        px += f * corners_from_com[j, 0]
        py += f * corners_from_com[j, 1]
    if total <= 1e-9:
        return min(max(1.0, last_scale - rate), last_scale + rate)
    d = math.hypot(cop_from_com[0] - px / total, cop_from_com[1] - py / total)
    return scale_at_distance(d, last_scale, start_m, span_m, least, rate)


def trunk_gains(configured: np.recarray, buffer: np.recarray, scale: float, least: float,
                trunk_least: float) -> np.recarray:
    """The gains record (joint_torques.GAINS) of (1d)'s trunk PD for this cycle: ``configured`` while the floor
    holds (``scale`` 1), else a copy in ``buffer`` with the roll/pitch stiffness and damping
    times ``trunk_least + (1 - trunk_least) (scale - least) / (1 - least)``.

    While a push saturates the CoP, the trunk PD pulling a trunk that the push pitched
    forward back upright turns the ground force behind the CoM: the CoM decelerated at
    65-90 % of what the CoP at the toes gives (double support, 19 N s forward); with the
    gains lowered the trunk keeps its lean and the braking is the pendulum's."""
    if scale >= 1.0:
        return configured
    f = trunk_least + (1.0 - trunk_least) * min(max((scale - least) / max(1.0 - least, 1e-9), 0.0), 1.0)
    scale_trunk_gains.unchecked(configured, buffer, f)
    return buffer


@kernel("void(gains, gains, f8)", writes=("buffer",), records={"gains": GAINS})
def scale_trunk_gains(configured, buffer, factor):
    """``buffer``: ``configured`` with the trunk's roll/pitch stiffness and damping times ``factor``
    (a kernel: a record's field costs microseconds from Python)."""
    c, b = configured[0], buffer[0]
    b.base_kp, b.base_kd, b.yaw_kp, b.yaw_kd = factor * c.base_kp, factor * c.base_kd, c.yaw_kp, c.yaw_kd


class FloorRelief:
    """The floor factor and the trunk gains of one gait, per cycle: the static and quasi-dynamic
    gaits' (:meth:`lower_bounds`), and the dynamic gait's double support to rest
    (:meth:`lower_bounds_at`)."""

    def __init__(self, params: FloorReliefParams, torque_gains: np.ndarray, period_s: float):
        """``params``: this block's (``ControllerConfig.floor_relief``); ``torque_gains``: the
        configured gains of (1d)."""
        self.params = params
        self.enabled = params.least < 1.0
        self.scale = 1.0  # the corner-force floor's factor
        self._rate = period_s / max(params.ramp_s, 1e-9)
        self._lower = np.zeros(N_CORNERS)
        self._configured = torque_gains
        self.gains = torque_gains  # this cycle's trunk gains: the configured, or lowered
        self._gains_now = torque_gains.copy()

    def lower_bounds(self, last_fz: np.ndarray, corners_from_com: np.ndarray, cop_from_com: np.ndarray,
                     bounds) -> np.ndarray:
        """This cycle's lower corner bounds [N]: ``bounds.lower`` times the floor factor
        (arguments as :func:`floor_scale`'s; ``bounds`` the contact schedule's CornerBounds);
        the trunk gains (:attr:`gains`) with it."""
        if not self.enabled:
            return bounds.lower
        p = self.params
        self.scale = s = floor_scale.unchecked(last_fz, corners_from_com, cop_from_com, self.scale,
                                               p.start_m, p.span_m, p.least, self._rate)
        return self._applied(s, bounds, trunk=True)

    def lower_bounds_at(self, distance_m: float, bounds) -> np.ndarray:
        """:meth:`lower_bounds` where the distance [m] between the CoP asked for and the one the
        support gives is known (:func:`scale_at_distance`), the floor alone giving way (:attr:`gains`
        stay the configured: the dynamic gait's)."""
        if not self.enabled:
            return bounds.lower
        p = self.params
        self.scale = s = scale_at_distance.unchecked(float(distance_m), self.scale, p.start_m, p.span_m, p.least,
                                                     self._rate)  # floats only
        return self._applied(s, bounds, trunk=False)

    def _applied(self, s: float, bounds, trunk: bool) -> np.ndarray:
        """The lower bounds times the floor factor ``s`` and (``trunk``) the trunk gains that go with it."""
        lower = bounds.lower
        if s < 1.0:
            lower = np.multiply(lower, s, out=self._lower)
        if trunk and (s < 1.0 or self.gains is not self._configured):  # the trunk's PD gives way with it
            both = bounds.feet[0] and bounds.feet[1]  # in single support it cost backward pushes: kept there
            self.gains = trunk_gains(self._configured, self._gains_now, s if both else 1.0, self.params.least,
                                     self.params.trunk_least)
        return lower
