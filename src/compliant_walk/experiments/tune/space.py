"""What ``compliant-walk tune`` searches: named ``[controller]`` gains, each within bounds.

A gain is a number field of :class:`ControllerConfig` (``com_kp_xy``) or one component of a
vector field (``swing_kp[3]``). Its bounds default to half and twice the suite's first
scenario's value, within the key's valid range; ``--bound KEY=LO:HI`` sets them. CMA-ES
works in [0, 1] per gain: logarithmic in the value when the lower bound is above zero (a
gain's effect goes with its ratio), linear otherwise.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from compliant_walk.controller.params.config import ControllerConfig, flat_field
from compliant_walk.controller.params.flat_keys import FLAT_KEYS
from compliant_walk.errors import ConfigError
from compliant_walk.params import describe_range

DEFAULT_GAINS = ("com_kp_xy", "com_kd_xy", "com_ki_xy", "base_kp_nm_rad", "base_kd_nms_rad")
DEFAULT_SPAN = 2.0  # default bounds: [value / DEFAULT_SPAN, value * DEFAULT_SPAN], within the valid range
_NAME = re.compile(r"^([a-z_]+)(?:\[(\d+)\])?$")


@dataclass(frozen=True)
class Gain:
    """One searched gain: its ``[controller]`` key (``com_kp_xy`` or ``swing_kp[3]``), bounds
    and whether it is searched in log(value)."""

    key: str
    lo: float
    hi: float
    log: bool

    @property
    def scenario_key(self) -> str:
        """The dotted scenario key, ``controller.com_kp_xy``."""
        return f"controller.{self.key}"

    def value(self, u: float) -> float:
        """The gain at ``u`` in [0, 1] (clipped)."""
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            return self.lo * (self.hi / self.lo) ** u
        return self.lo + (self.hi - self.lo) * u

    def unit(self, value: float) -> float:
        """Where ``value`` lies in [0, 1] (clipped to the bounds)."""
        value = min(max(float(value), self.lo), self.hi)
        if self.log:
            return math.log(value / self.lo) / math.log(self.hi / self.lo)
        return (value - self.lo) / (self.hi - self.lo)


def tunable_names() -> list[str]:
    """The ``[controller]`` keys that can be tuned: number fields and vector components."""
    names = []
    for key in FLAT_KEYS:
        f = flat_field(key)
        default = f.default
        if isinstance(default, bool) or f.metadata.get("lo") is None:
            continue
        if isinstance(default, tuple):
            names += [f"{key}[{i}]" for i in range(len(default))]
        elif isinstance(default, int | float):
            names.append(key)
    return names


def _field(key: str) -> tuple[dataclasses.Field, int | None]:
    match = _NAME.match(key)
    if match is None or key not in tunable_names():
        raise ConfigError(f"not a tunable [controller] gain; valid: {', '.join(tunable_names())}", source=f"--gains {key}")
    name, index = match.groups()
    return flat_field(name), None if index is None else int(index)


def current_value(config: ControllerConfig, key: str) -> float:
    """The value of gain ``key`` in ``config``."""
    _, index = _field(key)
    value = config.flat()[_NAME.match(key).group(1)]
    return float(value if index is None else value[index])


def _parse_bound(text: str) -> tuple[str, float, float]:
    key, sep, rest = text.partition("=")
    lo_text, sep2, hi_text = rest.partition(":")
    try:
        if not (sep and sep2):
            raise ValueError
        return key.strip(), float(lo_text), float(hi_text)
    except ValueError:
        raise ConfigError("expected KEY=LO:HI, e.g. com_kp_xy=20:80", source=f"--bound {text}") from None


def parse_gains(names: Sequence[str], bounds: Sequence[str], base: ControllerConfig) -> tuple[Gain, ...]:
    """The searched gains: ``names`` (default :data:`DEFAULT_GAINS`) with ``bounds``
    (``KEY=LO:HI``, each for one of the names).

    Raises:
        ConfigError: an unknown or repeated gain, a malformed bound, bounds outside the key's
            valid range or not ``LO < HI``; the message names the option and the valid range.
    """
    names = list(names) or list(DEFAULT_GAINS)
    if len(set(names)) != len(names):
        raise ConfigError(f"a gain is named twice: {', '.join(names)}", source="--gains")
    given: dict[str, tuple[float, float]] = {}
    for text in bounds:
        key, lo, hi = _parse_bound(text)
        if key not in names:
            raise ConfigError(f"{key!r} is not among the tuned gains ({', '.join(names)}); add it to --gains",
                              source=f"--bound {text}")
        given[key] = (lo, hi)
    gains = []
    for key in names:
        field, _ = _field(key)
        meta = field.metadata
        valid_lo, valid_hi = meta["lo"], meta["hi"]
        if key in given:
            lo, hi = given[key]
            where = f"--bound {key}={lo:g}:{hi:g}"
        else:
            value = current_value(base, key)
            if value > 0:
                lo, hi = max(value / DEFAULT_SPAN, valid_lo), min(value * DEFAULT_SPAN, valid_hi)
            else:
                lo, hi = valid_lo, valid_hi
            where = f"--gains {key}"
        low_bad = lo <= valid_lo if meta.get("lo_open") else lo < valid_lo
        high_bad = hi >= valid_hi if meta.get("hi_open") else hi > valid_hi
        if not (math.isfinite(lo) and math.isfinite(hi)) or low_bad or high_bad or not lo < hi:
            raise ConfigError(f"bounds [{lo:g}, {hi:g}] must satisfy LO < HI within the valid range "
                              f"{describe_range(meta)}", source=where)
        gains.append(Gain(key=key, lo=float(lo), hi=float(hi), log=lo > 0))
    return tuple(gains)
