"""Accuracy of every conversion against the mpmath oracle, in float64 eps.

Requirement: over the edge-case bank (angles down to 1e-12 rad from identity, within
1e-12 of pi, exact half turns about axis-aligned and diagonal axes, ``w < 0``, random),
the worst error, measured as the angle of the rotation between the library's float
result and the exact result for the float inputs actually passed, is at most
:data:`BUDGET` eps for quaternion <-> matrix, axis/angle, rotation vector and MRP.

The conversions are the ``accuracy`` cases of the registry of operations
(tests/registry.py: inputs, call, error measure, budget). Each runs twice over the bank: one rotation at a time (shape ``()``, the
plain-Python scalar path) and as one batch (the loop kernels, compiled and as Python
through the ``jit`` fixture). Run with ``-s`` to see the precision budget of each: mean
and worst error in eps and the input where the worst one occurred.

The oracle is slow, so the library side is vectorised and the oracle loops once per
distinct (input, output) row: the single and batch paths give the same bits, so each
row is measured once.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from orientation import Rotation

from . import edge_cases, oracle
from .conftest import EPS64
from .registry import BUDGET, OPERATIONS, Accuracy, mrps, non_orthonormal_matrices, rotvecs

UNIT_NORM_BUDGET = 2.0
"""``| |q| - 1 |`` allowed for a normalised quaternion or axis, in eps: the division by
the rounded norm and the rounding of each component."""

CONVERSIONS: list[Accuracy] = [case for op in OPERATIONS for case in op.accuracy]
"""Every accuracy case of the registry (tests/registry.py), in its order."""
_BY_NAME = {c.name: c for c in CONVERSIONS}
_MEASURED: dict[str, dict[bytes, float]] = {c.name: {} for c in CONVERSIONS}
"""Per case, the error of each (input, output) row already measured, by its bytes."""


def _rows(arrays: tuple[np.ndarray, ...], i: int) -> tuple:
    """Row ``i`` of each array: a float64 array, or a float for a scalar per row."""
    rows = [np.asarray(a[i], dtype=np.float64) for a in arrays]
    return tuple(float(r) if r.ndim == 0 else r for r in rows)


def _measure(conv: Accuracy, given, out) -> np.ndarray:
    """Error of each row in eps; rows already measured (same bits) come from the cache."""
    n = len(given[0])
    errors = np.empty(n)
    cache = _MEASURED[conv.name]
    for i in range(n):
        g, o = _rows(given, i), _rows(out, i)
        key = b"|".join(np.float64(a).tobytes() for a in g + o)
        if key not in cache:
            cache[key] = conv.error(g, o)
        errors[i] = cache[key]
    return errors


def _single(conv: Accuracy, args: tuple[np.ndarray, ...]):
    """The conversion one rotation (shape ``()``) at a time, stacked."""
    results = [conv.run(*_rows(args, i)) for i in range(len(args[0]))]
    given = tuple(np.stack([r[0][k] for r in results]) for k in range(len(results[0][0])))
    out = tuple(np.stack([np.asarray(r[1][k]) for r in results]) for k in range(len(results[0][1])))
    return given, out


STATS: dict[tuple[str, str], tuple[int, float, float, str]] = {}
"""(conversion, path) -> (rows, mean eps, worst eps, worst input), filled as tests run."""


@pytest.fixture(scope="module", autouse=True)
def precision_budget_table():
    """Print every measured budget as one table when the module is done (``-s``)."""
    yield
    if STATS:
        print("\n\nprecision budget (eps)      path            rows    mean   worst")
        for (name, path), (n, mean, worst, _) in sorted(STATS.items()):
            print(f"{name:<28}{path:<15}{n:>6}{mean:>8.3f}{worst:>8.3f}")


def _report(conv: Accuracy, path: str, errors: np.ndarray, labels: list[str]) -> None:
    worst = int(np.argmax(errors))
    STATS[(conv.name, path)] = (len(errors), float(np.mean(errors)), float(errors[worst]), labels[worst])
    print(
        f"\n{conv.name:<28} {path:<13} n={len(errors):<5} mean {np.mean(errors):6.3f} eps   "
        f"worst {errors[worst]:6.3f} eps  at {labels[worst]}"
    )
    assert errors[worst] <= conv.budget, (
        f"{conv.name} ({path}): worst error {errors[worst]:.3f} eps > {conv.budget} eps at {labels[worst]}"
    )


_NAMES = list(_BY_NAME)


@pytest.mark.parametrize("name", _NAMES)
def test_single(name):
    conv = _BY_NAME[name]
    args, labels = conv.inputs()
    given, out = _single(conv, args)
    assert all(o.shape[0] == len(labels) for o in out)
    _report(conv, "single", _measure(conv, given, out), labels)


@pytest.mark.parametrize("name", _NAMES)
def test_batch(name, jit):
    conv = _BY_NAME[name]
    args, labels = conv.inputs()
    given, out = conv.run(*args)
    _report(conv, f"batch/{jit}", _measure(conv, given, out), labels)


def test_batch_matches_single(jit):
    """The batch kernels and the scalar path are one formula: the same bits (the full
    single/batch parity over every operation is tests/test_single_batch.py)."""
    for conv in CONVERSIONS:
        args, _ = conv.inputs()
        _, single = _single(conv, args)
        _, batch = conv.run(*args)
        for a, b in zip(single, batch):
            assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), conv.name


# -- properties of the exported values beyond the rotation they stand for -----------------


def _units(x) -> float:
    return float(x) / EPS64


def test_from_quat_unit_norm(jit):
    q = Rotation.from_quat(edge_cases.quaternions()).as_quat()
    err = max(_units(abs(oracle.norm([oracle.mpf(c) for c in r]) - 1)) for r in q)
    assert err <= UNIT_NORM_BUDGET, f"|q| - 1 up to {err:.3f} eps"


def test_as_axis_angle_unit_axis_and_range(jit):
    axis, angle = Rotation.from_quat(edge_cases.quaternions()).as_axis_angle()
    err = max(_units(abs(oracle.norm([oracle.mpf(c) for c in a]) - 1)) for a in axis)
    assert err <= UNIT_NORM_BUDGET, f"|axis| - 1 up to {err:.3f} eps"
    assert np.all((angle >= 0.0) & (angle <= math.pi))


def test_as_rotvec_relative_accuracy(jit):
    """Near the identity the rotation angle error is tiny in absolute terms whatever the
    formula; the rotation vector must also be accurate relative to its own length."""
    q = Rotation.from_quat(edge_cases.quaternions()).as_quat()
    v = Rotation.from_quat(q).as_rotvec()
    worst, at = 0.0, ""
    for r, got, name in zip(q, v, edge_cases.labels()):
        exact = oracle.quat_to_rotvec(r)
        size = oracle.norm(exact)
        if size == 0:
            assert not np.any(got)
            continue
        rel = _units(oracle.norm([oracle.mpf(a) - b for a, b in zip(got, exact)]) / size)
        if rel > worst:
            worst, at = rel, name
    print(f"\nas_rotvec relative error: worst {worst:.3f} eps at {at}")
    assert worst <= BUDGET, f"worst relative error {worst:.3f} eps at {at}"


# -- extreme scales --------------------------------------------------------------------------

_TINY = 2.0**-1074


def _ulp_close(got, exact, ulps: float = 2.0) -> bool:
    """Each component within ``ulps`` of its own spacing, subnormals included."""
    for a, b in zip(got, exact):
        if abs(oracle.mpf(a) - b) > ulps * max(abs(float(b)) * EPS64, _TINY):
            return False
    return True


def _extreme_quats() -> tuple[np.ndarray, list[str]]:
    q, names = edge_cases.quaternions()[::7], edge_cases.labels()[::7]
    rows, labels = [], []
    for scale in (1e200, 1e-200, 1e300, 1e-300, 1e-310, 2.0**-1060):
        rows.append(q * scale)
        labels += [f"x{scale:.3g}/{n}" for n in names]
    special = [
        [5e-324, 0.0, 0.0, 0.0],
        [0.0, 0.0, -5e-324, 0.0],
        [5e-324, 5e-324, 5e-324, 5e-324],
        [1e-310, -3e-310, 2e-310, 4e-320],
        [1e200, 1e-200, 0.0, 1.0],
        [1e-200, 1e200, -1e200, 1e-200],
        [1.7e308, 1.7e308, -1.7e308, 1.7e308],
        [1.7e308, 0.0, 5e-324, 0.0],
        [1e154, 1e154, 1e-154, 0.0],
    ]
    rows.append(np.array(special))
    labels += [f"special {s}" for s in special]
    return np.concatenate(rows), labels


@pytest.mark.parametrize("path", ["single", "batch"])
def test_from_quat_extreme_scales(path, jit):
    q, labels = _extreme_quats()
    out = np.array([Rotation.from_quat(r).as_quat() for r in q]) if path == "single" else Rotation.from_quat(q).as_quat()
    for r, got, name in zip(q, out, labels):
        exact = oracle.unit(r)
        assert oracle.angle_in_eps(exact, got) <= BUDGET, name
        assert _units(abs(oracle.norm([oracle.mpf(c) for c in got]) - 1)) <= UNIT_NORM_BUDGET, name
        assert _ulp_close(got, exact), f"{name}: {got.tolist()}"


def _tiny_rotvecs() -> tuple[np.ndarray, list[str]]:
    (v,), names = rotvecs()
    v, names = v[::7], names[::7]
    rows = [v * 1e-300, v * 1e-305, np.array([[1e-300, 0, 0], [1e-300, 1e-300, 1e-300], [-1e-300, 3e-300, 2e-301]])]
    labels = [f"x1e-300/{n}" for n in names] + [f"x1e-305/{n}" for n in names] + ["e_x 1e-300", "diag 1e-300", "mixed"]
    return np.concatenate(rows), labels


@pytest.mark.parametrize("path", ["single", "batch"])
def test_from_rotvec_tiny(path, jit):
    """``(cos(t/2), sin(t/2)/t v)`` for ``|v|`` near 1e-300: ``w = 1`` and the vector part
    ``v / 2`` to the last bit (the squared norm underflows, so the careful norm is used)."""
    v, labels = _tiny_rotvecs()
    out = np.array([Rotation.from_rotvec(r).as_quat() for r in v]) if path == "single" else Rotation.from_rotvec(v).as_quat()
    for r, got, name in zip(v, out, labels):
        exact = oracle.rotvec_to_quat(r)
        assert got[0] == 1.0, name
        assert _ulp_close(got, exact), f"{name}: {got.tolist()}"


def _huge_mrps() -> tuple[np.ndarray, list[str]]:
    (p,), names = mrps()
    nonzero = [i for i in range(0, len(p), 7) if np.any(p[i])]
    unit_p = p[nonzero] / np.linalg.norm(p[nonzero], axis=-1, keepdims=True)
    names = [names[i] for i in nonzero]
    rows, labels = [], []
    for scale in (1e100, 1e151, 1e200, 1e300):
        rows.append(unit_p * scale)
        labels += [f"x{scale:.3g}/{n}" for n in names]
    special = [[1e200, 0.0, 0.0], [1e200, 1.0, -1e199], [1e308, 1e307, 0.0], [-1e160, 1e160, 1e160]]
    rows.append(np.array(special))
    labels += [f"special {s}" for s in special]
    return np.concatenate(rows), labels


@pytest.mark.parametrize("path", ["single", "batch"])
def test_from_mrp_huge(path, jit):
    """MRPs with norms up to 1e308, where ``|p|^2`` overflows: the shadow set ``-p / |p|^2``
    gives the same rotation, and the vector part ``~ 2 / |p|`` keeps its digits."""
    p, labels = _huge_mrps()
    out = np.array([Rotation.from_mrp(r).as_quat() for r in p]) if path == "single" else Rotation.from_mrp(p).as_quat()
    for r, got, name in zip(p, out, labels):
        exact = oracle.mrp_to_quat(r)
        assert oracle.angle_in_eps(exact, got) <= BUDGET, name
        sign = 1 if exact[0] * got[0] > 0 else -1
        assert _ulp_close(got, [sign * c for c in exact], ulps=4.0), f"{name}: {got.tolist()}"


# -- the oracle itself ----------------------------------------------------------------------


def test_oracle_is_self_consistent():
    """Eigenvector and SVD give the same nearest rotation; each representation's maps
    invert each other to far below float64 eps."""
    (m,), _ = non_orthonormal_matrices()
    for a in m[:: len(m) // 12]:
        from_eig = oracle.quat_to_matrix(oracle.matrix_to_quat(a.tolist()))
        from_svd = oracle.nearest_rotation_svd(a.tolist())
        assert max(abs(from_eig[i][j] - from_svd[i][j]) for i in range(3) for j in range(3)) < 1e-40
    for q in edge_cases.quaternions()[::5]:
        assert oracle.angle_between(q, oracle.matrix_to_quat(oracle.quat_to_matrix(q))) < 1e-40
        assert oracle.angle_between(q, oracle.rotvec_to_quat(oracle.quat_to_rotvec(q))) < 1e-40
        assert oracle.angle_between(q, oracle.axis_angle_to_quat(*oracle.quat_to_axis_angle(q))) < 1e-40
        assert oracle.angle_between(q, oracle.mrp_to_quat(oracle.quat_to_mrp(q))) < 1e-40
