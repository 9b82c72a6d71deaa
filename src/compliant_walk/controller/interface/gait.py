"""What a gait gives the controller's cycle: one small interface, three strategies.

The cycle of Fig. 2 is the same whichever gait runs (controller/controller.py): the estimate,
the gait sequencer, the gait's CoM (or DCM) reference (1a) and desired ground force f_P with
its CoP (1b), the force distribution (1c), the torques (1d) and the swing leg (2). What
differs between the static, quasi-dynamic and dynamic gaits is behind :class:`Gait`:

- ``hold``: before the sequencer advances, whether its clock is held back, and why (a
  :class:`Hold`: the lift-off waits for the capture point, a late or an early touchdown);
- ``ready``: whether a double support may end (the quasi-dynamic gait waits for its CoM);
- ``enter_phase`` / ``within_phase``: a new phase begins, or the current one goes on;
- ``com_reference`` then ``ground_force``: (1a) and (1b) for this cycle, with the corner
  bounds' lower limits the gait gives the distribution (the static gaits' floor relief);
- ``trunk_gains``: the gains of (1d)'s trunk PD this cycle; ``regulator.loads_applied``: the
  corner forces (1c) found, which the next (1b) weights the support by.

The strategies live with their blocks: ``static_gait.static_gait.StaticGait`` and
``static_gait.quasi_dynamic.QuasiDynamicGait`` (the paper's (1a), (1b)), and
``dcm.dynamic_gait.DynamicGait`` (a DCM reference and law, with stepping to recover).
"""

from __future__ import annotations

import abc
import enum
from typing import NamedTuple

import numpy as np


class HoldReason(enum.IntEnum):
    """Why the gait sequencer's clock is held back (``GaitSequencer.hold_back``)."""

    LIFT_OFF = 1         # static gaits: the capture point is not yet where single support needs it
    LATE_TOUCHDOWN = 2   # a swing not yet down when its time is up (dynamic: above the stance sole; static: reaching down)
    EARLY_TOUCHDOWN = 3  # dynamic gait: the double support lasts the time an early touchdown cut
    STEP_TIMING = 4      # dynamic gait: a swing lands early to recover (a negative hold: the clock advanced)


class Hold(NamedTuple):
    """Run the current phase's clock back by ``by_s`` [s], as at ``at_s`` [s], to no less
    than ``earliest_elapsed_s`` [s] into the phase, for ``reason``; a negative ``by_s``
    advances it (the phase ends that much sooner)."""

    reason: HoldReason
    by_s: float
    at_s: float
    earliest_elapsed_s: float


class GaitContext(NamedTuple):
    """What a gait is built from: the controller's blocks it reads (or, the swing leg, asks
    to retarget) and the robot's constants."""

    config: object         # params.config.ControllerConfig (with walking_config's CoM height)
    gait: object           # params.config.GaitParams
    sequencer: object      # planning.gait_sequencer.GaitSequencer (read; held back only through Hold)
    estimator: object      # estimation.estimation.KinematicEstimator (the feet's orientations)
    model_error: object    # estimation.model_error.ModelErrorEstimate (the weight and CoP-offset estimate)
    swing: object          # swing.swing_leg.SwingLeg
    mass_kg: float
    gravity_m_s2: float
    period_s: float        # the control period [s]
    torque_gains: np.recarray  # the configured gains of (1d) (torques.joint_torques.torque_gains, a GAINS record)


class Gait(abc.ABC):
    """One gait's part of the cycle (see the module's docstring for the order of the calls).

    Attributes every gait has:
        reference: this cycle's CoM reference, a ``static_gait.com_trajectory.COM_REFERENCE``
            record.
        com_desired: (3,) its desired CoM in G [m] (a view of ``reference``: a record's field
            costs about 4 us to look up from Python).
        ramp_s: the corner-load ramps of its double supports [s].
        trunk_gains: the gains of (1d) this cycle (a ``torques.joint_torques.GAINS`` record),
            set by :meth:`ground_force`.
        regulator: the block of (1b), with ``corner_loads`` (last cycle's (8,) [N]) and
            ``loads_applied(fz)``, this cycle's (8,) vertical corner forces [N] (kept, not copied).
    """

    reference: np.recarray
    com_desired: np.ndarray
    ramp_s: float
    trunk_gains: np.recarray

    @abc.abstractmethod
    def hold(self, t: float, state, touchdown: bool) -> Hold | None:
        """Before the sequencer advances at ``t`` [s]: a hold of its clock, or None."""

    def ready(self) -> bool:
        """Whether a double support whose time is up may end now."""
        return True

    @abc.abstractmethod
    def enter_phase(self, t: float, state, phase, landed) -> None:
        """The sequencer's ``phase`` began at ``t`` [s] (after the swing leg's lift-off or
        landing; ``landed``: the foot that touched down at a double support's start, or None)."""

    @abc.abstractmethod
    def within_phase(self, t: float, state) -> None:
        """The current phase goes on at ``t`` [s]."""

    @abc.abstractmethod
    def com_reference(self, t: float, state) -> None:
        """(1a): this cycle's reference, into :attr:`reference`."""

    @abc.abstractmethod
    def ground_force(self, t: float, state, phase, elapsed_s: float, bounds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(1b): f_P (3,) [N], its CoP (3,) from the CoM [m] and the corners' lower force
        bounds (8,) [N] (``bounds``'s, or the gait's own), valid until the next cycle."""
