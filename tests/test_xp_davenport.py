"""Davenport angles on torch, JAX and array_api_strict arrays: the values of the numpy path
(the oracle here; tests/test_euler.py holds that one to scipy and mpmath) to a few eps of
the dtype, for axes whose first and third are not orthogonal, for basis axes that make an
Euler sequence, near gimbal lock and at it; the dtype and library kept, no host copy, the
numpy path's errors word for word, finite gradients, and ``jax.jit``."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from orientation import Rotation
from orientation import functional as F

from .backends import available, get, no_host, params

BACKENDS = params()
_S60 = math.sqrt(0.75)
AXES = {
    # the third axis 60 degrees from the first, either way round (lam > 0, lam < 0)
    "oblique": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.5, _S60, 0.0]]),
    "oblique reversed": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.5, -_S60, 0.0]]),
    # not unit, not basis: normalised first
    "tilted": np.array([[0.0, 2.0, 2.0], [3.0, 0.0, 0.0], [0.0, 1.0, -0.2]]),
    # basis axes z, y, x: the Euler sequence ZYX (intrinsic) or zyx (extrinsic)
    "zyx": np.eye(3)[[2, 1, 0]],
    "zxz": np.eye(3)[[2, 0, 2]],
}
KINDS = ("intrinsic", "extrinsic")
# budgets in eps of the dtype, against the numpy path (whose own rounding is in them)
BUDGET = {"float64": 8.0, "float32": 8.0}


@pytest.fixture(params=BACKENDS)
def be(request):
    return get(request.param)


def _eps(dtype) -> float:
    return float(np.finfo(dtype).eps)


def _put(be, a, dtype):
    return be.put(np.asarray(a, dtype))


def _angles(rng, n=64):
    return rng.uniform(-3.0, 3.0, size=(n, 3))


def _in_eps(got, ref, dtype, weight=1.0) -> float:
    """Worst difference in eps of ``dtype`` (angles wrapped: pi and -pi are one angle),
    each times ``weight``."""
    d = np.abs(np.asarray(got, np.float64) - ref)
    d = np.minimum(d, np.abs(d - 2 * math.pi))
    return float(np.max(d * weight)) / _eps(dtype)


def _rotation_eps(q, ref, dtype) -> float:
    """Largest rotation angle between quaternions, in eps of ``dtype``."""
    q, ref = np.asarray(q, np.float64), np.asarray(ref, np.float64)
    dot = np.abs(np.sum(q * ref, axis=-1))
    vec = q[..., :1] * ref[..., 1:] - ref[..., :1] * q[..., 1:] - np.cross(q[..., 1:], ref[..., 1:])
    vec = np.linalg.norm(vec, axis=-1)
    return float(np.max(2 * np.arctan2(vec, dot))) / _eps(dtype)


def _locks(axes, kind) -> tuple[float, float]:
    """The two middle angles at gimbal lock: the ends of the middle angle's range,
    ``[-lam, pi - lam]``, or ``[lam - pi, lam]`` when the signed angle ``lam`` from the first
    axis to the third (in extrinsic order) is negative."""
    n = F.euler._davenport_axes(axes)
    n1, n2, n3 = (n[2], n[1], n[0]) if kind == "intrinsic" else (n[0], n[1], n[2])
    lam = math.atan2(float(np.cross(n1, n2) @ n3), float(n1 @ n3))
    return (-lam, math.pi - lam) if lam >= 0 else (-lam - math.pi, -lam)


def _lock_distance(axes, kind, middle):
    """How far middle angles are from the lock at either end of their range."""
    lo, hi = _locks(axes, kind)
    return np.minimum(np.abs(middle - lo), np.abs(hi - middle))


def _lock_quats(axes, kind, near):
    """Rotations at and ``near`` (radians) from the lock of ``axes``: the middle angle at
    each end of its range, plus or minus ``near``."""
    rows = []
    for middle in _locks(axes, kind):
        for d in (0.0, near, -near):
            rows.append([0.7, middle + d, -1.1])
    return F.quat_from_davenport(axes, kind, np.array(rows))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", AXES)
def test_values_as_the_numpy_path(be, name, kind, dtype, rng):
    axes = AXES[name]
    angles = _angles(rng).astype(dtype)
    q_ref = F.quat_from_davenport(axes, kind, angles)
    q = F.quat_from_davenport(axes, kind, be.put(angles))
    assert be.is_native(q) and be.get(q).dtype == dtype
    assert _rotation_eps(be.get(q), q_ref, dtype) <= BUDGET[np.dtype(dtype).name]
    # back, about numpy axes and about axes of the data's library
    ref = F.davenport_from_quat(q_ref, axes, kind)
    # the first and third angles move by about eps / distance to the lock under a rounding
    # of the rotation (functional.euler's docstring), so they are held to eps there
    weight = np.minimum(1.0, _lock_distance(axes, kind, ref[..., 1]))
    budget = BUDGET[np.dtype(dtype).name]
    for ax in (axes, _put(be, axes, dtype)):
        got = F.davenport_from_quat(be.put(q_ref), ax, kind)
        assert be.is_native(got) and be.get(got).dtype == dtype
        assert _in_eps(be.get(got)[..., 1], ref[..., 1], dtype) <= budget, name
        assert _in_eps(be.get(got)[..., ::2], ref[..., ::2], dtype, weight[..., None]) <= budget, name
        again = F.quat_from_davenport(ax, kind, got)
        assert _rotation_eps(be.get(again), q_ref, dtype) <= budget


@pytest.mark.parametrize("kind", KINDS)
def test_basis_axes_are_the_euler_sequence(be, kind, rng):
    """About basis axes z, y, x the Davenport angles are the Euler angles of ZYX / zyx, on
    the array-API path as on the numpy one."""
    seq = "ZYX" if kind == "intrinsic" else "zyx"
    q = F.quat_from_euler(seq, _angles(rng))
    want = be.get(F.euler_from_quat(be.put(q), seq))
    got = be.get(F.davenport_from_quat(be.put(q), be.put(AXES["zyx"]), kind))
    weight = np.minimum(1.0, _lock_distance(AXES["zyx"], kind, want[..., 1]))[..., None]
    assert _in_eps(got, want, np.float64, weight) <= 8.0


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", ["oblique", "oblique reversed", "zxz"])
def test_near_and_at_gimbal_lock(be, name, kind, dtype):
    """At the lock the rule (third angle 0) gives the numpy path's angles; 1e-3 (float32)
    or 1e-7 (float64) from it every angle is determined and the triple reproduces the
    rotation; the middle angle is the numpy path's to a few eps either way."""
    axes = AXES[name]
    near = 1e-3 if dtype == np.float32 else 1e-7
    q = _lock_quats(axes, kind, near).astype(dtype)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        ref = F.davenport_from_quat(q, axes, kind)
        got = be.get(F.davenport_from_quat(be.put(q), axes, kind))
    assert len(seen) == 2 and str(seen[0].message) == str(seen[1].message)  # 2 of 6 at the lock
    assert "2 of 6 rotations" in str(seen[0].message)
    budget = BUDGET[np.dtype(dtype).name]
    assert _in_eps(got[..., 1], ref[..., 1], dtype) <= budget
    locked = np.array([True, False, False] * 2)
    assert _in_eps(got[locked], ref[locked], dtype) <= budget
    back = F.quat_from_davenport(axes, kind, got.astype(np.float64))
    assert _rotation_eps(back, q.astype(np.float64), dtype) <= budget


