"""What every array-API formula (:mod:`orientation.xp`) and every facade that carries
such arrays shares: the namespace of its arrays, components, series,
the safe square root, the checks of eager input and the NaN of traced input.

No formula of a rotation is here; the concept modules beside this one hold them.
"""

from __future__ import annotations

import math
import sys
import threading
from typing import Any

import numpy as np

__all__: list[str] = []

_PLAIN = (float, int, str, bool, type(None), list, tuple)


def foreign(x: Any) -> bool:
    """Whether ``x`` is an array of another array-API library than numpy (torch tensors
    and their subclasses, JAX arrays and tracers, CuPy, ``array_api_strict``, anything
    with ``__array_namespace__``): the arrays :mod:`orientation.xp` serves. Only the
    type is looked at: nothing is imported or converted."""
    t = type(x)
    if t is np.ndarray or t in _PLAIN:
        return False
    if t.__module__.startswith("numpy") or isinstance(x, np.ndarray):
        return False
    # torch tensors (and their subclasses) have no __array_namespace__
    return hasattr(t, "__array_namespace__") or any(c.__module__.startswith("torch") for c in t.__mro__[:-1])


is_foreign = foreign


def namespace(*arrays: Any) -> Any:
    """The array-API namespace of ``arrays`` (non-arrays among them are ignored; numpy
where none is of another library).

    torch gets ``torch`` itself: every call the formulas make exists there under the same
    name, and ``array_api_compat``'s wrappers of binary functions ask ``torch.result_type``,
    which breaks a ``torch.compile`` graph. Others get ``array_api_compat``'s namespace.
    """
    xs = [a for a in arrays if is_foreign(a)]
    if not xs:
        return np
    if not hasattr(type(xs[0]), "__array_namespace__"):  # torch.Tensor and its subclasses
        import torch

        if not _TORCH_READY and not torch.compiler.is_compiling():
            torch_setup()
        return torch
    from array_api_compat import array_namespace

    xp = array_namespace(*xs)
    if not _JAX_READY and xp.__name__.startswith("jax"):
        jax_setup()
    return xp


_TORCH_READY: list[bool] = []
_JAX_READY: list[bool] = []
_JAX_REGISTERED: set[type] = set()
PYTREES: list[tuple[type, Any, Any]] = []
"""Classes holding arrays, with their ``(flatten, unflatten)``: registered as JAX pytrees
(:func:`jax_setup`) without importing JAX where they are defined."""


def pytree(flatten: Any, unflatten: Any) -> Any:
    """Class decorator: the class is a JAX pytree once JAX arrays reach the library
    (``flatten(obj) -> (children, aux)``, ``unflatten(aux, children) -> obj``; nothing
    validated in ``unflatten``: JAX rebuilds objects from placeholder leaves)."""

    def register(cls: type) -> type:
        PYTREES.append((cls, flatten, unflatten))
        if _JAX_READY:
            jax_setup()
        return cls

    return register


def jax_setup() -> None:
    """Register the library's array-holding classes as JAX pytrees (``Rotation``,
    ``Quaternion``: one array leaf each, no static data), so they pass through
    ``jax.jit``, ``jax.vmap`` and ``jax.grad``. Done at the first JAX array, or when
    ``orientation.xp`` is imported after JAX."""
    import jax

    for cls, flatten, unflatten in PYTREES:
        if cls not in _JAX_REGISTERED:
            jax.tree_util.register_pytree_node(cls, flatten, unflatten)
            _JAX_REGISTERED.add(cls)
    if not _JAX_READY:
        _JAX_READY.append(True)


