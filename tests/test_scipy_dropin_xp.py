"""``orientation.scipy`` against ``scipy.spatial.transform`` 1.17 on torch, JAX and
``array_api_strict`` arrays, with and without ``SCIPY_ARRAY_API=1``.

scipy reads the variable once, at import, and so does the drop-in: each mode runs in one
fresh process (``python -m tests.test_scipy_dropin_xp on|off``) that computes the whole
table, every case on every backend through both libraries, and prints it as JSON; the
tests compare the two tables here: the kind of result (the rotation, transform or
array, its library and dtype, or the exception's class) and the values, to a few eps of
the dtype. The departures listed in docs/scipy.md ("Arrays of other libraries") are
pinned in ``DIFFERENCES``; everything else must agree. In array-API mode the drop-in also
runs every case on a torch tensor that refuses conversion to numpy, so a host copy
anywhere on the way fails the case.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from .backends import available

pytestmark = pytest.mark.skipif(
    not all(available(n) for n in ("torch", "jax", "array_api_strict")),
    reason="torch, jax and array_api_strict (with array_api_compat) are needed: pip install -e '.[torch,jax]'",
)

_RNG = np.random.default_rng(11)
Q = _RNG.normal(size=(4, 4))
Q /= np.linalg.norm(Q, axis=1, keepdims=True)
V = _RNG.normal(size=(4, 3))
A3 = 0.8 * _RNG.uniform(-1.0, 1.0, size=(4, 3))  # Euler angles away from gimbal lock
# Davenport axes: the third 60 degrees from the first (and orthogonal to the second), and
# that set beside a basis sequence
DAV = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.5, 0.75**0.5, 0.0]])
DAV2 = np.stack([DAV, np.eye(3)[[2, 0, 2]]])
M = np.eye(4)
M[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
M[:3, 3] = [1.0, -2.0, 0.5]
TIMES = np.array([0.0, 1.0, 2.5, 3.0])
AT = np.array([0.25, 1.75, 3.0])
W = np.array([0.5, 2.0, 1.0, 3.0])
W_INF = np.array([1.0, np.inf, 2.0, 0.5])  # the second pair is the primary one

BACKENDS = ("torch32", "torch64", "jax32", "jax64", "strict32", "strict64")

# case -> call(namespace of the library's classes, converter of numpy arrays to the backend)
CASES: dict[str, Any] = {
    "from_quat": lambda s, x: s.R.from_quat(x(Q)),
    "as_quat": lambda s, x: s.R.from_quat(x(Q)).as_quat(),
    "as_quat canonical scalar_first": lambda s, x: s.R.from_quat(x(-Q)).as_quat(canonical=True, scalar_first=True),
    "from_matrix": lambda s, x: s.R.from_matrix(x(_matrices())).as_quat(),
    "as_matrix": lambda s, x: s.R.from_quat(x(Q)).as_matrix(),
    "from_rotvec": lambda s, x: s.R.from_rotvec(x(V)),
    "as_rotvec": lambda s, x: s.R.from_quat(x(Q)).as_rotvec(),
    "from_euler": lambda s, x: s.R.from_euler("zyx", x(A3)),
    "as_euler": lambda s, x: s.R.from_quat(x(Q)).as_euler("XYZ"),
    "from_mrp": lambda s, x: s.R.from_mrp(x(0.4 * V)),
    "as_mrp": lambda s, x: s.R.from_quat(x(Q)).as_mrp(),
    "apply": lambda s, x: s.R.from_quat(x(Q)).apply(x(V)),
    "apply inverse": lambda s, x: s.R.from_quat(x(Q)).apply(x(V), inverse=True),
    "apply numpy vectors": lambda s, x: s.R.from_quat(x(Q)).apply(V),
    "numpy rotations apply": lambda s, x: s.R.from_quat(Q).apply(x(V)),
    "compose": lambda s, x: s.R.from_quat(x(Q)) * s.R.from_quat(x(Q[::-1].copy())),
    "compose with numpy": lambda s, x: s.R.from_quat(x(Q)) * s.R.from_quat(Q),
    "inv": lambda s, x: s.R.from_quat(x(Q)).inv(),
    "magnitude": lambda s, x: s.R.from_quat(x(Q)).magnitude(),
    "pow": lambda s, x: s.R.from_quat(x(Q)) ** 0.3,
    "concatenate": lambda s, x: s.R.concatenate([s.R.from_quat(x(Q)), s.R.from_quat(x(Q[0]))]),
    "getitem": lambda s, x: s.R.from_quat(x(Q))[1:3],
    "approx_equal": lambda s, x: s.R.from_quat(x(Q)).approx_equal(s.R.from_quat(x(Q))),
    "mean": lambda s, x: s.R.from_quat(x(Q)).mean(),
    "mean weights": lambda s, x: s.R.from_quat(x(Q)).mean(x(W)),
    "mean numpy weights": lambda s, x: s.R.from_quat(x(Q)).mean(W),
    "reduce": lambda s, x: s.R.from_quat(x(Q)).reduce(s.R.from_quat(x(Q[:2]))),
    "reduce indices": lambda s, x: s.R.from_quat(x(Q)).reduce(s.R.from_quat(x(Q[:2])), s.R.from_quat(x(Q[1:])),
                                                                return_indices=True),
    "from_davenport": lambda s, x: s.R.from_davenport(x(np.eye(3)), "e", x(A3)),
    "as_davenport": lambda s, x: s.R.from_quat(x(Q)).as_davenport(x(np.eye(3)[::-1].copy()), "i"),
    "from_davenport oblique": lambda s, x: s.R.from_davenport(x(DAV), "i", x(A3), degrees=True),
    "as_davenport oblique": lambda s, x: s.R.from_quat(x(Q)).as_davenport(x(DAV), "e", degrees=True),
    "from_davenport batched axes": lambda s, x: s.R.from_davenport(x(DAV2), "e", x(A3[:2])),
    "as_davenport batched axes": lambda s, x: s.R.from_quat(x(Q[:2])).as_davenport(x(DAV2), "i"),
    "from_davenport two axes": lambda s, x: s.R.from_davenport(x(DAV[:2]), "e", x(A3[:, :2])),
    "from_davenport one axis": lambda s, x: s.R.from_davenport(x(DAV[1:2]), "i", x(A3[:, :1])),
    "from_davenport numpy axes": lambda s, x: s.R.from_davenport(DAV, "e", x(A3)),
    "as_davenport numpy axes": lambda s, x: s.R.from_quat(x(Q)).as_davenport(DAV, "e"),
    "from_davenport not orthogonal": lambda s, x: s.R.from_davenport(x(DAV[[0, 2, 1]]), "e", x(A3)),
    "align_vectors": lambda s, x: s.R.align_vectors(x(V), x(V[::-1].copy())),
    "align_vectors weights sensitivity": lambda s, x: s.R.align_vectors(x(V), x(V[::-1].copy()), x(W),
                                                                        return_sensitivity=True),
    "align_vectors primary": lambda s, x: s.R.align_vectors(x(V), x(V[::-1].copy()), x(W_INF)),
    "align_vectors one pair": lambda s, x: s.R.align_vectors(x(V[0]), x(V[1])),
    "Slerp": lambda s, x: s.Slerp(x(TIMES), s.R.from_quat(x(Q)))(x(AT)),
    "Slerp numpy times": lambda s, x: s.Slerp(TIMES, s.R.from_quat(x(Q)))(AT),
    "RotationSpline": lambda s, x: s.RS(x(TIMES), s.R.from_quat(x(Q)))(x(AT)),
    "RotationSpline rates": lambda s, x: s.RS(x(TIMES), s.R.from_quat(x(Q)))(x(AT), 1),
    "RotationSpline accelerations": lambda s, x: s.RS(x(TIMES), s.R.from_quat(x(Q)))(x(AT), 2),
    "rt.from_matrix": lambda s, x: s.RT.from_matrix(x(M)),
    "rt.as_matrix": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).as_matrix(),
    "rt.apply": lambda s, x: s.RT.from_matrix(x(M)).apply(x(V)),
    "rt.apply numpy points": lambda s, x: s.RT.from_matrix(x(M)).apply(V),
    "rt.compose": lambda s, x: s.RT.from_matrix(x(M)) * s.RT.from_components(x(V), s.R.from_quat(x(Q))),
    "rt.from_components": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))),
    "rt.inv": lambda s, x: s.RT.from_matrix(x(M)).inv(),
    "rt.as_exp_coords": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).as_exp_coords(),
    "rt.as_dual_quat": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).as_dual_quat(),
    "rt.rotation": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).rotation.as_quat(),
    "rt.mean": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).mean(),
    "rt.mean weights": lambda s, x: s.RT.from_components(x(V), s.R.from_quat(x(Q))).mean(x(W)),
}

_SPLINES = ("RotationSpline", "RotationSpline rates", "RotationSpline accelerations")
_ALL = BACKENDS
_FLOAT64 = ("torch64", "jax64", "strict64")

# (case, mode) -> {backend: the drop-in's outcome} where it departs from scipy on purpose
# (docs/scipy.md, "Arrays of other libraries"); scipy's own outcome is pinned beside it
DIFFERENCES: dict[tuple[str, str], dict[str, tuple[str, str]]] = {
    # scipy 1.17's RotationSpline fails inside on every array-API input (AttributeError,
    # TypeError); the drop-in's follows scipy's default-mode curve (test_array_api_spline_...)
    **{(case, "on"): {b: ("ok", "error") for b in _ALL} for case in _SPLINES},
    # scipy 1.17's array-API reduce with one side only takes quaternions of ones (not the
    # identity) for the other and hands out what are not rotations; the drop-in's are
    # those of scipy's default mode (test_array_api_mode_as_scipys_default_mode)
    ("reduce", "on"): {b: ("ok", "ok") for b in _ALL},
    # mixing libraries: the drop-in refuses, scipy converts or refuses depending on the library
    ("compose with numpy", "on"): {"jax32": ("TypeError", "ok"), "jax64": ("TypeError", "ok")},
}
# scipy's default mode: a 2-D array_api_strict array fails its conversion ("Could not
# convert ... to a NumPy dtype") and a read-only float64 JAX buffer fails its Cython
# memoryviews ("buffer source array is read-only"); the drop-in converts both to numpy
for _case in CASES:
    _row = DIFFERENCES.setdefault((_case, "off"), {})
    if _case not in ("numpy rotations apply", "align_vectors one pair"):  # these pass no 2-D strict array
        _row.update({b: ("ok", "error") for b in ("strict32", "strict64")})
for _case in ("from_rotvec", "from_mrp", "as_davenport", "as_davenport oblique", "as_davenport batched axes", "apply",
              "apply inverse", "numpy rotations apply"):
    DIFFERENCES[(_case, "off")]["jax64"] = ("ok", "error")
_STRICT = ("strict32", "strict64")
# scipy's default mode refuses batched axes beside one batch axis of rotations ("Buffer has
# wrong number of dimensions"); the drop-in broadcasts them (docs/scipy.md)
DIFFERENCES[("as_davenport batched axes", "off")].update({b: ("ok", "error") for b in ("torch32", "torch64",
                                                                                       "jax32")})
# both refuse the axes; scipy's array-API mode does not check them on JAX arrays at all
DIFFERENCES[("from_davenport not orthogonal", "off")].update({b: ("ValueError", "error") for b in _STRICT})
DIFFERENCES[("from_davenport not orthogonal", "on")] = {b: ("ValueError", "ok") for b in ("jax32", "jax64")}
# numpy axes make the angles numpy, and scipy's conversion of a 2-D strict array fails
DIFFERENCES[("from_davenport numpy axes", "on")] = {b: ("ok", "error") for b in _STRICT}
DIFFERENCES[("numpy rotations apply", "on")] = {"jax64": ("ok", "error")}
# identical float32 rotations: scipy composes one with the other's inverse and measures
# the angle of the product, whose float32 rounding (up to 3e-8 rad here) exceeds the
# default atol of 1e-8, so some compare unequal; the drop-in's distance is exact there
DIFFERENCES[("approx_equal", "on")] = {"torch32": ("ok", "ok"), "jax32": ("ok", "ok")}

# budgets in eps of the dtype: 8 everywhere but the mean (float32 input made float64 is
# off unit norm, and the two means normalise it at different points: 11 eps measured)
# and RotationSpline, whose rates scipy solves for to 1e-9 only (docs/scipy.md): its
# rotations differ by up to 1.7e8 eps (4e-8) from the drop-in's
BUDGET = {"mean": 16, "RotationSpline": 2**28, "RotationSpline rates": 2**30, "RotationSpline accelerations": 2**30,
          "rt.mean": 24, "align_vectors": 16, "align_vectors weights sensitivity": 32}
# where scipy's array-API mode fails (RotationSpline) or errs (reduce), the drop-in's
# results there against scipy's default-mode ones, in eps of the backend's dtype
AS_DEFAULT_MODE = (*_SPLINES, "reduce")
DEFAULT_MODE_BUDGET = {case: {"float32": 16, "float64": BUDGET.get(case, 8)} for case in AS_DEFAULT_MODE}


def _matrices() -> np.ndarray:
    w, x, y, z = Q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)  # fmt: skip


# -- the child process ------------------------------------------------------------------


def _converters() -> dict[str, Any]:
    import array_api_strict as xs
    import jax
    import torch

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    return {
        "torch32": lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32),
        "torch64": lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float64),
        "jax32": lambda a: jnp.asarray(np.asarray(a), dtype=jnp.float32),
        "jax64": lambda a: jnp.asarray(np.asarray(a), dtype=jnp.float64),
        "strict32": lambda a: xs.asarray(np.asarray(a), dtype=xs.float32),
        "strict64": lambda a: xs.asarray(np.asarray(a), dtype=xs.float64),
    }


def _outcome(x: Any) -> Any:
    """A result as JSON: ``[kind, library, dtype, values]`` (rotations by their matrices,
    transforms by theirs), or a list of such for a tuple."""
    if isinstance(x, tuple):
        return [_outcome(y) for y in x]
    kind = "array"
    if hasattr(x, "single") and hasattr(x, "as_quat"):
        kind, x = "Rotation", x.as_matrix()
    elif hasattr(x, "single") and hasattr(x, "translation"):
        kind, x = "RigidTransform", x.as_matrix()
    t = type(x)
    if any(c.__module__.startswith("torch") for c in t.__mro__[:-1]):
        import torch

        library, x = "torch", x.as_subclass(torch.Tensor)
    else:
        library = t.__module__.split(".")[0].replace("jaxlib", "jax")
    dtype = str(getattr(x, "dtype", type(x).__name__)).split(".")[-1]
    return [kind, library, dtype, np.asarray(x).astype(np.float64).tolist()]


def _run(call: Any) -> Any:
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return _outcome(call())
    except Exception as exc:  # the class is what is compared
        return ["error", type(exc).__name__, str(exc)[:200]]


def table(mode: str, backends: list[str]) -> dict[str, Any]:
    """Every case on each of ``backends`` through scipy and the drop-in (and, in array-API
    mode with torch64 among them, through the drop-in on a tensor that refuses the host)."""
    from types import SimpleNamespace

    import scipy.spatial.transform as sst
    from scipy._lib._array_api import SCIPY_ARRAY_API

    import orientation.scipy as ost
    from orientation._scipy_rotation import ARRAY_API

    from .backends import no_host

    libs = {name: SimpleNamespace(R=m.Rotation, Slerp=m.Slerp, RS=m.RotationSpline, RT=m.RigidTransform)
            for name, m in (("scipy", sst), ("orientation", ost))}  # fmt: skip
    out: dict[str, Any] = {"array_api": [bool(SCIPY_ARRAY_API), ARRAY_API]}
    conv = {b: x for b, x in _converters().items() if b in backends}
    for lib, ns in libs.items():
        out[lib] = {case: {b: _run(lambda: call(ns, x)) for b, x in conv.items()} for case, call in CASES.items()}
    if mode == "on" and "torch64" in backends:
        out["no_host"] = {case: _run(lambda: call(libs["orientation"], no_host)) for case, call in CASES.items()}
    return out


# -- the tests --------------------------------------------------------------------------


# the children run at once, array-API mode in two (eager JAX compiles each operation it
# meets for each shape and dtype: about 90 s for each JAX dtype through both libraries)
_PARTS = (("off", BACKENDS), ("on", ("jax32", "torch32", "torch64", "strict32", "strict64")), ("on", ("jax64",)))


def _child(mode: str, backends: tuple[str, ...]) -> subprocess.Popen[str]:
    env = dict(os.environ)
    env.pop("SCIPY_ARRAY_API", None)
    if mode == "on":
        env["SCIPY_ARRAY_API"] = "1"
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return subprocess.Popen([sys.executable, "-m", "tests.test_scipy_dropin_xp", mode, ",".join(backends)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=root, env=env)  # fmt: skip


@pytest.fixture(scope="module")
def tables() -> dict[str, dict[str, Any]]:
    children = [(mode, _child(mode, backends)) for mode, backends in _PARTS]
    out: dict[str, dict[str, Any]] = {}
    for mode, child in children:
        stdout, stderr = child.communicate()
        assert child.returncode == 0, stdout + stderr
        part = json.loads(stdout)
        whole = out.setdefault(mode, {"array_api": part["array_api"], "orientation": {}, "scipy": {}})
        assert whole["array_api"] == part["array_api"]
        for lib in ("orientation", "scipy"):
            for case, row in part[lib].items():
                whole[lib].setdefault(case, {}).update(row)
        whole.update({k: v for k, v in part.items() if k == "no_host"})
    for mode in out:  # every case on every backend, once
        for lib in ("orientation", "scipy"):
            assert all(sorted(row) == sorted(BACKENDS) for row in out[mode][lib].values()), (mode, lib)
    return out


def _status(o: Any) -> str:
    return "error" if o[0] == "error" else "ok"


def _eps(dtype: str) -> float:
    return float(np.finfo(np.float32 if dtype == "float32" else np.float64).eps)


def _mismatch(ours: Any, theirs: Any, budget: float = 8, dtype: str | None = None) -> str | None:
    """Why the drop-in's outcome is not scipy's (values beyond ``budget`` eps of ``dtype``,
    by default the result's), or None. The arrays of a tuple are held to the eps of its
    first item, the rotation in the input's dtype: scipy hands out float64 residuals
    computed in float32 from float32 input."""
    if theirs[0] == "error" or ours[0] == "error":
        return None if ours[0] == theirs[0] else f"scipy {theirs[:2]}, drop-in {ours[:3]}"
    if isinstance(theirs[0], list):
        found = [_mismatch(a, b, budget, dtype or theirs[0][2]) for a, b in zip(ours, theirs)]
        return next((f for f in found if f), None if len(ours) == len(theirs) else "tuple lengths differ")
    if ours[:3] != theirs[:3]:
        return f"scipy {theirs[:3]}, drop-in {ours[:3]}"
    a, b = np.asarray(ours[3]), np.asarray(theirs[3])
    tol = budget * _eps(dtype or theirs[2]) * np.maximum(1.0, np.abs(b))
    if a.shape != b.shape or not np.all(np.abs(a - b) <= tol):
        worst = float(np.max(np.abs(a - b) / tol * budget)) if a.shape == b.shape else "-"
        return f"values differ by up to {worst} eps ({dtype or theirs[2]})"
    return None


@pytest.mark.parametrize("mode", ["off", "on"])
def test_both_read_the_variable_at_import(tables, mode):
    assert tables[mode]["array_api"] == [mode == "on"] * 2


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("mode", ["off", "on"])
def test_as_scipy(tables, mode, case):
    """Same kind, library, dtype and values as scipy (or the same exception class), on
    every backend, except the pinned departures, where both sides are as documented."""
    wrong = []
    pinned = DIFFERENCES.get((case, mode), {})
    for b in BACKENDS:
        ours, theirs = tables[mode]["orientation"][case][b], tables[mode]["scipy"][case][b]
        if b in pinned:
            want_ours, want_theirs = pinned[b]
            got = (ours[1] if ours[0] == "error" else "ok", _status(theirs))
            if got != (want_ours, want_theirs):
                wrong.append(f"{b}: expected drop-in {want_ours} / scipy {want_theirs}, got {got} ({ours[:3]})")
            continue
        why = _mismatch(ours, theirs, BUDGET.get(case, 8))
        if why:
            wrong.append(f"{b}: {why}")
    assert not wrong, "\n".join(wrong)


def test_off_mode_returns_numpy_float64(tables):
    """Without the variable every array handed out is a numpy float64 array (bool for
    ``approx_equal``, int64 for the indices of ``reduce``), as scipy's."""
    for case, row in tables["off"]["orientation"].items():
        for b, o in row.items():
            for i, leaf in enumerate(o if o and isinstance(o[0], list) else [o]):
                want = "bool" if case == "approx_equal" else "int64" if case == "reduce indices" and i else "float64"
                if leaf[0] != "error":
                    assert leaf[1:3] == ["numpy", want], (case, b, leaf[:3])


_CONVERTED = ("numpy rotations apply", "from_davenport numpy axes")  # numpy beside a tensor: converted, as scipy's


@pytest.mark.parametrize("case", [c for c in CASES if c not in _CONVERTED])
def test_array_api_mode_makes_no_host_copy(tables, case):
    """On a tensor that refuses conversion to numpy, each case gives what it gives on a
    plain float64 tensor, and each refused one refuses the same way."""
    ours, plain = tables["on"]["no_host"][case], tables["on"]["orientation"][case]["torch64"]
    assert ours[:2] == plain[:2], (ours, plain)
    assert _mismatch(ours, plain) is None


@pytest.mark.parametrize("case", AS_DEFAULT_MODE)
def test_array_api_mode_as_scipys_default_mode(tables, case):
    """Where scipy's array-API mode fails or errs (pinned in ``DIFFERENCES``), the drop-in
    keeps each backend's library and dtype and gives the values scipy gives in its default
    mode for the same numbers (float32 input converted to float64 there)."""
    wrong = []
    for b in BACKENDS:
        ours = tables["on"]["orientation"][case][b]
        theirs = tables["off"]["scipy"][case]["torch32" if b.endswith("32") else "torch64"]
        library, dtype = {"torch": "torch", "jax": "jax", "strict": "array_api_strict"}[b[:-2]], f"float{b[-2:]}"
        leaves = [ours] if ours[0] != "error" and not isinstance(ours[0], list) else ours
        kept = all(leaf[1:3] == [library, dtype] or leaf[2] == "int64" for leaf in leaves)
        as_numpy = [[leaf[0], "numpy", "float64" if leaf[2] != "int64" else "int64", leaf[3]] for leaf in leaves]
        why = "error" if ours[0] == "error" else None if kept else f"kind {ours[:3]}"
        why = why or _mismatch(as_numpy if isinstance(ours[0], list) else as_numpy[0], theirs,
                               DEFAULT_MODE_BUDGET[case][dtype], dtype)  # fmt: skip
        if why:
            wrong.append(f"{b}: {why} ({str(ours)[:200]})")
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("name", ["torch", "jax", "array_api_strict"])
def test_scipy_sign_on_the_array_api_path_as_the_kernel(name):
    """The sign scipy's ``from_matrix`` gives (largest component positive, ties to the first
    of x, y, z, w), branch-free, bit for bit the kernel's, ties and zeros included."""
    from orientation import functional as F

    from .backends import get

    h = 0.5
    ties = np.array([
        [h, h, h, h], [-h, h, -h, h], [h, -h, -h, h], [-h, -h, h, -h], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, -1.0],
        [-1.0, 0.0, 0.0, 0.0], [0.0, -0.6, 0.8, 0.0], [0.0, 0.6, -0.6, 0.0],
    ])  # fmt: skip
    q = np.concatenate([ties, Q, -Q])
    be = get(name)
    got = F.quat_largest_positive(be.put(q))
    assert be.is_native(got)
    np.testing.assert_array_equal(be.get(got), F.quat_largest_positive(q))


