"""Dynamic gait: what the controller runs instead of (1a) and (1b) when ``mode = "dynamic"``.

The DCM reference of the sequencer's current phase (controller/dcm/dcm_plan.py) and the DCM law
(controller/dcm/dcm_regulator.py), with the buffers they share across cycles. The force
distribution (1c), the torques (1d) and the swing leg (2) are the other gaits' own.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import (
    DCM_REFERENCE,
    K_EXP,
    K_HERMITE,
    PHASE,
    build_plan,
    dcm_reference,
    new_dcm_reference,
    plan_reference,
)
from compliant_walk.controller.dcm.dcm_regulator import DCM_LAW, DcmRegulator, dcm_force
from compliant_walk.controller.dcm.step_recovery import touchdown_dcm_error
from compliant_walk.controller.dcm.toe_off import roll_m
from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.estimation.model_error import MODEL_ERROR
from compliant_walk.controller.interface.enums import SINGLE
from compliant_walk.controller.interface.gait import Hold, HoldReason
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import as_kernel_record
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.loop_budget import loop_delay_s
from compliant_walk.controller.planning.gait_sequencer import GaitSequencer
from compliant_walk.controller.static_gait.com_trajectory import COM_REFERENCE

RAMP_SHARE = 0.5  # a foot's load ramps over at most this share of a double support
DCM_INTEGRAL_LEAK_S = 5.0  # time constant of the DCM error integral's leak [s]
LATE_TOUCHDOWN_MAX_S = 0.15  # a single support waits at most this long for a late touchdown [s]
LATE_HEIGHT_M = 0.01  # ... while the swing sole is more than this above the stance sole [m]
EARLY_TOUCHDOWN_S = 0.03  # a single support this much shorter than planned ended at an early touchdown [s]


def contact_ramp_s(config: ControllerConfig, double_support_s: float) -> float:
    """The corner-load ramp of the dynamic gait [s]: ``contact_ramp_s``, but at most half a
    double support (the landing foot's ramp up, then the leaving foot's ramp down)."""
    return min(config.forces.contact_ramp_s, RAMP_SHARE * double_support_s)


class DcmGait:
    """The reference and the law of the dynamic gait, one kernel call per cycle (the bench
    reports its time under com_regulator)."""

    def __init__(self, sequencer: GaitSequencer, config: ControllerConfig, mass_kg: float, gravity_m_s2: float,
                 period_s: float, sole_half_length_m: float = 0.0):
        """``sole_half_length_m`` [m]: what ``config.dcm.heel_to_toe`` is a share of (dcm/toe_off.py)."""
        self.omega_per_s = math.sqrt(gravity_m_s2 / config.com_plan.height_m)
        self.com_height_m = config.com_plan.height_m
        self.sequencer = sequencer
        self.roll_m = roll_m(config.dcm.heel_to_toe, sole_half_length_m)  # the VRP's heel-to-toe roll [m]
        self.table = build_plan(sequencer.plan, sequencer.phases, self.omega_per_s, roll_m=self.roll_m)
        self.reference = new_dcm_reference()  # this cycle's, in G (dcm_plan.DCM_REFERENCE)
        self.largest_error_m = 0.0  # the predicted touchdown error's largest component [m] (when predicted this cycle)
        self.regulator = DcmRegulator(mass_kg=mass_kg, gravity_m_s2=gravity_m_s2, com_height_m=config.com_plan.height_m,
                                      gain_per_s=config.dcm.gain_per_s,
                                      height_gains=(config.com_regulator.kp_z, config.com_regulator.kd_z),
                                      filter_s=config.com_regulator.force_filter_s if config.actuator.ideal else 0.0,
                                      period_s=period_s, integral=(config.dcm.ki_per_s2, DCM_INTEGRAL_LEAK_S, 0.1),
                                      loop_delay_s=loop_delay_s(config.actuator, period_s))
        self.regulator.weigh_support_by_agreement(config.dcm.support_agreement_m_s)
        law = self.regulator.law[0]
        self.touchdown_error = law.touchdown  # the predicted touchdown DCM error [m, G] (a view)
        self._f_p, self._cop = law.f_p, law.cop  # what update returns (views)
        self._xi_measured, self._xi_desired = law.xi, self.reference[0].xi  # views
        self._index, self._phase_start_s = sequencer.index, sequencer.phase_start_s  # the phase of last cycle
        # the table as a plain structured array: a recarray's slice or row field costs 4-100 us a phase change
        self._plan = as_kernel_record(self.table.view(np.ndarray))
        self._row = self._plan[self._index:self._index + 1]  # its row of the plan (a one-element view)
        self._scratch = new_dcm_reference()
        self._held_s = 0.0  # how long this double support is held after an early touchdown [s]
        self._pending: Hold | None = None  # the hold update found, for the sequencer's next advance
        self._late_s = 0.0  # how long this single support has waited for its touchdown [s]
        self._ramp_s = contact_ramp_s(config, sequencer.gait.double_support_s)
        self._period_s = period_s
        self._before_leaving = config.dcm.hold_before_leaving
        self.early_touchdowns = 0  # double supports re-planned after an early touchdown
        self.swing_moment = law.moment  # the swing leg's k_dot the law's CoP is shifted for (a view; SwingLeg writes it)

    def update(self, t: float, state, supporting: np.ndarray, estimate, com_reference: np.ndarray,
               remaining_s: float = -1.0) -> tuple[np.ndarray, np.ndarray]:
        """This cycle's reference and f_P (3,) [N] with its CoP (3,) [m, from the CoM] (rows
        of the law's record: valid until the next cycle), in one kernel call: ``state`` the estimator's KinematicState,
        ``supporting`` the (8,) corner mask, ``estimate`` the ModelErrorEstimate; ``com_reference`` (a
        com_trajectory.COM_REFERENCE record) receives the CoM reference (its ``pos`` and ``vel``). With
        ``remaining_s`` >= 0 [s] (StepRecovery.remaining_s) the same call predicts the DCM error at
        the touchdown that far ahead (step_recovery.touchdown_dcm_error) into ``touchdown_error``,
        its largest component into ``largest_error_m``."""
        seq, reg = self.sequencer, self.regulator
        if seq.index != self._index:
            self._phase_changed(seq.index, seq.phase_start_s)
        elapsed = t - self._phase_start_s
        if self._held_s > 0.0:
            self._pending = self._hold(t, elapsed)
        self.largest_error_m = dcm_cycle.unchecked(self._row, elapsed, state.record, reg.corner_loads,
                                                   supporting, reg.law, self.reference, estimate.record,
                                                   com_reference, remaining_s)
        return self._f_p, self._cop

    def _phase_changed(self, index: int, start_s: float) -> None:
        """A new phase began at ``start_s`` [s]. After a single support cut short by an early
        touchdown (by d seconds), the double support's DCM piece starts where the single
        support's reference stood at the touchdown (its DCM, velocity and CoM) instead of at
        its planned end, ahead of it, and lasts d longer: the reference keeps the plan's timing
        and does not jump. The sequencer's double support is held for those d seconds with
        both feet loaded (:meth:`_hold`; docs/design.md, "Dynamic gait on terrain")."""
        table, plan, previous = self.table, self._plan, self._index
        self._index, self._phase_start_s, began_s = index, start_s, self._phase_start_s
        self._row = plan[index:index + 1]
        self._held_s = 0.0
        kinds = plan["kind"]
        if index != previous + 1 or kinds[index] != K_HERMITE or kinds[previous] != K_EXP:
            return
        lasted_s = start_s - began_s
        early_s = float(plan["duration"][previous]) - lasted_s
        if early_s < EARLY_TOUCHDOWN_S:
            return
        scratch, row = self._scratch, table[index]
        plan_reference(table, previous, lasted_s, self.omega_per_s, scratch)
        ref = scratch[0]
        row.xi0, row.v0, row.com0 = ref.xi[:2], ref.xi_dot[:2], ref.com[:2]
        row.duration += early_s
        self._held_s = early_s
        if index + 1 < len(table):  # the next phase's CoM starts where this one's now ends
            plan_reference(table, index, row.duration, self.omega_per_s, scratch)
            table[index + 1].com0 = ref.com[:2]
        self.early_touchdowns += 1

    def replan(self, table: np.recarray) -> None:
        """Follow ``table`` from now on: a commanded walk's replanning (dcm/commanded_walk.py),
        whose rows up to the current phase are this table's."""
        self.table = table
        self._plan = as_kernel_record(table.view(np.ndarray))
        self._row = self._plan[self._index:self._index + 1]

    def restart_piece(self, t: float) -> None:
        """The current phase's row of the table was replaced (dcm/double_support_rest.py): its
        time runs from ``t`` [s], and no early touchdown's hold is pending."""
        self._phase_start_s, self._held_s, self._pending = t, 0.0, None

    def left_weight(self, t: float) -> float:
        """The left foot's share of the plan-to-G offset at ``t`` [s] (dcm_plan.dcm_reference's blend)."""
        row = self._row
        duration, w0, w1 = float(row["duration"][0]), float(row["weight0"][0]), float(row["weight1"][0])
        s = 1.0
        if duration > 0.0:
            u = min(max((t - self._phase_start_s) / duration, 0.0), 1.0)
            s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
        return float(w0 + s * (w1 - w0))

    def take_hold(self) -> Hold | None:
        """The early touchdown's hold that the last :meth:`update` found (then forgotten): the
        controller applies it before the sequencer's next advance, and nothing reads the
        sequencer's clock in between."""
        hold, self._pending = self._pending, None
        return hold

    @property
    def late_s(self) -> float:
        """How long this single support has waited for a late touchdown [s] (wait_for_touchdown)."""
        return self._late_s

    def wait_for_touchdown(self, t: float, period_s: float, sole_centres: np.ndarray) -> Hold | None:
        """A single support whose time is up while its swing sole is still more than
        ``LATE_HEIGHT_M`` above the stance sole (``sole_centres`` (2, 3) in G [m], the
        controller's kinematics) and no touchdown was seen goes on for at most
        ``LATE_TOUCHDOWN_MAX_S`` (the hold returned keeps the sequencer's clock just short of
        its end; the swing holds its foothold, the DCM reference its end): a swing that lags
        its reference lands before its load ramps up (docs/design.md, "Dynamic gait on terrain")."""
        seq = self.sequencer
        phase = seq.phase
        if phase.kind != SINGLE:
            self._late_s = 0.0
            return None
        target = phase.duration_s - 0.5 * period_s
        elapsed = seq.elapsed_s(t)
        if (elapsed > target and self._late_s < LATE_TOUCHDOWN_MAX_S
                and sole_centres[int(phase.other), 2] - sole_centres[int(phase.stance), 2] > LATE_HEIGHT_M):
            self._late_s += elapsed - target
            return Hold(HoldReason.LATE_TOUCHDOWN, elapsed - target, t, 0.0)
        return None

    def _hold(self, t: float, elapsed_s: float) -> Hold:
        """The hold of the sequencer's double support at the end of the landing foot's load
        ramp for the time an early touchdown cut from the single support (``elapsed_s`` [s]:
        this double support's time by the DCM's clock). With a double support of two ramps that
        is the leaving foot's ramp's first instant, whose bounds cap that foot's corners at their
        loads then (forces/contact_schedule.py); with ``dcm_hold_before_leaving`` it waits 1.5
        control periods before it (in a 0.15 s double support the landing foot then at 0.99 of its
        ramp, its bound near the weight), and the leaving foot's ramp starts from its loads after
        the wait."""
        seq = self.sequencer
        hold_at = self.hold_point_s()
        target = min(elapsed_s, hold_at) if elapsed_s < hold_at + self._held_s else elapsed_s - self._held_s
        return Hold(HoldReason.EARLY_TOUCHDOWN, seq.elapsed_s(t) - target, t, 0.0)

    def hold_point_s(self) -> float:
        """Where in the current double support the sequencer's clock waits after an early
        touchdown [s]: the end of the landing foot's ramp, or with ``dcm_hold_before_leaving``
        1.5 control periods before the leaving foot's ramp if that comes first (the sequencer
        takes a hold a cycle after it is found)."""
        before_leaving = self.sequencer.phase.duration_s - self._ramp_s - 1.5 * self._period_s
        return min(self._ramp_s, before_leaving) if self._before_leaving else self._ramp_s

    def dcm_estimated(self) -> np.ndarray:
        """The DCM measured last cycle, in G [m] (z: the CoM's height)."""
        return self._xi_measured

    def dcm_desired(self) -> np.ndarray:
        """The DCM reference of last cycle, in G [m]."""
        return self._xi_desired


