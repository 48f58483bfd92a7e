"""RigidTransform and pose interpolation: accuracy against mpmath, behaviour against scipy's
RigidTransform, group properties, batch behaviour and bad input.

The poses are the edge bank's rotations (tests/edge_cases.py: identity, half turns exact
and conjugated, 1e-12 from the identity and from a half turn, ``w < 0``, gimbal lock,
random) each with a translation of norm 0 or 1e-9 to 1e9 in a random direction.

Errors are in float64 eps: the rotation part as the angle of the rotation between the
result and the exact one, the translation part as the distance to the exact translation
relative to the pose's scale (the largest translation, point or twist the result was
made of), so 0 where that is 0. Run with ``-s`` for the table of worst errors.
"""

from __future__ import annotations

import functools
import math
import pickle
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mpmath import mp
from scipy.spatial.transform import RigidTransform as SciTransform
from scipy.spatial.transform import Rotation as SciRotation

from orientation import OrientationWarning, PoseSlerp, RigidTransform, Rotation, normalize_dual_quat, pose_slerp, slerp
from orientation import functional as F

from . import edge_cases, oracle, oracle_pose
from .conftest import EPS32, EPS64

BUDGET = 4.0
"""Worst error of one conversion, in eps."""
ROUND_TRIP_BUDGET = 2 * BUDGET
SCLERP_BUDGET = 8.0
"""A ScLERP midpoint is a log, a scaling and an exp: two conversions."""

MAGNITUDES = (0.0, 1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9)
SHAPES = [(), (1,), (3, 1, 2)]


# -- inputs -------------------------------------------------------------------------------


@functools.cache
def bank() -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The edge bank's quaternions, each with a translation whose norm cycles through
    :data:`MAGNITUDES`, and the rows' names."""
    q = edge_cases.quaternions()
    g = np.random.default_rng(edge_cases.SEED + 14)
    d = g.standard_normal((len(q), 3))
    magnitude = np.array(MAGNITUDES)[np.arange(len(q)) % len(MAGNITUDES)]
    t = d / np.linalg.norm(d, axis=-1, keepdims=True) * magnitude[:, None]
    names = [f"{n} |t|={m:g}" for n, m in zip(edge_cases.labels(), magnitude)]
    return q, t, names


def bank_poses() -> RigidTransform:
    q, t, _ = bank()
    return RigidTransform.from_components(t, Rotation.from_quat(q))


def _partners() -> np.ndarray:
    return np.random.default_rng(edge_cases.SEED + 15).permutation(len(bank()[0]))


def _sci(p: RigidTransform) -> SciTransform:
    return SciTransform.from_components(p.translation, SciRotation.from_quat(p.rotation.as_quat(), scalar_first=True))


# -- error measures ---------------------------------------------------------------------------


def _norm(v) -> object:
    return oracle.norm([mp.mpf(c) for c in v])


def _t_err(got, exact, scale) -> float:
    """``|got - exact| / scale`` in eps; 0 only if exact where the scale is 0."""
    with mp.workdps(oracle.DPS):
        diff = oracle.norm([mp.mpf(float(a)) - b for a, b in zip(got, exact)])
        if scale == 0:
            return 0.0 if diff == 0 else math.inf
        return float(diff / scale) / EPS64


def _pose_err(got_q, got_t, exact: tuple, scale) -> tuple[float, float]:
    return oracle.angle_in_eps(exact[0], got_q), _t_err(got_t, exact[1], scale)


STATS: dict[str, tuple[int, float, float, str]] = {}


@pytest.fixture(scope="module", autouse=True)
def worst_error_table():
    yield
    if STATS:
        print("\n\npose accuracy (eps)                 rows   worst   at")
        for name, (n, _, worst, at) in sorted(STATS.items()):
            print(f"{name:<34}{n:>6}{worst:>8.3f}   {at}")


def _report(name: str, errors: list[tuple[float | None, float]], names: list[str], budget: float) -> None:
    """Assert the worst rotation and translation errors are within ``budget`` (a part
    given as None is not measured)."""
    for part, k in (("rotation", 0), ("translation", 1)):
        if errors[0][k] is None:
            continue
        e = np.array([x[k] for x in errors])
        worst = int(np.argmax(e))
        STATS[f"{name} ({part})"] = (len(e), float(np.mean(e)), float(e[worst]), names[worst])
        assert e[worst] <= budget, f"{name}: {part} error {e[worst]:.3f} eps > {budget} at {names[worst]}"


def _exact(q, t) -> tuple:
    return oracle_pose.pose(q, t)


_MEMO: dict = {}


def memo(fn, *args):
    """``fn(*args)`` computed once per distinct value of the (float) arguments: both kernel
    paths give the same bits, so the oracle runs once for them."""
    key = (fn.__qualname__,) + tuple(np.asarray(a, dtype=np.float64).tobytes() if not isinstance(a, int) else a for a in args)
    if key not in _MEMO:
        _MEMO[key] = fn(*args)
    return _MEMO[key]


# -- accuracy against mpmath ----------------------------------------------------------------------


@functools.cache
def _exact_matrices() -> np.ndarray:
    """The bank poses' homogeneous matrices, correctly rounded."""
    q, t, _ = bank()
    return np.array([[oracle.to_float(row) for row in oracle_pose.matrix(_exact(a, b))] for a, b in zip(q, t)])


@functools.cache
def _exact_logs() -> np.ndarray:
    """The bank poses' principal exponential coordinates, correctly rounded."""
    q, t, _ = bank()
    return np.array([oracle.to_float(oracle_pose.log(_exact(a, b))) for a, b in zip(q, t)])


@functools.cache
def _exact_duals() -> np.ndarray:
    q, t, _ = bank()
    return np.array([oracle.to_float(oracle_pose.dual_quat(_exact(a, b))) for a, b in zip(q, t)])


def _size(*vectors) -> object:
    return max(_norm(v) for v in vectors)


def _block_quat(m: np.ndarray) -> tuple:
    """The exact nearest rotation of a 4x4 matrix's rotation block."""
    return oracle.matrix_to_quat(np.asarray(m)[:3, :3].tolist())


def _sclerp(qa, ta, qb, tb, s, sign) -> tuple:
    return oracle_pose.sclerp(_exact(qa, ta), _exact(qb, tb), s, sign)


def test_as_matrix_accuracy(jit):
    q, t, names = bank()
    m = bank_poses().as_matrix()
    assert np.all(m[:, 3] == [0.0, 0.0, 0.0, 1.0])
    errors = [
        _pose_err(memo(_block_quat, mi), mi[:3, 3], _exact(a, b), _norm(b))
        for mi, a, b in zip(m, q, t)
    ]
    _report("as_matrix", errors, names, BUDGET)


