"""The small enumerations the controller and the analysis share: feet, phase kinds, support codes.

They are ``IntEnum``s, so a foot indexes the (2, ...) per-foot arrays and the run log's
``support`` column keeps its integer codes (0 double, 1 left, 2 right). "No foot" is
``None`` at the Python level; a compiled kernel that needs it as an integer gets -1
(:data:`NO_FOOT`), converted where the kernel is called.
Reading a member through its class (``Foot.LEFT``) costs a few hundred ns on Python 3.11, a
module-level alias (``LEFT`` below) one global lookup: the per-cycle code uses the aliases.
A member handed to a compiled kernel makes numba's dispatch tens of microseconds slower
than an ``int``: convert with ``int()`` (or :func:`kernel_foot`) at the call.
"""

from __future__ import annotations

from enum import IntEnum

NO_FOOT = -1  # "no foot" as the kernels take it (an i8 argument)


class Foot(IntEnum):
    """A foot; its value indexes the per-foot arrays (left first, as in ``names.SIDES``)."""

    LEFT = 0
    RIGHT = 1

    @property
    def other(self) -> Foot:
        """The other foot."""
        return Foot(1 - self.value)


class PhaseKind(IntEnum):
    """A support phase of the gait: a CoM transfer on both feet, or a swing on one."""

    DOUBLE = 0
    SINGLE = 1


class Support(IntEnum):
    """Which feet support the robot, as the run log's ``support`` column codes it."""

    DOUBLE = 0
    LEFT = 1
    RIGHT = 2

    @classmethod
    def on(cls, foot: Foot) -> Support:
        """Single support on ``foot``."""
        return cls(1 + int(foot))

    @classmethod
    def of(cls, kind: PhaseKind, stance: Foot) -> Support:
        """The support of a phase of kind ``kind`` whose stance foot is ``stance``."""
        return cls.DOUBLE if kind == PhaseKind.DOUBLE else cls.on(stance)


LEFT, RIGHT = Foot.LEFT, Foot.RIGHT
FEET = (LEFT, RIGHT)
DOUBLE, SINGLE = PhaseKind.DOUBLE, PhaseKind.SINGLE


def kernel_foot(foot: Foot | None) -> int:
    """``foot`` as a kernel takes it: its index, or :data:`NO_FOOT` for None."""
    return NO_FOOT if foot is None else int(foot)