def torch_setup() -> None:
    """Let ``torch.compile`` see through the C twins of single-item paths
    (``orientation._single``): Dynamo cannot trace a C callable, so each is marked
    ``allow_in_graph``, which records the call and traces what it does with tensors
    (the array-API formulas, where the twin hands every non-numpy input).

    Done when ``orientation.xp`` is imported after torch, and at the first tensor
    that arrives outside a compiled region; a program that imports orientation before
    torch and compiles before any eager call calls ``orientation.xp.prepare_torch()``.
    """
    import torch

    if _TORCH_READY:
        return
    sixd = sys.modules.get("orientation.functional.sixd")
    if sixd is not None:  # its autograd.Function, defined here: Dynamo cannot trace a class definition
        sixd._torch_procrustes()
    for name, module in list(sys.modules.items()):
        if name.startswith("orientation.functional") and module is not None:
            for f in vars(module).values():
                if type(f).__name__ == "Single" and type(f).__module__ == "orientation._single":
                    torch._dynamo.allow_in_graph(f)
    _TORCH_READY.append(True)


def is_torch(xp: Any) -> bool:
    return getattr(xp, "__name__", "") == "torch"


# -- building blocks -----------------------------------------------------------------------


def require(a: Any, tail: int | tuple[int, ...], what: str = "an array") -> None:
    """ValueError unless the last axes of ``a`` are ``tail`` (a length, or lengths)."""
    tail = (tail,) if isinstance(tail, int) else tuple(tail)
    if len(a.shape) < len(tail) or tuple(a.shape)[len(a.shape) - len(tail) :] != tail:
        raise ValueError(f"expected {what} of shape (..., {', '.join(map(str, tail))}), got {tuple(a.shape)}")


def parts(a: Any, n: int) -> list[Any]:
    """The ``n`` components along the last axis of ``a`` (torch: one ``unbind`` call
    rather than ``n`` selections). ValueError if that axis is not of length ``n``
    (shapes are known under tracing too; JAX would clamp an index out of range, and
    give a wrong result without an error)."""
    require(a, n)
    if a.ndim > 1 and type(a).__module__.startswith("torch"):
        return list(a.unbind(-1))
    return [a[..., i] for i in range(n)]


def cross(xp: Any, a: Any, b: Any) -> Any:
    """Cross products of vectors ``(..., 3)`` (torch's ``cross``, numpy's ``cross``, which
    numpy 1 has and ``linalg.cross`` not, the array API's ``linalg.cross``)."""
    if xp is np:
        return np.cross(a, b)
    return xp.cross(a, b, dim=-1) if is_torch(xp) else xp.linalg.cross(a, b)


def stack(xp: Any, cs: list[Any]) -> Any:
    """Components back into an array ``(..., len(cs))``, broadcasting them first."""
    shape = _broadcast_shape([tuple(c.shape) for c in cs])
    cs = [c if tuple(c.shape) == shape else xp.broadcast_to(c, shape) for c in cs]
    return xp.stack(cs, axis=-1)


def _broadcast_shape(shapes: list[tuple[int, ...]]) -> tuple[int, ...]:
    n = max(len(s) for s in shapes)
    out = []
    for dims in zip(*[(1,) * (n - len(s)) + s for s in shapes]):
        big = [d for d in dims if d != 1]
        if big and any(d != big[0] for d in big):
            raise ValueError(f"batch shapes {' and '.join(map(str, shapes))} do not broadcast")
        out.append(big[0] if big else 1)
    return tuple(out)


def batch_shape(*arrays_and_tails: tuple[Any, int]) -> tuple[int, ...]:
    """The broadcast batch shape of arrays with ``t`` trailing representation axes each."""
    return _broadcast_shape([tuple(a.shape)[: a.ndim - t] for a, t in arrays_and_tails])


def eps(x: Any) -> float:
    """The machine epsilon of ``x``'s floating dtype."""
    return 1.1920928955078125e-07 if _is_f32(x) else 2.220446049250313e-16


def _is_f32(x: Any) -> bool:
    return str(x.dtype).endswith("float32")


def horner(u: Any, coeffs: tuple[float, ...]) -> Any:
    """``c0 + c1 u + c2 u^2 + ...`` (a series in ``u = theta^2``: finite derivatives at 0)."""
    r = coeffs[-1]
    for c in coeffs[-2::-1]:
        r = r * u + c
    return r