def test_as_dual_quat_accuracy(jit):
    """The real part as a rotation; the dual part ``(0, t) q / 2`` relative to its norm."""
    q, t, names = bank()
    d = bank_poses().as_dual_quat()
    errors = []
    for di, a, b in zip(d, q, t):
        exact = oracle_pose.dual_quat(_exact(a, b))
        errors.append((oracle.angle_in_eps(exact[:4], di[:4]), _t_err(di[4:], exact[4:], _norm(exact[4:]))))
    _report("as_dual_quat", errors, names, BUDGET)


def test_as_exp_coords_accuracy(jit):
    """The rotation vector as the rotation it stands for; ``rho`` relative to the larger
    of ``|rho|`` and ``|t|``."""
    q, t, names = bank()
    e = bank_poses().as_exp_coords()
    errors = []
    for ei, a, b in zip(e, q, t):
        exact = memo(lambda x, y: oracle_pose.log(_exact(x, y)), a, b)
        errors.append((oracle.angle_in_eps(oracle.unit(a), oracle.rotvec_to_quat(ei[:3])),
                       _t_err(ei[3:], exact[3:], max(_norm(exact[3:]), _norm(b)))))  # fmt: skip
    _report("as_exp_coords", errors, names, BUDGET)


_FROM = {
    # name: (inputs, the constructor, the exact pose of one input row, the row's scale)
    "from_matrix": (_exact_matrices, RigidTransform.from_matrix,
                    lambda m: (memo(_block_quat, m), oracle_pose.vec(m[:3, 3])), lambda m, exact: _norm(m[:3, 3])),
    "from_dual_quat": (_exact_duals, RigidTransform.from_dual_quat, oracle_pose.from_dual_quat,
                       lambda d, exact: _norm(exact[1])),
    "from_exp_coords": (_exact_logs, RigidTransform.from_exp_coords, lambda e: memo(oracle_pose.exp, e),
                        lambda e, exact: max(_norm(exact[1]), _norm(e[3:]))),
}  # fmt: skip


@pytest.mark.parametrize("name", list(_FROM))
def test_from_accuracy(name, jit):
    """Each constructor on the correctly rounded representations of the bank poses,
    against the exact pose of those floats; ``from_exp_coords``'s scale is the larger of
    ``|t|`` and ``|rho|``."""
    inputs, build, exact_of, scale_of = _FROM[name]
    x = inputs()
    p = build(x)
    errors = []
    for a, b, xi in zip(p.rotation.as_quat(), p.translation, x):
        exact = exact_of(xi)
        errors.append(_pose_err(a, b, exact, scale_of(xi, exact)))
    _report(name, errors, bank()[2], BUDGET)


@functools.cache
def _partner_poses() -> tuple[np.ndarray, np.ndarray]:
    q, t, _ = bank()
    k = _partners()
    return q[k], t[k]


def test_compose_inverse_apply_accuracy(jit):
    q, t, names = bank()
    q2, t2 = _partner_poses()
    a = bank_poses()
    b = RigidTransform.from_components(t2, Rotation.from_quat(q2))
    ab, inv = a * b, a.inv()
    v = np.random.default_rng(3).standard_normal((len(q), 3)) * np.array(MAGNITUDES[::-1])[np.arange(len(q)) % 8, None]
    moved = a.apply(v)
    back = a.apply(v, inverse=True)
    compose_errors, inverse_errors, apply_errors, back_errors = [], [], [], []
    for i in range(len(q)):
        pa, pb = _exact(q[i], t[i]), _exact(q2[i], t2[i])
        exact = oracle_pose.compose(pa, pb)
        compose_errors.append(_pose_err(ab.rotation.as_quat()[i], ab.translation[i], exact, _size(t[i], t2[i])))
        inverse_errors.append(_pose_err(inv.rotation.as_quat()[i], inv.translation[i], oracle_pose.inverse(pa), _norm(t[i])))
        scale = _size(t[i], v[i])
        apply_errors.append((None, _t_err(moved[i], oracle_pose.apply(pa, v[i]), scale)))
        back_errors.append((None, _t_err(back[i], oracle_pose.apply(oracle_pose.inverse(pa), v[i]), scale)))
    _report("compose", compose_errors, names, BUDGET)
    _report("inv", inverse_errors, names, BUDGET)
    _report("apply", apply_errors, names, BUDGET)
    _report("apply inverse", back_errors, names, BUDGET)


@pytest.mark.parametrize("via", ["matrix", "exp_coords", "dual_quat"])
def test_round_trips(via, jit):
    q, t, names = bank()
    p = bank_poses()
    back = {
        "matrix": lambda: RigidTransform.from_matrix(p.as_matrix()),
        "exp_coords": lambda: RigidTransform.from_exp_coords(p.as_exp_coords()),
        "dual_quat": lambda: RigidTransform.from_dual_quat(p.as_dual_quat()),
    }[via]()
    stored = p.rotation.as_quat()
    errors = [
        _pose_err(a, b, _exact(s, ti), _norm(ti)) for a, b, s, ti in zip(back.rotation.as_quat(), back.translation, stored, t)
    ]
    _report(f"round trip {via}", errors, names, ROUND_TRIP_BUDGET)


