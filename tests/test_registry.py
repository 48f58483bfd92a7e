"""Every public operation has an entry in the registry of operations (tests/registry.py).

The public operations are the methods of ``Rotation``, ``Quaternion`` and
``RigidTransform`` (class and static methods included, properties not: they are
attributes) with the arithmetic operators they define, and the functions of
``orientation.functional``. One is covered when running the registry's calls executes its
code, batch and single item, or when an entry names it as its C twin (the twin runs in
its place). Whatever is public, not covered and not in :data:`EXCLUDED` fails the test,
and so does an exclusion that has become covered or public no more.
"""

from __future__ import annotations

import inspect
import sys

import numpy as np

from orientation import Quaternion, RigidTransform, Rotation
from orientation import functional as F
from tests import edge_cases
from tests.registry import OPERATIONS

_FACADES = (Rotation, Quaternion, RigidTransform)
_OPERATORS = {"__mul__", "__rmul__", "__matmul__", "__rmatmul__", "__pow__", "__truediv__", "__add__", "__sub__",
              "__neg__", "__eq__"}  # fmt: skip

_NO_INPUT = "no input to take a row of: the identity of the batch shape asked for"
_DRAWS = ("draws from a random generator: a batch of n draws is not n single draws, the stream is "
          "consumed in another order (the distributions are tested in test_rotation and test_statistics)")  # fmt: skip
_LAYOUT = "moves rows about and computes nothing"
_SERIES = ("works along a time series: each step depends on its neighbours, so a row alone is no item "
           "(tested in test_calculus, test_euler and test_interpolation)")  # fmt: skip
_KEY_SET = ("builds a key-frame curve from the whole key set, one item; its evaluations are the slerp_keys, "
            "squad_keys and rotation_spline_keys entries")  # fmt: skip

EXCLUDED: dict[str, str] = {
    "Rotation.identity": _NO_INPUT,
    "RigidTransform.identity": _NO_INPUT,
    "Rotation.random": _DRAWS,
    "Rotation.sample": _DRAWS,
    "RigidTransform.random": _DRAWS,
    "functional.sample": _DRAWS,
    "Rotation.concatenate": _LAYOUT,
    "Rotation.reshape": _LAYOUT,
    "RigidTransform.concatenate": _LAYOUT,
    "RigidTransform.reshape": _LAYOUT,
    "functional.angular_velocity_series": _SERIES,
    "functional.integrate_series": _SERIES,
    "functional.unwrap_euler": _SERIES,
    "functional.squad_controls": _KEY_SET,
    "functional.spline_times": _KEY_SET,
}
"""Public operations with no entry in the registry, each with the reason it has none."""


def public_operations() -> dict[str, object]:
    """``"Class.method"`` or ``"functional.name"`` -> the function."""
    found: dict[str, object] = {}
    for cls in _FACADES:
        for name in dir(cls):
            if name.startswith("_") and name not in _OPERATORS:
                continue
            attr = inspect.getattr_static(cls, name)
            if isinstance(attr, (classmethod, staticmethod)):
                attr = attr.__func__
            if inspect.isfunction(attr) and attr.__module__.startswith("orientation."):
                found[f"{cls.__name__}.{name}"] = attr
    for name in F.__all__:
        f = getattr(F, name)
        if callable(f) and not isinstance(f, type):
            found[f"functional.{name}"] = f
    return found


def _code(f):
    return inspect.unwrap(f).__code__


def _executed() -> set:
    """The code objects run by every entry's call, on a batch and on its first item."""
    q = edge_cases.quaternions()[:8]
    runs = []
    for op in OPERATIONS:
        args = op.inputs(q)
        runs += [(op.call, args), (op.call, tuple(a[0] for a in args))]
    for call, args in runs:  # once untraced, so that compiling kernels is not traced
        call(*args)
    seen: set = set()

    def record(frame, event, arg):
        if event == "call":
            seen.add(frame.f_code)

    sys.setprofile(record)
    try:
        for call, args in runs:
            call(*args)
    finally:
        sys.setprofile(None)
    return seen


def test_every_public_operation_has_an_entry():
    public = public_operations()
    executed = _executed()
    twins = {_code(op.twin) for op in OPERATIONS if op.twin is not None}
    uncovered = {name for name, f in public.items() if _code(f) not in executed | twins}
    missing = sorted(uncovered - EXCLUDED.keys())
    assert not missing, f"public operations without an entry in tests/registry.py: {missing}"
    stale = sorted(EXCLUDED.keys() - uncovered)
    assert not stale, f"excluded, but covered by an entry or no longer public: {stale}"


def test_the_registry_names_are_unique_and_its_facets_complete():
    names = [op.name for op in OPERATIONS]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    labels = [(op.scipy.group, op.scipy.label or op.name) for op in OPERATIONS if op.scipy is not None]
    assert len(labels) == len(set(labels)), "a label appears twice in one benchmark table"
    cases = [case.name for op in OPERATIONS for case in op.accuracy]
    assert len(cases) == len(set(cases))
    for op in OPERATIONS:
        assert op.twin is None or hasattr(op.twin, "__wrapped__"), f"{op.name}: {op.twin!r} has no C twin"
    assert np.all([case.budget > 0 for op in OPERATIONS for case in op.accuracy])
