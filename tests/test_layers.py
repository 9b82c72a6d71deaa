"""The package is layered, and imports point only down the layers.

From the bottom: ``errors`` (0), ``params`` (1), ``robot`` (2), ``controller`` (3), ``plant``
and ``scenarios`` (4), ``sim`` and ``analysis`` (5), ``outputs`` (6), ``experiments``,
``bench`` and ``viewer`` (7), the command line ``cli`` (8) and ``python -m`` (9). A module may
import its own package and any lower layer; two packages of one layer do not import each other.
"""

from __future__ import annotations

from pathlib import Path

from import_scan import SRC, imported_modules, module_name

LAYERS = {
    "errors": 0, "params": 1,
    "robot": 2,
    "controller": 3,
    "plant": 4, "scenarios": 4,
    "sim": 5, "analysis": 5,
    "outputs": 6,
    "experiments": 7, "bench": 7, "viewer": 7,
    "cli": 8, "__main__": 9,
}
ROOT_MODULES = {"cli.py", "errors.py", "params.py", "__init__.py", "__main__.py"}


def top(module: str) -> str:
    """The first component under compliant_walk ('' for the package itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def violations(path: Path) -> list[str]:
    own = top(module_name(path))
    bad = []
    for name in imported_modules(path):
        if not name.startswith("compliant_walk.") or top(name) not in LAYERS:
            continue
        other = top(name)
        if other != own and LAYERS[other] >= LAYERS[own]:
            bad.append(f"{module_name(path)} (layer {LAYERS[own]}) imports {name} (layer {LAYERS[other]})")
    return bad


def package_files() -> list[Path]:
    return [p for p in SRC.rglob("*.py") if p.parent != SRC or p.name != "__init__.py"]


def test_the_package_root_holds_only_the_entry_points():
    assert {p.name for p in SRC.glob("*.py")} == ROOT_MODULES
    assert {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()} <= set(LAYERS)


def test_every_module_belongs_to_a_layer():
    for path in package_files():
        assert top(module_name(path)) in LAYERS, f"{path.relative_to(SRC)} is in no layer"


def test_imports_point_only_down_the_layers():
    bad = [v for path in package_files() for v in violations(path)]
    assert not bad, "\n".join(bad)


def test_the_layer_check_flags_an_upward_import(tmp_path, monkeypatch):
    """The check can fail: a controller module that imports the closed loop is flagged."""
    probe = SRC / "controller" / "_probe_layers.py"
    for source, flagged in (("from compliant_walk.sim.closed_loop import simulate", True),
                            ("from ..plant import plant", True),
                            ("from compliant_walk import simulate", True),
                            ("from compliant_walk.robot import names", False),
                            ("from .kernels.jit import kernel", False)):
        probe.write_text(source + "\n")
        try:
            assert bool(violations(probe)) == flagged, source
        finally:
            probe.unlink()