def _sclerp_pairs() -> tuple[RigidTransform, RigidTransform, list[str]]:
    """Each bank pose with a shuffled partner, with itself moved by a small twist, and with
    itself moved by a half turn (and 1e-12 short of one) about a random axis."""
    q, t, names = bank()
    a = bank_poses()
    q2, t2 = _partner_poses()
    partner = RigidTransform.from_components(t2, Rotation.from_quat(q2))
    g = np.random.default_rng(4)
    axes = g.standard_normal((len(q), 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    small = RigidTransform.from_exp_coords(np.hstack([1e-7 * axes, g.standard_normal((len(q), 3))]))
    angle = np.where(np.arange(len(q)) % 2 == 0, np.pi, np.pi - 1e-12)[:, None]
    half = RigidTransform.from_exp_coords(np.hstack([angle * axes, g.standard_normal((len(q), 3))]))
    first = RigidTransform.concatenate([a, a, a])
    second = RigidTransform.concatenate([partner, a * small, a * half])
    labels = [f"{n} / partner" for n in names] + [f"{n} / small twist" for n in names] + [f"{n} / half turn" for n in names]
    return first, second, labels


def _branches(qa, ta, qb, tb) -> tuple[int, ...]:
    """The twists of ``a^-1 b`` to compare with: the principal one, and where ``a^-1 b`` is
    within rounding of a half turn (``|w| <= 64 eps``) also the one on the other side.
    There both screws (and both slerp arcs) are correct for the floats given: each is
    exact for inputs within an eps of them, and which one the library takes depends on
    the rounded sign of ``w``."""
    near = abs(oracle_pose.relative_w(_exact(qa, ta), _exact(qb, tb))) <= 64 * EPS64
    return (1, -1) if near else (1,)


@pytest.mark.parametrize("s", [0.5, 0.25])
def test_sclerp_accuracy(s, jit):
    """``a (a^-1 b)^s`` against mpmath (the nearer branch at half turns, :func:`_branches`)."""
    a, b, names = _sclerp_pairs()
    out = pose_slerp(a, b, s, path="screw")
    qa, ta, qb, tb = a.rotation.as_quat(), a.translation, b.rotation.as_quat(), b.translation
    errors = []
    for i in range(len(qa)):
        scale = _size(ta[i], tb[i])
        options = [_pose_err(out.rotation.as_quat()[i], out.translation[i], memo(_sclerp, qa[i], ta[i], qb[i], tb[i], s, k),
                             scale) for k in _branches(qa[i], ta[i], qb[i], tb[i])]  # fmt: skip
        errors.append(min(options, key=max))
    _report(f"ScLERP s={s}", errors, names, SCLERP_BUDGET)


def test_power_and_decoupled_accuracy(jit):
    """``T^(1/2)`` (ScLERP from the identity) and the decoupled midpoint: the rotation the
    slerp midpoint (the screw's rotation), the translation the mean of the ends."""
    p = bank_poses()
    q, t, names = p.rotation.as_quat(), p.translation, bank()[2]
    half = p**0.5
    q2, t2 = _partner_poses()
    b = RigidTransform.from_components(t2, Rotation.from_quat(q2))
    q2 = b.rotation.as_quat()
    mid = pose_slerp(p, b, 0.5)
    one, zero = np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3)
    power_errors, decoupled_errors = [], []
    for i in range(len(q)):
        exact = memo(_sclerp, one, zero, q[i], t[i], 0.5, 1)
        power_errors.append(_pose_err(half.rotation.as_quat()[i], half.translation[i], exact, _norm(t[i])))
        exact_t = [(mp.mpf(float(x)) + mp.mpf(float(y))) / 2 for x, y in zip(t[i], t2[i])]
        options = [
            _pose_err(mid.rotation.as_quat()[i], mid.translation[i],
                      (memo(_sclerp, q[i], t[i], q2[i], t2[i], 0.5, k)[0], exact_t), _size(t[i], t2[i]))
            for k in _branches(q[i], t[i], q2[i], t2[i])
        ]  # fmt: skip
        decoupled_errors.append(min(options, key=max))
    _report("power 0.5", power_errors, names, SCLERP_BUDGET)
    _report("decoupled midpoint", decoupled_errors, names, BUDGET)


def test_oracle_is_self_consistent():
    """Exp and Log invert each other; the twist of a pure rotation about an axis through
    the point c is ``(phi, -phi x c)`` (Lynch & Park, Modern Robotics, sec. 3.3.2)."""
    q, t, _ = bank()
    for a, b in list(zip(q, t))[::23]:
        p = _exact(a, b)
        back = oracle_pose.exp(oracle_pose.log(p))
        assert oracle.angle_between(p[0], back[0]) < 1e-40
        assert _norm([x - y for x, y in zip(p[1], back[1])]) < 1e-40 * (1 + _norm(p[1]))
    c = [1.0, 2.0, -0.5]
    phi = [0.3, -0.2, 0.9]
    r = oracle.rotvec_to_quat(phi)
    moved = oracle_pose.compose((r, oracle_pose.vec([0, 0, 0])), (oracle.unit([1, 0, 0, 0]), oracle_pose.vec([-x for x in c])))
    about_c = oracle_pose.compose((oracle.unit([1, 0, 0, 0]), oracle_pose.vec(c)), moved)
    twist = oracle_pose.log(about_c)
    rho = np.cross(np.array(phi), np.array(c))
    assert max(abs(float(twist[3 + i]) + rho[i]) for i in range(3)) < 1e-15


# -- behaviour against scipy's RigidTransform ------------------------------------------------------


def _assert_matrices_close(ours, theirs, scale, k=16.0):
    """Rotation blocks within ``k`` eps, translation columns within ``k`` eps of ``scale``
    (per row), last rows exactly equal."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert np.all(ours[..., 3, :] == theirs[..., 3, :])
    assert np.max(np.abs(ours[..., :3, :3] - theirs[..., :3, :3])) <= k * EPS64
    err = np.linalg.norm(ours[..., :3, 3] - theirs[..., :3, 3], axis=-1)
    assert np.all(err <= k * EPS64 * np.asarray(scale)), np.max(err / np.maximum(scale, 1e-300)) / EPS64


def _scale(*translations) -> np.ndarray:
    return np.max([np.linalg.norm(t, axis=-1) for t in translations], axis=0)


def test_matrices_match_scipy(jit):
    p = bank_poses()
    ours, theirs = p.as_matrix(), _sci(p).as_matrix()
    _assert_matrices_close(ours, theirs, _scale(p.translation), 4)
    m = _exact_matrices()
    _assert_matrices_close(RigidTransform.from_matrix(m).as_matrix(), SciTransform.from_matrix(m).as_matrix(), _scale(m[:, :3, 3]))
    # a shear: both replace the block by its polar factor and keep the translation
    shear = np.array([[1.0, 1.0, 0.0, 5.0], [0.0, 1.0, 0.0, -1.0], [0.0, 0.0, 1.0, 2.0], [0.0, 0.0, 0.0, 1.0]])
    _assert_matrices_close(RigidTransform.from_matrix(shear).as_matrix(), SciTransform.from_matrix(shear).as_matrix(), 5.0)


def test_group_operations_match_scipy(jit):
    p = bank_poses()
    q2, t2 = _partner_poses()
    b = RigidTransform.from_components(t2, Rotation.from_quat(q2))
    sp, sb = _sci(p), _sci(b)
    scale = _scale(p.translation, b.translation)
    _assert_matrices_close((p * b).as_matrix(), (sp * sb).as_matrix(), scale)
    _assert_matrices_close((p @ b).as_matrix(), (sp * sb).as_matrix(), scale)
    _assert_matrices_close(p.inv().as_matrix(), sp.inv().as_matrix(), _scale(p.translation))
    v = np.random.default_rng(5).standard_normal((len(p), 3)) * 1e3
    for inverse in (False, True):
        err = np.linalg.norm(p.apply(v, inverse=inverse) - sp.apply(v, inverse=inverse), axis=-1)
        assert np.all(err <= 16 * EPS64 * _scale(p.translation, v))
    rv = np.linalg.norm(p.apply(v, translate=False) - sp.rotation.apply(v), axis=-1)
    assert np.all(rv <= 16 * EPS64 * _scale(v))
    # broadcasting of a (4, 5, 1) batch against (2, 3) points, as scipy documents it
    p3 = RigidTransform.random((4, 5, 1), rng=6)
    pts = np.random.default_rng(6).standard_normal((2, 3))
    ours3, theirs3 = p3.apply(pts), _sci(p3).apply(pts)
    assert ours3.shape == theirs3.shape == (4, 5, 2, 3)
    assert np.max(np.abs(ours3 - theirs3)) <= 16 * EPS64 * 10


def test_exp_coords_match_scipy(jit):
    """scipy's series below 1e-3 rad lose up to ~100 eps just above the switch (its closed
    forms cancel there); the bank has no angle there, so 64 eps relative covers both.

    Within rounding of a half turn the twist is two-valued (``phi`` or ``-phi``, each with
    its ``rho``); scipy takes the sign from its matrix, this library from the stored
    quaternion, so there both are checked to be twists of the pose."""
    p = bank_poses()
    ours, theirs = p.as_exp_coords(), _sci(p).as_exp_coords()
    scale = _scale(p.translation, ours[:, 3:])
    half = np.abs(p.rotation.as_quat()[:, 0]) <= 64 * EPS64
    assert 40 < np.count_nonzero(half) < len(p) / 2
    assert np.all(np.linalg.norm(ours[~half, :3] - theirs[~half, :3], axis=-1) <= 64 * EPS64)
    assert np.all(np.linalg.norm(ours[~half, 3:] - theirs[~half, 3:], axis=-1) <= 64 * EPS64 * scale[~half])
    for e in (ours[half], theirs[half]):
        assert _close(RigidTransform.from_exp_coords(e), p[half], 16, _scale(p.translation[half]))
    e = _exact_logs()
    _assert_matrices_close(RigidTransform.from_exp_coords(e).as_matrix(), SciTransform.from_exp_coords(e).as_matrix(),
                           _scale(e[:, 3:]), 64)  # fmt: skip
    # scipy's documented example: t = (1, 2, 3) after a quarter turn about z
    quarter = RigidTransform.from_components([1, 2, 3], Rotation.from_rotvec([0, 0, np.pi / 2]))
    assert np.allclose(quarter.as_exp_coords(), [0, 0, np.pi / 2, 3 * np.pi / 4, np.pi / 4, 3], rtol=0, atol=4 * EPS64 * 3)


def test_dual_quats_match_scipy(jit):
    p = bank_poses()
    ours, theirs = p.as_dual_quat(scalar_first=False), _sci(p).as_dual_quat()
    sign = np.where(np.sum(ours[:, :4] * theirs[:, :4], axis=-1) < 0, -1.0, 1.0)[:, None]
    scale = np.maximum(_scale(p.translation), 1.0)[:, None]
    assert np.all(np.abs(ours - sign * theirs) <= 16 * EPS64 * scale)
    # the stored sign: the real part is the stored quaternion, w < 0 included
    assert np.array_equal(p.as_dual_quat()[:, :4], p.rotation.as_quat())
    assert np.all(p.as_dual_quat(canonical=True)[:, 0] >= 0)
    d = _sci(p).as_dual_quat()
    _assert_matrices_close(RigidTransform.from_dual_quat(d, scalar_first=False).as_matrix(),
                           SciTransform.from_dual_quat(d).as_matrix(), _scale(p.translation))  # fmt: skip
    # scipy normalises drifted dual quaternions the same way
    g = np.random.default_rng(7)
    drifted = d * g.uniform(0.5, 2.0, (len(d), 1)) + 1e-3 * g.standard_normal(d.shape)
    ours_n = RigidTransform.from_dual_quat(drifted, scalar_first=False, non_unit="normalize")
    _assert_matrices_close(ours_n.as_matrix(), SciTransform.from_dual_quat(drifted).as_matrix(), np.maximum(_scale(p.translation), 1.0))


def test_power_matches_scipy(jit):
    """scipy documents ``p ** n`` as ``from_exp_coords(n * as_exp_coords())``; its compiled
    ``**`` departs from that by up to ~1e-7 for some rotations beyond 2 rad, so the
    comparison is with the documented expression (and with ``**`` where scipy takes its
    exact paths: 0, 1, -1). Fractional powers of a half turn are two-valued (the twist
    is), so there ours is checked against its own logarithm."""
    p = bank_poses()
    sp = _sci(p)
    scale = np.maximum(_scale(p.translation), 1.0)
    half = np.abs(p.rotation.as_quat()[:, 0]) <= 64 * EPS64
    for n in (0.5, -1.7, 2.5):  # not small: scipy loses ~100 eps for angles just above 1e-3
        ours = (p**n).as_matrix()
        _assert_matrices_close(ours[~half], SciTransform.from_exp_coords(n * sp[~half].as_exp_coords()).as_matrix(),
                               abs(n) * scale[~half], 64)  # fmt: skip
        _assert_matrices_close(ours[half], RigidTransform.from_exp_coords(n * p[half].as_exp_coords()).as_matrix(),
                               abs(n) * scale[half], 64)  # fmt: skip
    _assert_matrices_close((p**0).as_matrix(), (sp**0).as_matrix(), scale, 0)
    _assert_matrices_close((p**1).as_matrix(), (sp**1).as_matrix(), scale, 16)
    _assert_matrices_close((p**-1).as_matrix(), (sp**-1).as_matrix(), scale, 16)


def test_mean_matches_scipy(jit):
    g = np.random.default_rng(8)
    centre = RigidTransform.random(rng=8, translation_scale=10.0)
    p = centre * RigidTransform.from_exp_coords(0.3 * g.standard_normal((200, 6)))
    sp = _sci(p)
    w = g.uniform(0.0, 2.0, 200)
    for weights in (None, w):
        _assert_matrices_close(p.mean(weights).as_matrix(), sp.mean(weights).as_matrix(), 10.0, 64)
    grid = p.reshape(20, 10)
    _assert_matrices_close(grid.mean(axis=1).as_matrix(), _sci(grid).mean(axis=1).as_matrix(), 10.0, 64)


def test_components_match_scipy():
    p = bank_poses()
    t, r = p.as_components()
    st_, sr = _sci(p).as_components()
    assert np.array_equal(t, st_) and np.all(r.angle_to(Rotation.from_quat(sr.as_quat(), scalar_first=False)) <= 4 * EPS64)  # scipy keeps a matrix
    assert np.array_equal(RigidTransform.from_translation(t).as_matrix(), SciTransform.from_translation(t).as_matrix())
    _assert_matrices_close(RigidTransform.from_rotation(r).as_matrix(), SciTransform.from_rotation(sr).as_matrix(), 1.0, 4)
    assert np.array_equal(RigidTransform.identity((2, 3)).as_matrix(), SciTransform.identity(shape=(2, 3)).as_matrix())


# -- properties --------------------------------------------------------------------------------------

seeds = st.integers(0, 2**32 - 1)


def sample(shape, seed) -> RigidTransform:
    """Uniform rotations mixed with near-identity and near-half-turn ones, translations of
    varied size."""
    g = np.random.default_rng(seed)
    q = g.standard_normal(shape + (4,))
    flat = q.reshape(-1, 4)
    flat[::3, 1:] *= 1e-9
    flat[1::3, 0] *= 1e-9
    t = g.standard_normal(shape + (3,)) * 10.0 ** g.integers(-6, 6, shape + (1,))
    return RigidTransform.from_components(t, Rotation.from_quat(q))


def _close(a: RigidTransform, b: RigidTransform, k: float, scale) -> bool:
    ok_r = np.all(np.asarray(a.angle_to(b)) <= k * EPS64)
    ok_t = np.all(np.asarray(a.translation_distance(b)) <= k * EPS64 * np.asarray(scale))
    return bool(ok_r and ok_t)


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_group_axioms(shape, seed):
    a, b, c = sample(shape, seed), sample(shape, seed + 1), sample(shape, seed + 2)
    scale = _scale(a.translation, b.translation, c.translation)
    assert _close((a * b) * c, a * (b * c), 16, scale)
    e = RigidTransform.identity(shape)
    assert np.all((a * e) == a) and np.all((e * a) == a)
    assert _close(a * a.inv(), e, 8, _scale(a.translation))
    assert _close(a.inv() * a, e, 8, _scale(a.translation))
    assert _close((a * b).inv(), b.inv() * a.inv(), 16, scale)
    # the rotation of a composition is the composition of the rotations, to the bit
    assert np.all((a * b).rotation.as_quat() == (a.rotation * b.rotation).as_quat())


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_apply_matches_matrix(shape, seed):
    a, b = sample(shape, seed), sample(shape, seed + 3)
    p = np.random.default_rng(seed).standard_normal(shape + (3,)) * 100
    m = a.as_matrix()
    expected = np.einsum("...ij,...j->...i", m[..., :3, :3], p) + m[..., :3, 3]
    scale = _scale(a.translation, p)[..., None]
    assert np.all(np.abs(a.apply(p) - expected) <= 8 * EPS64 * scale)
    assert np.all(np.abs(a.apply(a.apply(p), inverse=True) - p) <= 16 * EPS64 * scale)
    assert np.all(np.abs(a.apply(p, translate=False) - a.rotation.apply(p)) == 0)
    assert np.all(np.abs(a.apply(p, translate=False, inverse=True) - a.rotation.apply(p, inverse=True)) == 0)
    both = (a * b).apply(p)
    assert np.all(np.abs(both - a.apply(b.apply(p))) <= 16 * EPS64 * _scale(a.translation, b.translation, p)[..., None])
    _assert_matrices_close((a * b).as_matrix(), a.as_matrix() @ b.as_matrix(), _scale(a.translation, b.translation))


@pytest.mark.parametrize("angle", [0.0, 1e-300, 1e-12, 1e-6, 0.4999, 0.5, 0.5001, 1.0, 3.0, np.pi - 1e-9, np.pi - 1e-15])
def test_exp_log_round_trip_near_zero_and_half_turns(angle, jit):
    """Twists whose rotation angle is near 0, at the Jacobians' series threshold (0.5) and
    near pi: Log(Exp(x)) = x, and the pose the other way round."""
    g = np.random.default_rng(int(angle * 1e6) % 2**32)
    axis = g.standard_normal((20, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    rho = g.standard_normal((20, 3)) * 10.0 ** g.integers(-3, 4, (20, 1))
    e = np.hstack([angle * axis, rho])
    back = RigidTransform.from_exp_coords(e).as_exp_coords()
    assert np.all(np.linalg.norm(back[:, :3] - e[:, :3], axis=-1) <= 8 * EPS64 * max(angle, 1e-300) + 4 * EPS64 * 1e-300)
    assert np.all(np.linalg.norm(back[:, 3:] - rho, axis=-1) <= 16 * EPS64 * np.linalg.norm(rho, axis=-1))
    p = RigidTransform.from_exp_coords(e)
    assert _close(RigidTransform.from_exp_coords(p.as_exp_coords()), p, 8, _scale(p.translation))


def test_exact_half_turn_twist_either_sign():
    """At exactly pi, ``q`` and ``-q`` (w = 0) give the twists on either side; both are the
    pose's logarithm."""
    for axis in ([1.0, 0.0, 0.0], [0.0, 0.6, 0.8]):
        for sign in (1.0, -1.0):
            p = RigidTransform.from_components([1.0, -2.0, 0.5], Rotation.from_quat([0.0, *(sign * np.array(axis))]))
            e = p.as_exp_coords()
            assert np.allclose(np.linalg.norm(e[:3]), np.pi, rtol=0, atol=4 * EPS64)
            assert _close(RigidTransform.from_exp_coords(e), p, 8, 2.5)


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_powers(shape, seed):
    a = sample(shape, seed)
    scale = np.maximum(_scale(a.translation), 1e-300)
    e = RigidTransform.identity(shape)
    assert np.all(a**0 == e)
    assert _close(a**1, a, 8, scale)
    assert _close(a**-1, a.inv(), 8, scale)
    half = a**0.5
    assert _close(half * half, a, 16, scale)
    assert _close(a**0.3 * a**0.2, half, 16, scale)
    assert np.all((a**0.5).rotation.as_quat() == a.rotation.power(0.5).as_quat())
    assert np.all(a ** np.full(shape, 0.5) == half)