def sqrt_where(xp: Any, small: Any, n2: Any) -> Any:
    """``sqrt(n2)`` where ``small`` is False and 1 where it is True: the first half of the
    double ``where``. Where the caller then selects a series in ``n2``, neither the value
    nor the gradient of the unused square root can be infinite or NaN (a ``where`` on the
    output alone still multiplies that NaN by 0 on the way back)."""
    return xp.sqrt(xp.where(small, xp.ones_like(n2), n2))


def safe_norm(xp: Any, n2: Any) -> Any:
    """``sqrt(n2)`` whose gradient at ``n2 = 0`` is 0 (the norm's least subgradient), not
    the infinity or NaN of ``sqrt`` itself."""
    zero = n2 <= 0.0
    return xp.where(zero, xp.zeros_like(n2), sqrt_where(xp, zero, n2))


def sign_nonneg(xp: Any, w: Any) -> Any:
    """+1 where ``w >= 0``, -1 where ``w < 0``: the factor that picks the ``w >= 0``
    quaternion (a constant, so it carries no gradient)."""
    return xp.where(w < 0.0, -xp.ones_like(w), xp.ones_like(w))


def as_float(xp: Any, a: Any) -> Any:
    """``a`` as a floating array: float32 and float64 stay, anything else becomes float64."""
    name = str(a.dtype)
    if name.endswith("float32") or name.endswith("float64"):
        return a
    if "complex" in name or "bool" in name:
        raise TypeError(f"expected real numbers, got an array of dtype {a.dtype}")
    return xp.astype(a, xp.float64) if not is_torch(xp) else a.to(xp.float64)


# -- bad input: clear errors when eager, NaN (and an opt-in check) when traced ------------

_state = threading.local()


def checks_enabled() -> bool:
    return getattr(_state, "checkify", False)


def torch_tracing() -> bool:
    """Whether ``torch.compile`` is tracing now. It traces numpy arrays too (as tensors, by
    ``torch._numpy``), and ``np.asarray`` of numbers: their values cannot be read, so
    numpy data beside tensors is taken into torch there (torch is not imported here)."""
    torch = sys.modules.get("torch")
    return torch is not None and bool(torch.compiler.is_compiling())


def _jax_staging() -> bool:
    """Whether JAX is staging a program (``jax.jit``, or a transformation inside one):
    then every operation gives a tracer, that on a concrete array (a constant of the
    function) too, so a concrete input is no sign that its results can be read. Under
    ``jax.grad`` or ``jax.vmap`` alone, operations on constants stay concrete (and
    eager checks of them still raise). Outside any transformation this is one call;
    inside one, one small operation tells, once per trace. Without JAX's trace context
    (another JAX), only tracers count."""
    global _JAX_TRACE
    try:
        from jax._src import core
    except ImportError:  # pragma: no cover - another JAX
        return False
    ctx = getattr(core, "trace_ctx", None)
    if ctx is None or not hasattr(ctx, "is_top_level") or ctx.is_top_level():
        return False
    trace = core.unsafe_get_current_trace()
    if _JAX_TRACE[0] is not trace:
        import jax.numpy as jnp

        _JAX_TRACE = (trace, isinstance(jnp.zeros(()) + 1.0, core.Tracer))
    return bool(_JAX_TRACE[1])


_JAX_TRACE: tuple[Any, bool] = (None, False)


def is_lazy(x: Any) -> bool:
    """Whether the values of ``x`` are unknown while the code runs: JAX tracers, torch
    tensors under ``torch.compile`` or inside ``torch.func`` transforms. Bad input to
    these cannot raise; it becomes NaN."""
    module = type(x).__module__
    if module.startswith("jax"):
        jax_core = sys.modules.get("jax.core")
        return jax_core is not None and (isinstance(x, jax_core.Tracer) or _jax_staging())
    if module.startswith("torch"):
        import torch

        if torch.compiler.is_compiling():
            return True
        functorch = torch._C._functorch
        return bool(functorch.is_functorch_wrapped_tensor(x))
    return False


