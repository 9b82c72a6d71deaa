"""The package is layered, and imports point only down the layers.

From the bottom: ``errors`` (0), ``params`` (1), ``robot`` (2), ``controller`` (3),
``scenarios`` (4), ``plant`` (5; built from a scenario's ``[plant]`` and ``[sim]``), ``sim`` and
``analysis`` (6), ``outputs`` (7), ``experiments``, ``bench`` and ``viewer`` (8), the command line
``cli`` (9) and ``python -m`` (10). A module may
import its own package and any lower layer; two packages of one layer do not import each other.
"""

from __future__ import annotations

from pathlib import Path

from import_scan import SRC, imported_modules, module_name

LAYERS = {
    "errors": 0, "params": 1,
    "robot": 2,
    "controller": 3,
    "scenarios": 4,
    "plant": 5,
    "sim": 6, "analysis": 6,
    "outputs": 7,
    "experiments": 8, "bench": 8, "viewer": 8,
    "cli": 9, "__main__": 10,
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


# Inside the controller: sub-packages by responsibility, in layers of their own. A block
# imports only lower layers (and its own package); the kernels import no block.
CONTROLLER_LAYERS = {
    "kernels": 0,
    "interface": 1,
    "params": 2,
    "estimation": 3, "planning": 3,
    "forces": 4, "torques": 4,
    "swing": 5, "static_gait": 5, "safety": 5,
    "dcm": 6,
    "": 7,  # the controller's root modules: controller.py (the cycle of Fig. 2), blocks.py (its blocks), warm_up.py
}


def controller_part(module: str) -> str | None:
    """The controller sub-package of a module ('' for the controller's root modules), or None outside it."""
    parts = module.split(".")
    if parts[:2] != ["compliant_walk", "controller"]:
        return None
    if len(parts) == 2:
        return ""
    return parts[2] if (SRC / "controller" / parts[2]).is_dir() else ""


def controller_violations(path: Path) -> list[str]:
    own = controller_part(module_name(path))
    bad = []
    for name in imported_modules(path):
        other = controller_part(name)
        if other is None or other == own or other not in CONTROLLER_LAYERS:
            continue
        if CONTROLLER_LAYERS[other] >= CONTROLLER_LAYERS[own]:
            bad.append(f"{module_name(path)} ({own or 'root'}, layer {CONTROLLER_LAYERS[own]}) imports {name} "
                       f"({other or 'root'}, layer {CONTROLLER_LAYERS[other]})")
    return bad


def controller_files() -> list[Path]:
    return [p for p in (SRC / "controller").rglob("*.py") if p != SRC / "controller" / "__init__.py"]


def test_every_controller_module_sits_in_a_sub_package_with_a_layer():
    for path in controller_files():
        assert controller_part(module_name(path)) in CONTROLLER_LAYERS, f"{path.relative_to(SRC)} is in no layer"
    assert {p.stem for p in (SRC / "controller").glob("*.py")} <= {"__init__", "blocks", "controller", "warm_up"}


def test_controller_imports_point_only_down_its_layers():
    bad = [v for path in controller_files() for v in controller_violations(path)]
    assert not bad, "\n".join(bad)


def test_the_controller_layer_check_flags_a_kernel_importing_a_block():
    probe = SRC / "controller" / "kernels" / "_probe_layers.py"
    for source, flagged in (("from compliant_walk.controller.static_gait.com_trajectory import hold", True),
                            ("from compliant_walk.controller.controller import CompliantWalkController", True),
                            ("from compliant_walk.controller.kernels.jit import kernel", False)):
        probe.write_text(source + "\n")
        try:
            assert bool(controller_violations(probe)) == flagged, source
        finally:
            probe.unlink()