def test_screw_path_is_constant_twist(jit):
    """Along the screw, equal steps of ``s`` are the same relative motion; the midpoint is
    ``a (a^-1 b)^(1/2)``; the rotations are slerp's, to the bit."""
    a, b = sample((6,), 1), sample((6,), 2)
    s = np.linspace(0.0, 1.0, 9)[:, None]
    path = pose_slerp(a, b, s, path="screw")
    steps = path[:-1].inv() * path[1:]
    scale = _scale(a.translation, b.translation)
    assert _close(steps, steps[:1], 64, scale)
    assert _close(path[4], a * (a.inv() * b) ** 0.5, 16, scale)
    assert np.all(path.rotation.as_quat() == slerp(a.rotation, b.rotation, s).as_quat())
    assert np.all(path[0] == a)
    assert _close(path[-1], b, 16, scale)
    # a pure translation's screw is the straight line; a rotation about a fixed axis stays on it
    ta, tb = RigidTransform.from_translation([1.0, 2.0, 3.0]), RigidTransform.from_translation([3.0, -2.0, 1.0])
    assert np.allclose(pose_slerp(ta, tb, 0.25, path="screw").translation, [1.5, 1.0, 2.5], rtol=0, atol=8 * EPS64)
    c = np.array([1.0, 1.0, 0.0])
    about_c = [RigidTransform.from_translation(c) * RigidTransform.from_rotation(Rotation.from_rotvec([0, 0, x]))
               * RigidTransform.from_translation(-c) for x in (0.2, 1.4)]  # fmt: skip
    mid = pose_slerp(*about_c, 0.5, path="screw")
    expected = RigidTransform.from_components(c - Rotation.from_rotvec([0, 0, 0.8]).apply(c), Rotation.from_rotvec([0, 0, 0.8]))
    assert _close(mid, expected, 8, 2.0)


