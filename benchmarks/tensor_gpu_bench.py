"""``python -m benchmarks.tensor_gpu_bench``: the tensor benchmark's tables on a GPU.

The same operations, sizes, dtypes and peers as ``benchmarks.tensor_bench``, on CUDA
torch (``--device cuda``) and on JAX's GPU backend, when they are present; CuPy, which
has no peer library here, is timed alone. Without a GPU it says so and measures
nothing (no GPU is needed for anything else in the project).
"""

from __future__ import annotations

import sys

from . import tensor_bench
from .timing import compare, format_time


def _cuda() -> bool:
    try:
        import torch
    except ImportError:
        return False
    return bool(torch.cuda.is_available())


def _jax_gpu() -> bool:
    try:
        import jax
    except ImportError:
        return False
    try:
        return bool(jax.devices("gpu"))
    except RuntimeError:
        return False


def _cupy() -> bool:
    try:
        import cupy
    except ImportError:
        return False
    try:
        return cupy.cuda.runtime.getDeviceCount() > 0
    except Exception:  # noqa: BLE001 - no driver, no device
        return False


def run_cupy(sizes: tuple[int, ...], dtypes: tuple[str, ...]) -> None:
    """The torch table's rows for CuPy arrays, ours alone (no peer library takes CuPy
    arrays; CuPy has no derivatives, so forward only), each call waited for."""
    import cupy

    print("\ncupy (ours alone: no peer library takes CuPy arrays), forward, times per call")
    print(f"{'operation':<16}{'dtype':<9}{'N':>9}{'ours':>11}")
    for name, make in tensor_bench.OURS.items():
        for dtype in dtypes:
            for n in sizes:
                x = {k: cupy.asarray(a.astype(dtype)) for k, a in tensor_bench.inputs(n).items()}
                args, fn = make(x)
                t = compare({name: lambda: (fn(*args), cupy.cuda.Device().synchronize())}, 5, 0.02)[name]
                print(f"{name:<16}{dtype:<9}{n:>9}{format_time(t):>11}")


def main() -> int:
    found = {"CUDA torch": _cuda(), "JAX GPU": _jax_gpu(), "CuPy": _cupy()}
    if not any(found.values()):
        print("no GPU found (no CUDA torch, no JAX GPU backend, no CuPy device): nothing measured; "
              "benchmarks.tensor_bench has the CPU tables")
        return 0
    print("GPU back ends: " + ", ".join(k for k, v in found.items() if v))
    if found["CUDA torch"]:
        tensor_bench.THREADS[0] = 1
        tensor_bench.run_torch(tensor_bench.SIZES, tensor_bench.DTYPES, None, "cuda")
    if found["JAX GPU"]:
        tensor_bench.run_jax(tensor_bench.SIZES, tensor_bench.DTYPES)
    if found["CuPy"]:
        run_cupy(tensor_bench.SIZES, tensor_bench.DTYPES)
    return 0


if __name__ == "__main__":
    sys.exit(main())
