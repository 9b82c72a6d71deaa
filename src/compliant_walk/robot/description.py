"""A robot description: which file, which joints are the legs, where the soles are.

A description is read from a robot TOML file (format in README.md, "Use it on your own
robot"; the shipped ones are ``robot/talos.toml`` and ``robot/g1.toml``) or is the shipped
TaeMu model (:data:`TAEMU`). Reading checks the file's keys, types and ranges; the names
are checked against the model file when it is compiled (``robot/adapter.py``). Every
problem is one :class:`~compliant_walk.errors.ConfigError` naming the TOML file and key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path
from typing import Any

from compliant_walk.errors import ConfigError
from compliant_walk.robot import names as taemu

SHIPPED_ROBOTS = ("taemu", "talos", "g1")
#: the optional pip package with the TALOS and G1 models (extra ``robots``)
ROBOT_DATA_PACKAGE = "example-robot-data"
ROBOT_DATA_PLACEHOLDER = "{example-robot-data}"  # in a path: that package's share/example-robot-data folder
KEYS = ("name", "file", "trunk", "imu", "com_height", "joint_armature", "joint_damping", "legs", "sole", "hold",
        "torque_limits", "packages")
SOLE_KEYS = ("length", "width", "centre", "corners", "left", "right")


@dataclass(frozen=True)
class SoleRect:
    """A rectangular sole in the frame of the body of each leg's ankle-roll joint: its
    centre [m] on the sole plane (left foot; the right foot mirrors y), length along x and
    width along y [m]. The four corners are derived from it."""

    length_m: float
    width_m: float
    centre_m: tuple[float, float, float]


@dataclass(frozen=True)
class RobotDescription:
    """One robot: its model file and the names the controller needs (README.md, "Use it on your own robot").

    Attributes:
        name: short name (``taemu``, ``talos``, ``g1`` or the TOML's).
        file: absolute path of the MJCF or URDF.
        prepared: the file already holds the motors, sensors, sole sites and IMU under the
            names of ``robot/robot_names.py`` (the shipped TaeMu MJCF); otherwise
            ``robot/adapter.py`` adds them.
        legs: (12,) left leg then right leg: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
        trunk: the floating-base body.
        imu: a site or body whose frame the IMU takes (mounted on the trunk or on a held body).
        sole: the sole rectangle, or None when ``corners`` names four sites per foot (or
            ``sole_frames`` are given without a length and width: measured on the feet).
        corners: ((left 4), (right 4)) corner sites in the order front-left, front-right,
            back-right, back-left, or () with ``sole``.
        sole_frames: (left, right) a body or site on each sole plane (the sole is centred on
            it when ``sole`` gives the size, else on the foot's collision geometry), or ().
        hold: (joint, angle [rad]) of the joints held fixed; every other joint that is not a
            leg joint is held at 0.
        torque_limits_nm: (joint, limit [N m]) replacing the file's effort limit.
        com_height_m: the walking CoM height above the soles [m], or None: derived
            (docs/design.md, "Gains that follow the robot").
        joint_armature: rotor inertia added to each leg joint [kg m^2].
        joint_damping: viscous damping of each leg joint [N m s/rad].
        packages: (name, folder) for ``package://name/...`` mesh paths of a URDF.
        source: the TOML file, for error messages (None: built in Python).
    """

    name: str
    file: str
    legs: tuple[str, ...]
    trunk: str
    imu: str = taemu.IMU_SITE
    sole: SoleRect | None = None
    corners: tuple[tuple[str, ...], ...] = ()
    sole_frames: tuple[str, ...] = ()
    hold: tuple[tuple[str, float], ...] = ()
    torque_limits_nm: tuple[tuple[str, float], ...] = ()
    com_height_m: float | None = None
    joint_armature: float = 0.05
    joint_damping: float = 0.2
    packages: tuple[tuple[str, str], ...] = ()
    prepared: bool = False
    source: str | None = None

    @property
    def is_urdf(self) -> bool:
        return self.file.lower().endswith(".urdf")


def _taemu() -> RobotDescription:
    xml = str(resources.files("compliant_walk.robot").joinpath("taemu.xml"))
    return RobotDescription(name="taemu", file=xml, legs=taemu.JOINTS, trunk=taemu.TRUNK_BODY,
                            corners=(taemu.FOOT_CORNER_SITES["left"], taemu.FOOT_CORNER_SITES["right"]),
                            com_height_m=0.76, prepared=True)


TAEMU = _taemu()


def robot_data_folder(source: str | None = None, key: str | None = None) -> Path:
    """The installed example-robot-data's model folder, or a ConfigError saying how to install it."""
    try:
        folder = Path(str(distribution(ROBOT_DATA_PACKAGE).locate_file("cmeel.prefix/share/example-robot-data")))
    except PackageNotFoundError:
        folder = None
    if folder is None or not folder.is_dir():
        raise ConfigError(f"this robot's model comes from the optional package {ROBOT_DATA_PACKAGE}, which is not "
                          "installed: pip install 'compliant-walk[robots]'", key=key, source=source)
    return folder


def load_robot(model: str, relative_to: str | Path | None = None, key: str = "robot.model",
               scenario: str | None = None) -> RobotDescription:
    """The description named by a scenario's ``[robot] model``: a shipped robot's name or
    the path of a robot TOML (relative to ``relative_to``, the scenario's folder)."""
    if not isinstance(model, str) or not model:
        raise ConfigError(f"expected a robot name ({', '.join(SHIPPED_ROBOTS)}) or the path of a robot TOML, "
                          f"got {model!r}", key=key, source=scenario)
    if model == "taemu":
        return TAEMU
    if model in SHIPPED_ROBOTS:
        return load_description_file(Path(str(resources.files("compliant_walk.robot").joinpath(f"{model}.toml"))))
    path = Path(model)
    if not path.is_absolute() and relative_to is not None:
        path = Path(relative_to) / path
    if not path.is_file():
        raise ConfigError(f"{model!r} is neither a shipped robot ({', '.join(SHIPPED_ROBOTS)}) nor a robot TOML file",
                          key=key, source=scenario)
    return load_description_file(path)


def load_description_file(path: Path) -> RobotDescription:
    """Read and check a robot TOML (keys, types, ranges, that the model file exists)."""
    source = str(path)
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"not valid TOML: {err}", source=source) from None
    return description_from_dict(data, source, path.parent)


def description_from_dict(data: dict[str, Any], source: str | None, folder: Path) -> RobotDescription:
    err = lambda msg, key=None: ConfigError(msg, key=key, source=source)  # noqa: E731
    for key in data:
        if key not in KEYS:
            raise err(f"unknown key. Valid keys: {', '.join(KEYS)}", key)
    for key in ("file", "trunk", "legs", "sole"):
        if key not in data:
            raise err("required key missing", key)
    name = _string(data.get("name", Path(source).stem if source else "robot"), "name", source)
    file = _path(_string(data["file"], "file", source), folder, "file", source)
    if not file.lower().endswith((".urdf", ".xml")):
        raise err(f"{file!r}: expected an MJCF (.xml) or URDF (.urdf) file", "file")
    if not Path(file).is_file():
        raise err(f"no such file {file!r}", "file")
    legs = _legs(data["legs"], source)
    corners, sole, sole_frames = _sole(data["sole"], source)
    hold = tuple((str(j), _number(v, f"hold.{j}", source, -6.3, 6.3)) for j, v in _mapping(data, "hold", source).items())
    limits = tuple((str(j), _number(v, f"torque_limits.{j}", source, 0.0, 1e5, lo_open=True))
                   for j, v in _mapping(data, "torque_limits", source).items())
    for joint, _ in limits:
        if joint not in legs:
            raise err(f"not a leg joint; the leg joints: {', '.join(legs)}", f"torque_limits.{joint}")
    for joint, _ in hold:
        if joint in legs:
            raise err("a leg joint cannot be held", f"hold.{joint}")
    packages = [(str(k), _path(_string(v, f"packages.{k}", source), folder, f"packages.{k}", source))
                for k, v in _mapping(data, "packages", source).items()]
    if ROBOT_DATA_PLACEHOLDER in str(data["file"]) and ROBOT_DATA_PACKAGE not in dict(packages):
        packages.append((ROBOT_DATA_PACKAGE, str(robot_data_folder(source, "file"))))
    com = data.get("com_height")
    return RobotDescription(
        name=name, file=file, legs=legs, trunk=_string(data["trunk"], "trunk", source),
        imu=_string(data.get("imu", taemu.IMU_SITE), "imu", source), sole=sole, corners=corners,
        sole_frames=sole_frames, hold=hold,
        torque_limits_nm=limits, com_height_m=None if com is None else _number(com, "com_height", source, 0.2, 2.0),
        joint_armature=_number(data.get("joint_armature", 0.05), "joint_armature", source, 0.0, 10.0),
        joint_damping=_number(data.get("joint_damping", 0.2), "joint_damping", source, 0.0, 100.0),
        packages=tuple(packages), source=source)


def _string(value: Any, key: str, source: str | None) -> str:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"expected a non-empty string, got {value!r}", key=key, source=source)
    return value