def test_decoupled_path(jit):
    a, b = sample((6,), 3), sample((6,), 4)
    s = np.array([-0.5, 0.0, 0.3, 0.5, 1.0, 2.0])[:, None]
    path = pose_slerp(a, b, s)
    assert np.all(path.rotation.as_quat() == slerp(a.rotation, b.rotation, s).as_quat())
    assert np.array_equal(path.translation[1], a.translation) and np.array_equal(path.translation[4], b.translation)
    expected = a.translation + s[..., None] * (b.translation - a.translation)
    assert np.allclose(path.translation, expected, rtol=0, atol=8 * EPS64 * _scale(a.translation, b.translation).max())


def test_pose_slerp_keys(jit):
    times = np.array([0.0, 0.5, 2.0, 2.25, 4.0])
    keys = sample((5,), 9)
    for path in ("decoupled", "screw"):
        f = PoseSlerp(times, keys, path=path)
        scale = _scale(keys.translation).max()
        assert _close(f(times), keys, 8, scale)
        x = np.array([0.1, 1.0, 2.1, 3.9])
        k = np.array([0, 1, 2, 3])
        u = (x - times[k]) / (times[k + 1] - times[k])
        got = f(x)
        assert np.all(got == pose_slerp(keys[k], keys[k + 1], u, path=path))
        assert f(x.reshape(2, 2)).shape == (2, 2) and f(1.0).shape == ()
        for i, xi in enumerate(x):  # a single time gives the bits of its row
            assert np.all(f(xi) == got[i])
        with pytest.raises(ValueError, match="within the key times .* extrapolate=True"):
            f(4.5)
        ex = PoseSlerp(times, keys, path=path, extrapolate=True)
        outside = ex(np.array([-1.0, 5.0]))
        assert np.all(outside[0] == pose_slerp(keys[0], keys[1], -2.0, path=path))
        assert np.all(outside[1] == pose_slerp(keys[3], keys[4], (5.0 - 2.25) / 1.75, path=path))


