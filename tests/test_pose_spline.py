"""PoseSpline: the C2 spline through key poses, its twists and their rates of change.

The rotation part against orientation.RotationSpline (the same curve, bit for bit); the
translation part against scipy's CubicSpline with the same end rates; velocities and
accelerations in every frame against finite differences of the pose curve; continuity at
the keys; extrapolation only when asked for; key times at any scale; bad input.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from orientation import PoseSpline, RigidTransform, RotationSpline, calculus

from .conftest import EPS64


def _keys(rng, n=8):
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 1.5, n - 1))])
    poses = RigidTransform.from_exp_coords(rng.standard_normal((n, 6)) * [1.0, 1.0, 1.0, 3.0, 3.0, 3.0])
    return times, poses


def test_the_rotation_is_the_rotation_spline(jit, rng):
    times, poses = _keys(rng)
    sp = PoseSpline(times, poses)
    rs = RotationSpline(times, poses.rotation)
    x = np.concatenate([times, rng.uniform(times[0], times[-1], 50)])
    assert np.array_equal(sp(x).rotation.as_quat(), rs(x).as_quat())
    assert np.array_equal(sp(x, 1)[:, :3], rs(x, 1))  # body angular velocity
    assert np.array_equal(sp(x, 2)[:, :3], rs(x, 2))


def test_the_translation_is_the_c2_cubic_through_the_keys(jit, rng):
    times, poses = _keys(rng)
    t = poses.translation
    sp = PoseSpline(times, poses)
    ends = ((1, (t[1] - t[0]) / (times[1] - times[0])), (1, (t[-1] - t[-2]) / (times[-1] - times[-2])))
    ref = CubicSpline(times, t, bc_type=ends)
    x = rng.uniform(times[0], times[-1], 100)
    size = np.abs(t).max()
    assert np.abs(sp(times).translation - t).max() <= 16 * EPS64 * size
    assert np.abs(sp(x).translation - ref(x)).max() <= 64 * EPS64 * size
    assert np.abs(sp(x, 1, frame="world")[:, 3:] - ref(x, 1)).max() <= 1e3 * EPS64 * size
    assert np.abs(sp(x, 2, frame="world")[:, 3:] - ref(x, 2)).max() <= 1e4 * EPS64 * size


def test_two_keys_move_at_constant_velocity(rng):
    times, poses = _keys(rng, 2)
    sp = PoseSpline(times, poses)
    x = np.linspace(times[0], times[1], 9)
    v = (poses.translation[1] - poses.translation[0]) / (times[1] - times[0])
    assert np.abs(sp(x, 1, frame="world")[:, 3:] - v).max() <= 64 * EPS64 * np.abs(v).max()


@pytest.mark.parametrize("frame", ["body", "spatial", "world"])
def test_twists_and_their_rates_are_the_derivatives_of_the_curve(jit, rng, frame):
    times, poses = _keys(rng)
    sp = PoseSpline(times, poses)
    x = rng.uniform(times[0] + 0.01, times[-1] - 0.01, 30)
    d = 1e-6
    xi = sp(x, 1, frame=frame)
    before, after = sp(x - d), sp(x + d)
    if frame == "world":
        fd = np.concatenate(
            [calculus.twist(before, after, 2 * d, "spatial")[:, :3], (after.translation - before.translation) / (2 * d)],
            axis=-1,
        )
    else:
        fd = calculus.twist(before, after, 2 * d, frame)
    # central differences: truncation ~ d^2 |xi''|, rounding ~ eps |T| / d
    assert np.abs(fd - xi).max() <= 1e-7 * max(1.0, np.abs(xi).max()), frame
    acc = sp(x, 2, frame=frame)
    fd2 = (sp(x + d, 1, frame=frame) - sp(x - d, 1, frame=frame)) / (2 * d)
    assert np.abs(fd2 - acc).max() <= 1e-6 * max(1.0, np.abs(acc).max()), frame


def test_velocity_and_acceleration_are_continuous_at_the_keys(jit, rng):
    """Across a key, a continuous rate changes in proportion to the step (the next
    derivative times 2h); a jump would not shrink with it."""
    times, poses = _keys(rng)
    sp = PoseSpline(times, poses)
    inner = times[1:-1]

    def jump(order, frame, h):
        return np.abs(sp(inner + h, order, frame=frame) - sp(inner - h, order, frame=frame))

    for frame in ("body", "spatial", "world"):
        for order in (1, 2):
            size = np.abs(sp(inner, order, frame=frame)).max()
            wide, narrow = jump(order, frame, 1e-5), jump(order, frame, 1e-8)
            assert np.all(narrow <= 0.01 * wide + 1e-9 * size), (frame, order)


def test_extrapolation_is_an_explicit_option(rng):
    times, poses = _keys(rng)
    with pytest.raises(ValueError, match=r"within the key times .* got -0.5 at index 1; .*extrapolate=True"):
        PoseSpline(times, poses)([0.0, -0.5])
    ext = PoseSpline(times, poses, extrapolate=True)
    inside = PoseSpline(times, poses)
    assert np.array_equal(ext(times).as_matrix(), inside(times).as_matrix())
    # the end segments continue: continuous through the last key
    e = 1e-7
    last = times[-1]
    assert (ext(last + e).inv() * ext(last)).as_exp_coords().__abs__().max() <= 1e-5
    assert np.all(np.isfinite(ext(np.array([times[0] - 1.0, last + 1.0]), 2)))


@pytest.mark.parametrize("e", [-600, -40, 40, 600])
def test_key_times_at_any_power_of_two_scale_give_the_same_poses(rng, e):
    times, poses = _keys(rng, 5)
    x = np.linspace(times[0], times[-1], 11)
    ref = PoseSpline(times, poses)
    scaled = PoseSpline(np.ldexp(times, e), poses)
    got = scaled(np.ldexp(x, e))
    assert np.max(got.angle_to(ref(x))) <= 64 * EPS64
    assert np.abs(got.translation - ref(x).translation).max() <= 64 * EPS64 * np.abs(poses.translation).max()
    assert np.allclose(np.ldexp(scaled(np.ldexp(x, e), 1), e), ref(x, 1), rtol=1e-12, atol=1e-12)


def test_shapes_and_bad_input(rng):
    times, poses = _keys(rng, 4)
    sp = PoseSpline(times, poses)
    assert sp(0.5).shape == () and sp(np.full((2, 3), 0.5)).shape == (2, 3)
    assert sp(np.full((2, 3), 0.5), 1).shape == (2, 3, 6)
    with pytest.raises(ValueError, match="order"):
        sp(0.5, 3)
    with pytest.raises(ValueError, match="frame"):
        sp(0.5, 1, frame="local")
    with pytest.raises(ValueError, match="strictly increasing"):
        PoseSpline(times[::-1], poses)
    with pytest.raises(ValueError, match="as many key times as poses"):
        PoseSpline(times[:3], poses)
    with pytest.raises(ValueError, match=r"shape \(n,\)"):
        PoseSpline(times[:1], poses[:1].reshape(1, 1))
    with pytest.raises(TypeError, match="RigidTransform"):
        PoseSpline(times, poses.rotation)
    with pytest.raises(ValueError, match="finite"):
        sp(np.nan)