_CHECK_TEXT = (
    "orientation: invalid input under tracing (a zero, non-finite, singular or reflecting item, as the "
    "eager call would report); the result is NaN there"
)


def traced_if(x: Any, pred: Any, compute: Any, otherwise: Any, operand: list[Any]) -> list[Any]:
    """``compute(operand)`` where the traced ``pred`` may be true, ``otherwise(operand)``
    where it is not, for the formulas that select a costly part with ``where``; both take
    and return lists of arrays of one shape. A JAX tracer's program decides at run time
    (``jax.lax.cond``, which ``vmap`` makes a select of both), and so does a tensor under
    ``torch.compile`` (``torch.cond``, on the arrays stacked into one: its operands and
    results may not share memory); any other array computes it (``where`` selects the
    results)."""
    module = type(x).__module__
    if module.startswith("jax") and is_lazy(x):
        import jax

        return jax.lax.cond(pred, compute, otherwise, operand)
    if module.startswith("torch"):
        import torch

        if torch.compiler.is_compiling():
            def branch(f: Any) -> Any:
                return lambda packed: torch.stack(f(list(packed.unbind(0))))

            return list(torch.cond(pred, branch(compute), branch(otherwise), (torch.stack(operand),)).unbind(0))
    return compute(operand)


def iterate(
    lazy: bool, n: int, step: Any, state: tuple[Any, ...], finished: Any, torch_loop: bool = True
) -> tuple[Any, ...]:
    """``state`` (a tuple of arrays) after at most ``n`` calls ``state = step(*state)``,
    for iterations that hold their state once ``finished(*state)`` (a boolean 0-d
    array: every set converged, or diverged) holds, so that the steps after it change
    nothing. Eager arrays (``lazy`` false) stop there, one boolean read per step. Traced
    ones compile one loop body, not ``n`` unrolled steps: a JAX tracer's is
    ``lax.fori_loop`` (``n`` steps; its ``while_loop`` has no reverse derivative), a
    tensor's under ``torch.compile`` is ``torch.while_loop``, which also stops at
    ``finished`` and is differentiated too (the geodesic mean's 64 steps took, to
    compile unrolled, 24 s with the eager backend, 690 s with inductor; as one loop 2 s and
    24 s. ``torch_loop=False`` unrolls them there too). ``torch.func``
    transforms get the ``n`` steps unrolled."""
    x = state[0]
    module = type(x).__module__
    if lazy and module.startswith("jax"):
        import jax

        return tuple(jax.lax.fori_loop(0, n, lambda _, s: tuple(step(*s)), tuple(state)))
    if lazy and module.startswith("torch"):
        import torch

        if torch_loop and torch.compiler.is_compiling():
            from torch._higher_order_ops.while_loop import while_loop

            def going(i: Any, *s: Any) -> Any:
                return (i < n) & ~finished(*s)

            def body(i: Any, *s: Any) -> tuple[Any, ...]:
                return (i + 1, *step(*s))

            start = torch.zeros((), dtype=torch.int64, device=x.device)
            return tuple(while_loop(going, body, (start, *state))[1:])
    for _ in range(n):
        state = tuple(step(*state))
        if not lazy and bool(finished(*state)):
            break
    return state


def check(x: Any, bad: Any, message: Any) -> None:
    """Raise ValueError where ``bad`` (a boolean array of the batch shape) holds for eager
    ``x``: ``message(index)`` says what arrived at the first bad index. For traced ``x``
    nothing is raised (the formulas have made the result NaN there); inside
    :func:`orientation.xp.checks` JAX input gets a ``checkify`` check instead."""
    if is_lazy(x) or is_lazy(bad):  # bad is traced where another input was
        if checks_enabled() and type(x).__module__.startswith("jax"):
            import jax.numpy as jnp
            from jax.experimental import checkify

            checkify.check(~jnp.any(bad), _CHECK_TEXT)
        return
    xp = namespace(x)
    if not bool(xp.any(bad)):
        return
    flat = xp.reshape(bad, (-1,))
    i = int(xp.argmax(xp.astype(flat, xp.int32) if not is_torch(xp) else flat.to(xp.int32)))
    shape = tuple(bad.shape)
    index = None
    if shape:
        idx = []
        for n in reversed(shape):
            idx.append(i % n)
            i //= n
        index = tuple(reversed(idx))
    raise ValueError(message(index))