def test_mean_is_rotation_mean_and_weighted_translation():
    p = sample((7, 3), 11)
    w = np.random.default_rng(11).uniform(0.1, 2.0, (7, 3))
    m = p.mean(w, axis=0)
    assert m.shape == (3,)
    assert np.all(m.rotation.as_quat() == p.rotation.mean(w, axis=0).as_quat())
    expected = np.sum(w[..., None] * p.translation, axis=0) / np.sum(w, axis=0)[:, None]
    assert np.allclose(m.translation, expected, rtol=16 * EPS64, atol=0)
    assert p.mean().shape == () and p.mean(axis=(0, 1)).shape == ()
    single = p[0, 0]
    assert np.all(single.mean().translation == single.translation)
    huge = p.mean(w * 1e300, axis=0)  # weights whose sums overflow give the same mean
    assert np.allclose(huge.translation, m.translation, rtol=16 * EPS64, atol=0)


def test_distances():
    a, b = sample((10,), 12), sample((10,), 13)
    angle = a.angle_to(b)
    assert np.all(angle == a.rotation.angle_to(b.rotation))
    d = a.translation_distance(b)
    assert np.allclose(d, np.linalg.norm(b.translation - a.translation, axis=-1), rtol=4 * EPS64, atol=0)
    assert np.allclose(d, np.linalg.norm((a.inv() * b).translation, axis=-1), rtol=64 * EPS64, atol=0)
    combined = a.distance(b, length_scale=0.5)
    assert np.allclose(combined, np.hypot(d, 0.5 * angle), rtol=4 * EPS64, atol=0)
    assert np.all(a.distance(b, 0.0) == d)
    # invariant under a change of the world frame
    w = sample((), 14)
    assert np.allclose((w * a).distance(w * b, 0.5), combined, rtol=1e-9, atol=0)
    assert np.all(a.distance(a, 2.0) <= 2.0 * 4 * EPS64)  # the angle of q* q is within rounding of 0


def test_approx_equal_and_equality():
    a = sample((5,), 15)
    flipped = RigidTransform.from_components(a.translation, Rotation.from_quat(-a.rotation.as_quat()))
    assert np.all(a == flipped) and np.all(a.approx_equal(flipped))
    nudged = a * RigidTransform.from_exp_coords([1e-10, 0, 0, 0, 0, 0])
    assert np.all(a.approx_equal(nudged)) and not np.any(a == nudged)
    assert not np.any(a.approx_equal(a * RigidTransform.from_exp_coords([1e-6, 0, 0, 0, 0, 0])))
    moved = RigidTransform.from_translation([1e-3, 0.0, 0.0]) * a
    assert not np.any(a.approx_equal(moved))
    assert np.all(a.approx_equal(moved, translation_atol=2e-3))
    assert np.all(a != moved)


# -- construction, batch behaviour, dtypes ----------------------------------------------------------


