"""Interpolation: slerp against an mpmath oracle, key-frame interpolators against scipy."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRotation
from scipy.spatial.transform import RotationSpline as SciRotationSpline
from scipy.spatial.transform import Slerp as SciSlerp

from orientation import Rotation, RotationSpline, Slerp, Squad, lerp, nlerp, sign_continuous, slerp
from orientation import functional as F

from .conftest import EPS64, unit_norm_error

ANGLES = [1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 1.0, 3.0, math.pi - 1e-9]


# -- mpmath oracle (40 digits) on the float inputs -------------------------------------------


def _mp_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]


def _mp_unit(q):
    q = [mp.mpf(float(x)) for x in q]
    n = mp.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def mp_slerp(a, b, t, path="short"):
    """``a (a^-1 b)^t`` at 40 digits and the angle travelled ``|t| theta``."""
    with mp.workdps(40):
        a, b = _mp_unit(a), _mp_unit(b)
        d = sum(x * y for x, y in zip(a, b))
        if (path == "short" and d < 0) or (path == "long" and d > 0):
            b = [-x for x in b]
        r = _mp_mul([a[0], -a[1], -a[2], -a[3]], b)
        s = mp.sqrt(r[1] ** 2 + r[2] ** 2 + r[3] ** 2)
        h = mp.atan2(s, r[0])
        t = mp.mpf(float(t))
        k = mp.sin(t * h) / s
        return _mp_mul(a, [mp.cos(t * h), k * r[1], k * r[2], k * r[3]]), abs(2 * t * h)


def mp_angle(c, e):
    """Angle of the rotation between the float quaternion ``c`` and the exact ``e``."""
    with mp.workdps(40):
        c = _mp_unit(c)
        v = _mp_mul([e[0], -e[1], -e[2], -e[3]], c)
        return float(2 * mp.atan2(mp.sqrt(v[1] ** 2 + v[2] ** 2 + v[3] ** 2), abs(v[0])))


def _pairs(rng, angle, n, start=None):
    """``n`` pairs a random (or ``start``) orientation apart by ``angle``, random signs of b."""
    a = Rotation.random(n, rng=rng).as_quat() if start is None else np.tile(start, (n, 1))
    axis = rng.standard_normal((n, 3))
    b = (Rotation.from_quat(a) * Rotation.from_axis_angle(axis, np.full(n, angle))).as_quat()
    return a, b * rng.choice([-1.0, 1.0], size=(n, 1))


# -- slerp accuracy --------------------------------------------------------------------------


@pytest.mark.parametrize("angle", ANGLES)
def test_slerp_exact_against_mpmath(jit, rng, angle):
    """Within one eps (rounding the result) plus 8 eps times the angle travelled."""
    a, b = _pairs(rng, angle, 12)
    t = rng.uniform(-0.5, 1.5, 12)
    batch = slerp(a, b, t)
    worst = 0.0
    for i in range(12):
        e, travelled = mp_slerp(a[i], b[i], t[i])
        for c in (batch[i], slerp(a[i], b[i], t[i])):
            err = mp_angle(c, e)
            assert err <= EPS64 * (1.0 + 8.0 * travelled), (angle, t[i], err / EPS64)
            worst = max(worst, (err / EPS64 - 1.0) / travelled)
    assert worst <= 8.0


@pytest.mark.parametrize("angle", ANGLES)
def test_slerp_from_identity_is_relatively_exact(rng, angle):
    """Where the result can hold it (near the identity), the error is eps relative to the angle."""
    a, b = _pairs(rng, angle, 8, start=np.array([1.0, 0.0, 0.0, 0.0]))
    t = rng.uniform(0.05, 1.5, 8)
    c = slerp(a, b, t)
    for i in range(8):
        e, travelled = mp_slerp(a[i], b[i], t[i])
        assert mp_angle(c[i], e) <= 8.0 * EPS64 * travelled


def test_power_is_slerp_from_identity(rng):
    r = Rotation.random(20, rng=rng)
    t = rng.uniform(-2.0, 2.0, 20)
    p = r**t
    for i in range(20):
        e, travelled = mp_slerp([1.0, 0.0, 0.0, 0.0], r.as_quat()[i], t[i])
        assert mp_angle(p.as_quat()[i], e) <= EPS64 * (1.0 + 8.0 * travelled)
    assert np.all((r**0.5 * r**0.5).angle_to(r) <= 4 * EPS64)
    assert np.all((r**-1).angle_to(r.inv()) <= 2 * EPS64)
    assert np.all(r.power(0.0) == Rotation.identity(20))
    sci = SciRotation.from_quat(r.as_quat(), scalar_first=True) ** 0.3
    assert np.all(r.power(0.3).angle_to(Rotation.from_quat(sci.as_quat(scalar_first=True))) <= 8 * EPS64)


# -- special ends ------------------------------------------------------------------------------


def test_identical_and_opposite_quaternions_do_not_move(jit, rng):
    q = Rotation.random(6, rng=rng).as_quat()
    t = np.linspace(-1.0, 2.0, 6)
    assert np.array_equal(slerp(q, q, t), q)
    assert np.array_equal(slerp(q, -q, t), q)
    assert np.array_equal(slerp(q[0], -q[0], 0.7), q[0])


def test_half_turn_apart_is_a_half_turn_towards_b_as_given(jit):
    a = np.array([1.0, 0.0, 0.0, 0.0])
    b = np.array([0.0, 0.0, 1.0, 0.0])  # a half turn about y: a.b = 0
    t = np.linspace(0.0, 1.0, 9)
    c = slerp(a, b, t)
    assert np.all(np.isfinite(c))
    expected = np.stack([np.cos(t * np.pi / 2), 0 * t, np.sin(t * np.pi / 2), 0 * t], axis=-1)
    assert np.max(np.abs(c - expected)) <= 2 * EPS64
    # About the other axis sign when b is given negated: the other, equally short, half turn.
    assert np.max(np.abs(slerp(a, -b, t) - expected * [1, 0, -1, 0])) <= 2 * EPS64


def test_long_and_given_paths(jit, rng):
    a, b = _pairs(rng, 1.0, 6)
    t = rng.uniform(0.0, 1.0, 6)
    short_b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    assert np.max(np.abs(slerp(a, b, t, path="long") - slerp(a, -short_b, t, path="given"))) <= 4 * EPS64
    for i in range(6):
        e, travelled = mp_slerp(a[i], b[i], t[i], "long")
        assert abs(travelled - t[i] * (2 * math.pi - 1.0)) < 1e-12
        assert mp_angle(slerp(a[i], b[i], t[i], path="long"), e) <= EPS64 * (1.0 + 8.0 * travelled)
        e, travelled = mp_slerp(a[i], b[i], t[i], "given")
        assert mp_angle(slerp(a[i], b[i], t[i], path="given"), e) <= EPS64 * (1.0 + 8.0 * travelled)
    full = slerp(a[0], a[0], 0.5, path="long")  # the long way to itself: a full turn about x
    assert np.max(np.abs(full - (Rotation.from_quat(a[0]) * Rotation.from_rotvec([math.pi, 0, 0])).as_quat())) < 4 * EPS64


# -- shapes, types, lerp and nlerp ----------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (1,), (3, 1, 2)])
def test_broadcasting_matches_single_calls(jit, rng, shape):
    a = Rotation.random(shape, rng=rng)
    b = Rotation.random((1,) if shape else (), rng=rng)
    t = rng.uniform(size=(2,) + (1,) * len(shape))
    c = slerp(a, b, t)
    assert isinstance(c, Rotation) and c.shape == np.broadcast_shapes(a.shape, b.shape, t.shape)
    qa, qb = np.broadcast_to(a.as_quat(), c.shape + (4,)), np.broadcast_to(b.as_quat(), c.shape + (4,))
    tt = np.broadcast_to(t, c.shape)
    for idx in np.ndindex(c.shape):
        assert np.array_equal(c.as_quat()[idx], slerp(qa[idx], qb[idx], tt[idx]))
    assert slerp(a.as_quat().astype(np.float32), b.as_quat().astype(np.float32), np.float32(0.5)).dtype == np.float32


def test_lerp_and_nlerp(jit, rng):
    a, b = _pairs(rng, 2.0, 10)
    t = rng.uniform(size=10)
    short_b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    assert np.max(np.abs(lerp(a, b, t) - (a + t[:, None] * (short_b - a)))) <= 4 * EPS64
    n = nlerp(a, b, t)
    assert np.max(np.abs(np.linalg.norm(n, axis=-1) - 1)) <= 2 * EPS64
    assert np.max(np.abs(nlerp(a, b, 0.5) - slerp(a, b, 0.5))) <= 4 * EPS64  # same midpoint
    # nlerp stays on the slerp arc: its point is slerp at some other parameter.
    plane = np.linalg.svd(np.stack([a, short_b, n], axis=1))[1][:, 2]
    assert np.max(plane) <= 1e-14
    assert isinstance(nlerp(Rotation.from_quat(a), Rotation.from_quat(b), t), Rotation)
    with pytest.raises(ValueError, match="nlerp between opposite quaternions"):
        nlerp(a, -a, 0.5, path="given")


def test_sign_continuous(rng):
    q = sign_continuous(Rotation.random(50, rng=rng)).as_quat()
    flipped = q * rng.choice([-1.0, 1.0], size=(50, 1))
    fixed = sign_continuous(flipped)
    assert np.all(np.sum(fixed[1:] * fixed[:-1], axis=-1) >= 0)
    assert np.array_equal(fixed[0], flipped[0]) and np.array_equal(np.abs(fixed), np.abs(flipped))
    grid = np.stack([flipped, flipped[::-1]], axis=0)
    assert np.array_equal(sign_continuous(grid, axis=1)[0], fixed)
    assert isinstance(sign_continuous(Rotation.from_quat(flipped)), Rotation)


# -- key-frame interpolators ----------------------------------------------------------------------


def _keys(rng, n, step=0.6):
    """Key times with uneven spacing and a random walk of orientations."""
    times = np.cumsum(rng.uniform(0.5, 1.5, n))
    steps = Rotation.from_rotvec(rng.normal(size=(n - 1, 3)) * step)
    q = [Rotation.random(rng=rng)]
    for s in steps:
        q.append(q[-1] * s)
    return times, Rotation.concatenate(q)


def _sci(r):
    return SciRotation.from_quat(r.as_quat(), scalar_first=True)


def test_slerp_keyframes_match_scipy(jit, rng):
    times, keys = _keys(rng, 15)
    t = np.concatenate([times, rng.uniform(times[0], times[-1], 200)])
    ours = Slerp(times, keys)(t)
    theirs = Rotation.from_quat(SciSlerp(times, _sci(keys))(t).as_quat(scalar_first=True))
    assert np.max(ours.angle_to(theirs)) <= 8 * EPS64
    assert np.max(ours[: len(times)].angle_to(keys)) <= 4 * EPS64
    assert Slerp(times, keys)(t[:6].reshape(2, 3)).shape == (2, 3)
    assert Slerp(times, keys)(times[3]).shape == ()


def test_squad_through_keys_with_continuous_velocity(jit, rng):
    times, keys = _keys(rng, 8)
    times = np.arange(8.0)  # Shoemake's control points are for evenly spaced keys
    sq = Squad(times, keys)
    assert np.max(sq(times).angle_to(keys)) <= 8 * EPS64
    h = 1e-6
    for k in times[1:-1]:
        left = (sq(k - h).inv() * sq(k)).as_rotvec() / h
        right = (sq(k).inv() * sq(k + h)).as_rotvec() / h
        assert np.max(np.abs(left - right)) <= 1e-4
    mid = sq(np.linspace(times[0], times[-1], 50))
    assert np.all(np.isfinite(mid.as_quat()))


def test_rotation_spline_matches_scipy_and_is_c2(jit, rng):
    times, keys = _keys(rng, 10)
    sp = RotationSpline(times, keys)
    sci = SciRotationSpline(times, _sci(keys))
    t = rng.uniform(times[0], times[-1], 100)
    got = sp(t)
    assert np.max(sp(times).angle_to(keys)) <= 16 * EPS64
    # scipy stops its fixed-point iteration at 1e-9; the curves agree to that.
    assert np.max(got.angle_to(Rotation.from_quat(sci(t).as_quat(scalar_first=True)))) <= 1e-8
    assert np.max(np.abs(sp(t, 1) - sci(t, 1))) <= 1e-8
    assert np.max(np.abs(sp(t, 2) - sci(t, 2))) <= 1e-7
    h = 1e-7
    inner = times[1:-1]
    for order, tol in ((1, 1e-5), (2, 1e-5)):
        jump = sp(inner + h, order) - sp(inner - h, order)
        assert np.max(np.abs(jump)) <= tol, (order, np.max(np.abs(jump)))
    # Angular velocity is body-frame: q' = q (0, w) / 2.
    d = 1e-6
    w = sp(t, 1)
    fd = (sp(t - d).inv() * sp(t + d)).as_rotvec() / (2 * d)
    assert np.max(np.abs(fd - w)) <= 1e-6
    two = RotationSpline(times[:2], keys[:2])
    assert np.max(two(times[:2]).angle_to(keys[:2])) <= 8 * EPS64


# -- key times of any spacing ------------------------------------------------------------------

# key times and query times that scale exactly by any power of two down to the least
# subnormal (multiples of 2^-3 below 2^1); at 2^1023 the middle interval (2.25 * 2^1023)
# is beyond the float range while every key time is within it
_KEY_TIMES = np.array([-1.75, -1.5, 0.75, 1.5])
_QUERY_TIMES = np.array([-1.75, -1.625, -1.5, -0.25, 0.5, 0.875, 1.5])
_SCALES = [-1071, -1000, -400, -340, -100, 100, 340, 400, 1000, 1023]


def _interpolators(cls, times, keys):
    """``cls`` (an orientation class or a scipy drop-in) built at ``times``, as a callable
    returning scalar-first quaternions, then its angular rates if it has them."""
    from orientation import scipy as ost

    if cls in (ost.Slerp, ost.RotationSpline):
        f = cls(times, ost.Rotation.from_quat(keys.as_quat(scalar_first=False)))
        quats = lambda t: f(t).as_quat(scalar_first=True)  # noqa: E731
    else:
        f = cls(times, keys)
        quats = lambda t: f(t).as_quat()  # noqa: E731
    return quats, (lambda t, order: f(t, order)) if "Spline" in cls.__name__ else None


def _key_frame_classes():
    from orientation import scipy as ost

    return [Slerp, Squad, RotationSpline, ost.Slerp, ost.RotationSpline]


@pytest.mark.parametrize("cls", _key_frame_classes(), ids=lambda c: f"{c.__module__}.{c.__name__}")
@pytest.mark.parametrize("e", _SCALES)
def test_key_times_at_any_power_of_two_scale_give_the_same_rotations(jit, rng, cls, e):
    """Scaling the time axis by a power of two changes nothing but the rates' units: the
    rotations are the same bits as at unit spacing, from subnormal key intervals to ones
    beyond the float range."""
    keys = Rotation.random(len(_KEY_TIMES), rng=rng)
    plain, plain_rates = _interpolators(cls, _KEY_TIMES, keys)
    scaled, scaled_rates = _interpolators(cls, np.ldexp(_KEY_TIMES, e), keys)
    expected = plain(_QUERY_TIMES)
    got = scaled(np.ldexp(_QUERY_TIMES, e))
    assert np.array_equal(got, expected)
    assert unit_norm_error(got) <= 4
    if plain_rates is not None:
        for order in (1, 2):
            with np.errstate(over="ignore"):  # rates beyond the float range are not compared
                want = np.ldexp(plain_rates(_QUERY_TIMES, order), -e * order)
            if np.all(np.isfinite(want)) and np.all((want == 0) | (np.abs(want) >= np.finfo(float).tiny)):
                assert np.array_equal(scaled_rates(np.ldexp(_QUERY_TIMES, e), order), want)


@pytest.mark.parametrize("e", [-60, -40, -20, 20, 40, 60])
def test_rotation_spline_at_ordinary_scales_is_the_same_curve(jit, rng, e):
    """Key intervals the spline is computed at as given (within 2^-64 to 2^64): the same
    curve within rounding. Its iteration for the rates stops relative to their size, not
    at an absolute 1e-14, which stopped it after one step for intervals of 2^20 and more
    (a curve 3e-4 rad off at 2^40)."""
    keys = Rotation.random(len(_KEY_TIMES), rng=rng)
    plain = RotationSpline(_KEY_TIMES, keys)
    scaled = RotationSpline(np.ldexp(_KEY_TIMES, e), keys)
    got = scaled(np.ldexp(_QUERY_TIMES, e))
    assert np.max(got.angle_to(plain(_QUERY_TIMES))) <= 16 * EPS64
    for order in (1, 2):
        want = plain(_QUERY_TIMES, order)
        rates = np.ldexp(scaled(np.ldexp(_QUERY_TIMES, e), order), e * order)
        assert np.max(np.abs(rates - want)) <= 1e-12 * np.abs(want).max()


@pytest.mark.parametrize("cls", _key_frame_classes(), ids=lambda c: f"{c.__module__}.{c.__name__}")
@pytest.mark.parametrize("spacing", [1e-300, 1e-200, 1e-125, 1e-110, 1e105, 1e110, 1e200, 1e300])
def test_extreme_key_spacing_gives_rotations(rng, cls, spacing):
    """Key spacings that are not powers of two: rotations within a few eps of unit norm,
    through the keys, and (in units of the spacing) the curve of ordinary spacing."""
    keys = Rotation.random(len(_KEY_TIMES), rng=rng)
    times = (_KEY_TIMES + 2.0) * spacing
    queries = (_QUERY_TIMES + 2.0) * spacing
    queries[[0, -1]] = times[[0, -1]]  # rounding must not take them outside the key times
    quats, _ = _interpolators(cls, times, keys)
    got = quats(queries)
    assert unit_norm_error(got) <= 4
    at_keys = Rotation.from_quat(quats(times))
    assert np.max(at_keys.angle_to(keys)) <= 16 * EPS64
    reference, _ = _interpolators(cls, times / spacing, keys)
    assert np.max(Rotation.from_quat(got).angle_to(Rotation.from_quat(reference(queries / spacing)))) <= 1e-12


def test_rotation_spline_rejects_key_intervals_too_unequal_to_represent(rng):
    """The spline's cubic coefficients go with the cube of each interval: intervals
    differing by more than a factor 2^640 cannot all be represented in one time unit."""
    keys = Rotation.random(4, rng=rng)
    with pytest.raises(ValueError, match=r"key intervals from 1\.9e-211 to 1 differ by more than a factor 2\^640"):
        RotationSpline([0.0, 2.0**-700, 1.0, 2.0], keys)


@pytest.mark.parametrize("cls", [RotationSpline, "dropin"])
def test_rotation_spline_whose_rates_diverge_is_an_error(rng, cls):
    """Random keys 1/1000 apart next to keys 1 apart: the fixed-point iteration for the
    rates diverges (scipy's too: "array must not contain infs or NaNs"); no NaN rotations."""
    from orientation import scipy as ost

    keys = Rotation.random(4, rng=rng)
    times = [0.0, 2.0**-10, 1.0, 2.0]
    with pytest.raises(ValueError, match=r"angular rates at the keys did not converge .*key intervals from 0\.000977 to 1"):
        if cls == "dropin":
            ost.RotationSpline(times, ost.Rotation.from_quat(keys.as_quat(scalar_first=False)))
        else:
            RotationSpline(times, keys)


def test_spline_extrapolated_beyond_the_float_range_is_an_error(rng):
    """The drop-in extrapolates the end segments; where their cubic overflows there is no
    rotation to return (scipy raises too)."""
    from orientation import scipy as ost

    f = ost.RotationSpline([0.0, 1.0, 2.0], ost.Rotation.random(3, rng=1))
    assert np.all(np.isfinite(f([-1e30, 1e30]).as_quat()))
    with pytest.raises(ValueError, match=r"rotation spline at time 1e\+120 .*overflows"):
        f([0.5, 1e120])


# -- Euler angles: component-wise interpolation depends on the sequence; slerp does not --------------


def test_euler_interpolation_depends_on_sequence_slerp_does_not():
    a = Rotation.from_rotvec([0.3, -1.2, 0.4])
    b = Rotation.from_rotvec([-0.9, 0.5, 1.1])
    mids = []
    for seq in ("xyz", "zyx", "ZXZ"):
        ea, eb = a.as_euler(seq), b.as_euler(seq)
        mids.append(Rotation.from_euler(seq, (ea + eb) / 2))
        ends = Rotation.from_euler(seq, ea), Rotation.from_euler(seq, eb)
        assert np.all(slerp(ends[0], ends[1], 0.5).angle_to(slerp(a, b, 0.5)) <= 8 * EPS64)
    assert mids[0].angle_to(mids[1]) > 0.05 and mids[1].angle_to(mids[2]) > 0.05
    assert slerp(Rotation.from_matrix(a.as_matrix()), b, 0.5).angle_to(slerp(a, b, 0.5)) <= 8 * EPS64


# -- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", [Slerp, Squad, RotationSpline])
def test_bad_key_frames(cls, rng):
    times, keys = _keys(rng, 4)
    with pytest.raises(ValueError, match="strictly increasing key times, got times"):
        cls([0.0, 1.0, 1.0, 2.0], keys)
    with pytest.raises(ValueError, match="at least two keys, got 1"):
        cls([0.0], keys[:1])
    with pytest.raises(ValueError, match="as many key times as rotations, got 3 times and 4"):
        cls(times[:3], keys)
    with pytest.raises(ValueError, match="finite key times"):
        cls([0.0, np.nan, 2.0, 3.0], keys)
    with pytest.raises(TypeError, match="Rotation of shape"):
        cls(times, keys.as_quat())
    f = cls(times, keys)
    with pytest.raises(ValueError, match="expected finite times, got nan at index"):
        f([times[0], np.nan])
    with pytest.raises(ValueError, match="within the key times"):
        f(times[-1] + 1.0)


def test_bad_pairwise_input():
    q = np.array([1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite interpolation parameters t, got nan"):
        slerp(q, q, np.nan)
    with pytest.raises(ValueError, match="path to be one of"):
        slerp(q, q, 0.5, path="longest")
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
        slerp(q[:3], q, 0.5)
    with pytest.raises(TypeError, match="both ends"):
        slerp(Rotation.identity(), q, 0.5)
    with pytest.raises(ValueError, match="finite exponents"):
        Rotation.identity() ** np.inf
    with pytest.raises(ValueError, match="order 0"):
        RotationSpline([0.0, 1.0], Rotation.identity(2))(0.5, order=3)


def test_a_number_is_the_fraction_of_every_pair(rng):
    """A Python number as ``t`` of the pairwise interpolations is the fraction of every
    pair, in the pairs' dtype (as a tensor's number is)."""
    q = F.quat_normalize(rng.standard_normal((5, 4)))
    p = F.quat_normalize(rng.standard_normal((5, 4)))
    for f in (F.quat_slerp, F.quat_nlerp, F.quat_lerp):
        assert np.array_equal(f(q, p, 0.3), f(q, p, np.full(5, 0.3)))
    assert np.array_equal(F.quat_power(q, 0.7), F.quat_power(q, np.full(5, 0.7)))
    q32, p32 = q.astype(np.float32), p.astype(np.float32)
    assert F.quat_slerp(q32, p32, 0.5).dtype == np.float32
    assert np.array_equal(F.quat_slerp(q32, p32, 0.5), F.quat_slerp(q32, p32, np.full(5, 0.5, np.float32)))
