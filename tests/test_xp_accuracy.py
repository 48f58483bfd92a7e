"""Accuracy of the array-API path in float64 against the mpmath oracle: the edge-case
bank and error measures of tests/test_accuracy.py, on each backend, within twice the
numpy path's worst error for each conversion, every one (the branch-free formulas
repeat the kernels' compensated arithmetic only where it decides the worst case, as the
rotation vector's angle does; twice the numpy path's worst is the budget). Run with ``-s`` for the table."""

from __future__ import annotations

import numpy as np
import pytest

from . import test_accuracy as acc
from .backends import get, params

NAMES = [c.name for c in acc.CONVERSIONS]

N_RANDOM = 40
"""Random rotations of the bank kept (every named edge case is kept): the oracle's cost
is per row."""

def _subset(args: tuple[np.ndarray, ...], labels: list[str]) -> tuple[tuple[np.ndarray, ...], list[str]]:
    seen, keep = 0, []
    for i, label in enumerate(labels):
        if label.startswith("random/"):
            seen += 1
            if seen > N_RANDOM:
                continue
        keep.append(i)
    return tuple(a[keep] for a in args), [labels[i] for i in keep]
TABLE: dict[tuple[str, str], tuple[float, float]] = {}


def _worst(conv, given, out) -> tuple[float, int]:
    errors = acc._measure(conv, given, out)
    i = int(np.argmax(errors))
    return float(errors[i]), i


@pytest.fixture(scope="module", autouse=True)
def table():
    yield
    if TABLE:
        print("\n\nfloat64 worst error (eps)       numpy   " + "  ".join(f"{b:>16}" for b in ("torch", "jax")))
        for name in NAMES:
            row = [TABLE.get((name, b)) for b in ("torch", "jax")]
            base = next((r[0] for r in row if r), None)
            if base is None:
                continue
            print(f"{name:<30}{base:7.3f}   " + "  ".join(f"{r[1]:16.3f}" if r else f"{'-':>16}" for r in row))


@pytest.mark.parametrize("backend", params("torch", "jax"))
@pytest.mark.parametrize("name", NAMES)
def test_within_twice_numpy(backend, name):
    be = get(backend)
    conv = acc._BY_NAME[name]
    args, labels = _subset(*conv.inputs())
    numpy_worst, _ = _worst(conv, *conv.run(*args))
    given, out = conv.run(*[be.put(a) for a in args])
    given = tuple(be.get(g) for g in given)
    out = tuple(be.get(o) for o in out)
    worst, i = _worst(conv, given, out)
    TABLE[(name, backend)] = (numpy_worst, worst)
    budget = max(2.0 * numpy_worst, 1.0)
    assert worst <= budget, f"{name} on {backend}: {worst:.3f} eps at {labels[i]} (numpy {numpy_worst:.3f})"
