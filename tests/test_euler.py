"""Euler and Davenport angles: scipy agreement, mpmath accuracy at gimbal lock, exact
degrees, ranges, the gimbal policy, continuity helpers and bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRotation

from orientation import EulerSequence, OrientationWarning, Rotation, interpolate_euler, unwrap_euler
from orientation._kernels import kernel
from orientation._kernels.euler import euler_from_quat, euler_from_quat_rows
from orientation.euler import SEQUENCES

from .conftest import EPS64
from .oracle import angle_in_eps, quat, to_float
from .oracle_euler import euler_to_quat, sequence_to_quat

ALL = SEQUENCES + tuple(s.lower() for s in SEQUENCES)
SHAPES = [(), (1,), (3, 1, 2)]


def _proper(seq: str) -> bool:
    return seq[0].upper() == seq[2].upper()


def _same_rotation(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.minimum(np.abs(p - q).max(-1), np.abs(p + q).max(-1))


@pytest.mark.parametrize("seq", ALL)
@pytest.mark.parametrize("shape", SHAPES)
def test_matches_scipy(jit, seq, shape, rng):
    angles = rng.uniform(-3.1, 3.1, shape + (3,))
    q = Rotation.from_euler(seq, angles).as_quat()
    ref = SciRotation.from_euler(seq, angles.reshape(-1, 3)).as_quat(scalar_first=True).reshape(shape + (4,))
    assert q.shape == shape + (4,)
    assert np.all(_same_rotation(q, ref) <= 4 * EPS64)
    back = Rotation.from_quat(ref).as_euler(seq)
    sci = SciRotation.from_quat(ref.reshape(-1, 4), scalar_first=True).as_euler(seq).reshape(shape + (3,))
    assert back.shape == shape + (3,)
    assert np.abs(back - sci).max() <= 16 * EPS64


@pytest.mark.parametrize("seq", ALL)
def test_round_trip_at_and_near_gimbal_lock(jit, seq, rng):
    """from_euler(as_euler(q)) is within 8 eps of q (mpmath), at the lock and 1e-12, 1e-3 away."""
    locks = (0.0, math.pi) if _proper(seq) else (math.pi / 2, -math.pi / 2)
    inside = (lambda m: 0.0 <= m <= math.pi) if _proper(seq) else (lambda m: abs(m) <= math.pi / 2)
    qs = []
    for lock in locks:
        for offset in (0.0, 1e-15, 1e-12, 1e-3):
            for sign in (1.0, -1.0):
                if inside(lock + sign * offset):
                    a = [rng.uniform(-math.pi, math.pi), lock + sign * offset, rng.uniform(-math.pi, math.pi)]
                    qs.append(to_float(euler_to_quat(seq, a)))
    q = np.array(qs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrientationWarning)
        angles = Rotation.from_quat(q).as_euler(seq)
        single = Rotation.from_quat(q[0]).as_euler(seq)
    assert np.array_equal(single, angles[0])
    stored = Rotation.from_quat(q).as_quat()
    again = Rotation.from_euler(seq, angles).as_quat()
    for k in range(len(q)):
        assert angle_in_eps(euler_to_quat(seq, angles[k].tolist()), quat(stored[k])) <= 8
        assert angle_in_eps(quat(again[k]), quat(stored[k])) <= 8


@kernel
def _row_by_row(q, out, i, j, k, intrinsic, scale, lock_tol):
    """The plain loop over the scalar function that the two-pass batch kernel replaces."""
    locked = 0
    for r in range(q.shape[0]):
        t1, t2, t3, lk = euler_from_quat(q[r, 0], q[r, 1], q[r, 2], q[r, 3], i, j, k, intrinsic, scale, lock_tol)
        out[r, 0] = t1
        out[r, 1] = t2
        out[r, 2] = t3
        locked += lk
    return locked


@pytest.mark.parametrize("seq", ALL)
def test_batch_passes_match_the_scalar_function(jit, seq, rng):
    """The batch kernel's branch-free pass and its second pass over the locked rows give,
    bit for bit, what the scalar function gives row by row, locked or not."""
    locks = (0.0, math.pi) if _proper(seq) else (math.pi / 2, -math.pi / 2)
    a = rng.uniform(-math.pi, math.pi, (60, 3))
    a[:40, 1] = np.repeat(locks, 20) + rng.choice([0.0, 1e-16, -1e-16, 1e-15, 1e-12], 40)
    q = np.concatenate([Rotation.from_euler(seq, a).as_quat(), -np.eye(4), rng.normal(size=(20, 4))])
    i, j, k = EulerSequence.parse(seq).indices
    intrinsic = seq.isupper()
    for scale, tol in ((1.0, 4 * EPS64), (180 / math.pi, 1e-9)):
        ref = np.empty((len(q), 3))
        n_locked = _row_by_row(q, ref, i, j, k, intrinsic, scale, tol)
        out = np.empty((len(q), 3))
        assert euler_from_quat_rows(q, out, i, j, k, intrinsic, scale, tol) == n_locked > 0
        assert np.array_equal(out, ref)
        strided = np.empty((len(q), 3))
        euler_from_quat_rows(np.repeat(q, 2, axis=0)[::2], strided, i, j, k, intrinsic, scale, tol)
        assert np.array_equal(strided, ref)


def test_precision_budget_random(jit, rng):
    """Mean and worst as_euler error over random rotations, in eps, against mpmath."""
    q = Rotation.random(300, rng).as_quat()
    for seq in ("ZYX", "zxz"):
        angles = Rotation.from_quat(q).as_euler(seq)
        errors = [angle_in_eps(euler_to_quat(seq, angles[k].tolist()), quat(q[k])) for k in range(len(q))]
        assert max(errors) <= 6 and np.mean(errors) <= 1.5


@pytest.mark.parametrize("seq", ALL)
def test_ranges(jit, seq, rng):
    angles = Rotation.random(2000, rng).as_euler(seq)
    for col in (0, 2):
        assert np.all((angles[:, col] > -math.pi) & (angles[:, col] <= math.pi))
    lo, hi = (0.0, math.pi) if _proper(seq) else (-math.pi / 2, math.pi / 2)
    assert np.all((angles[:, 1] >= lo) & (angles[:, 1] <= hi))


def test_degrees_reduce_exactly(jit):
    h = math.sqrt(0.5)
    assert Rotation.from_euler("z", 90, degrees=True).as_quat().tolist() == [h, 0.0, 0.0, h]
    assert Rotation.from_euler("z", [90, 90], degrees=True).as_quat().tolist() == [[h, 0, 0, h]] * 2
    assert Rotation.from_euler("x", 180, degrees=True).as_quat().tolist() == [0.0, 1.0, 0.0, 0.0]
    assert Rotation.from_euler("ZYX", [90, 0, 0], degrees=True).as_quat().tolist() == [h, 0, 0, h]
    r = Rotation.from_euler("z", 90, degrees=True)
    assert (r * r * r * r).angle_to(Rotation.identity()) <= 2 * EPS64
    for big in (360.0 * 2**40 + 90.0, 90.0 + 360.0 * 7, 90.0 - 360.0 * 3, 2.0**80):
        q = Rotation.from_euler("y", big, degrees=True).as_quat()
        ref = to_float(sequence_to_quat([(0, 1, 0)], True, [math.fmod(big, 360.0)], degrees=True))
        assert _same_rotation(q, ref) == 0.0


def test_quarter_turns_give_exact_matrices(jit):
    for seq in ("z", "x", "y", "ZYX", "zxz", "XYX"):
        for k in (-1, 1, 2, 3, 5):
            r = Rotation.from_euler(seq, [90.0 * k] * len(seq) if len(seq) > 1 else 90.0 * k, degrees=True)
            m = r.as_matrix()
            assert set(np.unique(m).tolist()) <= {-1.0, 0.0, 1.0}, (seq, k, m)
    r = Rotation.from_euler("z", 90, degrees=True)
    assert r.as_matrix().tolist() == [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    m = r.as_matrix()
    assert (m @ m @ m @ m).tolist() == np.eye(3).tolist()
    assert (r * r * r * r).as_matrix().tolist() == np.eye(3).tolist()




def test_single_and_two_axis(jit):
    r = Rotation.from_euler("z", 30, degrees=True)
    assert Rotation.from_axis_angle([0, 0, 1], math.radians(30)).angle_to(r) <= 2 * EPS64
    assert Rotation.from_euler("z", [10, 20, 30], degrees=True).shape == (3,)
    two = Rotation.from_euler("XY", [0.3, 0.4]).as_quat()
    ref = SciRotation.from_euler("XY", [0.3, 0.4]).as_quat(scalar_first=True)
    assert _same_rotation(two, ref) <= 2 * EPS64
    with pytest.raises(ValueError, match="three-axis"):
        r.as_euler("z")


def test_sequences_parse_and_explain():
    s = EulerSequence.parse("xyz")
    assert s == EulerSequence("XYZ", "extrinsic") and hash(s) == hash(EulerSequence("xyz", "extrinsic"))
    assert "extrinsic" in repr(s) and "intrinsic" in repr(EulerSequence.parse("ZYX"))
    assert str(EulerSequence.parse("ZYX")) == "intrinsic Z-Y'-X''"
    assert EulerSequence.parse("ZXZ").proper and not s.proper and s.scipy == "xyz"
    with pytest.raises(ValueError, match="mixed upper and lower case"):
        EulerSequence.parse("xYz")
    with pytest.raises(ValueError, match="twice in a row"):
        EulerSequence.parse("xxy")
    with pytest.raises(ValueError, match="XYZ XZY YXZ YZX ZXY ZYX XYX"):
        Rotation.identity().as_euler("abc")
    with pytest.raises(ValueError, match="kind"):
        EulerSequence("ZYX", "rotating")
    r = Rotation.from_euler(EulerSequence("ZYX", "intrinsic"), [0.1, 0.2, 0.3])
    assert r == Rotation.from_euler("ZYX", [0.1, 0.2, 0.3])


def test_gimbal_policy(jit):
    r = Rotation.from_euler("ZYX", [[0.5, 90, 0.2], [0.5, 45, 0.2], [0.1, -90, 0.3]], degrees=True)
    with pytest.warns(OrientationWarning, match="2 of 3 rotations are at gimbal lock") as record:
        angles = r.as_euler("ZYX")
    assert len(record) == 1
    assert angles[0, 2] == 0.0 and angles[2, 2] == 0.0 and angles[1, 2] != 0.0
    assert np.all(Rotation.from_euler("ZYX", angles).angle_to(r) <= 8 * EPS64)
    with pytest.raises(ValueError, match="gimbal lock"):
        r.as_euler("ZYX", gimbal="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r.as_euler("ZYX", gimbal="ignore")
        r[1].as_euler("ZYX")
    locked, distance = r.gimbal_lock("ZYX")
    assert locked.tolist() == [True, False, True]
    assert distance[1] == pytest.approx(math.pi / 4, abs=4 * EPS64)
    near = Rotation.from_euler("ZYX", [0.5, math.pi / 2 - 1e-9, 0.2])
    locked, distance = near.gimbal_lock("ZYX", tol=1e-6)
    assert locked and distance == pytest.approx(1e-9, rel=1e-6)


def test_bad_input(jit):
    with pytest.raises(ValueError, match="index 1 is not finite"):
        Rotation.from_euler("ZYX", [[0, 0, 0], [0, np.nan, 0]])
    with pytest.raises(ValueError, match="not finite"):
        Rotation.from_euler("ZYX", [0, np.inf, 0])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        Rotation.from_euler("ZYX", [0.1, 0.2])
    with pytest.raises(ValueError, match="gimbal"):
        Rotation.identity().as_euler("ZYX", gimbal="hide")


def test_hint_and_unwrap(jit, rng):
    r = Rotation.from_euler("ZYX", [3.1, 0.2, -3.1])
    hint = np.array([3.1 - 2 * math.pi + 0.05, 0.2, -3.1 + 2 * math.pi - 0.05])
    near = r.as_euler("ZYX", hint=hint)
    assert np.abs(near - [3.1 - 2 * math.pi, 0.2, 2 * math.pi - 3.1]).max() <= 16 * EPS64
    assert Rotation.from_euler("ZYX", near).angle_to(r) <= 8 * EPS64
    # a yaw sweep through 180 degrees and a pitch sweep over the top (the other branch)
    t = np.linspace(0, 1, 200)
    path = Rotation.from_euler("ZYX", np.stack([3 * t - 1, 2.0 * t - 0.5, 0.3 + 0 * t], -1) * [2, 1.2, 1])
    raw = path.as_euler("ZYX", gimbal="ignore")
    smooth = unwrap_euler(raw, "ZYX")
    assert np.abs(np.diff(smooth, axis=0)).max() < 0.2 < np.abs(np.diff(raw, axis=0)).max()
    assert np.all(Rotation.from_euler("ZYX", smooth).angle_to(path) <= 16 * EPS64)
    deg = unwrap_euler(np.degrees(raw), "ZYX", degrees=True)
    assert np.allclose(np.radians(deg), smooth, atol=1e-12)
    # at gimbal lock (pitch +90 degrees fixes yaw - roll) the free split follows the hint
    locked = Rotation.from_euler("ZYX", [0.7, math.pi / 2, 0.1])
    free = locked.as_euler("ZYX", hint=[0.65, 1.5, 0.05])
    assert np.abs(free - [0.65, math.pi / 2, 0.05]).max() <= 8 * EPS64


@pytest.mark.parametrize("seq", ALL)
def test_hint_at_gimbal_lock_keeps_the_rotation(jit, seq, rng):
    locks = (0.0, math.pi) if _proper(seq) else (math.pi / 2, -math.pi / 2)
    for lock in locks:
        a = rng.uniform(-3, 3, (20, 3))
        a[:, 1] = lock
        r = Rotation.from_euler(seq, a)
        hint = a + rng.uniform(-0.3, 0.3, a.shape)
        free = r.as_euler(seq, hint=hint)
        assert np.all(Rotation.from_euler(seq, free).angle_to(r) <= 8 * EPS64)
        assert np.abs(free - hint).max() < 0.6


def test_interpolate_short_way():
    out = interpolate_euler(np.array([170.0, 10, -170]), np.array([-170.0, 20, 170]), np.array(0.5), degrees=True)
    assert np.allclose(out, [180.0, 15, 180.0])
    many = interpolate_euler(np.zeros(3), np.array([3.0, 1.0, -3.0]), np.linspace(0, 1, 5))
    assert many.shape == (5, 3) and np.allclose(many[-1], [3.0, 1.0, -3.0])


@pytest.mark.parametrize("kind", ["intrinsic", "extrinsic"])
def test_davenport_matches_scipy(jit, kind, rng):
    n1 = np.array([0.0, 0.0, 1.0])
    n2 = np.array([1.0, 0.0, 0.0])
    for lam in (0.0, 0.4, -1.1, math.pi / 2):
        n3 = math.cos(lam) * n1 + math.sin(lam) * np.cross(n1, n2)
        axes = np.stack([n1, n2, n3])
        angles = rng.uniform(-3, 3, (50, 3))
        q = Rotation.from_davenport(axes, kind, angles).as_quat()
        ref = SciRotation.from_davenport(axes, kind, angles).as_quat(scalar_first=True)
        assert np.all(_same_rotation(q, ref) <= 4 * EPS64)
        back = Rotation.from_quat(ref).as_davenport(axes, kind)
        sci = SciRotation.from_quat(ref, scalar_first=True).as_davenport(axes, kind)
        assert np.abs(back - sci).max() <= 64 * EPS64
    with pytest.raises(ValueError, match="orthogonal"):
        Rotation.from_davenport(np.eye(3)[[0, 0, 1]] + [[0, 0.1, 0], [0, 0, 0], [0, 0, 0]], kind, [0, 0, 0])


@pytest.mark.parametrize("kind", ["intrinsic", "extrinsic"])
def test_davenport_middle_angle_range_follows_the_sign_of_lam(kind, rng):
    """[-lam, pi - lam] for lam >= 0, [-pi - lam, -lam] for lam < 0 (the docstring's rule),
    lam signed from the first axis to the third in the extrinsic order; scipy's ranges too."""
    n2 = np.array([0.0, 1.0, 0.0])
    q = rng.standard_normal((20_000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    for theta in (0.6, -0.6, 1.3, -1.3):
        first, third = np.array([1.0, 0.0, 0.0]), np.array([math.cos(theta), 0.0, -math.sin(theta)])
        axes = np.stack([first, n2, third])
        n1, n3 = (third, first) if kind == "intrinsic" else (first, third)
        lam = math.atan2(np.cross(n1, n2) @ n3, n1 @ n3)
        lo, hi = (-lam, math.pi - lam) if lam >= 0 else (-math.pi - lam, -lam)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            middle = Rotation.from_quat(q).as_davenport(axes, kind)[:, 1]
            sci = SciRotation.from_quat(q, scalar_first=True).as_davenport(axes, kind)[:, 1]
        for m in (middle, sci):
            assert m.min() >= lo - 4 * EPS64 and m.max() <= hi + 4 * EPS64
            assert m.min() < lo + 0.05 and m.max() > hi - 0.05  # the whole range is reached
