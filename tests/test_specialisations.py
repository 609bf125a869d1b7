"""The compiled kernel is compiled once per argument type, not once per constant.

numba types a Python ``int`` or ``bool`` constant passed to a compiled function as a literal
(``Literal[int](0)``) and compiles the callee once for every value: a second copy of
``pairwise_certificate`` (0 or COMPASS_STEPS compass steps) and three of ``cable_clearance``
(its three selections) were found that way, with the events of ``numba.core.event`` on a fresh
cache (explorer/solvers/_kernel.py, module notes). These tests read the source instead: they
compile nothing and run in a fraction of a second.

The scan sees calls by bare name (``callee(x, 0)``, the form the compiled modules use) with a
constant written in the call, as a literal, a negated literal or an upper-case module
constant, positional or keyword. It does not see calls through a module attribute
(``module.callee(x, 0)``), nor a constant first bound to a local variable (``k = 0;
callee(x, k)``, which numba also types as a literal) or folded from an expression.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
import textwrap
import types

import numpy as np
from numba.core.registry import CPUDispatcher

import explorer.physics
import explorer.solvers
from explorer.solvers._kernel import _plain


def _compiled_modules():
    for package in (explorer.physics, explorer.solvers):
        for info in pkgutil.iter_modules(package.__path__):
            module = importlib.import_module(f"{package.__name__}.{info.name}")
            yield module


def _literal_arguments(module):
    """(function, line, callee, argument) of the compiled calls, by bare name, that pass a
    Python int or bool constant written in the call (see the module notes for what is not seen).
    """
    tree = ast.parse(open(module.__file__).read())
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.FunctionDef):
            continue
        if not isinstance(getattr(module, node.name, None), CPUDispatcher):
            continue
        for call in ast.walk(node):
            if not isinstance(call, ast.Call) or not isinstance(call.func, ast.Name):
                continue
            if not isinstance(getattr(module, call.func.id, None), CPUDispatcher):
                continue
            for arg in list(call.args) + [k.value for k in call.keywords]:
                value = None
                if isinstance(arg, ast.Constant):
                    value = arg.value
                elif isinstance(arg, ast.UnaryOp) and isinstance(arg.operand, ast.Constant):
                    value = arg.operand.value
                elif isinstance(arg, ast.Name) and arg.id.lstrip("_").isupper():
                    value = getattr(module, arg.id, None)       # a module constant
                if isinstance(value, (bool, int)) and not isinstance(value, np.integer):
                    found.append((node.name, call.lineno, call.func.id, ast.unparse(arg)))
    return found


def test_no_python_literal_reaches_a_compiled_callee():
    """No compiled function passes a Python int or bool constant to another compiled one.

    Such a call compiles the callee once more for each value (the module notes of
    explorer/solvers/_kernel.py); ``np.int64(...)``, ``np.bool_(...)`` or a numpy-integer
    constant keeps one specialisation.
    """
    found = []
    for module in _compiled_modules():
        found += [(module.__name__,) + f for f in _literal_arguments(module)]
    assert found == []


def test_the_checker_finds_a_literal(tmp_path):
    """The scan above is not vacuous: a module with literal arguments is reported."""
    source = textwrap.dedent("""
        import numba
        import numpy as np
        @numba.njit
        def callee(a, k):
            return a + k
        @numba.njit
        def caller(a):
            return callee(a, 2) + callee(a, -1) + callee(a, np.int64(3)) + callee(a, 0.5)
    """)
    path = tmp_path / "fake_kernel.py"
    path.write_text(source)
    module = types.ModuleType("fake_kernel")
    module.__file__ = str(path)
    exec(compile(source, str(path), "exec"), module.__dict__)
    found = _literal_arguments(module)
    assert [(f[0], f[2], f[3]) for f in found] == [("caller", "callee", "2"),
                                                   ("caller", "callee", "-1")]


def test_plain_makes_a_frozen_array_writable():
    """A read-only array (a frozen Robot's) reaches the kernel as a writable C-order copy.

    numba types read-only arrays apart from writable ones and would compile the pose loop
    again (explorer/solvers/_kernel.py, module notes); a writable one is passed as it is.
    """
    frozen = np.arange(6.0).reshape(2, 3)
    frozen.setflags(write=False)
    out = _plain(frozen)
    assert out.flags.writeable and out.flags.c_contiguous
    np.testing.assert_array_equal(out, frozen)
    ready = np.zeros((2, 3))
    assert _plain(ready) is ready
    strided = np.arange(12.0).reshape(3, 4)[:, ::2]
    assert _plain(strided).flags.c_contiguous
