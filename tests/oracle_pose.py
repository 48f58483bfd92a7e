"""Reference rigid transforms in mpmath at :data:`oracle.DPS` digits, from the definitions.

A pose is a unit quaternion (four mpf, see :mod:`tests.oracle`) and a translation (three
mpf), acting as ``p' = R p + t``. The float inputs are taken exactly.

* The se(3) exponential is the matrix exponential of the twist
  ``[[K, rho], [0, 0]]`` (``K = [phi]x``): its rotation block is ``exp(K)``, the rotation by
  ``|phi|`` about ``phi`` (:func:`oracle.rotvec_to_quat`), and its translation column is
  the power series ``sum_{n>=0} K^n rho / (n + 1)!``, summed here term by term
  (``K v = phi x v``) until the terms are below ``10^-DPS`` of the sum. No closed form of
  the library's is used.
* The logarithm takes the principal rotation vector (:func:`oracle.quat_to_rotvec`) and
  solves that series' linear map for ``rho`` (its three columns are the series applied to
  the basis vectors).
* Dual quaternions: ``r = q``, ``d = (0, t) q / 2`` (Hamilton products), and back
  ``t = 2 vec(d r*) / |r|^2``.
* ScLERP: ``a Exp(s Log(a^-1 b))`` with the products of poses written out.
"""

from __future__ import annotations

from collections.abc import Sequence

from mpmath import mp

from . import oracle
from .oracle import DPS, conjugate, multiply, unit

__all__ = ["vec", "pose", "compose", "inverse", "apply", "matrix", "exp", "log", "dual_quat", "from_dual_quat", "sclerp"]

_precise = mp.workdps(DPS)


def vec(v: Sequence) -> tuple:
    """Three floats (taken exactly) or mpf as a tuple of mpf."""
    return tuple(mp.mpf(c) for c in v)


def pose(q: Sequence, t: Sequence) -> tuple[tuple, tuple]:
    """A float pose ``(q, t)`` as exact mpf: the unit quaternion of ``q`` and ``t``."""
    return unit(q), vec(t)


@_precise
def _cross(a: Sequence, b: Sequence) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_precise
def apply(p: tuple, v: Sequence) -> tuple:
    """``R v + t``."""
    q, t = p
    r = oracle.rotate(q, [mp.mpf(c) for c in v])
    return tuple(a + b for a, b in zip(r, t))


@_precise
def compose(a: tuple, b: tuple) -> tuple:
    """``a b``: ``(qa qb, Ra tb + ta)``."""
    return multiply(a[0], b[0]), apply(a, b[1])


@_precise
def inverse(p: tuple) -> tuple:
    """``(q*, -R^T t)``."""
    qi = conjugate(p[0])
    return qi, tuple(-c for c in oracle.rotate(qi, p[1]))


@_precise
def matrix(p: tuple) -> list[list]:
    """``[[R, t], [0, 0, 0, 1]]`` as nested lists of mpf."""
    r = oracle.quat_to_matrix(p[0])
    return [r[i] + [p[1][i]] for i in range(3)] + [[mp.mpf(0)] * 3 + [mp.mpf(1)]]


@_precise
def _series(phi: Sequence, rho: Sequence) -> tuple:
    """``sum_{n>=0} K^n rho / (n + 1)!`` with ``K v = phi x v``."""
    term = tuple(mp.mpf(c) for c in rho)
    total = term
    size = oracle.norm(total)
    n = 1
    while True:
        term = tuple(c / (n + 1) for c in _cross(phi, term))
        total = tuple(a + b for a, b in zip(total, term))
        n += 1
        if oracle.norm(term) <= mp.mpf(10) ** (-DPS - 5) * max(size, oracle.norm(total)) or n > 400:
            return total


@_precise
def exp(e: Sequence) -> tuple:
    """The pose ``Exp(phi, rho)`` of six floats (rotation vector first)."""
    phi, rho = vec(e[:3]), vec(e[3:])
    return oracle.rotvec_to_quat(phi), _series(phi, rho)


@_precise
def log(p: tuple, sign: int = 1) -> tuple:
    """The principal twist ``(phi, rho)`` (six mpf) of a pose (angle in [0, pi], from the
    quaternion with ``w >= 0``); ``sign=-1`` takes the other one, from the quaternion with
    ``w <= 0`` (angle in [pi, 2 pi]: at a half turn, the twist on the other side)."""
    q = p[0] if p[0][0] >= 0 else tuple(-c for c in p[0])
    if sign < 0:
        q = tuple(-c for c in q)
    phi = oracle.quat_to_rotvec(q, shortest=False)
    columns = [_series(phi, [mp.mpf(int(i == j)) for j in range(3)]) for i in range(3)]
    v = mp.matrix([[columns[j][i] for j in range(3)] for i in range(3)])
    rho = mp.lu_solve(v, mp.matrix(list(p[1])))
    return tuple(phi) + tuple(rho[i] for i in range(3))


@_precise
def dual_quat(p: tuple) -> tuple:
    """``(r, d)``, eight mpf scalar-first: ``r = q``, ``d = (0, t) q / 2``."""
    q, t = p
    d = multiply((mp.mpf(0),) + tuple(t), q)
    return tuple(q) + tuple(c / 2 for c in d)


@_precise
def from_dual_quat(d: Sequence) -> tuple:
    """The pose of eight floats ``(r, d)`` scalar-first: ``(r / |r|, 2 vec(d r*) / |r|^2)``."""
    r, du = vec(d[:4]), vec(d[4:])
    n2 = sum(c * c for c in r)
    prod = multiply(du, conjugate(r))
    return unit(r), tuple(2 * c / n2 for c in prod[1:])


@_precise
def sclerp(a: tuple, b: tuple, s: float, sign: int = 1) -> tuple:
    """``a Exp(s Log(a^-1 b))``, the principal twist (or the other branch, ``sign=-1``)."""
    twist = log(compose(inverse(a), b), sign)
    k = mp.mpf(s)
    return compose(a, exp([k * c for c in twist]))


def relative_w(a: tuple, b: tuple) -> object:
    """``w`` of ``qa* qb``: near 0 the two screws through a half turn are equally short."""
    return multiply(conjugate(a[0]), b[0])[0]
