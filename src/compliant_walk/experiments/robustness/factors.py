"""The factors of model error, sensor noise and actuator lag the controller must hold under.

Each factor is one scenario key, the value at which the robot walks (``nominal``, the
ideal plant), the far end of the bisection (``worst``), the value the controller must
reach (``target``, the requirement) and the range drawn in the randomised runs
(``half``: half of the target range, every factor at once).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from compliant_walk.scenarios import PlantSpec


@dataclass(frozen=True)
class Factor:
    """One factor's bisection: from ``nominal`` (walks) toward ``worst``.

    ``geometric`` bisects on a log scale (a bandwidth, where 20 Hz to 40 Hz matters as much
    as 40 Hz to 80 Hz). Only ``noisy`` factors run several seeds per value; the others are
    deterministic (one run says it).
    """

    name: str
    key: str
    nominal: float
    worst: float
    target: float
    half: tuple[float, float]
    unit: str = ""
    geometric: bool = False
    noisy: bool = False  # the plant draws from sim.seed: several seeds per value are needed

    def midpoint(self, good: float, bad: float) -> float:
        if self.geometric:
            return (good * bad) ** 0.5
        return 0.5 * (good + bad)

    def reaches(self, limit: float) -> bool:
        """The limit found is at or beyond the target (measured from the nominal value)."""
        return (limit - self.target) * (self.worst - self.nominal) >= -1e-12

    @property
    def field(self) -> str:
        return re.sub(r"\[\d+\]$", "", self.key.split(".", 1)[1])


FACTORS: tuple[Factor, ...] = (
    Factor("mass low", "plant.mass_scale", 1.0, 0.5, 0.8, (0.9, 1.1), "x model"),
    Factor("mass high", "plant.mass_scale", 1.0, 2.0, 1.2, (0.9, 1.1), "x model"),
    Factor("CoM offset x", "plant.com_offset[0]", 0.0, 0.1, 0.03, (-0.015, 0.015), "m"),
    Factor("CoM offset y", "plant.com_offset[1]", 0.0, 0.1, 0.03, (-0.015, 0.015), "m"),
    Factor("friction", "plant.friction", 1.0, 0.05, 0.4, (0.7, 1.0)),
    Factor("joint noise", "plant.joint_noise", 0.0, 0.05, 0.005, (0.0, 0.0025), "rad", noisy=True),
    Factor("gyro noise", "plant.gyro_noise", 0.0, 1.0, 0.1, (0.0, 0.05), "rad/s", noisy=True),
    # lower bandwidth is more lag; half of the range from ideal to 20 Hz: no lag to 40 Hz
    Factor("torque bandwidth", "plant.torque_bandwidth_hz", 1000.0, 1.0, 20.0, (40.0, 1000.0), "Hz", geometric=True),
    # rounded up to whole control periods: any delay in (0, 0.002] s is one cycle
    Factor("sensor delay", "plant.sensor_delay_s", 0.0, 0.05, 0.002, (0.0, 0.001), "s"),
)


def available(factors: tuple[Factor, ...] = FACTORS) -> tuple[tuple[Factor, ...], tuple[Factor, ...]]:
    """(factors whose key this build's schema has, factors whose key it lacks)."""
    fields = {f.name for f in dataclasses.fields(PlantSpec)}
    have = tuple(f for f in factors if f.field in fields)
    return have, tuple(f for f in factors if f.field not in fields)


def random_vary(factors: tuple[Factor, ...]) -> dict[str, tuple[float, float]]:
    """The ``uniform`` range of every key of the randomised runs (one per key)."""
    out: dict[str, tuple[float, float]] = {}
    for f in factors:
        out.setdefault(f.key, f.half)
    return out
