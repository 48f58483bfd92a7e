"""``python -m benchmarks.tensor_bench``: the array-API path on torch tensors against roma,
kornia and scipy's array-API ``Rotation`` (``SCIPY_ARRAY_API=1``), and under ``jax.jit``
against jaxlie.

Each row is one operation at one dtype and size, forward alone or forward plus a
backward pass of ``out.sum()``; times are medians of interleaved repeats
(``benchmarks.timing``), ours through ``orientation.functional`` (the layer
``Rotation`` calls, without its validation), every library in its own quaternion
layout (ours and kornia's scalar-first, roma's and scipy's scalar-last; the inputs are
prepared outside the timing). ``best/ours`` is the faster peer's time over ours (above 1:
we are faster). The last column names the libraries whose forward or backward pass gives
NaN at the identity (``id``) or at a half turn (``pi``) for that operation, float64.

Options: ``--sizes 1000 1000000``, ``--dtypes float32 float64``, ``--ops ...``,
``--device cuda`` (benchmarks/tensor_gpu_bench.py), ``--no-jax``.
"""

from __future__ import annotations

import argparse
import math
import os
import warnings
from collections.abc import Callable
from typing import Any

os.environ.setdefault("SCIPY_ARRAY_API", "1")  # before scipy is imported: its array-API path

import numpy as np  # noqa: E402

from orientation import functional as F  # noqa: E402

from .timing import compare, format_time  # noqa: E402

SIZES = (1000, 1_000_000)
DTYPES = ("float32", "float64")
REPEATS, BUDGET = 5, 0.02
THREADS = [1]
"""torch's intra-op threads for every library alike (``--threads``): on a machine whose
cores other work shares, OpenMP workers that wait for a descheduled sibling make
small elementwise operations 10 to 40 times slower, whoever calls them."""
LIBS = ("ours", "roma", "kornia", "scipy")


def _optional(name: str) -> Any:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return __import__(name)
    except ImportError:
        return None


def _xyzw(q: Any) -> Any:
    return q[..., [1, 2, 3, 0]]


# -- the operations: name -> library -> (inputs -> (args, function)) ------------------------


def _scipy_rotation() -> Any:
    from scipy.spatial.transform import Rotation

    return Rotation


OURS: dict[str, Callable[[dict[str, Any]], tuple[tuple[Any, ...], Callable[..., Any]]]] = {
    "quat -> matrix": lambda x: ((x["q"],), F.matrix_from_quat),
    "matrix -> quat": lambda x: ((x["m"],), lambda m: F.quat_from_matrix(m)[0]),
    "rotvec -> quat": lambda x: ((x["v"],), F.quat_from_rotvec),
    "quat -> rotvec": lambda x: ((x["q"],), F.rotvec_from_quat),
    "6D -> matrix": lambda x: ((x["six"],), lambda s: F.matrix_from_6d(s, "columns")),
    "compose": lambda x: ((x["q"], x["p"]), F.quat_compose),
    "apply": lambda x: ((x["q"], x["pts"]), F.quat_rotate),
    "slerp": lambda x: ((x["q"], x["p"], x["t"]), F.quat_slerp),
}
"""Our side of each row: the arguments taken from the inputs, and the function; for arrays
of any library."""


