"""Reading a robot's MJCF or URDF into an MjSpec, with the usual fixes, each reported in one line.

- URDF mesh paths: ``package://NAME/...`` through the description's ``[packages]``, else a
  folder named NAME above the URDF; relative paths from the URDF's folder.
- A URDF's own ``<mujoco>`` block is kept: the compiler settings the adapter needs are merged into it.
- Meshes MuJoCo cannot read (``.dae``, ``.ply``, ``.glb`` ...) are converted to STL in memory
  with trimesh (the optional extra ``mesh``); without it, or for a missing file, the geoms
  that use them are dropped (the robot's own geoms only show in pictures; they collide with
  nothing).
- Zero masses and inertias that break the triangle inequality are repaired with MuJoCo's
  ``balanceinertia``, ``boundmass`` and ``boundinertia``, the links named.

Every failure that remains is a ConfigError naming the robot TOML and the key.
"""

from __future__ import annotations

import hashlib
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from compliant_walk.errors import ConfigError

MUJOCO_MESH_SUFFIXES = (".stl", ".obj", ".msh")
BOUND_MASS_KG = 1e-3          # the least mass of a moving link after the repair
BOUND_INERTIA_KG_M2 = 1e-6    # the least principal inertia after the repair
MESH_EXTRA = "pip install 'compliant-walk[mesh]'"
_COMPILER = {"strippath": "false", "fusestatic": "false", "discardvisual": "false"}
_INERTIA_ERRORS = ("mass and inertia", "inertia must satisfy", "balanceinertia", "boundmass", "positive definite",
                   "eigenvalues")
_converted: dict[tuple[str, float], bytes | None] = {}


def read_spec(desc, fixes: list[str]) -> mujoco.MjSpec:
    """``desc``'s file as an MjSpec, its meshes readable; appends one line per fix to ``fixes``."""
    err = lambda msg: ConfigError(msg, key="file", source=desc.source)  # noqa: E731
    try:
        if desc.is_urdf:
            spec = mujoco.MjSpec.from_string(urdf_text(desc, fixes))
        else:
            spec = mujoco.MjSpec.from_file(desc.file)
    except ValueError as exc:
        raise err(f"{Path(desc.file).name} is not a model MuJoCo can read: {exc}") from None
    except OSError as exc:
        raise err(f"{desc.file} cannot be read: {exc}") from None
    _fix_meshes(spec, desc, fixes)
    return spec


def urdf_text(desc, fixes: list[str]) -> str:
    """The URDF with its mesh paths absolute and the adapter's compiler settings in its ``<mujoco>`` block."""
    try:
        root = ET.fromstring(Path(desc.file).read_text())
    except ET.ParseError as exc:
        raise ConfigError(f"{Path(desc.file).name} is not valid XML: {exc}", key="file", source=desc.source) from None
    if root.tag != "robot":
        raise ConfigError(f"{Path(desc.file).name}: no <robot> element at the top", key="file", source=desc.source)
    folder = Path(desc.file).parent
    packages = dict(desc.packages)
    relative, found = 0, {}
    for mesh in root.iter("mesh"):
        name = mesh.get("filename")
        if not name:
            continue
        match = re.match(r"package://([^/]+)/(.*)", name)
        if match:
            package, rest = match.groups()
            base = packages.get(package) or found.get(package) or _package_folder(folder, package)
            if base is None:
                raise ConfigError(f"mesh {name!r}: no folder for package {package!r}; give it in [packages] "
                                  f"({package} = \"/path/to/{package}\")", key=f"packages.{package}", source=desc.source)
            if package not in packages and package not in found:
                found[package] = base
                fixes.append(f"package://{package}/ read from {base} (a folder above the URDF)")
            mesh.set("filename", str(Path(base) / rest))
        elif name.startswith("file://"):
            mesh.set("filename", name[len("file://"):])
        elif not Path(name).is_absolute():
            mesh.set("filename", str((folder / name).resolve()))
            relative += 1
    if relative:
        fixes.append(f"{relative} mesh path(s) relative to the URDF resolved from {folder}")
    block = root.find("mujoco")
    if block is None:
        block = ET.Element("mujoco")
        root.insert(0, block)
    compiler = block.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(block, "compiler")
    for key, value in _COMPILER.items():
        compiler.set(key, value)
    return ET.tostring(root, encoding="unicode")


def _package_folder(folder: Path, package: str) -> str | None:
    for parent in (folder, *folder.parents):
        if parent.name == package:
            return str(parent)
        if (parent / package).is_dir():
            return str(parent / package)
    return None