def check_rows(xp: Any, lazy: bool, x: Any, v: Any, message: Any) -> Any:
    """The mask of the bad rows of ``x`` (namespace ``xp``; ``lazy``: :func:`is_lazy`),
    those where ``v`` (of the batch shape, or with a last axis of 1 that the mask keeps:
    a number per row that is finite exactly for a good row) is not finite, checked as
    :func:`check` does. For eager ``x`` the usual case, no bad row, costs one reduction
    and one number read from the device (the sum of ``v`` is finite; if it overflows,
    the rows are looked at one by one), and returns None (eager results are not
    poisoned; if the sum overflowed, the mask, all False): four operations fewer than a
    mask and ``any``."""
    if not lazy and bool(xp.abs(xp.sum(v)) < math.inf):
        return None
    bad = ~xp.isfinite(v)
    check(x, bad[..., 0] if bad.ndim == len(x.shape) else bad, message)
    return bad


def extremes(xp: Any, a: Any) -> tuple[float, float]:
    """The least and the greatest entry of ``a`` as numbers (``inf`` and ``-inf`` for an
    empty ``a``): two numbers read from the device, one ``aminmax`` on torch (of the
    detached tensor: a test, not a value to differentiate, and torch warns at a number
    read from a tensor that requires its gradient). torch's are NaN if an entry is; JAX's
    max and min on the CPU ignore a NaN among 4096 entries or more (jax 0.10.2), so no
    finiteness test is made of them."""
    if math.prod(a.shape) == 0:
        return math.inf, -math.inf
    lo, hi = xp.aminmax(a.detach()) if is_torch(xp) else (xp.min(a), xp.max(a))
    return float(lo), float(hi)


def sum_last(xp: Any, a: Any, keepdims: bool = False) -> Any:
    """The sum over the last axis. On torch a last axis of 3 or 4 is added slice by
    slice on many rows, and one of 3 in float64 always, to the same bits (torch adds in
    order; but a sum of zeros that are all -0 is -0 here, +0 there): there torch's
    reduction over so short an axis costs several times as much (10^6 rows: 27 against
    3 ms in float64 for 3, 6.7 against 1.2 ms in float32; at a thousand rows float64's
    takes 29 us against 14, float32's 10 against 13)."""
    k = a.shape[-1] if a.ndim else 0
    if is_torch(xp) and k in (3, 4) and (math.prod(a.shape) >= 1 << 18 or (k == 3 and a.dtype == xp.float64)):
        s = a[..., 0:1] + a[..., 1:2]
        for i in range(2, k):
            s = s + a[..., i : i + 1]
        return s if keepdims else s[..., 0]
    return xp.sum(a, axis=-1, keepdims=keepdims)


def quiet(xp: Any) -> Any:
    """A context in which numpy's arithmetic does not warn of a division by 0, an
    overflow or an invalid operation: for formulas that let a bad row become NaN or
    infinite and then report it. For every namespace but torch's (which does not warn,
    and under ``torch.compile`` would break the graph at ``np.errstate``):
    ``array_api_strict`` computes with numpy."""
    import contextlib

    return contextlib.nullcontext() if is_torch(xp) else np.errstate(divide="ignore", invalid="ignore", over="ignore")


def where_text(index: Any) -> str:
    if index is None or index == ():
        return ""
    return f" at index {index[0] if len(index) == 1 else index}"