def test_dual_quat_unit_check_and_normalisation():
    p = sample((6,), 16)
    d = p.as_dual_quat()
    drifted = d * 1.001
    with pytest.raises(ValueError, match=r"6 of 6 dual quaternions are not unit .*normalize_dual_quat"):
        RigidTransform.from_dual_quat(drifted)
    with pytest.warns(OrientationWarning, match="not unit"):
        RigidTransform.from_dual_quat(drifted, non_unit="warn")
    fixed = normalize_dual_quat(drifted)
    assert np.all(RigidTransform.from_dual_quat(fixed) == RigidTransform.from_dual_quat(drifted, non_unit="normalize"))
    r, du = fixed[:, :4], fixed[:, 4:]
    assert np.all(np.abs(np.linalg.norm(r, axis=-1) - 1) <= 2 * EPS64)
    assert np.all(np.abs(np.sum(r * du, axis=-1)) <= 8 * EPS64 * np.linalg.norm(du, axis=-1))
    skewed = d.copy()
    skewed[:, 4:] += 1e-3 * d[:, :4]  # a dual part not orthogonal to the real part
    with pytest.raises(ValueError, match="not unit"):
        RigidTransform.from_dual_quat(skewed)
    # (the added 1e-3 r is rounded into d: errors of eps * 1e-3 beside small translations)
    assert _close(RigidTransform.from_dual_quat(skewed, non_unit="normalize"), p, 8, np.maximum(_scale(p.translation), 1e-3))
    xyzw = normalize_dual_quat(p.as_dual_quat(scalar_first=False) * 3, scalar_first=False)
    assert np.allclose(xyzw, p.as_dual_quat(scalar_first=False), rtol=0, atol=4 * EPS64 * max(1, _scale(p.translation).max()))


@pytest.mark.parametrize("shape", SHAPES)
def test_batch_behaviour(shape):
    p = sample(shape, 17)
    assert p.shape == shape and p.ndim == len(shape) and p.size == math.prod(shape)
    assert RigidTransform.from_matrix(p.as_matrix()).shape == shape
    assert p.as_matrix().shape == shape + (4, 4) and p.as_exp_coords().shape == shape + (6,)
    assert p.as_dual_quat().shape == shape + (8,) and p.translation.shape == shape + (3,)
    q = pickle.loads(pickle.dumps(p))
    assert np.all(q == p) and q.shape == shape
    assert "p' = R p + t" in repr(p) and "scalar-first (w, x, y, z)" in repr(p)
    if shape:
        assert len(p) == shape[0]
        assert np.array_equal(p[0].as_matrix(), p.as_matrix()[0])
        assert p[..., :1].shape == shape[:-1] + (1,)
        assert [x.shape for x in p] == [shape[1:]] * shape[0]
        flat = p.reshape(-1)
        assert flat.shape == (p.size,) and np.all(flat.reshape(shape) == p)
        both = RigidTransform.concatenate([p, p])
        assert both.shape == (2 * shape[0],) + shape[1:]
    else:
        with pytest.raises(TypeError, match="no len"):
            len(p)
        with pytest.raises(TypeError, match="cannot be indexed"):
            p[0]


def test_immutable():
    t = np.array([1.0, 2.0, 3.0])
    p = RigidTransform.from_translation(t)
    t[0] = 99.0
    p.translation[1] = 99.0
    assert np.array_equal(p.translation, [1.0, 2.0, 3.0])
    with pytest.raises(AttributeError):
        p.extra = 1
    with pytest.raises(TypeError, match="from_matrix"):
        RigidTransform(np.eye(4))


def test_concatenate_and_mixed_shapes():
    a = RigidTransform.identity()
    b = RigidTransform.random(2, rng=1)
    assert RigidTransform.concatenate([a, b]).shape == (3,)
    assert RigidTransform.concatenate([b.reshape(1, 2), b.reshape(1, 2)], axis=1).shape == (1, 4)
    with pytest.raises(ValueError, match="cannot concatenate"):
        RigidTransform.concatenate([b.reshape(1, 2), RigidTransform.random(3, rng=2).reshape(1, 3)])
    with pytest.raises(TypeError, match="RigidTransform"):
        RigidTransform.concatenate([b, Rotation.identity()])


def test_rotation_on_either_side():
    p, r = sample((4,), 18), Rotation.random(4, rng=18)
    rt = RigidTransform.from_rotation(r)
    assert np.all(p * r == p * rt) and np.all(r * p == rt * p) and np.all(r @ p == rt @ p)
    with pytest.raises(TypeError):
        p * 2.0
    with pytest.raises(TypeError):
        2.0 * p


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_dtypes(dtype):
    q = Rotation.from_quat(np.array([[1.0, 0.2, 0.3, 0.1]], dtype))
    t = np.array([[1.0, 2.0, 3.0]], dtype)
    p = RigidTransform.from_components(t, q)
    eps = EPS32 if dtype == np.float32 else EPS64
    for out in (p.as_matrix(), p.as_exp_coords(), p.as_dual_quat(), p.translation, p.apply(t), (p * p).translation,
                (p ** dtype(0.5)).translation, pose_slerp(p, p.inv(), dtype(0.5), path="screw").translation):  # fmt: skip
        assert out.dtype == dtype
    assert RigidTransform.from_matrix(p.as_matrix()).dtype == dtype
    assert _close(RigidTransform.from_exp_coords(p.as_exp_coords()), p, 8 * eps / EPS64, 4.0)
    # float32 only if every input is, as for rotations
    mixed = RigidTransform.from_components(t.astype(np.float64), q)
    assert mixed.dtype == np.float64 and mixed.translation.dtype == np.float64
    assert (p**0.5).dtype == np.float64


# -- bad input -------------------------------------------------------------------------------------


def _matrix(**entries) -> np.ndarray:
    m = np.tile(np.eye(4), (3, 1, 1))
    for key, value in entries.items():
        i, j = int(key[1]), int(key[2])
        m[2, i, j] = value
    return m


@pytest.mark.parametrize(
    "entries, message",
    [
        ({"m30": 1e-20}, r"transformation matrix at index 2 does not have the last row \[0, 0, 0, 1\] exactly: .*1e-20"),
        ({"m33": 1.0 + 2.0**-52}, r"at index 2 does not have the last row .*1.0000000000000002"),
        ({"m33": 2.0}, "at index 2 does not have the last row"),
        ({"m01": np.nan}, "at index 2 is not finite"),
        ({"m13": np.inf}, "at index 2 is not finite"),
        ({"m32": np.nan}, "at index 2 is not finite"),
        ({"m00": -1.0}, "at index 2 is a reflection"),
        ({"m00": 0.0}, "at index 2 is singular"),
    ],
)
def test_bad_matrices(entries, message):
    with pytest.raises(ValueError, match=message):
        RigidTransform.from_matrix(_matrix(**entries))
    with pytest.raises(ValueError, match=message.replace("at index 2 ", "")):
        RigidTransform.from_matrix(_matrix(**entries)[2])