def _number(value: Any, key: str, source: str | None, lo: float, hi: float, lo_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"expected a number in [{lo}, {hi}], got {value!r}", key=key, source=source)
    if value < lo or value > hi or (lo_open and value == lo):
        raise ConfigError(f"{value!r} is out of range; valid range {'(' if lo_open else '['}{lo}, {hi}]",
                          key=key, source=source)
    return float(value)


def _mapping(data: dict[str, Any], key: str, source: str | None) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"expected a table [{key}], got {value!r}", key=key, source=source)
    return value


def _path(text: str, folder: Path, key: str, source: str | None) -> str:
    if ROBOT_DATA_PLACEHOLDER in text:
        text = text.replace(ROBOT_DATA_PLACEHOLDER, str(robot_data_folder(source, key)))
    path = Path(text)
    return str(path if path.is_absolute() else (folder / path).resolve())


def _joint_list(value: Any, key: str, source: str | None, count: int) -> tuple[str, ...]:
    if not isinstance(value, list) or len(value) != count or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"expected {count} names, got {value!r}", key=key, source=source)
    return tuple(value)


def _legs(value: Any, source: str | None) -> tuple[str, ...]:
    if not isinstance(value, dict) or set(value) != set(taemu.SIDES):
        raise ConfigError("expected a table with keys left and right, each six joints: "
                          f"{', '.join(taemu.LEG_JOINT_KINDS)}", key="legs", source=source)
    legs = sum((_joint_list(value[side], f"legs.{side}", source, taemu.LEG) for side in taemu.SIDES), ())
    if len(set(legs)) != len(legs):
        raise ConfigError("a joint is named twice", key="legs", source=source)
    return legs