def _fix_meshes(spec: mujoco.MjSpec, desc, fixes: list[str]) -> None:
    folder = Path(desc.file).parent / (spec.meshdir or "")
    converted, dropped_missing, dropped_format = [], [], []
    assets = dict(spec.assets)
    have_trimesh = _trimesh() is not None
    for mesh in list(spec.meshes):
        if not mesh.file:
            continue
        path = Path(mesh.file) if Path(mesh.file).is_absolute() else (folder / mesh.file)
        suffix = path.suffix.lower()
        if not path.is_file():
            dropped_missing.append(mesh)
            continue
        mesh.file = str(path.resolve())
        if suffix in MUJOCO_MESH_SUFFIXES:
            continue
        data = _to_stl(path) if have_trimesh else None
        if data is None:
            dropped_format.append(mesh)
            continue
        key = f"converted-{hashlib.sha1(str(path).encode()).hexdigest()[:12]}.stl"
        assets[key] = data
        mesh.file = key
        converted.append(suffix)
    spec.meshdir = ""
    spec.assets = assets
    if converted:
        kinds = ", ".join(sorted(set(converted)))
        fixes.append(f"{len(converted)} mesh(es) in {kinds} converted to STL with trimesh (MuJoCo cannot read {kinds})")
    if dropped_missing or dropped_format:
        gone = dropped_missing + dropped_format
        names = {m.name for m in gone}
        count = 0
        for geom in list(spec.geoms):
            if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.meshname in names:
                spec.delete(geom)
                count += 1
        for mesh in gone:
            spec.delete(mesh)
        why = []
        if dropped_format:
            kinds = ", ".join(sorted({Path(str(m.file)).suffix.lower() for m in dropped_format}))
            why.append(f"{len(dropped_format)} in {kinds}, which MuJoCo cannot read ({MESH_EXTRA} converts them)")
        if dropped_missing:
            why.append(f"{len(dropped_missing)} missing")
        fixes.append(f"meshes dropped ({'; '.join(why)}) with their {count} geom(s): they only show in pictures")


def _trimesh():
    try:
        import trimesh
    except ImportError:
        return None
    return trimesh


def _to_stl(path: Path) -> bytes | None:
    key = (str(path), path.stat().st_mtime)
    if key not in _converted:
        trimesh = _trimesh()
        try:
            mesh = trimesh.load(str(path), force="mesh")
            if path.suffix.lower() == ".dae":
                mesh.apply_transform(collada_to_z_up(path.read_text(errors="replace")[:20000]))
            data = None
            if len(getattr(mesh, "faces", ())) > 0:
                out = io.BytesIO()
                mesh.export(out, file_type="stl")
                data = out.getvalue()
        except Exception:  # noqa: BLE001 - any decoder failure drops the mesh (it only shows in pictures)
            data = None
        _converted[key] = data
    return _converted[key]


def collada_to_z_up(head: str) -> np.ndarray:
    """The 4x4 transform that takes a Collada file's coordinates (its ``<unit meter>`` and
    ``<up_axis>``, read from the start of the file ``head``) to metres, z up."""
    unit = re.search(r"<unit\b[^>]*\bmeter=\"([^\"]+)\"", head)
    up = re.search(r"<up_axis>\s*([XYZ])_UP", head)
    scale = float(unit.group(1)) if unit else 1.0
    turns = {"Y": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],   # y up: +90 deg about x
             "X": [[0, -1, 0], [0, 0, -1], [1, 0, 0]]}  # x up, -y right
    rot = turns.get(up.group(1) if up else "Z", np.eye(3))
    out = np.eye(4)
    out[:3, :3] = scale * np.asarray(rot, dtype=float)
    return out


def compile_repaired(spec: mujoco.MjSpec, desc, fixes: list[str]) -> mujoco.MjModel:
    """Compile ``spec``; on MuJoCo's mass or inertia errors, repair (balanceinertia,
    boundmass, boundinertia), naming the links, and compile again."""
    try:
        return spec.compile()
    except ValueError as exc:
        message = str(exc)
        if not any(k in message.lower() for k in _INERTIA_ERRORS):
            raise ConfigError(f"{Path(desc.file).name} does not compile in MuJoCo: {message}", key="file",
                              source=desc.source) from None
    bad = bad_inertia_bodies(spec)
    spec.compiler.balanceinertia = True
    spec.compiler.boundmass = max(spec.compiler.boundmass, BOUND_MASS_KG)
    spec.compiler.boundinertia = max(spec.compiler.boundinertia, BOUND_INERTIA_KG_M2)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise ConfigError(f"{Path(desc.file).name} does not compile in MuJoCo, even with its inertias repaired: {exc}",
                          key="file", source=desc.source) from None
    fixes.append(f"inertias repaired (balanceinertia, boundmass {BOUND_MASS_KG} kg, boundinertia "
                 f"{BOUND_INERTIA_KG_M2} kg m^2) of: {', '.join(bad) or 'bodies MuJoCo rejected'}")
    return model


def bad_inertia_bodies(spec: mujoco.MjSpec) -> list[str]:
    """The bodies with joints whose mass is not positive or whose inertia is not a physical one."""
    bad = []
    moving = {joint.parent.name for joint in spec.joints}
    for body in spec.bodies:
        if body.name == "world" or body.name not in moving:
            continue
        full = np.asarray(body.fullinertia, dtype=float)
        if np.isfinite(full).all() and np.any(full != 0):
            mat = np.array([[full[0], full[3], full[4]], [full[3], full[1], full[5]], [full[4], full[5], full[2]]])
            diag = np.linalg.eigvalsh(mat)
        else:
            diag = np.sort(np.asarray(body.inertia, dtype=float))
        if body.mass <= 0 or diag.min() <= 0 or diag[0] + diag[1] < diag[2] * (1 - 1e-9):
            bad.append(body.name)
    return bad
