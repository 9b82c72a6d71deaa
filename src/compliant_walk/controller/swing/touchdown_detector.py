"""(2) Touchdown found from the measured joint torques (no sole sensors): the swing leg's
momentum observer (contact_estimation.py) gives the sole force that explains the leg's
external torque, and a touchdown is that force above its own free-swing baseline.

The baseline is the force's mean and spread between two swing phases (BASELINE_FROM to the
arming phase, TOUCHDOWN_ARMED_FROM; later for a climb, whose forward motion runs late), so a
model error (a mass 20 % off shifts the free-swing estimate by 8-15 N) or sensor noise does
not read as contact. One detector serves both legs, one swing at a time (SwingLeg owns it).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.interface.enums import Foot
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing.contact_estimation import SwingContactObserver, contact_ends_swing

OBSERVER_GAIN_PER_S = 100.0  # contact observer bandwidth [1/s]
OBSERVER_FROM = 0.3          # swing phase from which the observer runs
BASELINE_FROM = 0.35         # its free-swing mean and spread are taken from here ...
TOUCHDOWN_ARMED_FROM = 0.5   # ... to here, from where it may end the swing
# a climb's (swing_trajectory.py) horizontal motion runs late in the swing: its baseline and arming
# come later (armed from 0.5, its fast forward motion read as contact at phase 0.52-0.67, 4-6 cm up)
CLIMB_BASELINE_FROM, CLIMB_ARMED_FROM = 0.55, 0.75
_NO_FORCE = np.zeros(3)
_NO_FORCE.flags.writeable = False


class TouchdownDetector:
    """Call :meth:`start` at each lift-off, then :meth:`observed_dofs` and :meth:`touchdown`
    every cycle of the swing."""

    def __init__(self, config: ControllerConfig, control_period_s: float, legs: list[slice],
                 leg_dofs: list[np.ndarray]):
        """``legs``: each leg's joints in the readings (order names.JOINTS, per Foot); ``leg_dofs``:
        their columns in the Jacobians (int64)."""
        self.config = config
        self.observer = SwingContactObserver(OBSERVER_GAIN_PER_S, control_period_s,
                                             alpha_of(config.touchdown.filter_s, control_period_s))
        self._legs, self._leg_dofs = legs, leg_dofs
        self._window = (BASELINE_FROM, TOUCHDOWN_ARMED_FROM)  # this swing's baseline start and arming phase
        self._baseline = [0, 0.0, 0.0]  # free-swing samples: count, sum [N], sum of squares [N^2]
        self._phase = 0.0  # the swing phase of the last observed_dofs call
        self.force_estimate = np.zeros(3)  # the sole force estimate of the last cycle [N] (zeros: none)

    def start(self, climb: bool, horizontal_fraction: float) -> None:
        """A new swing: the observer reset and the baseline emptied; ``climb``: a climb's later
        window; ``horizontal_fraction``: the swing's horizontal motion ends at this share of it
        (with ``touchdown_after_horizontal`` the arming waits for it)."""
        self.observer.reset()
        armed = TOUCHDOWN_ARMED_FROM
        if self.config.touchdown.after_horizontal:  # not while the horizontal motion decelerates (TouchdownParams)
            armed = max(armed, horizontal_fraction)
        self._window = (CLIMB_BASELINE_FROM, CLIMB_ARMED_FROM) if climb else (BASELINE_FROM, armed)
        self._baseline = [0, 0.0, 0.0]

    def observed_dofs(self, phase: float, side: Foot) -> np.ndarray | None:
        """At swing ``phase`` (0-1) of the ``side`` leg: its Jacobian columns while the observer
        runs (late in the swing), else None."""
        self._phase = phase
        if phase < OBSERVER_FROM:
            return None
        return self._leg_dofs[side]

    def no_observation(self) -> bool:
        """A cycle without an observation (outside the observer's part of a swing): no force
        estimate, no touchdown (False)."""
        self.force_estimate = _NO_FORCE
        return False

    def touchdown(self, state: KinematicState, reading: SensorReading, momentum: np.ndarray | None,
                  weight_n: float, side: Foot, duration_s: float, shift_done_s: float) -> bool:
        """Is the ``side`` foot pressing on something? ``momentum``: the generalised momentum
        M[dofs, :] qvel [kg m^2/s] of the columns :meth:`observed_dofs` gave (None when it gave
        None); ``weight_n``: the robot's weight [N] (the controller's estimate); ``duration_s``:
        the swing's [s]; ``shift_done_s``: when a retarget's shift is done [s after lift-off].

        The observer's vertical force must exceed its free-swing mean by ``touchdown_force_n``
        and by ``touchdown_noise_factor`` free-swing standard deviations, and with
        ``touchdown_after_horizontal`` not while a retarget's shift runs."""
        if momentum is None:
            return self.no_observation()
        self.force_estimate = self.observer.update(momentum, reading.joint_torque_nm[self._legs[side]],
                                                   state.jacobians, side, self._leg_dofs[side], weight_n).copy()
        fz, base = float(self.force_estimate[2]), self._baseline
        if self._phase < self._window[1]:
            if self._phase >= self._window[0]:
                base[0] += 1
                base[1] += fz
                base[2] += fz * fz
            return False
        mean = spread = 0.0
        if base[0] > 1:
            mean = base[1] / base[0]
            spread = max(base[2] / base[0] - mean * mean, 0.0) ** 0.5
        cfg = self.config
        if cfg.touchdown.after_horizontal and self._phase * duration_s < shift_done_s:
            return False  # a retarget's shift still moves the sole: its acceleration reads as contact
        threshold = max(cfg.touchdown.force_n, cfg.touchdown.noise_factor * spread)
        return contact_ends_swing(cfg.touchdown) and fz - mean > threshold