def _sole(value: Any, source: str | None) -> tuple[tuple[tuple[str, ...], ...], SoleRect | None, tuple[str, ...]]:
    if not isinstance(value, dict):
        raise ConfigError("expected a table [sole]", key="sole", source=source)
    for key in value:
        if key not in SOLE_KEYS:
            raise ConfigError(f"unknown key. Valid keys: {', '.join(SOLE_KEYS)}", key=f"sole.{key}", source=source)
    if "corners" in value:
        if len(value) != 1:
            raise ConfigError("give either corners, or left and right (sole frames), or length, width and centre",
                              key="sole", source=source)
        corners = value["corners"]
        if not isinstance(corners, dict) or set(corners) != set(taemu.SIDES):
            raise ConfigError("expected a table with keys left and right, each four sites (front-left, front-right, "
                              "back-right, back-left)", key="sole.corners", source=source)
        return tuple(_joint_list(corners[s], f"sole.corners.{s}", source, 4) for s in taemu.SIDES), None, ()
    if "left" in value or "right" in value:
        frames = tuple(_string(value.get(s), f"sole.{s}", source) for s in taemu.SIDES)
        if "centre" in value:
            raise ConfigError("the sole is centred by its frames: give no centre with left and right", key="sole.centre",
                              source=source)
        if ("length" in value) != ("width" in value):
            raise ConfigError("give both length and width, or neither (measured on the feet' collision geometry)",
                              key="sole.width" if "length" in value else "sole.length", source=source)
        if "length" not in value:
            return (), None, frames
        return (), SoleRect(length_m=_number(value["length"], "sole.length", source, 0.02, 1.0),
                            width_m=_number(value["width"], "sole.width", source, 0.02, 1.0),
                            centre_m=(0.0, 0.0, 0.0)), frames
    for key in ("length", "width", "centre"):
        if key not in value:
            raise ConfigError("required key missing (or give corners, or left and right sole frames)",
                              key=f"sole.{key}", source=source)
    centre = value["centre"]
    if not isinstance(centre, list) or len(centre) != 3:
        raise ConfigError(f"expected 3 numbers [m], got {centre!r}", key="sole.centre", source=source)
    return (), SoleRect(length_m=_number(value["length"], "sole.length", source, 0.02, 1.0),
                        width_m=_number(value["width"], "sole.width", source, 0.02, 1.0),
                        centre_m=tuple(_number(c, "sole.centre", source, -1.0, 1.0) for c in centre)), ()
