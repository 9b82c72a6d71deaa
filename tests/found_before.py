"""The dynamic gait's estimate and crossing steps as they were where some contrast cases were found.

Before the support's velocity came from the loaded corners that stand still
(controller/dcm/support_velocity.py), the dynamic gait's gyro low-pass went from 10 to 5 ms and its
crossing steps came on, and before the walk could stop on both feet in any double support (the
backward and side rests, controller/dcm/double_support_rest.py), these walks fell without the
mechanism each test shows, and walked with it.
With today's defaults some of them walk without it, and one falls either way (docs/design.md, "The
support's velocity"): so these tests pin the settings they were found with, and say so.
"""

from __future__ import annotations

#: flat [controller] keys: the support's velocity by the loads alone, the 10 ms gyro low-pass, no crossing
#: steps, and no stop on both feet beyond the first double support (the backward and side rests came after)
AS_FOUND = {"dcm_support_agreement_m_s": 0.0, "gyro_filter_s": 0.01, "recovery_crossing": False,
            "recovery_backward_rest": False, "recovery_side_rest": False}