def test_float32_and_degrees(be, rng):
    angles = rng.uniform(-170.0, 170.0, size=(8, 3)).astype(np.float32)
    axes = AXES["oblique"]
    q = F.quat_from_davenport(axes, "extrinsic", be.put(angles), degrees=True)
    ref = F.quat_from_davenport(axes, "extrinsic", angles, degrees=True)
    assert be.get(q).dtype == np.float32 and _rotation_eps(be.get(q), ref, np.float32) <= 8.0
    got = F.davenport_from_quat(q, axes, "extrinsic", degrees=True)
    assert be.get(got).dtype == np.float32
    back = F.quat_from_davenport(axes, "extrinsic", be.get(got).astype(np.float64), degrees=True)
    assert _rotation_eps(back, ref, np.float32) <= 8.0


def test_batched_axes_of_the_data_library(be, rng):
    """Axes ``(..., 3, 3)`` of the data's library broadcast with the batch: each row as
    the numpy path gives it for its own axes."""
    sets = np.stack([AXES["oblique"], AXES["zyx"], AXES["tilted"], AXES["oblique reversed"]])
    angles = _angles(rng, 4)
    q = be.get(F.quat_from_davenport(be.put(sets), "intrinsic", be.put(angles)))
    back = be.get(F.davenport_from_quat(be.put(q), be.put(sets), "intrinsic"))
    for i in range(4):
        ref = F.quat_from_davenport(sets[i], "intrinsic", angles[i])
        assert _rotation_eps(q[i], ref, np.float64) <= 8.0
        assert _in_eps(back[i], F.davenport_from_quat(ref, sets[i], "intrinsic"), np.float64) <= 8.0