def test_non_orthonormal_policy():
    m = np.eye(4)
    m[0, 1] = 1e-3
    assert RigidTransform.from_matrix(m).rotation.approx_equal(Rotation.from_matrix(m[:3, :3]))
    with pytest.raises(ValueError, match="1 of 1 matrices are not orthonormal"):
        RigidTransform.from_matrix(m, non_orthonormal="raise")
    with pytest.warns(OrientationWarning, match="not orthonormal"):
        RigidTransform.from_matrix(m, non_orthonormal="warn")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RigidTransform.from_matrix(m, non_orthonormal="warn", tol=1e-2)


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: RigidTransform.from_matrix(np.eye(3)), ValueError, r"expected transformation matrices of shape \(\.\.\., 4, 4\), got \(3, 3\)"),
        (lambda: RigidTransform.from_dual_quat(np.zeros(8)), ValueError, "dual quaternion is zero"),
        (lambda: RigidTransform.from_dual_quat([[1, 0, 0, 0, 0, 0, 0, 0]] * 2 + [[0, 0, 0, 0, 1, 2, 3, 4]]), ValueError,
         "dual quaternion at index 2 is zero"),
        (lambda: RigidTransform.from_dual_quat([1, 0, 0, 0, 0, np.nan, 0, 0]), ValueError, "dual quaternion is not finite"),
        (lambda: normalize_dual_quat(np.zeros((2, 8))), ValueError, "dual quaternion at index 0 is zero"),
        (lambda: RigidTransform.from_dual_quat(np.zeros(7)), ValueError, r"shape \(\.\.\., 8\)"),
        (lambda: RigidTransform.from_exp_coords([[0, 0, 0, 0, 0, 0], [0, 0, np.nan, 0, 0, 0]]), ValueError,
         "exponential coordinates at index 1 is not finite"),
        (lambda: RigidTransform.from_exp_coords([0, 0, 0, np.inf, 0, 0]), ValueError, "exponential coordinates is not finite"),
        (lambda: RigidTransform.from_translation([[0, 0, 0], [1, np.nan, 0]]), ValueError, "translation at index 1 is not finite"),
        (lambda: RigidTransform.from_components(np.zeros((2, 3)), Rotation.identity(3)), ValueError,
         r"batch shapes \(2,\) and \(3,\) do not broadcast"),
        (lambda: RigidTransform.from_components(np.zeros(3), np.array([1, 0, 0, 0])), TypeError, "expected rotation as a Rotation"),
        (lambda: RigidTransform.from_rotation(np.eye(3)), TypeError, "expected rotation as a Rotation"),
        (lambda: RigidTransform.random(2) * RigidTransform.random(3), ValueError, r"batch shapes .* do not broadcast"),
        (lambda: RigidTransform.random(2).apply(np.zeros((3, 3))), ValueError, r"batch shapes .* do not broadcast"),
        (lambda: RigidTransform.random(2).apply([[0, 0, 0], [np.nan, 0, 0]]), ValueError, "point at index 1 is not finite"),
        (lambda: RigidTransform.random().apply([0, 0, np.inf], translate=False), ValueError, "vector is not finite"),
        (lambda: RigidTransform.random() ** np.nan, ValueError, "expected finite exponents"),
        (lambda: pose_slerp(RigidTransform.random(), RigidTransform.random(), 0.5, path="helix"), ValueError, "expected path"),
        (lambda: pose_slerp(RigidTransform.random(), Rotation.random(), 0.5), TypeError, "expected a RigidTransform"),
        (lambda: RigidTransform.random().distance(RigidTransform.random(), -1.0), ValueError, "nonnegative length_scale"),
        (lambda: RigidTransform.random(3).mean(weights=[1, -1, 1]), ValueError, "nonnegative weights"),
        (lambda: RigidTransform.random(3).mean(weights=[1, 1]), ValueError, "broadcastable"),
        (lambda: RigidTransform.from_dual_quat(np.r_[1.0, np.zeros(7)], non_unit="ignore"), ValueError, "expected non_unit"),
        (lambda: PoseSlerp([0, 1, 1], RigidTransform.random(3)), ValueError, "strictly increasing"),
        (lambda: PoseSlerp([0, 1], RigidTransform.random(3)), ValueError, "as many key times as poses"),
        (lambda: PoseSlerp([0, 1], RigidTransform.random((2, 1))), ValueError, r"shape \(n,\)"),
        (lambda: PoseSlerp([0, 1], RigidTransform.random(2))(np.nan), ValueError, "expected finite times"),
    ],
)
def test_bad_input(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_functional_layer_takes_arrays():
    """The functional functions are the facade's, on plain arrays."""
    p = sample((4,), 19)
    q, t = p.rotation.as_quat(), p.translation
    assert np.array_equal(F.matrix_from_pose(q, t), p.as_matrix())
    assert np.array_equal(F.exp_coords_from_pose(q, t), p.as_exp_coords())
    qi, ti = F.pose_inverse(q, t)
    assert np.array_equal(qi, p.inv().rotation.as_quat()) and np.array_equal(ti, p.inv().translation)
    q2, t2, res = F.pose_from_matrix(p.as_matrix())
    assert np.all(res <= 16 * EPS64) and np.array_equal(t2, t)


@pytest.mark.parametrize("dtypes", [(np.float32, np.float64, np.float32), (np.float64, np.float32, np.float32),
                                    (np.float32, np.float32, np.float64)])  # fmt: skip
def test_functional_single_items_of_mixed_dtypes(dtypes):
    """One item gives its row of a batch, whichever inputs are float32 (float32 out only
    if all are)."""
    p = sample((5,), 20)
    q, t = p.rotation.as_quat().astype(dtypes[0]), p.translation.astype(dtypes[1])
    v = np.random.default_rng(20).standard_normal((5, 3)).astype(dtypes[2])
    calls = [lambda q, t, v: F.matrix_from_pose(q, t), lambda q, t, v: F.exp_coords_from_pose(q, t)] + [
        lambda q, t, v, a=a, b=b: F.pose_apply(q, t, v, translate=a, inverse=b) for a in (True, False) for b in (True, False)
    ]
    for call in calls:
        whole = call(q, t, v)
        for i in range(5):
            one = call(q[i], t[i], v[i])
            assert one.dtype == whole.dtype and one.tobytes() == whole[i].tobytes()
