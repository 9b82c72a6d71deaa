"""The DCM law's cycle rerun on copies of its record, with one field set (a helper of the tests
that compare the law's output with an input and without it)."""

import numpy as np

from compliant_walk.controller.dcm.dcm_regulator import CLIP_MARGIN_M, clip_to_support, dcm_force
from compliant_walk.controller.interface.enums import DOUBLE


def supporting_corners(controller) -> np.ndarray:
    """(8,) which corners support in the controller's current phase (both feet in a double support)."""
    phase = controller.sequencer.phase
    return phase.stance == np.arange(8) // 4 if phase.kind != DOUBLE else np.ones(8, dtype=bool)


def rerun_law(controller, field: str, values) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """This cycle of ``controller``'s DCM law rerun once per value of ``field`` on copies of its
    record and of the weight estimate's: (f_P [N], CoP from the CoM [m], CoP shift [m]) each."""
    dcm, state = controller.dcm, controller.estimator.state
    supporting = supporting_corners(controller)
    outputs = []
    for value in values:
        copy = dcm.regulator.law.copy()
        copy[0][field] = value
        dcm_force(copy, controller.model_error.record.copy(), dcm.reference, state.record,
                  dcm.regulator.corner_loads, supporting)
        outputs.append((np.array(copy[0].f_p), np.array(copy[0].cop), np.array(copy[0].shift)))
    return outputs


def cop_is_free(controller, cop: np.ndarray) -> bool:
    """Whether the CoP ``cop`` [m, from the CoM] lies inside the support polygon with 1 mm to spare
    beyond the law's clip margin (at the clip a CoP is not free to move)."""
    state = controller.estimator.state
    com = state.record[0].com
    x, y = clip_to_support(com[0] + cop[0], com[1] + cop[1], state.corners, supporting_corners(controller),
                           CLIP_MARGIN_M + 1e-3)
    return bool(np.hypot(x - com[0] - cop[0], y - com[1] - cop[1]) <= 1e-12)
