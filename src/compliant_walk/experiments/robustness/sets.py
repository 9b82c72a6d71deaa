"""The randomised sets of the robustness suite: which keys each draws, over which range and
law, on which scenarios.

``half``: the single factors' half ranges (factors.py), every one at once, the bandwidth
log-uniformly, whether the single-factor limits run first. ``hardware``: every imperfection
of a real robot at once, each uniformly over a hardware-like range (a hydraulic servo of
20-60 Hz with up to 4 ms of torque and 4 ms of sensor delay among them); no limits; the
controller is told the nominal actuator, the middle of each of its ranges (:func:`nominal_actuator`:
40 Hz, 2 + 2 ms, 1.5 N m of joint friction), as a robot's maker would know it (``--ideal-actuator``: told nothing).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from compliant_walk.experiments.robustness.factors import FACTORS, random_vary


class Law(enum.Enum):
    """How a key is drawn (the sweep file's distribution)."""

    UNIFORM = "uniform"
    LOG_UNIFORM = "loguniform"


@dataclass(frozen=True)
class Draw:
    """One key's range [lo, hi] and law."""

    key: str
    lo: float
    hi: float
    law: Law = Law.UNIFORM

    def __post_init__(self) -> None:
        if not self.lo <= self.hi:
            raise ValueError(f"Draw {self.key}: lo {self.lo} > hi {self.hi}")


@dataclass(frozen=True)
class RandomSet:
    """A named set: its draws, the scenarios it runs by default and whether the single-factor
    limits run before it."""

    name: str
    draws: tuple[Draw, ...]
    scenarios: tuple[str, ...]
    limits: bool
    title: str
    #: fixed keys (a grid of one value each) the runs share: the controller's assumed actuator
    told: tuple[tuple[str, float], ...] = ()

    def vary(self) -> dict[str, Draw]:
        return {d.key: d for d in self.draws}


#: the plant's actuator draws and the controller key that assumes each
ACTUATOR_KEYS = (("plant.torque_bandwidth_hz", "controller.actuator_bandwidth_hz"),
                 ("plant.sensor_delay_s", "controller.actuator_sensor_delay_s"),
                 ("plant.torque_delay_s", "controller.actuator_torque_delay_s"),
                 ("plant.joint_friction", "controller.actuator_friction_nm"))


def nominal_actuator(draws: tuple[Draw, ...]) -> tuple[tuple[str, float], ...]:
    """The controller told the middle of each of the plant's actuator ranges in ``draws``."""
    by_key = {d.key: d for d in draws}
    return tuple((told, 0.5 * (by_key[plant].lo + by_key[plant].hi)) for plant, told in ACTUATOR_KEYS
                 if plant in by_key)


def _half_draws() -> tuple[Draw, ...]:
    return tuple(Draw(key, lo, hi, Law.LOG_UNIFORM if key.endswith("bandwidth_hz") else Law.UNIFORM)
                 for key, (lo, hi) in random_vary(FACTORS).items())


HALF = RandomSet(
    "half", _half_draws(),
    ("level", "rocker-across", "step-up", "step-down", "dynamic", "rocker-across-dynamic"), limits=True,
    title="every factor drawn at once, uniformly within half of its range (bandwidth log-uniformly)")

_HARDWARE_DRAWS = (
    Draw("plant.mass_scale", 0.9, 1.1), Draw("plant.com_offset[0]", -0.02, 0.02),
    Draw("plant.com_offset[1]", -0.02, 0.02), Draw("plant.friction", 0.5, 1.0),
    Draw("plant.joint_noise", 0.0, 0.003), Draw("plant.gyro_noise", 0.0, 0.05),
    Draw("plant.torque_bandwidth_hz", 20.0, 60.0), Draw("plant.torque_delay_s", 0.0, 0.004),
    Draw("plant.torque_noise", 0.0, 2.0), Draw("plant.sensor_delay_s", 0.0, 0.004),
    Draw("plant.encoder_resolution", 0.0, 0.001), Draw("plant.gyro_bias[0]", -0.02, 0.02),
    Draw("plant.gyro_bias[1]", -0.02, 0.02), Draw("plant.imu_tilt_bias_deg[0]", -1.0, 1.0),
    Draw("plant.imu_tilt_bias_deg[1]", -1.0, 1.0), Draw("plant.joint_friction", 0.0, 3.0),
    Draw("plant.link_mass_noise", 0.0, 0.1), Draw("plant.ground_stiffness", 0.01, 0.04))
HARDWARE = RandomSet(
    "hardware", _HARDWARE_DRAWS, ("level", "rocker-across", "step-down", "dynamic"), limits=False,
    title="every imperfection of a real robot drawn at once, each uniformly over its hardware range, the "
          "controller told the middle of the actuator's ranges", told=nominal_actuator(_HARDWARE_DRAWS))

SETS: dict[str, RandomSet] = {s.name: s for s in (HALF, HARDWARE)}
