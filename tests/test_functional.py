"""The functional layer's shape: modules import in one direction only (no cycle, not even
through an import inside a function), the functional layer and the kernels never import
a facade, every public function is documented, and the public modules of the first
layout serve the same functions."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import numpy as np
import pytest

import orientation
from orientation import Rotation, calculus, euler, functional as F, geometry, interpolation, ops, statistics

PACKAGE = Path(orientation.__file__).parent
FACADES = {"orientation.rotation", "orientation.quaternion", "orientation.interpolation", "orientation.geometry",
           "orientation.statistics", "orientation.calculus", "orientation.conventions", "orientation.scipy",
           "orientation.ops", "orientation.euler", "orientation.pose", "orientation"}  # fmt: skip


def _module_name(path: Path) -> str:
    parts = ("orientation",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, set[str]]:
    return {_module_name(p): set() for p in PACKAGE.rglob("*.py")}


def import_graph() -> tuple[dict[str, set[str]], list[tuple[str, str, int]]]:
    """Each module of the package and the modules of the package it imports (anywhere in
    its source, imports inside functions included); and those inside functions, as
    (importer, imported, line)."""
    graph = _modules()
    inner: list[tuple[str, str, int]] = []
    for path in PACKAGE.rglob("*.py"):
        name = _module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(), str(path))
        functions = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]
        nested = {id(n) for f in functions for n in ast.walk(f) if n is not f}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                # "from . import x" names a submodule x where there is one
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in graph else base for a in node.names]
            else:
                continue
            for target in targets:
                if target in graph and target != name:
                    graph[name].add(target)
                    if id(node) in nested:
                        inner.append((name, target, node.lineno))
    return graph, inner


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_module_imports_one_that_imports_it_back():
    graph, _ = import_graph()
    assert cycles(graph) == []


def test_the_library_imports_nothing_inside_functions():
    """The command line (``cli`` and ``__main__``) defers its own modules on purpose, to
    start quickly; everywhere else every import is at the top of the module."""
    _, inner = import_graph()
    assert [i for i in inner if not i[0].startswith(("orientation.cli", "orientation.__main__"))] == []


def test_the_functional_layer_and_the_kernels_never_import_a_facade():
    graph, _ = import_graph()
    lower = [m for m in graph if m.startswith(("orientation.functional", "orientation._kernels"))]
    assert len(lower) > 10
    for module in lower:
        assert not graph[module] & FACADES, (module, graph[module] & FACADES)


def test_the_functional_layer_recognises_no_facade_object():
    """No sniffing of private slots (``hasattr(x, "_q")``) below the facades."""
    for path in (PACKAGE / "functional").glob("*.py"):
        source = path.read_text()
        for slot in ('"_q"', '"_c"', "._q", "._c", "._r"):
            assert slot not in source, (path.name, slot)


def test_every_public_function_is_documented_once():
    names = F.__all__
    assert len(names) == len(set(names))
    for name in names:
        obj = getattr(F, name)
        if callable(obj):
            assert inspect.getdoc(obj), name
    for module in (F.quaternion, F.matrix, F.rotvec, F.euler, F.interpolation, F.geometry, F.statistics, F.calculus,
                   F.pose):
        assert module.__doc__ and "orientation._kernels." in module.__doc__, module.__name__
        assert all(getattr(F, n) is getattr(module, n) for n in module.__all__)


def test_conversions_are_named_to_from_from():
    conversions = [n for n in F.__all__ if "_to_" in n]
    assert conversions == []


def test_the_first_layout_serves_the_same_functions():
    assert ops.quat_multiply is F.quat_multiply and ops.quat_compose is F.quat_compose
    assert ops.quat_to_xyzw is F.xyzw_from_quat
    renamed = ("asarray", "quat_to_xyzw")
    assert all(getattr(ops, n) is getattr(F, n) for n in ops.__all__ if n not in renamed)
    assert all(getattr(euler, n) is getattr(F, n) for n in euler.__all__)
    assert all(getattr(interpolation, n) is getattr(F, n) for n in ("quat_slerp", "quat_lerp", "quat_nlerp", "quat_power"))
    assert geometry.from_basis is F.quat_from_basis and geometry.between is F.between
    assert calculus.euler_rates_to_angular_velocity is F.angular_velocity_from_euler_rates
    assert calculus.angular_velocity_to_euler_rates is F.euler_rates_from_angular_velocity
    assert calculus.hat is F.hat and calculus.right_jacobian is F.right_jacobian
    assert statistics.MeanInfo is F.MeanInfo


def _bits(x):
    a = np.asarray(x)
    return a.dtype, a.shape, a.tobytes()


@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
def test_a_rotation_argument_is_its_stored_quaternions(shape):
    """The facade modules unwrap a Rotation once and hand its quaternions on unchanged;
    array_like quaternions are normalised first."""
    r = Rotation.random(shape, rng=1)
    s = Rotation.random(shape, rng=2)
    q, p = r.as_quat(), s.as_quat()
    assert _bits(calculus.log(r)) == _bits(F.rotvec_from_quat(q)) == _bits(r.log())
    assert _bits(calculus.adjoint(r)) == _bits(F.matrix_from_quat(q))
    assert _bits(calculus.angular_velocity(r, s, 0.5)) == _bits(F.angular_velocity(q, p, 0.5))
    assert _bits(r.angular_velocity(s, 0.5, "world")) == _bits(F.angular_velocity(q, p, 0.5, "world"))
    assert _bits(geometry.distance(r, s, "chordal_matrix")) == _bits(F.distance(q, p, "chordal_matrix"))
    assert _bits(geometry.swing_twist(r, [0.0, 0.0, 2.0])) == _bits(F.swing_twist(q, [0.0, 0.0, 2.0]))
    assert _bits(statistics.mean(r)) == _bits(F.mean(q)) == _bits(r.mean().as_quat())
    unnormalised = (2.0 * q).tolist()
    assert _bits(calculus.log(unnormalised)) == _bits(F.rotvec_from_quat(F.quat_normalize(2.0 * q)))
