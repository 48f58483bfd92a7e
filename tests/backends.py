"""The array libraries the array-API path is tested on, as pytest parameters that skip,
naming the library, where it is not installed (``make test`` installs them: .ci/run).

Each backend converts numpy arrays in (``put``) and out (``get``); JAX runs with 64-bit
floats enabled, as float64 tests need."""

from __future__ import annotations

import functools
import importlib.util
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import pytest


@dataclass(frozen=True)
class Backend:
    name: str
    put: Callable[[np.ndarray], Any]
    get: Callable[[Any], np.ndarray]
    is_native: Callable[[Any], bool]


def _torch() -> Backend:
    import torch

    return Backend("torch", lambda a: torch.as_tensor(np.asarray(a)), lambda t: t.detach().cpu().numpy(),
                   lambda t: isinstance(t, torch.Tensor))  # fmt: skip


def _jax() -> Backend:
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    return Backend("jax", lambda a: jnp.asarray(np.asarray(a)), lambda t: np.asarray(t), lambda t: isinstance(t, jax.Array))


def _strict() -> Backend:
    import array_api_strict as xs

    return Backend("array_api_strict", lambda a: xs.asarray(np.asarray(a)), lambda t: np.asarray(t),
                   lambda t: type(t).__module__.startswith("array_api_strict"))  # fmt: skip


_MAKERS = {"torch": (_torch, "torch"), "jax": (_jax, "jax"), "array_api_strict": (_strict, "array_api_strict")}


def available(name: str) -> bool:
    module = _MAKERS[name][1]
    return importlib.util.find_spec(module) is not None and importlib.util.find_spec("array_api_compat") is not None


def params(*names: str) -> list[Any]:
    names = names or tuple(_MAKERS)
    return [
        pytest.param(n, marks=pytest.mark.skipif(not available(n), reason=f"{n} (and array_api_compat) not installed: "
                                                 f"pip install -e '.[{'torch' if n == 'torch' else 'jax'}]'"), id=n)
        for n in names
    ]  # fmt: skip


def get(name: str) -> Backend:
    return _MAKERS[name][0]()



@functools.cache
def _no_host_class() -> type:
    import torch

    class NoHost(torch.Tensor):
        def __array__(self, *args, **kwargs):
            raise AssertionError("converted to numpy")

        def numpy(self, *args, **kwargs):
            raise AssertionError("converted to numpy")

        def tolist(self):
            raise AssertionError("copied to a list")

    return NoHost


def no_host(a: np.ndarray) -> Any:
    """``a`` as a torch tensor that refuses conversion to numpy and to lists: an operation
    that copies its data to the host fails on it."""
    import torch

    return torch.as_tensor(a).as_subclass(_no_host_class())
