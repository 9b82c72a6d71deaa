"""What the controller computed in its last cycle, for logging and analysis."""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.interface.enums import Support


class Diagnostics:
    """One cycle's references and forces. The controller keeps one and refills it each cycle
    (:meth:`record`) with views of its own buffers, so what it holds is valid until the next
    ``step``: copy what you keep (the loop's log does). ``supporting_corners`` is a shared,
    read-only mask.

    Vectors are kept in G (the gravity-aligned frame at the trunk); the support frame's
    origin and the S-frame values the log wants are derived only when read.

    Attributes:
        support: which feet support (Support: 0 double, 1 left foot only, 2 right foot only).
        step: swings completed.
        corners_g: (8, 3) sole corners in G [m].
        com_desired_g, com_estimated_g: (3,) desired and estimated CoM in G [m].
        cop_from_com: (3,) desired CoP minus the estimated CoM [m].
        corner_force_desired: (8,) desired vertical corner forces [N].
        supporting_corners: (8,) mask of the corners of supporting feet.
        ground_force: (3,) desired ground applied force f_P [N].
    """

    __slots__ = ("support", "step", "corners_g", "com_desired_g", "com_estimated_g", "cop_from_com",
                 "corner_force_desired", "supporting_corners", "ground_force", "_origin_g")

    def __init__(self, support: Support = Support.DOUBLE, step: int = 0, corners_g: np.ndarray | None = None,
                 com_desired_g: np.ndarray | None = None, com_estimated_g: np.ndarray | None = None,
                 cop_from_com: np.ndarray | None = None, corner_force_desired: np.ndarray | None = None,
                 supporting_corners: np.ndarray | None = None, ground_force: np.ndarray | None = None):
        self.support = support
        self.step = step
        self.corners_g = np.zeros((8, 3)) if corners_g is None else corners_g
        self.com_desired_g = np.zeros(3) if com_desired_g is None else com_desired_g
        self.com_estimated_g = np.zeros(3) if com_estimated_g is None else com_estimated_g
        self.cop_from_com = np.zeros(3) if cop_from_com is None else cop_from_com
        self.corner_force_desired = np.zeros(8) if corner_force_desired is None else corner_force_desired
        self.supporting_corners = np.ones(8, bool) if supporting_corners is None else supporting_corners
        self.ground_force = np.zeros(3) if ground_force is None else ground_force
        self._origin_g: np.ndarray | None = None

    def record(self, support: Support, step: int, corners_g: np.ndarray, com_desired_g: np.ndarray,
               com_estimated_g: np.ndarray, cop_from_com: np.ndarray, corner_force_desired: np.ndarray,
               supporting_corners: np.ndarray, ground_force: np.ndarray) -> None:
        """This cycle's values (no copies: about 0.3 us, where a fresh object with copies cost 1.5 us)."""
        self.support, self.step, self.corners_g, self.com_desired_g = support, step, corners_g, com_desired_g
        self.com_estimated_g, self.cop_from_com, self.corner_force_desired = com_estimated_g, cop_from_com, corner_force_desired
        self.supporting_corners, self.ground_force, self._origin_g = supporting_corners, ground_force, None

    @property
    def origin_g(self) -> np.ndarray:
        """The support frame's origin in G: the centre of the supporting corners [m]."""
        if self._origin_g is None:
            sup = self.supporting_corners
            self._origin_g = (sup @ self.corners_g) / float(sup.sum())
        return self._origin_g

    @property
    def com_desired(self) -> np.ndarray:
        """Desired CoM in S [m]."""
        return self.com_desired_g - self.origin_g

    @property
    def com_estimated(self) -> np.ndarray:
        """Estimated CoM in S [m]."""
        return self.com_estimated_g - self.origin_g

    @property
    def cop_desired(self) -> np.ndarray:
        """Desired CoP in S [m]."""
        return self.com_estimated_g + self.cop_from_com - self.origin_g
