"""Kernel boundaries stay short and checkable (controller/kernels/jit.py, kernels/records.py).

* No function in ``controller/`` takes more than 10 parameters (``self`` and ``cls`` not
  counted): a block's kernels take a few named records instead of long positional lists.
* With ``COMPLIANT_WALK_CHECKED=1`` the kernels are compiled with bounds checks on: an index
  outside an array raises IndexError (in a subprocess, since the mode is read at import).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import compliant_walk

CONTROLLER = Path(compliant_walk.__file__).parent / "controller"
MAX_PARAMETERS = 10


def parameter_count(function: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = function.args
    count = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)
    positional = a.posonlyargs + a.args
    return count - (1 if positional and positional[0].arg in ("self", "cls") else 0)


def long_signatures() -> dict[str, int]:
    """``path:Class.function`` -> its parameter count, for every function over the limit."""
    found = {}
    for path in sorted(CONTROLLER.rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            for child in ast.iter_child_nodes(node):
                child.parent = node  # type: ignore[attr-defined]
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and parameter_count(node) > MAX_PARAMETERS:
                owner = getattr(node, "parent", None)
                name = f"{owner.name}.{node.name}" if isinstance(owner, ast.ClassDef) else node.name
                found[f"{path.relative_to(CONTROLLER).as_posix()}:{name}"] = parameter_count(node)
    return found


def test_the_parameter_count_sees_positional_keyword_and_star_parameters_but_not_self():
    tree = ast.parse("class A:\n    def f(self, a, /, b, *c, d, **e): pass\ndef g(self, x): pass")
    method, function = tree.body[0].body[0], tree.body[1]
    assert parameter_count(method) == 5 and parameter_count(function) == 1


def test_no_function_in_the_controller_takes_more_than_10_parameters():
    found = long_signatures()
    assert not found, f"functions with more than {MAX_PARAMETERS} parameters (pass a named record): {found}"


CHECKED_PROBE = """
import numpy as np
from compliant_walk.controller.kernels import jit
from compliant_walk.controller.kernels.filters import low_pass
assert jit.CHECKED
try:
    low_pass(np.zeros(4), np.zeros(3), 0.5)  # reads x[3]: one past the end
except IndexError:
    print("IndexError")
"""


def test_in_checked_mode_a_kernel_reading_past_an_array_raises_index_error():
    env = dict(os.environ, COMPLIANT_WALK_CHECKED="1")
    env.pop("NUMBA_DISABLE_JIT", None)
    done = subprocess.run([sys.executable, "-c", CHECKED_PROBE], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "IndexError", done.stdout[-2000:]


def test_the_kernels_are_compiled_without_bounds_checks_unless_asked():
    from compliant_walk.controller.kernels import jit

    assert jit.CHECKED == (os.environ.get("COMPLIANT_WALK_CHECKED", "") not in ("", "0"))