if __name__ == "__main__":
    print(json.dumps(table(sys.argv[1], sys.argv[2].split(","))))


_TRACED = r"""
import json
import jax, jax.numpy as jnp, numpy as np, torch
jax.config.update("jax_enable_x64", True)
import scipy.spatial.transform as sst
import orientation.scipy as ost
from tests.test_scipy_dropin_xp import A3, AT, DAV, Q, TIMES, V, W_INF
out = {}
for name, m in (("scipy", sst), ("ours", ost)):
    R = m.Rotation
    out[name] = {
        "jit Slerp": np.asarray(jax.jit(lambda q, t: m.Slerp(TIMES, R.from_quat(q))(t).as_quat())(jnp.asarray(Q), jnp.asarray(AT))).tolist(),
        "jit align_vectors": np.asarray(jax.jit(lambda a, b: R.align_vectors(a, b)[0].as_quat())(jnp.asarray(V), jnp.asarray(V[::-1]))).tolist(),
        "jit align_vectors primary": np.asarray(jax.jit(lambda a, b, w: R.align_vectors(a, b, w)[0].as_quat())(
            jnp.asarray(V), jnp.asarray(V[::-1]), jnp.asarray(W_INF))).tolist(),
        "jit from_davenport": np.asarray(jax.jit(lambda a: R.from_davenport(jnp.asarray(DAV), "e", a).as_quat())(jnp.asarray(A3))).tolist(),
        "dtypes": [str(R.from_quat(torch.tensor(Q, dtype=torch.float32)).apply(torch.tensor(V)).dtype),
                   str(R.from_quat(jnp.asarray(Q, dtype=jnp.float32)).apply(jnp.asarray(V)).dtype),
                   str(m.RigidTransform.from_components(torch.tensor(V, dtype=torch.float32), R.from_quat(torch.tensor(Q, dtype=torch.float32))).apply(torch.tensor(V)).dtype)],
    }
print(json.dumps(out))
"""


def test_array_api_mode_under_jit_and_dtypes_of_apply():
    """In array-API mode, as scipy 1.17: ``jax.jit`` of Slerp (its quaternions with scipy's
    sign), align_vectors and from_davenport on traced arrays, where the values cannot be
    checked; float32 rotations and transforms apply float64 vectors in float32."""
    env = dict(os.environ, SCIPY_ARRAY_API="1")
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    run = subprocess.run([sys.executable, "-c", _TRACED], capture_output=True, text=True, cwd=root, env=env, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    out = json.loads(run.stdout.strip().splitlines()[-1])
    for case in ("jit Slerp", "jit align_vectors", "jit align_vectors primary", "jit from_davenport"):
        theirs, ours = np.asarray(out["scipy"][case]), np.asarray(out["ours"][case])
        assert ours.shape == theirs.shape and np.abs(ours - theirs).max() <= 16 * np.finfo(np.float64).eps, case
    assert out["ours"]["dtypes"] == out["scipy"]["dtypes"] == ["torch.float32", "float32", "torch.float32"]
