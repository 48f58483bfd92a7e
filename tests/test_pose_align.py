"""RigidTransform.align_points: Kabsch and Umeyama registration of point sets.

Against closed forms (sets that are exact images of each other, where the answer is
known), against an independent implementation (the SVD with the determinant correction
of Umeyama 1991, in numpy), and against scipy's ``Rotation.align_vectors`` on the centred
sets; proper rotations only, degenerate sets reported, batches and bad input.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRotation

from orientation import OrientationWarning, RigidTransform, Rotation

from .conftest import EPS32, EPS64


def _svd_oracle(a, b, w, scale):
    """Umeyama's closed form (IEEE TPAMI 13(4), 1991, eqs. 38-42): the SVD of the weighted
    cross-covariance with ``diag(1, 1, det)``, so a proper rotation."""
    w = w / w.sum()
    ca, cb = w @ a, w @ b
    ac, bc = a - ca, b - cb
    h = (w[:, None] * ac).T @ bc
    u, d, vt = np.linalg.svd(h)
    s_mat = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    r = u @ s_mat @ vt
    s = float(np.trace(np.diag(d) @ s_mat) / (w @ (bc * bc).sum(axis=1))) if scale else 1.0
    return r, ca - s * r @ cb, s


def _angle(r, m):
    """Angle between a Rotation and a rotation matrix."""
    return float(Rotation.from_matrix(m).angle_to(r))


def _cloud(g, n, spread=1.0, offset=0.0):
    return spread * g.standard_normal((n, 3)) + offset * g.standard_normal(3)


@pytest.mark.parametrize("offset", [0.0, 1.0, 1e3, 1e6])
def test_exact_images_are_recovered(jit, rng, offset):
    """b and a = T b: T comes back within the rounding of a itself (eps |a| / spread)."""
    b = np.stack([_cloud(rng, 7, offset=offset) for _ in range(12)])
    truth = RigidTransform.random(12, rng=rng, translation_scale=max(offset, 1.0))
    a = truth[:, None].apply(b)
    got, rms = RigidTransform.align_points(a, b)
    size = max(1.0, offset, float(np.abs(truth.translation).max()))
    assert np.max(got.angle_to(truth)) <= 16 * EPS64 * size
    # the rotation's error moves the far-off centroid: eps |a| / spread times |mean(b)|
    assert np.max(np.abs(got.translation - truth.translation)) <= 16 * EPS64 * size * size
    assert np.max(rms) <= 16 * EPS64 * size


def test_exact_similarities_are_recovered(jit, rng):
    b = np.stack([_cloud(rng, 9) for _ in range(6)])
    truth = RigidTransform.random(6, rng=rng, translation_scale=5.0)
    s = np.geomspace(1e-3, 1e3, 6)
    a = truth[:, None].apply(s[:, None, None] * b)
    got, scale, rms = RigidTransform.align_points(a, b, scale=True)
    # a is rounded to eps |t|, which is eps |t| / s of its spread
    cond = np.maximum(1.0, np.linalg.norm(truth.translation, axis=-1) / s)
    assert np.all(np.abs(scale / s - 1.0) <= 16 * EPS64 * cond)
    assert np.all(got.angle_to(truth) <= 64 * EPS64 * cond)
    size = np.abs(a).max(axis=(1, 2))  # the translation is found to a few eps of the points
    assert np.all(np.abs(got.translation - truth.translation).max(axis=-1) <= 16 * EPS64 * size)
    assert np.all(rms <= 16 * EPS64 * size)


@pytest.mark.parametrize("scale", [False, True])
def test_noisy_problems_against_the_svd_closed_form_and_scipy(jit, rng, scale):
    n, p = 11, 20
    b = rng.standard_normal((p, n, 3))
    truth = RigidTransform.random(p, rng=rng, translation_scale=2.0)
    a = truth[:, None].apply(b * 1.7) + 0.05 * rng.standard_normal((p, n, 3))
    w = rng.uniform(0.1, 2.0, (p, n))
    got = RigidTransform.align_points(a, b, w, scale=scale)
    t_got, rms = got[0], got[-1]
    for i in range(p):
        r, t, s = _svd_oracle(a[i], b[i], w[i], scale)
        # both are the unique optimum; they differ by rounding over the eigenvalue gap
        assert _angle(t_got[i].rotation, r) <= 256 * EPS64
        assert np.max(np.abs(t_got[i].translation - t)) <= 1024 * EPS64
        if scale:
            assert abs(got[1][i] - s) <= 256 * EPS64 * s
        resid = a[i] - (s * b[i] @ r.T + t)
        assert abs(rms[i] - np.sqrt(w[i] @ (resid**2).sum(axis=1) / w[i].sum())) <= 1e-12 * rms[i]
        if not scale:  # scipy's Wahba solution on the centred sets
            wn = w[i] / w[i].sum()
            ac, bc = a[i] - wn @ a[i], b[i] - wn @ b[i]
            sci, rssd = SciRotation.align_vectors(ac, bc, w[i])
            assert _angle(t_got[i].rotation, sci.as_matrix()) <= 256 * EPS64
            assert abs(rms[i] - rssd / np.sqrt(w[i].sum())) <= 1e-12 * rms[i]


def test_the_optimum_cannot_be_improved(rng):
    a, b = rng.standard_normal((8, 3)), rng.standard_normal((8, 3))
    got, rms = RigidTransform.align_points(a, b)
    for _ in range(20):
        nudge = RigidTransform.from_exp_coords(1e-4 * rng.standard_normal(6))
        other = (nudge * got).apply(b)
        assert np.sqrt(np.mean(np.sum((a - other) ** 2, axis=1))) >= rms


def test_a_mirror_image_gets_a_rotation_never_a_reflection(rng):
    b = rng.standard_normal((10, 3)) * [3.0, 2.0, 1.0]
    a = b * [1.0, 1.0, -1.0]  # the mirror image in the xy plane
    got, rms = RigidTransform.align_points(a, b)
    m = got.as_matrix()[:3, :3]
    assert abs(np.linalg.det(m) - 1.0) <= 8 * EPS64
    r, t, _ = _svd_oracle(a, b, np.ones(10), False)
    assert _angle(got.rotation, r) <= 256 * EPS64
    assert rms > 0.1  # a reflection would fit exactly; a rotation cannot


def test_batches_broadcast_and_weights_select(rng):
    b = rng.standard_normal((5, 3))
    truth = RigidTransform.random((2, 3), rng=rng)
    a = truth[..., None].apply(b)  # (2, 3, 5, 3) against one b
    got, rms = RigidTransform.align_points(a, b)
    assert got.shape == (2, 3) and rms.shape == (2, 3)
    assert np.max(got.angle_to(truth)) <= 64 * EPS64
    # a zero weight removes its pair: an outlier with weight 0 changes nothing
    a2 = a[0, 0].copy()
    a2[0] += 100.0
    w = np.array([0.0, 1.0, 1.0, 1.0, 1.0])
    one, _ = RigidTransform.align_points(a2, b, w)
    ref, _ = RigidTransform.align_points(a2[1:], b[1:])
    assert float(one.angle_to(ref)) <= 16 * EPS64


def test_float32_in_float32_out(rng):
    b = rng.standard_normal((6, 3)).astype(np.float32)
    truth = RigidTransform.random(rng=rng)
    a = truth.apply(b).astype(np.float32)
    got, rms = RigidTransform.align_points(a, b)
    assert got.dtype == np.float32 and rms.dtype == np.float32
    assert float(got.angle_to(truth)) <= 64 * EPS32


def test_degenerate_sets_are_reported(rng):
    line = np.outer(np.arange(5.0), [1.0, 2.0, 3.0]) + [0.5, -1.0, 2.0]
    r = Rotation.random(rng=rng)
    with pytest.warns(OrientationWarning, match=r"1 of 1 .* 1 with collinear points"):
        got, rms = RigidTransform.align_points(r.apply(line), line)
    assert rms <= 64 * EPS64 * 20  # still an optimal fit: the line is mapped onto its image
    same = np.tile([1.0, 2.0, 3.0], (4, 1))
    with pytest.warns(OrientationWarning, match="coincident points"):
        RigidTransform.align_points(rng.standard_normal((4, 3)), same)
    with pytest.warns(OrientationWarning, match="collinear"):
        RigidTransform.align_points(rng.standard_normal((2, 3)), rng.standard_normal((2, 3)))  # two points
    with pytest.warns(OrientationWarning, match="coincident"):
        got, rms = RigidTransform.align_points([[1.0, 2.0, 3.0]], [[0.0, 0.0, 1.0]])  # one point
    assert np.array_equal(got.apply([0.0, 0.0, 1.0]), [1.0, 2.0, 3.0])
    batch = np.stack([rng.standard_normal((5, 3)), line, rng.standard_normal((5, 3))])
    with pytest.warns(OrientationWarning, match=r"1 of 3 .* the first at index \(1,\)"):
        RigidTransform.align_points(batch, batch)
    with pytest.raises(ValueError, match="collinear"):
        RigidTransform.align_points(line, line, degenerate="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RigidTransform.align_points(line, line, degenerate="ignore")
        RigidTransform.align_points(rng.standard_normal((3, 3)), rng.standard_normal((3, 3)))  # a plane: unique


def test_bad_input(rng):
    a = rng.standard_normal((4, 3))
    with pytest.raises(ValueError, match=r"same n, got \(4, 3\) and \(5, 3\)"):
        RigidTransform.align_points(a, rng.standard_normal((5, 3)))
    with pytest.raises(ValueError, match=r"\(\.\.\., n, 3\)"):
        RigidTransform.align_points([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    bad = a.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"NaN or infinity in b at index \(2,\)"):
        RigidTransform.align_points(a, bad)
    with pytest.raises(ValueError, match="nonnegative weights"):
        RigidTransform.align_points(a, a, [1.0, -1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="nonnegative weights"):
        RigidTransform.align_points(a, a, [1.0, np.inf, 1.0, 1.0])
    with pytest.raises(ValueError, match="all-zero weights"):
        RigidTransform.align_points(a, a, np.zeros(4))
    with pytest.raises(ValueError, match=r"weights of shape \(\.\.\., 4\)"):
        RigidTransform.align_points(a, a, np.ones(3))
    with pytest.raises(ValueError, match="do not broadcast"):
        RigidTransform.align_points(np.stack([a, a]), np.stack([a, a, a]))
    with pytest.raises(ValueError, match="degenerate"):
        RigidTransform.align_points(a, a, degenerate="maybe")