def row_text(a: Any, index: Any, tail: int) -> str:
    """The row of ``a`` at ``index`` as a list, for an error message (one row to the host)."""
    row = a[index + (...,)] if index else a
    try:
        flat = namespace(row).reshape(row, (-1,)) if tail > 1 else row
        if hasattr(flat, "tolist"):
            return str(flat.tolist())
        return str([float(flat[i]) for i in range(flat.shape[0])] if flat.ndim else float(flat))
    except Exception:  # noqa: BLE001 - an array type that refuses conversion: say what it is
        return f"a {type(row).__name__}"


def poison(xp: Any, bad: Any, out: Any) -> Any:
    """``out`` with NaN wherever ``bad`` (batch shape) holds: the result of invalid
    traced input. Eager input that is bad has raised already (:func:`check`), so eager
    results (and a ``bad`` of None) skip the two operations."""
    if bad is None or not is_lazy(out):
        return out
    nan = xp.full_like(out, math.nan)
    return xp.where(bad[..., None], nan, out)


def asarray_like(xp: Any, t: Any, ref: Any, dtype: Any = None) -> Any:
    """``t`` (a number, numpy array or array of ``ref``'s library) as an array of ``ref``'s
    library, dtype (or ``dtype``, of that library) and device: how scalars such as slerp
    fractions and angles join."""
    dtype = ref.dtype if dtype is None else dtype
    if is_foreign(t):
        if type(t) is type(ref) and t.dtype == dtype:
            return t
        if is_torch(xp):
            return t.to(dtype=dtype, device=ref.device)
        return xp.astype(t, dtype)
    if is_torch(xp):  # (torch takes no numpy array of negative strides)
        t = np.ascontiguousarray(t) if type(t) is np.ndarray else t
        return xp.as_tensor(t, dtype=dtype, device=ref.device)
    if getattr(xp, "__name__", "").startswith("jax") or not is_foreign(ref):  # JAX places it (tracers have no device)
        return xp.asarray(t, dtype=dtype)
    device = getattr(ref, "device", None)
    try:
        return xp.asarray(t, dtype=dtype, device=device)
    except TypeError:
        return xp.asarray(t, dtype=dtype)


def joined(args: tuple[Any, ...] | list[Any], ref: Any) -> tuple[Any, ...]:
    """``args`` for one computation in the library of ``ref`` (an array of another library
    than numpy): numpy arrays as arrays of its library and device, and every array in
    float32 if all are float32, else in float64 (numpy's rule: integers count as
    float64; JAX without 64-bit floats keeps its float32); anything else as it is."""
    arrays = [a for a in args if type(a) is np.ndarray or foreign(a)]
    single = all(str(a.dtype).endswith("float32") for a in arrays)
    xp = namespace(ref)
    dtype = xp.float32 if single or not _has_float64(xp) else xp.float64
    out = []
    for a in args:
        if type(a) is np.ndarray or (foreign(a) and a.dtype != dtype):
            a = asarray_like(xp, a, ref, dtype)
        out.append(a)
    return tuple(out)


def _has_float64(xp: Any) -> bool:
    """Whether ``xp`` computes in float64 (JAX only with ``jax_enable_x64``)."""
    if not getattr(xp, "__name__", "").startswith("jax"):
        return True
    jax = sys.modules.get("jax")
    return bool(jax is not None and jax.config.read("jax_enable_x64"))


def join_queries(xp: Any, x: Any, *data: Any) -> tuple[Any, ...]:
    """Queries ``x`` of another library at a curve built from numpy arrays: ``x`` as
    float64 (the numpy curve's dtype), and ``data``'s numpy arrays as float64 arrays of
    ``x``'s library and device (other items as they are), so the curve answers in the
    queries' library, differentiable in them."""
    x = x.to(xp.float64) if is_torch(xp) else xp.astype(x, xp.float64)
    return (x, *(asarray_like(xp, a, x) if isinstance(a, np.ndarray) else a for a in data))