def test_rotation_keeps_tensors(be, rng):
    angles = _angles(rng, 5)
    for axes in (AXES["oblique"], be.put(AXES["oblique"])):
        r = Rotation.from_davenport(axes, "extrinsic", be.put(angles))
        assert be.is_native(r.as_quat())
        out = r.as_davenport(axes, "extrinsic")
        assert be.is_native(out)
        assert _in_eps(be.get(out), Rotation.from_davenport(AXES["oblique"], "extrinsic", angles).as_davenport(
            AXES["oblique"], "extrinsic"), np.float64) <= 8.0


@pytest.mark.skipif(not available("torch"), reason="torch not installed")
def test_no_host_copy(rng):
    angles = no_host(_angles(rng, 6))
    for axes in (AXES["oblique"], no_host(AXES["oblique"])):
        q = F.quat_from_davenport(axes, "intrinsic", angles)
        out = F.davenport_from_quat(q, axes, "intrinsic", gimbal="raise")
        assert type(out).__name__ == "NoHost"
    # at the lock the words name the axes as the numpy path does, read without a conversion
    locked = np.array([[0.3, -math.pi / 3.0, 0.2]])
    q = F.quat_from_davenport(AXES["oblique"], "intrinsic", locked)
    with pytest.raises(ValueError, match="Gimbal lock") as numpy_error:
        F.davenport_from_quat(q, AXES["oblique"], "intrinsic", gimbal="raise")
    with pytest.raises(ValueError, match="Gimbal lock") as tensor_error:
        F.davenport_from_quat(no_host(q), no_host(AXES["oblique"]), "intrinsic", gimbal="raise")
    assert str(tensor_error.value) == str(numpy_error.value)


def _error(f):
    with pytest.raises((ValueError, TypeError)) as info:
        f()
    return type(info.value), str(info.value)


BAD_AXES = {
    "zero": [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    "not orthogonal": [[1.0, 0.0, 0.0], [1.0, 1e-3, 0.0], [0.0, 0.0, 1.0]],
    "second not orthogonal to third": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]],
    "nan": [[1.0, 0.0, 0.0], [0.0, math.nan, 0.0], [0.0, 0.0, 1.0]],
}


@pytest.mark.parametrize("bad", BAD_AXES)
def test_bad_axes_words_as_numpy(be, bad):
    axes = np.array(BAD_AXES[bad])
    angles = np.array([[0.1, 0.2, 0.3]])
    q = F.quat_from_euler("xyz", angles)
    want = _error(lambda: F.quat_from_davenport(axes, "extrinsic", angles))
    assert want == _error(lambda: F.davenport_from_quat(q, axes, "extrinsic"))
    for ax in (axes, be.put(axes)):
        assert _error(lambda: F.quat_from_davenport(ax, "extrinsic", be.put(angles))) == want
        assert _error(lambda: F.davenport_from_quat(be.put(q), ax, "extrinsic")) == want


def test_other_errors_as_numpy(be):
    axes = AXES["oblique"]
    a = np.array([[0.1, 0.2, 0.3], [0.4, math.inf, 0.0]])
    q = F.quat_from_davenport(axes, "intrinsic", np.array([[0.1, 0.2, 0.3], [0.3, -math.pi / 3, 0.2]]))
    calls = {
        "kind": lambda x: F.quat_from_davenport(axes, "inner", x(a[:1])),
        "angles shape": lambda x: F.quat_from_davenport(axes, "intrinsic", x(a[:, :2])),
        "angles not finite": lambda x: F.quat_from_davenport(axes, "intrinsic", x(a)),
        "gimbal option": lambda x: F.davenport_from_quat(x(q), axes, "intrinsic", gimbal="loud"),
        "gimbal raise": lambda x: F.davenport_from_quat(x(q), axes, "intrinsic", gimbal="raise"),
        "axes shape (numpy)": lambda x: F.davenport_from_quat(x(q), axes[:2], "intrinsic"),
    }
    for name, call in calls.items():
        assert _error(lambda: call(be.put)) == _error(lambda: call(np.asarray)), name
    with pytest.raises(ValueError, match=r"expected three axes as an array of shape \(3, 3\) \(or \(\.\.\., 3, 3\)\), "
                                         r"got \(2, 3\)"):
        F.davenport_from_quat(be.put(q), be.put(axes[:2]), "intrinsic")