def torch_ops() -> dict[str, dict[str, Callable[[dict[str, Any]], tuple[tuple[Any, ...], Callable[..., Any]]]]]:
    import torch

    roma, kornia = _optional("roma"), _optional("kornia")
    R = _scipy_rotation()
    ops: dict[str, dict[str, Any]] = {
        "quat -> matrix": {
            "ours": OURS["quat -> matrix"],
            "roma": lambda x: ((x["qx"],), roma.unitquat_to_rotmat),
            "kornia": lambda x: ((x["q"],), kornia.geometry.conversions.quaternion_to_rotation_matrix),
            "scipy": lambda x: ((x["qx"],), lambda q: R.from_quat(q).as_matrix()),
        },
        "matrix -> quat": {
            "ours": OURS["matrix -> quat"],
            "roma": lambda x: ((x["m"],), roma.rotmat_to_unitquat),
            "kornia": lambda x: ((x["m"],), kornia.geometry.conversions.rotation_matrix_to_quaternion),
            "scipy": lambda x: ((x["m"],), lambda m: R.from_matrix(m).as_quat()),
        },
        "rotvec -> quat": {
            "ours": OURS["rotvec -> quat"],
            "roma": lambda x: ((x["v"],), roma.rotvec_to_unitquat),
            "kornia": lambda x: ((x["v"],), kornia.geometry.conversions.axis_angle_to_quaternion),
            "scipy": lambda x: ((x["v"],), lambda v: R.from_rotvec(v).as_quat()),
        },
        "quat -> rotvec": {
            "ours": OURS["quat -> rotvec"],
            "roma": lambda x: ((x["qx"],), roma.unitquat_to_rotvec),
            "kornia": lambda x: ((x["q"],), kornia.geometry.conversions.quaternion_to_axis_angle),
            "scipy": lambda x: ((x["qx"],), lambda q: R.from_quat(q).as_rotvec()),
        },
        "6D -> matrix": {
            "ours": OURS["6D -> matrix"],
            "roma": lambda x: ((x["six"],), lambda s: roma.special_gramschmidt(s.reshape(-1, 2, 3).transpose(-1, -2))),
        },
        "compose": {
            "ours": OURS["compose"],
            "roma": lambda x: ((x["qx"], x["px"]), roma.quat_product),
            "kornia": lambda x: ((x["q"], x["p"]), lambda a, b: (kornia.geometry.quaternion.Quaternion(a)
                                                                 * kornia.geometry.quaternion.Quaternion(b)).data),
            "scipy": lambda x: ((x["qx"], x["px"]), lambda a, b: (R.from_quat(a) * R.from_quat(b)).as_quat()),
        },
        "apply": {
            "ours": OURS["apply"],
            "roma": lambda x: ((x["qx"], x["pts"]), lambda q, v: roma.quat_action(q, v, is_normalized=True)),
            "scipy": lambda x: ((x["qx"], x["pts"]), lambda q, v: R.from_quat(q).apply(v)),
        },
        "slerp": {
            "ours": OURS["slerp"],
            "kornia": lambda x: ((x["q"], x["p"], x["t"]), lambda a, b, t: kornia.geometry.quaternion.Quaternion(a)
                                 .slerp(kornia.geometry.quaternion.Quaternion(b), t[..., None]).data),
        },
    }
    for name, libs in ops.items():
        if roma is None:
            libs.pop("roma", None)
        if kornia is None:
            libs.pop("kornia", None)
    del torch
    return ops


def inputs(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """The rows' inputs as float64 numpy arrays: unit quaternions ``q``, ``p`` (and
    ``qx``, ``px``, scalar last), their matrices ``m``, rotation vectors ``v``, 6D
    vectors ``six``, points ``pts`` and times ``t``."""
    g = np.random.default_rng(seed)
    q = F.quat_normalize(g.standard_normal((n, 4)))
    p = F.quat_normalize(g.standard_normal((n, 4)))
    m = F.matrix_from_quat(q)
    arrays = {"q": q, "qx": F.xyzw_from_quat(q), "p": p, "px": F.xyzw_from_quat(p), "m": m,
              "v": F.rotvec_from_quat(q), "six": F.sixd_from_matrix(m, "columns"),
              "pts": g.standard_normal((n, 3)), "t": g.uniform(size=n)}  # fmt: skip
    return arrays


def torch_inputs(n: int, dtype: str, device: str, seed: int = 0) -> dict[str, Any]:
    import torch

    dt = getattr(torch, dtype)
    return {k: torch.as_tensor(a, dtype=dt, device=device).contiguous() for k, a in inputs(n, seed).items()}


def edge_inputs(where: str, device: str) -> dict[str, Any]:
    """Two items, both at the identity (``id``) or both at an exact half turn (``pi``)."""
    import torch

    if where == "id":
        q = np.array([[1.0, 0.0, 0.0, 0.0]] * 2)
    else:
        q = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.6, 0.8]])
    m = F.matrix_from_quat(q)
    v = np.array([[0.0, 0.0, 0.0]] * 2) if where == "id" else math.pi * q[:, 1:]
    arrays = {"q": q, "qx": F.xyzw_from_quat(q), "p": q.copy(), "px": F.xyzw_from_quat(q), "m": m, "v": v,
              "six": F.sixd_from_matrix(m, "columns"), "pts": np.array([[1.0, 2.0, 3.0]] * 2),
              "t": np.array([0.5, 0.5])}  # fmt: skip
    return {k: torch.as_tensor(a, dtype=torch.float64, device=device) for k, a in arrays.items()}


def _leaves(args: tuple[Any, ...], grad: bool) -> tuple[Any, ...]:
    return tuple(a.detach().clone().requires_grad_(grad) for a in args)


