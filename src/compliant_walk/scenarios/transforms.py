"""Named changes of a whole scenario, for comparisons (each returns a new, validated scenario)."""

from __future__ import annotations

import dataclasses

from compliant_walk.controller.params.modes import ComProfile
from compliant_walk.scenarios.schema import Scenario


def without_smooth_allocation(scenario: Scenario) -> Scenario:
    """The same scenario with the contact ramps, the swing PD fades, the f_P low-pass and the
    quintic CoM transfer off (the paper's allocation: a cubic transfer, bounds that switch)."""
    controller = scenario.controller.with_flat(contact_ramp_s=0.0, swing_pd_ramp_s=0.0, com_profile=ComProfile.CUBIC,
                                     force_filter_s=0.0)
    return dataclasses.replace(scenario, controller=controller)