def test_gimbal_warning_words_as_numpy(be):
    axes = AXES["oblique"]
    q = _lock_quats(axes, "extrinsic", 1e-7)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        F.davenport_from_quat(q, axes, "extrinsic")
        F.davenport_from_quat(be.put(q), axes, "extrinsic")
        F.davenport_from_quat(be.put(q), be.put(axes), "extrinsic")
        F.davenport_from_quat(be.put(q), axes, "extrinsic", gimbal="ignore")
    assert len(seen) == 3
    assert len({(type(w.message), str(w.message)) for w in seen}) == 1


# -- gradients and tracing -------------------------------------------------------------

POINTS = {"generic": np.array([0.4, 0.9, -1.3]), "generic 2": np.array([-2.5, 2.0, 0.7]),
          "1e-3 from the lock": np.array([0.4, -math.pi / 3 + 1e-3, 1.2])}  # fmt: skip


@pytest.mark.skipif(not available("torch"), reason="torch not installed")
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("point", POINTS)
def test_gradcheck(point, kind):
    import torch

    axes = AXES["oblique"]
    a = POINTS[point]
    if kind == "intrinsic":
        a = a[::-1].copy()  # the middle angle's range is the same; the lock is at -lam either way
    x = torch.tensor(a, requires_grad=True)
    assert torch.autograd.gradcheck(lambda t: F.quat_from_davenport(axes, kind, t), (x,), eps=1e-7, atol=1e-6,
                                    rtol=1e-6)  # fmt: skip
    q = torch.tensor(F.quat_from_davenport(axes, kind, a), requires_grad=True)
    assert torch.autograd.gradcheck(lambda t: F.davenport_from_quat(t, axes, kind, gimbal="raise"), (q,), eps=1e-7,
                                    atol=1e-6, rtol=1e-6)  # fmt: skip


@pytest.mark.skipif(not available("torch"), reason="torch not installed")
def test_gradient_finite_at_the_lock():
    import torch

    q = torch.tensor(_lock_quats(AXES["oblique"], "extrinsic", 1e-7)[:1], requires_grad=True)
    F.davenport_from_quat(q, AXES["oblique"], "extrinsic", gimbal="ignore").sum().backward()
    assert torch.isfinite(q.grad).all()


@pytest.mark.skipif(not available("jax"), reason="jax not installed")
def test_jax_jit(rng):
    import jax

    be = get("jax")
    angles = be.put(_angles(rng, 16))
    axes = be.put(AXES["tilted"])

    @jax.jit
    def round_trip(ax, a):
        return F.davenport_from_quat(F.quat_from_davenport(ax, "intrinsic", a), ax, "intrinsic")

    got = be.get(round_trip(axes, angles))
    want = be.get(F.davenport_from_quat(F.quat_from_davenport(axes, "intrinsic", angles), axes, "intrinsic"))
    weight = np.minimum(1.0, _lock_distance(AXES["tilted"], "intrinsic", want[..., 1]))[..., None]
    assert _in_eps(got, want, np.float64, weight) <= 8.0
    # traced invalid axes cannot raise: NaN
    bad = be.get(round_trip(be.put(np.array(BAD_AXES["not orthogonal"])), angles))
    assert np.isnan(bad).all()
    # within the ranges (the middle angle in [-2 pi/3, pi/3] here) the round trip is the identity
    inside = be.put(rng.uniform([-3.0, -1.9, -3.0], [3.0, 0.9, 3.0], size=(16, 3)))
    grad = jax.jit(jax.grad(lambda a: F.davenport_from_quat(F.quat_from_davenport(AXES["oblique"], "extrinsic", a),
                                                            AXES["oblique"], "extrinsic").sum()))(inside)  # fmt: skip
    assert np.abs(be.get(grad) - 1.0).max() <= 64 * _eps(np.float64)


def test_numpy_data_joins_the_axes_library(be, rng):
    """numpy angles or quaternions beside axes of another library come back in its library."""
    angles = _angles(rng, 4)
    axes = be.put(AXES["tilted"])
    q = F.quat_from_davenport(axes, "extrinsic", angles)
    ref = F.quat_from_davenport(AXES["tilted"], "extrinsic", angles)
    assert be.is_native(q) and _rotation_eps(be.get(q), ref, np.float64) <= 8.0
    out = F.davenport_from_quat(ref, axes, "extrinsic")
    weight = np.minimum(1.0, _lock_distance(AXES["tilted"], "extrinsic", be.get(out)[..., 1]))[..., None]
    assert be.is_native(out)
    assert _in_eps(be.get(out), F.davenport_from_quat(ref, AXES["tilted"], "extrinsic"), np.float64, weight) <= 8.0