def _runner(args: tuple[Any, ...], fn: Callable[..., Any], backward: bool) -> Callable[[], Any]:
    """A call of ``fn`` (forward, or forward and backward) that returns once the work is
    done: on a GPU, kernels run after the call returns, so it waits for them."""
    import torch

    cuda = any(isinstance(a, torch.Tensor) and a.is_cuda for a in args)
    done = torch.cuda.synchronize if cuda else (lambda: None)
    if not backward:
        def forward() -> Any:
            with torch.no_grad():
                out = fn(*args)
            done()
            return out
        return forward
    leaves = _leaves(args, True)

    def both() -> Any:
        fn(*leaves).sum().backward()
        done()

    return both


def nans(ops: dict[str, Any], device: str) -> dict[str, list[str]]:
    """For each operation, the libraries (and points) whose output or gradient has NaN."""
    import torch

    found: dict[str, list[str]] = {name: [] for name in ops}
    for where in ("id", "pi"):
        x = edge_inputs(where, device)
        for name, libs in ops.items():
            for lib, build in libs.items():
                args, fn = build(x)
                leaves = _leaves(args, True)
                try:
                    out = fn(*leaves)
                    grads = torch.autograd.grad(out.sum(), [a for a in leaves], allow_unused=True)
                    bad = not bool(torch.isfinite(out).all()) or any(
                        g is not None and not bool(torch.isfinite(g).all()) for g in grads
                    )
                except Exception as exc:  # noqa: BLE001 - a failure is reported as such
                    found[name].append(f"{lib}({where}: {type(exc).__name__})")
                    continue
                if bad:
                    found[name].append(f"{lib}({where})")
    return found


def run_torch(sizes: tuple[int, ...], dtypes: tuple[str, ...], only: list[str] | None, device: str) -> None:
    import torch

    torch.set_num_threads(THREADS[0])
    ops = torch_ops()
    if only:
        ops = {k: v for k, v in ops.items() if k in only}
    bad = nans(ops, device)
    print(f"torch {torch.__version__} on {device} ({torch.get_num_threads()} threads); times per call, medians of "
          f"{REPEATS} interleaved repeats; the machine was shared with other work")  # fmt: skip
    header = f"{'operation':<16}{'dtype':<9}{'N':>9} {'pass':<9}" + "".join(f"{lib:>11}" for lib in LIBS)
    print(header + f"{'best/ours':>11}  NaN (float64, forward+backward)")
    for name, libs in ops.items():
        for dtype in dtypes:
            for n in sizes:
                x = torch_inputs(n, dtype, device)
                for backward in (False, True):
                    fns = {}
                    for lib, build in libs.items():
                        args, fn = build(x)
                        fns[lib] = _runner(args, fn, backward)
                        try:
                            fns[lib]()
                        except Exception:  # noqa: BLE001 - a library that cannot: no time
                            del fns[lib]
                    times = compare(fns, REPEATS, BUDGET)
                    peers = [t for lib, t in times.items() if lib != "ours"]
                    ratio = f"{min(peers) / times['ours']:11.2f}" if peers and "ours" in times else f"{'':>11}"
                    cells = "".join(f"{format_time(times[lib]) if lib in times else '-':>11}" for lib in LIBS)
                    mode = "fwd+bwd" if backward else "forward"
                    print(f"{name:<16}{dtype:<9}{n:>9} {mode:<9}{cells}{ratio}  {', '.join(bad[name]) or '-'}")


# -- JAX: jax.jit of ours against jaxlie --------------------------------------------------------


