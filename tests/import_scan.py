"""Which compliant_walk modules a source file imports, in any form (a helper of the tests)."""

from __future__ import annotations

import ast
from pathlib import Path

import compliant_walk

SRC = Path(compliant_walk.__file__).resolve().parent


def module_name(path: Path) -> str:
    """``compliant_walk.controller.swing.swing_leg`` for .../compliant_walk/controller/swing/swing_leg.py."""
    parts = path.resolve().relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, package: str | None = None) -> list[str]:
    """Absolute names of every module an import statement in ``path`` may load.

    ``package``: the package relative imports are resolved against (default: the file's own).
    Lazily imported public names of ``compliant_walk`` count as their modules.
    """
    if package is None:
        name = module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    names: list[str] = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1])
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module or ""
            names.append(module)
            names.extend(f"{module}.{alias.name}" for alias in node.names)
            if module == "compliant_walk":  # the package's lazily imported public names
                names.extend(compliant_walk._EXPORTS.get(alias.name, "") for alias in node.names)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) in (
                "import_module", "__import__"):
            names.extend(a.value for a in node.args if isinstance(a, ast.Constant) and isinstance(a.value, str))
    return names
