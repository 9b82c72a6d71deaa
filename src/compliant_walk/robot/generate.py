"""Generated biped descriptions for the tests: a TaeMu-like 12-joint biped drawn from a seed,
written as a URDF or an MJCF with its meshes and a robot TOML.

What a seed draws: the leg length (0.5-2 x TaeMu's 0.81 m) and the mass (0.5-2 x 64 kg);
the file format; the frame every link is written in (the trunk facing +x, +y, -x or -y;
foot frames with z down); each joint axis's sign; the foot's collision geometry (a box, an
STL, OBJ or PLY mesh, the meshes at paths relative to the file); whether the trunk is the
file's root or hangs below a massless ``base_link``; how the TOML gives the sole (sole frames,
or a rectangle where the frames allow). A zero-mass head on a joint asks for the inertia
repair. Nothing in it is TaeMu's file: the numbers are a plain box-and-link model.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

LEG_M, MASS_KG = 0.81, 64.4  # the size and mass at scale 1 (TaeMu's leg length; about TaeMu's mass)
KINDS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
AXES = ((0, 0, 1), (1, 0, 0), (0, 1, 0), (0, 1, 0), (0, 1, 0), (1, 0, 0))
RANGES = ((-0.5, 0.5), (-0.5, 0.5), (-1.6, 0.6), (-0.05, 2.3), (-1.0, 1.0), (-0.6, 0.6))
LIMITS_PER_KG_M = (300, 300, 300, 300, 200, 100)  # effort limits [N m] at 62.25 kg x 0.81 m, scaled by mass x size
FOOT_FORMATS = ("box", "stl", "obj", "ply")


@dataclass(frozen=True)
class Biped:
    """What one seed drew (module docstring)."""

    seed: int
    size: float          # leg length / 0.81 m
    mass: float          # mass / 64.4 kg
    fmt: str             # "urdf" or "mjcf"
    yaw_deg: int         # the file's frames: the conventional turned by this about z (forward: +x, -y, -x, +y)
    foot_down: bool      # foot frames with z down
    signs: tuple[int, ...]
    foot_mesh: str       # one of FOOT_FORMATS
    base_root: bool      # the trunk below a massless base_link
    sole_rect: bool      # the TOML gives a rectangle (only where the foot frames' x is forward or backward)


def draw(seed: int) -> Biped:
    rng = np.random.default_rng(seed)
    yaw = int(rng.choice([0, 90, 180, 270]))
    foot_down = bool(rng.random() < 0.5)
    return Biped(seed=seed, size=float(np.exp(rng.uniform(np.log(0.5), np.log(2.0)))),
                 mass=float(np.exp(rng.uniform(np.log(0.5), np.log(2.0)))), fmt=str(rng.choice(["urdf", "mjcf"])),
                 yaw_deg=yaw, foot_down=foot_down, signs=tuple(int(s) for s in rng.choice([-1, 1], 12)),
                 foot_mesh=str(rng.choice(FOOT_FORMATS)), base_root=bool(rng.random() < 0.5),
                 sole_rect=bool(yaw in (0, 180) and rng.random() < 0.5))


def _rot_z(deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw of ``rot`` (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    pitch = float(np.arcsin(-np.clip(rot[2, 0], -1.0, 1.0)))
    if abs(np.cos(pitch)) < 1e-9:
        return float(np.arctan2(-rot[1, 2], rot[1, 1])), pitch, 0.0
    return float(np.arctan2(rot[2, 1], rot[2, 2])), pitch, float(np.arctan2(rot[1, 0], rot[0, 0]))


def _quat(rot: np.ndarray) -> tuple[float, ...]:
    w = np.sqrt(max(0.0, 1.0 + np.trace(rot))) / 2.0
    if w > 1e-6:
        return (w, (rot[2, 1] - rot[1, 2]) / (4 * w), (rot[0, 2] - rot[2, 0]) / (4 * w), (rot[1, 0] - rot[0, 1]) / (4 * w))
    i = int(np.argmax(np.diag(rot)))
    j, k = (i + 1) % 3, (i + 2) % 3
    v = np.zeros(4)
    v[i + 1] = np.sqrt(max(0.0, 1.0 + rot[i, i] - rot[j, j] - rot[k, k])) / 2.0
    v[0] = (rot[k, j] - rot[j, k]) / (4 * v[i + 1])
    v[j + 1] = (rot[j, i] + rot[i, j]) / (4 * v[i + 1])
    v[k + 1] = (rot[k, i] + rot[i, k]) / (4 * v[i + 1])
    return tuple(v)


@dataclass
class _Link:
    name: str
    parent: str | None
    joint: str | None     # None: fixed to the parent
    kind: int             # index into KINDS, or -1
    origin: np.ndarray    # conventional frame, at the zero pose [m]
    rot: np.ndarray       # the link frame's axes in the conventional frame
    mass: float
    box: np.ndarray       # full sizes of its box [m] (its visual and inertia)
    box_at: np.ndarray    # the box centre from the origin, conventional [m]


def _links(b: Biped) -> list[_Link]:
    a, m = b.size, b.mass
    turn = _rot_z(b.yaw_deg)
    foot_rot = turn @ (np.diag([1.0, -1.0, -1.0]) if b.foot_down else np.eye(3))
    z = np.zeros(3)
    links = [_Link("trunk", "base_link" if b.base_root else None, None, -1, np.array([0, 0, 0.0]), turn, 36.0 * m,
                   np.array([0.25, 0.35, 0.4]) * a, np.array([0, 0, 0.15]) * a)]
    for s, side in enumerate(("l", "r")):
        y = (0.1 if s == 0 else -0.1) * a
        hip = np.array([0.0, y, -0.1 * a])
        knee, ankle = hip + [0, 0, -0.36 * a], hip + [0, 0, -0.72 * a]
        parts = [("hip_yaw_link", hip, 1.0, [0.08, 0.08, 0.08], z), ("hip_roll_link", hip, 1.0, [0.08, 0.08, 0.08], z),
                 ("thigh", hip, 6.0, [0.1, 0.1, 0.36], [0, 0, -0.18]), ("shank", knee, 4.0, [0.08, 0.08, 0.36],
                                                                          [0, 0, -0.18]),
                 ("ankle_link", ankle, 0.5, [0.05, 0.05, 0.05], z), ("foot", ankle, 1.7, [0.25, 0.15, 0.04],
                                                                      [0.025, 0, -0.07])]
        parent = "trunk"
        for k, (name, origin, mass, box, at) in enumerate(parts):
            link = f"{side}_{name}"
            links.append(_Link(link, parent, f"{side}_{KINDS[k]}", k, np.asarray(origin, float),
                               foot_rot if name == "foot" else turn, mass * m, np.asarray(box) * a,
                               np.asarray(at, float) * a))
            parent = link
        links.append(_Link(f"{side}_sole", f"{side}_foot", None, -1, ankle + [0.025 * a, 0, -0.09 * a], foot_rot, 0.0,
                           np.zeros(3), z))
    links.append(_Link("head", "trunk", "neck", -1, np.array([0, 0, 0.4 * a]), turn, 0.0, np.zeros(3), z))
    return links


def _box_inertia(mass: float, box: np.ndarray) -> np.ndarray:
    x, y, zz = box
    return mass / 12.0 * np.array([y * y + zz * zz, x * x + zz * zz, x * x + y * y])


def _box_mesh(size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    v = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float) * size / 2
    f = np.array([[0, 2, 3], [0, 3, 1], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4], [2, 6, 7], [2, 7, 3],
                  [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]])
    return v, f


def _write_mesh(path: Path, size: np.ndarray) -> None:
    v, f = _box_mesh(size)
    if path.suffix == ".stl":
        data = bytearray(b"generated box".ljust(80, b" ") + struct.pack("<I", len(f)))
        for tri in f:
            data += struct.pack("<12fH", 0, 0, 0, *v[tri].ravel(), 0)
        path.write_bytes(bytes(data))
    elif path.suffix == ".obj":
        path.write_text("".join(f"v {x:.6f} {y:.6f} {zz:.6f}\n" for x, y, zz in v)
                        + "".join(f"f {i + 1} {j + 1} {k + 1}\n" for i, j, k in f))
    else:
        path.write_text(f"ply\nformat ascii 1.0\nelement vertex {len(v)}\nproperty float x\nproperty float y\n"
                        f"property float z\nelement face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
                        + "".join(f"{x:.6f} {y:.6f} {zz:.6f}\n" for x, y, zz in v)
                        + "".join(f"3 {i} {j} {k}\n" for i, j, k in f))


def _fmt(values) -> str:
    return " ".join(f"{float(x):.6g}" for x in values)


def _axis_and_range(b: Biped, link: _Link) -> tuple[np.ndarray, tuple[float, float], float]:
    side = 0 if link.name.startswith("l_") else 1
    sign = b.signs[6 * side + link.kind]
    lo, hi = RANGES[link.kind]
    limit = LIMITS_PER_KG_M[link.kind] * b.mass * MASS_KG / 62.25 * b.size
    return sign * (link.rot.T @ np.array(AXES[link.kind], float)), ((lo, hi) if sign > 0 else (-hi, -lo)), limit


def _urdf(b: Biped, links: list[_Link], foot_file: dict[str, str]) -> str:
    by = {link.name: link for link in links}
    out = [f'<robot name="generated_{b.seed}">']
    if b.base_root:
        out.append('  <link name="base_link"/>')
        out.append('  <joint name="base_to_trunk" type="fixed"><parent link="base_link"/><child link="trunk"/>'
                   '<origin xyz="0 0 0.05" rpy="0 0 0.4"/></joint>')
    for link in links:
        out.append(f'  <link name="{link.name}">')
        if link.mass > 0:
            inv = link.rot.T
            out.append(f'    <inertial><origin xyz="{_fmt(inv @ link.box_at)}" rpy="{_fmt(_rpy(inv))}"/>'
                       f'<mass value="{link.mass:.6g}"/><inertia ixx="{{0:.6g}}" ixy="0" ixz="0" iyy="{{1:.6g}}" iyz="0" '
                       f'izz="{{2:.6g}}"/></inertial>'.format(*_box_inertia(link.mass, link.box)))
            origin = f'<origin xyz="{_fmt(inv @ link.box_at)}" rpy="{_fmt(_rpy(inv))}"/>'
            out.append(f'    <visual>{origin}<geometry><box size="{_fmt(link.box)}"/></geometry></visual>')
            shape = (f'<mesh filename="{foot_file[link.name]}"/>' if link.name in foot_file
                     else f'<box size="{_fmt(link.box)}"/>')
            out.append(f'    <collision>{origin}<geometry>{shape}</geometry></collision>')
        out.append("  </link>")
        if link.parent is None or link.parent == "base_link":
            continue
        parent = by[link.parent]
        xyz, rpy = parent.rot.T @ (link.origin - parent.origin), _rpy(parent.rot.T @ link.rot)
        if link.joint is None:
            out.append(f'  <joint name="{link.name}_fixed" type="fixed"><parent link="{parent.name}"/>'
                       f'<child link="{link.name}"/><origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/></joint>')
            continue
        if link.kind < 0:
            axis, (lo, hi), limit = link.rot.T @ np.array([0.0, 0.0, 1.0]), (-1.0, 1.0), 10.0
        else:
            axis, (lo, hi), limit = _axis_and_range(b, link)
        out.append(f'  <joint name="{link.joint}" type="revolute"><parent link="{parent.name}"/>'
                   f'<child link="{link.name}"/><origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/><axis xyz="{_fmt(axis)}"/>'
                   f'<limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{limit:.6g}" velocity="10"/></joint>')
    out.append("</robot>")
    return "\n".join(out) + "\n"


def _mjcf(b: Biped, links: list[_Link], foot_file: dict[str, str]) -> str:
    children: dict[str | None, list[_Link]] = {}
    for link in links:
        children.setdefault(link.parent if link.parent != "base_link" else "base_link", []).append(link)
    meshes = "".join(f'<mesh name="{n}_mesh" file="{Path(f).name}"/>' for n, f in foot_file.items())
    out = [f'<mujoco model="generated_{b.seed}"><compiler angle="radian" meshdir="meshes"/>'
           f"<asset>{meshes}</asset><worldbody>"]

    def body(link: _Link, parent: _Link | None, depth: int) -> None:
        pad = "  " * depth
        if parent is None:
            pos, rot = np.array([0.0, 0.0, 1.2 * b.size]), link.rot
        else:
            pos, rot = parent.rot.T @ (link.origin - parent.origin), parent.rot.T @ link.rot
        out.append(f'{pad}<body name="{link.name}" pos="{_fmt(pos)}" quat="{_fmt(_quat(rot))}">')
        if parent is None and not b.base_root:
            out.append(f"{pad}  <freejoint/>")
        if link.joint is not None:
            if link.kind < 0:
                axis, (lo, hi), limit = link.rot.T @ np.array([0.0, 0.0, 1.0]), (-1.0, 1.0), 10.0
            else:
                axis, (lo, hi), limit = _axis_and_range(b, link)
            out.append(f'{pad}  <joint name="{link.joint}" axis="{_fmt(axis)}" range="{lo:.6g} {hi:.6g}" limited="true" '
                       f'actuatorfrcrange="{-limit:.6g} {limit:.6g}" actuatorfrclimited="true"/>')
        if link.mass > 0:
            inv = link.rot.T
            out.append(f'{pad}  <inertial pos="{_fmt(inv @ link.box_at)}" quat="{_fmt(_quat(inv))}" mass="{link.mass:.6g}" '
                       f'diaginertia="{_fmt(_box_inertia(link.mass, link.box))}"/>')
            geom = (f'type="mesh" mesh="{link.name}_mesh"' if link.name in foot_file
                    else f'type="box" size="{_fmt(link.box / 2)}"')
            out.append(f'{pad}  <geom {geom} pos="{_fmt(inv @ link.box_at)}" quat="{_fmt(_quat(inv))}" mass="0"/>')
        elif link.joint is None:
            out.append(f'{pad}  <site name="{link.name}" size="0.005"/>')
        for child in children.get(link.name, []):
            body(child, link, depth + 1)
        out.append(f"{pad}</body>")

    trunk = next(link for link in links if link.name == "trunk")
    if b.base_root:
        out.append(f'  <body name="base_link" pos="0 0 {1.25 * b.size:.6g}" euler="0 0 0.4">')
        out.append('    <site name="base_site" size="0.005"/>')
        body(trunk, None, 2)
        out.append("  </body>")
    else:
        body(trunk, None, 1)
    out.append("</worldbody></mujoco>")
    return "\n".join(out) + "\n"


def write_biped(seed: int, folder: Path) -> Path:
    """Write seed ``seed``'s biped (its model file, meshes and ``robot.toml``) into ``folder``;
    the robot TOML's path."""
    b = draw(seed)
    folder.mkdir(parents=True, exist_ok=True)
    links = _links(b)
    foot_file = {}
    if b.foot_mesh != "box":
        (folder / "meshes").mkdir(exist_ok=True)
        for link in links:
            if link.name.endswith("_foot"):
                path = folder / "meshes" / f"{link.name}.{b.foot_mesh}"
                _write_mesh(path, link.box)
                foot_file[link.name] = f"meshes/{path.name}" if b.fmt == "urdf" else path.name
    name = f"generated_{seed}"
    model = folder / (f"{name}.urdf" if b.fmt == "urdf" else f"{name}.xml")
    model.write_text(_urdf(b, links, foot_file) if b.fmt == "urdf" else _mjcf(b, links, foot_file))
    legs = {side: ", ".join(f'"{side[0]}_{kind}"' for kind in KINDS) for side in ("left", "right")}
    if b.sole_rect:
        a = b.size
        foot = next(link for link in links if link.name == "l_foot")
        centre = foot.rot.T @ np.array([0.025 * a, 0.0, -0.09 * a])  # in the file's foot frame
        sole = f"length = {0.25 * a:.6g}\nwidth = {0.15 * a:.6g}\ncentre = [{', '.join(f'{c:.6g}' for c in centre)}]\n"
    else:
        sole = 'left = "l_sole"\nright = "r_sole"\n'
    toml = folder / "robot.toml"
    toml.write_text(f'# generated biped, seed {seed}: {b}\nname = "{name}"\nfile = "{model.name}"\ntrunk = "trunk"\n'
                    f'imu = "trunk"\n\n[legs]\nleft = [{legs["left"]}]\nright = [{legs["right"]}]\n\n[sole]\n{sole}')
    return toml