def run_jax(sizes: tuple[int, ...], dtypes: tuple[str, ...], only: list[str] | None = None) -> None:
    jax = _optional("jax")
    jaxlie = _optional("jaxlie")
    if jax is None:
        print("\njax is not installed: the jax.jit table is skipped")
        return
    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    ops: dict[str, dict[str, Callable[..., Any]]] = {
        "quat -> matrix": {"ours": F.matrix_from_quat, "jaxlie": lambda q: jaxlie.SO3(q).as_matrix()},
        "matrix -> quat": {"ours": lambda m: F.quat_from_matrix(m)[0], "jaxlie": lambda m: jaxlie.SO3.from_matrix(m).wxyz},
        "rotvec -> quat": {"ours": F.quat_from_rotvec, "jaxlie": lambda v: jaxlie.SO3.exp(v).wxyz},
        "quat -> rotvec": {"ours": F.rotvec_from_quat, "jaxlie": lambda q: jaxlie.SO3(q).log()},
        "compose": {"ours": lambda q: F.quat_compose(q, q[::-1]), "jaxlie": lambda q: (jaxlie.SO3(q) @ jaxlie.SO3(q[::-1])).wxyz},
        "apply": {"ours": lambda q: F.quat_rotate(q, q[:, 1:]), "jaxlie": lambda q: jaxlie.SO3(q) @ q[:, 1:]},
        # jaxlie has neither: ours alone
        "6D -> matrix": {"ours": lambda s: F.matrix_from_6d(s, "columns")},
        "slerp": {"ours": lambda q: F.quat_slerp(q, q[::-1], 0.3)},
    }
    if only:
        ops = {k: v for k, v in ops.items() if k in only}
    if jaxlie is None:
        for libs in ops.values():
            libs.pop("jaxlie", None)
    print(f"\njax {jax.__version__} on {jax.devices()[0].platform}: jax.jit-compiled batches (compile time excluded); "
          "times per call, medians of interleaved repeats")  # fmt: skip
    print(f"{'operation':<16}{'dtype':<9}{'N':>9} {'pass':<9}{'ours':>11}{'jaxlie':>11}{'jaxlie/ours':>13}  NaN (float64)")
    for name, libs in ops.items():
        for dtype in dtypes:
            for n in sizes:
                g = np.random.default_rng(1)
                q = F.quat_normalize(g.standard_normal((n, 4)))
                arg = {"quat -> matrix": q, "matrix -> quat": F.matrix_from_quat(q), "rotvec -> quat": F.rotvec_from_quat(q),
                       "quat -> rotvec": q, "compose": q, "apply": q, "slerp": q,
                       "6D -> matrix": F.sixd_from_matrix(F.matrix_from_quat(q), "columns")}[name]  # fmt: skip
                x = jnp.asarray(arg, dtype=getattr(jnp, dtype))
                for backward in (False, True):
                    fns = {}
                    for lib, f in libs.items():
                        jf = jax.jit(jax.grad(lambda a, f=f: jnp.sum(f(a)))) if backward else jax.jit(f)
                        jf(x).block_until_ready()
                        fns[lib] = lambda jf=jf: jf(x).block_until_ready()
                    times = compare(fns, REPEATS, BUDGET)
                    ratio = f"{times['jaxlie'] / times['ours']:13.2f}" if "jaxlie" in times else f"{'':>13}"
                    cells = "".join(f"{format_time(times[lib]) if lib in times else '-':>11}" for lib in ("ours", "jaxlie"))
                    flags = _jax_nans(jax, jnp, libs) if (dtype, n, backward) == (dtypes[0], sizes[0], False) else ""
                    print(f"{name:<16}{dtype:<9}{n:>9} {'fwd+bwd' if backward else 'forward':<9}{cells}{ratio}  {flags}")


def _jax_nans(jax: Any, jnp: Any, libs: dict[str, Any]) -> str:
    out = []
    for where, q in (("id", np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]])), ("pi", np.array([[0.0, 1, 0, 0], [0, 0, 0.6, 0.8]]))):
        for lib, f in libs.items():
            for arg in (q, F.matrix_from_quat(q), F.rotvec_from_quat(q)):
                try:
                    x = jnp.asarray(arg)
                    val = f(x)
                    grad = jax.grad(lambda a: jnp.sum(f(a)))(x)
                except Exception:  # noqa: BLE001 - another input shape: not this operation's
                    continue
                if not (bool(jnp.all(jnp.isfinite(val))) and bool(jnp.all(jnp.isfinite(grad)))):
                    out.append(f"{lib}({where})")
                break
    return ", ".join(out) or "-"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--dtypes", nargs="+", default=list(DTYPES))
    parser.add_argument("--ops", nargs="+")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--no-jax", action="store_true")
    parser.add_argument("--no-torch", action="store_true")
    parser.add_argument("--threads", type=int, default=THREADS[0])
    a = parser.parse_args(argv)
    THREADS[0] = a.threads
    if _optional("torch") is None:
        print("torch is not installed: the tensor benchmarks need it (pip install torch==2.13.0, then -e '.[torch,jax]')")
        return
    if not a.no_torch:
        run_torch(tuple(a.sizes), tuple(a.dtypes), a.ops, a.device)
    if not a.no_jax:
        run_jax(tuple(a.sizes), tuple(a.dtypes), a.ops)


if __name__ == "__main__":
    main()
