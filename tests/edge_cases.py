"""A named bank of edge-case unit quaternions, float64, scalar-first ``(w, x, y, z)``.

Every accuracy and property test draws from the same bank, so a rotation that breaks
one conversion is tried on all of them. Each family is a ``(n, 4)`` array in
:data:`BANK`; :func:`quaternions` stacks them and :func:`labels` names each row
(``"near_half_turn/1e-12/diag111"``), so a failing assertion can say which input it was.

The quaternions are the float64 values as written (unit up to rounding, not exactly);
oracles work on exactly these floats.

Families
--------
identity
    ``(1, 0, 0, 0)``.
half_turn_axis
    Exactly pi about x, y, z: ``w = 0`` and a unit vector part.
half_turn_diagonal
    Exactly pi (``w = 0``) about normalised diagonal axes (1,1,0), (1,0,1), (0,1,1),
    (1,-1,0), (1,1,1), (1,-1,1), (1,2,3).
half_turn_random_axis
    ``w = 0`` about random axes.
half_turn_conjugated
    ``r h r*`` evaluated in float64 for half turns ``h`` about x and (1,1,1) and random
    unit ``r``: pi up to rounding, so ``w`` is a few 1e-17 of either sign.
near_identity
    Angles 1e-12, 1e-9 and 1e-6 rad about each axis of :data:`AXES`.
near_half_turn
    Angles pi - 1e-12 and pi - 1e-9 about each axis, written directly as
    ``(sin(d/2), cos(d/2) n)`` so that ``w`` carries all its digits.
gimbal_lock
    For each of the 12 axis sequences, its middle angle at the lock (+-pi/2 Tait-Bryan,
    0 and pi proper Euler) and 1e-12 / 1e-8 from it, the outer angles random.
negative_w
    ``-q`` for every quaternion above: the same rotations with ``w < 0`` (``w = -0.0``
    for the half turns).
random
    :data:`N_RANDOM` rotations uniform on SO(3) (normalised Gaussian quaternions, seed
    :data:`SEED`); about half have ``w < 0``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = ["AXES", "BANK", "SEED", "N_RANDOM", "SMALL_ANGLES", "NEAR_PI_OFFSETS", "quaternions", "labels"]

SEED = 20261213
N_RANDOM = 300

SMALL_ANGLES = (1e-12, 1e-9, 1e-6)
NEAR_PI_OFFSETS = (1e-12, 1e-9)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _hamilton(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product of ``(..., 4)`` arrays, written out here so the bank does not
    depend on the library it tests."""
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=-1,
    )


#: Axis-aligned, diagonal and generic unit axes, by name.
AXES: dict[str, np.ndarray] = {
    "x": _unit([1, 0, 0]),
    "y": _unit([0, 1, 0]),
    "z": _unit([0, 0, 1]),
    "diag110": _unit([1, 1, 0]),
    "diag101": _unit([1, 0, 1]),
    "diag011": _unit([0, 1, 1]),
    "diag1m10": _unit([1, -1, 0]),
    "diag111": _unit([1, 1, 1]),
    "diag1m11": _unit([1, -1, 1]),
    "axis123": _unit([1, 2, 3]),
    "axis_m3_1_2": _unit([-3, 1, 2]),
}

_ALIGNED = ("x", "y", "z")
_DIAGONAL = ("diag110", "diag101", "diag011", "diag1m10", "diag111", "diag1m11", "axis123")


def _family(rows: list[tuple[str, np.ndarray]]) -> tuple[list[str], np.ndarray]:
    names = [n for n, _ in rows]
    return names, np.array([q for _, q in rows], dtype=np.float64).reshape(-1, 4)


@functools.cache
def _build() -> dict[str, tuple[list[str], np.ndarray]]:
    g = np.random.default_rng(SEED)
    def random_rotations(n: int) -> np.ndarray:
        q = g.standard_normal((n, 4))
        return q / np.linalg.norm(q, axis=-1, keepdims=True)

    fam: dict[str, tuple[list[str], np.ndarray]] = {}
    fam["identity"] = _family([("", np.array([1.0, 0.0, 0.0, 0.0]))])
    fam["half_turn_axis"] = _family([(a, np.r_[0.0, AXES[a]]) for a in _ALIGNED])
    fam["half_turn_diagonal"] = _family([(a, np.r_[0.0, AXES[a]]) for a in _DIAGONAL])
    axes = g.standard_normal((8, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    fam["half_turn_random_axis"] = _family([(str(i), np.r_[0.0, a]) for i, a in enumerate(axes)])

    conj = []
    for base in ("x", "diag111"):
        h = np.r_[0.0, AXES[base]]
        for i, r in enumerate(random_rotations(6)):
            rc = r * np.array([1.0, -1.0, -1.0, -1.0])
            conj.append((f"{base}/{i}", _hamilton(_hamilton(r, h), rc)))
    fam["half_turn_conjugated"] = _family(conj)

    near_id = []
    for t in SMALL_ANGLES:
        for name, n in AXES.items():
            near_id.append((f"{t:g}/{name}", np.r_[np.cos(0.5 * t), np.sin(0.5 * t) * n]))
    fam["near_identity"] = _family(near_id)

    near_pi = []
    for d in NEAR_PI_OFFSETS:
        for name, n in AXES.items():
            near_pi.append((f"{d:g}/{name}", np.r_[np.sin(0.5 * d), np.cos(0.5 * d) * n]))
    fam["near_half_turn"] = _family(near_pi)

    # Gimbal lock of every sequence (middle angle +-pi/2 for Tait-Bryan, 0 and pi for proper
    # Euler) and 1e-12 / 1e-8 from it, outer angles random: built from axis quaternions here.
    lock, g_lock = [], np.random.default_rng(SEED + 1)  # its own stream: the others stay as they were
    basis = {"x": 0, "y": 1, "z": 2}
    for seq in ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"):
        proper = seq[0] == seq[2]
        for centre in ((0.0, math.pi) if proper else (0.5 * math.pi, -0.5 * math.pi)):
            for offset in (0.0, 1e-12, -1e-12, 1e-8):
                outer = g_lock.uniform(-math.pi, math.pi, 2)
                q = np.array([1.0, 0.0, 0.0, 0.0])
                for axis, angle in zip(seq, (outer[0], centre + offset, outer[1])):
                    e = np.zeros(4)
                    e[0], e[1 + basis[axis]] = math.cos(0.5 * angle), math.sin(0.5 * angle)
                    q = _hamilton(q, e)
                lock.append((f"{seq}/{centre:.3f}/{offset:g}", q))
    fam["gimbal_lock"] = _family(lock)

    neg_names, neg = [], []
    for key, (names, q) in list(fam.items()):
        neg_names += [f"{key}/{n}" if n else key for n in names]
        neg.append(-q)
    fam["negative_w"] = (neg_names, np.concatenate(neg))

    fam["random"] = _family([(str(i), q) for i, q in enumerate(random_rotations(N_RANDOM))])
    return fam


#: Family name -> ``(n, 4)`` float64 quaternions (read-only).
BANK: dict[str, np.ndarray] = {}
for _key, (_names, _q) in _build().items():
    _q.setflags(write=False)
    BANK[_key] = _q


def quaternions() -> np.ndarray:
    """Every quaternion of the bank, ``(N, 4)`` float64, in the order of :func:`labels`."""
    return np.concatenate(list(BANK.values()))


def labels() -> list[str]:
    """``family/detail`` for each row of :func:`quaternions`."""
    out = []
    for key, (names, _) in _build().items():
        out += [f"{key}/{n}" if n else key for n in names]
    return out