@kernel("f8(row, f8, kinematics, f8[:], b1[:], law, reference, estimate, com_reference, f8)",
        writes=("law", "reference", "estimate", "com_reference"),
        records={"row": PHASE, "kinematics": KINEMATIC_STATE, "law": DCM_LAW, "reference": DCM_REFERENCE,
                 "estimate": MODEL_ERROR, "com_reference": COM_REFERENCE})
def dcm_cycle(row, elapsed_s, kinematics, last_fz, supporting, law, reference, estimate, com_reference, remaining_s):
    """``dcm_plan.dcm_reference`` (``row``: the phase's row of the plan table, a one-element view) then
    ``dcm_regulator.dcm_force``, one call (the arguments are theirs; the estimate's sole centres, CoM, CoM
    velocity, corners and corner velocities come as ``kinematics``, ``KinematicState.record``: one argument
    for five arrays; the law's state, f_P and its CoP are fields of ``law``), then with ``remaining_s`` >= 0
    the touchdown error's prediction (into ``law.touchdown``; returns its largest component [m], else 0)."""
    k, w = kinematics[0], law[0]
    dcm_reference(row, 0, elapsed_s, w.omega, w.com_height, k.sole_centres, reference, com_reference)
    dcm_force(law, estimate, reference, kinematics, last_fz, supporting)
    if remaining_s < 0.0:
        return 0.0
    return touchdown_dcm_error(law, reference, k.corners, supporting, remaining_s)
