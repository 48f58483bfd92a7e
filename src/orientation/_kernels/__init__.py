"""Compiled kernels: plain Python that numba compiles lazily.

Two kinds of function live in this package:

* ``@scalar`` functions take and return Python floats (tuples of them). They hold every
  formula of the library, once. A single rotation is computed by calling them directly,
  so converting one rotation never imports numba and never compiles anything.
* ``@kernel`` functions are loops over 2-D ``float64`` arrays that call the scalar
  functions row by row and write into a preallocated ``out``. They are compiled by numba
  on first call (never fastmath), memoised, and cached on disk under a hash of this
  package's source (:func:`_njit` says where, and why not numba's own stamp).

When a kernel is compiled, the scalar functions it names are swapped for their compiled
twins (compiled the same way, recursively), so one Python source serves both paths.

A process's first small batches run the kernels as Python instead: importing numba and
loading even one cached kernel costs about as much as interpreting a few hundred
thousand numbers, so a script or a command that converts a thousand rotations should
never pay it. Each process interprets up to :data:`INTERPRETED_ELEMENTS` numbers (the
sizes of a call's arrays, added over its calls), then compiles every kernel it calls,
from the first call too large for what is left on: at most about twice the cost of
the better choice made in hindsight. Interpreted or compiled, a kernel runs the same
scalar functions, so it gives the same bits (``tests/test_kernel_tier.py``);
``ORIENTATION_INTERPRETED_ELEMENTS=0`` or :func:`compiled_only` always compiles.
``NUMBA_DISABLE_JIT=1``, or :func:`jit_disabled`, runs every kernel as plain Python, which
lets tests see inside the kernel bodies.

The commonest single-rotation calls also have C twins (``src/orientation/_single.c``,
which names the scalar functions each one writes out): a change to one of those scalar
functions needs the same change there, and ``tests/test_single.py`` fails until the two
agree bit for bit. Some loop kernels have C row loops over those twins there too (the
table ``LOOPS`` of that module, by the kernel's name): where a C loop is as fast as the
compiled kernel it runs every batch, so a process converting only such batches never
imports numba; where it is slower (the compiled loops vectorise), it runs a process's
first batches in place of the interpreted kernel, drawing on the allowance for
1/:data:`C_LOOP_SHARE` of their numbers, unless the loop compiled ahead of time
(:func:`aot_loops`) takes them. The rows a C loop leaves (non-finite
components, gimbal lock, ...) run through the kernel's Python one by one, drawing on the
allowance in full, so results and statuses are the kernel's own
(``tests/test_row_loops.py``).
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import importlib.util
import os
import sys
import threading
import types
from collections.abc import Callable, Iterator
from typing import Any

from .status import OK

__all__ = [
    "scalar", "kernel", "rows", "jit_disabled", "jit_enabled", "compiled_only", "always_compile", "INTERPRETED_ELEMENTS",
    "C_LOOP_SHARE",
]

_ENV_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0").strip() not in ("", "0")
INTERPRETED_ELEMENTS = 100_000
"""Numbers a process's kernels interpret before they compile (loading numba and a cached
kernel takes about as long as interpreting 2-5 x 10^5 of them)."""
C_LOOP_SHARE = 100
"""A C row loop that is slower than its compiled kernel draws on that allowance for a
hundredth of its numbers: it runs them 120-420 times faster than the interpreted kernel
(20 000 random rows, one process, a shared machine), so 10^7 numbers (1.4 x 10^6
quaternions to Euler angles, 0.2 s) cost about what loading numba does."""


def _allowance() -> int:
    """``$ORIENTATION_INTERPRETED_ELEMENTS`` if it is a whole number, else :data:`INTERPRETED_ELEMENTS`."""
    try:
        return int(os.environ.get("ORIENTATION_INTERPRETED_ELEMENTS", INTERPRETED_ELEMENTS))
    except ValueError:  # a setting that is no number must not stop the package from importing
        return INTERPRETED_ELEMENTS


_state = {"jit": not _ENV_DISABLED, "interpret": _allowance()}

try:
    from .._single import LOOPS as _C_LOOPS
    from .._single import rows as _c_rows
except ImportError:  # built without a C compiler: the kernels alone
    _C_LOOPS, _c_rows = {}, None

_COMPILING = threading.RLock()

_SCALAR_MARK = "_orientation_scalar"
_INLINE = "_orientation_inline"
_COMPILED_BY = "_orientation_compiled_by"
_compiled_scalars: dict[Callable[..., Any], Any] = {}


def scalar(
    fn: Callable[..., Any] | None = None,
    *,
    inline: bool = False,
    compiled: Callable[[], Any] | None = None,
) -> Any:
    """Mark a float-in, float-out function as usable inside kernels.

    The function is the one implementation of its formula: a single item calls it as
    Python, and a compiled kernel calls its compiled copy, so the two give the same bits.

    ``inline=True`` has numba inline the compiled function into its callers: LLVM's own
    inliner leaves functions of a few dozen operations (an ``atan2``) as calls, and a
    call in a loop's body keeps the loop from vectorising. It costs compile time, so it
    is kept for the small functions on the hot paths.

    With ``compiled=factory``, compiled kernels call what ``factory()`` returns (a numba
    intrinsic for an instruction Python has no name for, such as a fused multiply-add)
    and Python calls the decorated function, which must compute the same correctly
    rounded result. The factory runs only when a kernel compiles, so it may import numba.
    """

    def mark(source: Callable[..., Any]) -> Callable[..., Any]:
        setattr(source, _SCALAR_MARK, True)
        setattr(source, _INLINE, inline)
        if compiled is not None:
            setattr(source, _COMPILED_BY, compiled)
        return source

    return mark if fn is None else mark(fn)


def _rebind(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Copy of ``fn`` whose globals name compiled twins of the scalar functions it calls."""
    import dis

    namespace = dict(fn.__globals__)
    # LOAD_GLOBAL names only: co_names also holds attribute names such as the exp of math.exp
    names = {ins.argval for ins in dis.get_instructions(fn) if ins.opname == "LOAD_GLOBAL"}
    for name in names:
        target = namespace.get(name)
        if getattr(target, _SCALAR_MARK, False):
            if target not in _compiled_scalars and hasattr(target, _COMPILED_BY):
                _compiled_scalars[target] = getattr(target, _COMPILED_BY)()
            elif target not in _compiled_scalars:
                options = {"inline": "always"} if getattr(target, _INLINE, False) else {}
                _compiled_scalars[target] = _njit(_rebind(target), **options)
            namespace[name] = _compiled_scalars[target]
    clone = types.FunctionType(
        fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__
    )
    clone.__qualname__ = fn.__qualname__
    clone.__module__ = fn.__module__
    return clone


# -- loops compiled ahead of time (_kernels/aot.py builds them at install) ----------------

#: the loops compiled ahead of time, by kernel name: (module of orientation._kernels, numba
#: signature, number of input arrays before the outputs). Arrays are C-contiguous, aligned,
#: native float64 (the compiled wrapper does not check the layout: :func:`_aot_takes` does);
#: any other argument takes the jit-compiled kernel.
AOT_SIGNATURES = {
    "matrix_from_quat_rows": ("matrix", "void(f8[:,::1], f8[:,::1])", 1),
    "quat_from_matrix_rows": ("matrix", "i8(f8[:,::1], f8[:,::1], f8[::1])", 1),
    "euler_from_quat_rows": ("euler", "i8(f8[:,::1], f8[:,::1], i8, i8, i8, b1, f8, f8)", 1),
    "normalize_fast_rows": ("quaternion", "b1(f8[:,::1], f8[:,::1])", 1),
    "normalize_fast_xyzw_rows": ("quaternion", "b1(f8[:,::1], f8[:,::1])", 1),
    "normalize_rows": ("quaternion", "i8(f8[:,::1], f8[:,::1])", 1),
    "xyzw_from_quat_rows": ("quaternion", "void(f8[:,::1], f8[:,::1])", 1),
    "rotvec_from_quat_rows": ("rotvec", "void(f8[:,::1], f8[:,::1])", 1),
    "quat_from_rotvec_rows": ("rotvec", "i8(f8[:,::1], f8[:,::1])", 1),
}
AOT_PREFIX = "_aot_"
#: the CPU the ahead-of-time loops are compiled for, and the /proc/cpuinfo flags it implies
AOT_TARGET = "x86-64-v3"
_AOT_FLAGS = ("avx", "avx2", "fma", "bmi1", "bmi2", "f16c", "movbe", "abm")
_KERNEL_SOURCES = os.path.dirname(os.path.abspath(__file__))


def _sha256(data: bytes) -> Any:
    """A SHA-256 hash object: CPython's own (``_sha2``, ``_sha256`` before 3.12), which
    loads in a quarter of ``hashlib``'s import (that loads OpenSSL: 3.5 ms of every
    start of the command); ``hashlib``'s where there is none. The digests are the same."""
    try:
        from _sha2 import sha256  # type: ignore[import-not-found]
    except ImportError:
        try:
            from _sha256 import sha256  # type: ignore[import-not-found]
        except ImportError:
            from hashlib import sha256
    return sha256(data)


def aot_module_name() -> str:
    """``_aot_`` and a hash of every source file of ``orientation._kernels`` and of
    Python's ``-O`` (which strips asserts): the ahead-of-time module of these sources."""
    h = _sha256(str(sys.flags.optimize).encode())
    for name in sorted(os.listdir(_KERNEL_SOURCES)):
        if name.endswith(".py"):
            with open(os.path.join(_KERNEL_SOURCES, name), "rb") as f:
                h.update(name.encode() + b"\0" + f.read())
    return AOT_PREFIX + h.hexdigest()[:16]


def _cpu_has_aot_target() -> bool:
    """Whether this CPU has the instructions of :data:`AOT_TARGET` (read on Linux; elsewhere
    the ahead-of-time loops are not used)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    return all(flag in flags for flag in _AOT_FLAGS)
    except OSError:
        pass
    return False


@functools.cache
def aot_loops() -> dict[str, Any]:
    """The ahead-of-time compiled loops of the current kernel sources, by kernel name;
    empty where none were built for these sources or this CPU lacks their instructions."""
    name = f"{__package__.rpartition('.')[0]}.{aot_module_name()}"
    if not _cpu_has_aot_target() or importlib.util.find_spec(name) is None:
        return {}
    module = importlib.import_module(name)
    return {k: v for k, v in vars(module).items() if k.endswith("_rows")}


class kernel:
    """A loop kernel: compiled by numba on first call, run as Python when jit is off."""


    def __init__(self, fn: Callable[..., Any]) -> None:
        self.py = fn
        self._compiled: Any = None
        functools.update_wrapper(self, fn)  # type: ignore[arg-type]

    @functools.cached_property
    def c_loop(self) -> tuple[int, str, bool] | None:
        """This kernel's C row loop (``orientation._single.LOOPS``): its index, what the
        kernel returns, and whether it serves every batch; None where there is none."""
        return _C_LOOPS.get(self.__name__)

    @functools.cached_property
    def aot(self) -> Any:
        """This kernel's loop compiled ahead of time (:func:`aot_loops`), or None."""
        return aot_loops().get(self.__name__)

    @functools.cached_property
    def _aot_arrays(self) -> tuple[tuple[int, bool], ...]:
        """Per argument of the ahead-of-time loop: its number of axes (0: a number) and
        whether it is written (an output)."""
        _, signature, inputs = AOT_SIGNATURES[self.__name__]
        specs = signature[signature.index("(") + 1 : -1].split(", ")
        arrays = [spec.count(",") + 1 if "[" in spec else 0 for spec in specs]  # f8[:,::1]: 2 axes
        return tuple((ndim, ndim > 0 and k >= inputs) for k, ndim in enumerate(arrays))

    def compiled(self) -> Any:
        """The numba dispatcher, compiling (or loading from the disk cache) on first use."""
        if self._compiled is None:
            # one thread at a time: two importing numba at once (the command's reading and
            # converting threads reaching their first compiled batch together) may each be
            # handed the other's partly initialised modules
            with _COMPILING:
                if self._compiled is None:
                    self._compiled = _njit(_rebind(self.py), nogil=True)
        return self._compiled

    def __call__(self, *args: Any) -> Any:
        if _state["jit"]:
            c = self.c_loop
            if c is not None and c[2]:
                done = _run_c(self, c, args)
                if done is not _UNSERVED:
                    return done
            # the loop compiled ahead of time is numba's own, vectorised: it goes before a
            # C loop that only spares a first batch numba's loading
            if self.aot is not None:
                if _aot_takes(self._aot_arrays, args):
                    return self.aot(*args)
                if _strided(args):
                    return _through_c_order(self, args)
            if c is not None and not c[2] and self._compiled is None and _draw(_size(args) // C_LOOP_SHARE):
                done = _run_c(self, c, args)  # it reads strided rows as they are
                if done is not _UNSERVED:
                    return done
            if self._compiled is not None or not _interpret(args):
                if _strided(args):
                    return _through_c_order(self, args)
                return self.compiled()(*args)
        import numpy as np

        # as compiled with error_model="numpy": overflow and 0/0 give inf/nan quietly
        with np.errstate(all="ignore"):
            return self.py(*args)


def _aot_takes(arrays: tuple[tuple[int, bool], ...], args: tuple[Any, ...]) -> bool:
    """Whether ``args`` are what an ahead-of-time loop's signature says: its compiled
    wrapper converts numbers, but reads any array's memory as C-contiguous float64."""
    if len(args) != len(arrays):
        return False
    for a, (ndim, written) in zip(args, arrays):
        if ndim:
            flags = getattr(a, "flags", None)
            if (flags is None or a.ndim != ndim or a.dtype.char != "d" or not a.dtype.isnative
                    or not flags.c_contiguous or not flags.aligned or (written and not flags.writeable)):  # fmt: skip
                return False
    return True


def _strided(args: tuple[Any, ...]) -> bool:
    """Whether an array among ``args`` is not C-contiguous (a column-major array, a slice)."""
    for a in args:
        flags = getattr(a, "flags", None)
        if flags is not None and not flags.c_contiguous:
            return True
    return False


def _through_c_order(k: kernel, args: tuple[Any, ...]) -> Any:
    """``k(*args)`` on C-contiguous copies of the arrays that are not; each copy the
    kernel wrote into (its bytes changed) is copied back into its own array, so an output
    gets what was written and an input is never written, not even with its own values
    (another thread may be writing it, a memory map would be marked dirty). ValueError
    for an output that cannot be written.

    The copies cost less than what they spare: the ahead-of-time loops and the C loops
    read rows as C-contiguous, and numba would otherwise compile the kernel anew for
    strided arrays (seconds) or the interpreter run it (measured: 4.8 s for a first
    10^6 column-major unit quaternions to ZYX angles, 0.05 s with copies).
    """
    import numpy as np

    copies, before = list(args), {}
    for i, a in enumerate(args):
        if hasattr(a, "flags") and not a.flags.c_contiguous:
            copies[i] = np.ascontiguousarray(a)
            before[i] = copies[i].copy()
    result = k(*copies)
    for i, old in before.items():
        new = copies[i]
        if not np.array_equal(new.reshape(-1).view(np.uint8), old.reshape(-1).view(np.uint8)):
            if not args[i].flags.writeable:
                raise ValueError(f"{k.__name__}: argument {i} is an output and is read-only")
            args[i][...] = new
    return result


def _interpret(args: tuple[Any, ...]) -> bool:
    """Whether a call of a kernel not compiled yet runs as Python, drawing on the process's allowance.

    Its work is the size of its arrays (a loop's rows times their widths). The first
    call that does not fit ends the allowance: numba is loaded from then on.
    """
    return _draw(_size(args))


def _size(args: tuple[Any, ...]) -> int:
    return sum(a.size for a in args if hasattr(a, "ndim"))


def _draw(size: int) -> bool:
    """Whether ``size`` numbers fit in what is left of the process's allowance (taking them if so)."""
    left = _state["interpret"]
    if left <= 0:
        return False
    if size > left:
        _state["interpret"] = 0
        return False
    _state["interpret"] = left - size
    return True


_UNSERVED = object()
_FIRST_RESULT = {"none": None, "first": -1, "count": 0, "all": True}


def _run_c(k: kernel, c: tuple[int, str, bool], args: tuple[Any, ...]) -> Any:
    """``k(*args)`` by its C row loop ``c``, or :data:`_UNSERVED` where that takes no such arguments.

    The rows the loop leaves run through the kernel's Python one at a time (a one-row
    slice of each array: the kernel's own bits and status), within the allowance;
    beyond it they go, gathered, to the compiled kernel.
    """
    index, result, _ = c
    left = _c_rows(index, *args)
    if left is None:
        return _UNSERVED
    total = _FIRST_RESULT[result]
    if not len(left):
        return total
    a, out, *params = args
    import numpy as np

    if _draw(len(left) * (a.shape[1] + out.shape[1])):
        with np.errstate(all="ignore"):
            for r in left.tolist():
                one = k.py(a[r : r + 1], out[r : r + 1], *params)
                if result == "first" and one >= 0:
                    return r
                if result == "count":
                    total += one
                elif result == "all":
                    total = total and bool(one)
        return total
    part = out[left]
    one = k.compiled()(np.ascontiguousarray(a[left]), part, *params)
    out[left] = part
    if result == "first":
        return int(left[one]) if one >= 0 else -1
    if result == "count":
        return one
    return bool(one) if result == "all" else None


def rows(
    fn: Callable[..., Any],
    ins: tuple[int, ...],
    outs: tuple[int, ...],
    *,
    status: bool = False,
    params: tuple[str, ...] = (),
) -> kernel:
    """The loop kernel that applies the scalar function ``fn`` to every row.

    ``ins`` and ``outs`` give the width of each input and output array (``0``: a 1-D array,
    one value a row). The kernel, named ``<fn>_rows``, takes the inputs, then the
    outputs, then the loop-invariant ``params`` (passed to ``fn`` after a row's values),
    and calls ``fn`` with the components of row ``i`` of every input in order, writing
    its results to row ``i`` of the outputs in order. With ``status``, ``fn`` returns a
    status code last and the kernel returns the index of the first row whose code is not
    ``OK``, else -1. Each 2-D array's width is checked first: besides safety, a known
    width lets LLVM vectorise the loop across rows.

    The loop is written out as source and compiled like a hand-written one, so a row
    loop is one line beside its formula.
    """
    name = f"{fn.__name__}_rows"
    a = [f"a{k}" for k in range(len(ins))]
    o = [f"o{k}" for k in range(len(outs))]
    lines = [f"def {name}({', '.join(a + o + list(params))}):"]
    wide = [(v, w) for v, w in zip(a + o, ins + outs) if w]
    if wide:
        lines.append(f"    if {' or '.join(f'{v}.shape[1] != {w}' for v, w in wide)}:")
        lines.append(f"        raise ValueError('expected rows of widths {ins} in and {outs} out')")
    lines.append(f"    for row in range({(a + o)[0]}.shape[0]):")
    args = [item for v, w in zip(a, ins) for item in ([f"{v}[row, {j}]" for j in range(w)] if w else [f"{v}[row]"])]
    results = [f"r{v}_{j}" for v, w in zip(o, outs) for j in range(max(w, 1))] + (["st"] if status else [])
    call = f"{fn.__name__}({', '.join(args + list(params))})"
    lines.append(f"        {', '.join(results)} = {call}")
    if status:
        lines.append("        if st != OK:")
        lines.append("            return row")
    for v, w in zip(o, outs):
        lines += [f"        {v}[row, {j}] = r{v}_{j}" for j in range(w)] if w else [f"        {v}[row] = r{v}_0"]
    if status:
        lines.append("    return -1")
    return _GeneratedKernel(fn, name, "\n".join(lines) + "\n")


class _GeneratedKernel(kernel):
    """A kernel whose loop is Python source compiled on its first call, not when its module is imported.

    Compiling the source of the forty-odd generated loops took a tenth of the command's start.
    """

    def __init__(self, fn: Callable[..., Any], name: str, source: str) -> None:
        self.fn, self.source, self._compiled = fn, source, None
        self.__name__ = self.__qualname__ = name
        self.__module__ = fn.__module__
        self.__doc__ = f"``{fn.__name__}`` of every row (generated by :func:`orientation._kernels.rows`)."

    @functools.cached_property
    def py(self) -> Callable[..., Any]:  # type: ignore[override]
        import linecache

        fn, name, source = self.fn, self.__name__, self.source
        module = sys.modules[fn.__module__]
        # a file name of its own, so tracebacks and numba's cache index name the loop
        filename = os.path.join(os.path.dirname(module.__file__), f"{name}.generated.py")
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        namespace = {fn.__name__: fn, "OK": OK, "__name__": fn.__module__}
        exec(compile(source, filename, "exec"), namespace)
        loop = namespace[name]
        loop.__qualname__ = name
        loop.__doc__ = self.__doc__
        return loop


def jit_enabled() -> bool:
    """Whether kernels currently run compiled."""
    return _state["jit"]


def always_compile() -> None:
    """Compile every kernel this process calls from now on, however small its arrays: for a
    long-lived process that will run many batches (a Dask worker), where interpreting the
    first ones only delays the compilation it will need anyway."""
    _state["interpret"] = 0


@contextlib.contextmanager
def compiled_only() -> Iterator[None]:
    """Run every kernel compiled inside the ``with`` block, however small its arrays (for tests)."""
    previous = _state["interpret"]
    _state["interpret"] = 0
    try:
        yield
    finally:
        _state["interpret"] = previous


@contextlib.contextmanager
def jit_disabled() -> Iterator[None]:
    """Run every kernel as plain Python inside the ``with`` block (for tests and coverage)."""
    previous = _state["jit"]
    _state["jit"] = False
    try:
        yield
    finally:
        _state["jit"] = previous


def _njit(fn: Callable[..., Any], **options: Any) -> Any:
    """``fn`` compiled by numba, cached on disk where a cache can be written.

    numba stamps a cache entry with the one file its function is written in, but a kernel
    inlines scalar functions from other files: an entry must be stamped with all of them.
    So every kernel of a process is cached in one directory, ``kernels-<key>``, and key
    and stamp are a hash of every source file of this package, of numba's version and of
    Python's ``-O`` (which strips asserts). The files are stat'ed when this package is
    imported and hashed when the first kernel compiles, after loading any not loaded yet;
    if they changed in between, what runs is not what is on disk, and that process
    compiles in memory only. (Where numba reads ``NUMBA_CACHE_LOCATOR_CLASSES``, that
    setting replaces this package's locator as it replaces numba's own.)

    The directory is made in the first writable of ``$NUMBA_CACHE_DIR/<copy>/``,
    ``_kernels/__pycache__/`` and numba's per-user cache (``~/.cache/numba/<copy>/`` on
    Linux), where ``<copy>`` names this copy's folder as numba does
    (``_kernels_<sha1 of its path>``). Making a new one deletes all but the four most
    recently used there; deleting any of them by hand is safe at any time. Where none can
    be written, or an entry cannot be read or saved, kernels compile in memory, silently.
    """
    import numba

    # error_model="numpy": 1/0 gives inf instead of raising, which also keeps the
    # loops free of per-division checks; callers validate inputs instead.
    dispatcher = numba.njit(error_model="numpy", **options)(fn)
    cache = _disk_cache()
    if cache is not None:
        # what cache=True does (Dispatcher.enable_caching), with this package's cache; if
        # numba cannot make one, the dispatcher keeps its null cache: memory only
        with contextlib.suppress(Exception):
            dispatcher._cache = cache(dispatcher.py_func)
    return dispatcher


_KEY_PREFIX = "kernels-"
_KEYS_KEPT = 4  # more than one, so that switching back to a branch finds its kernels
_HERE = os.path.dirname(os.path.abspath(__file__))


def _source_files() -> list[tuple[str, int, int, int]]:
    """``(path, inode, mtime_ns, size)`` of every Python file of this package, in a fixed order."""
    found = []
    for folder, subfolders, names in os.walk(_HERE):
        subfolders[:] = sorted(name for name in subfolders if name != "__pycache__")
        for name in sorted(names):
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                stat = os.stat(path)
                found.append((path, stat.st_ino, stat.st_mtime_ns, stat.st_size))
    return found


try:
    # stat'ed at import, as the files are loaded (a few microseconds); hashing them waits
    # for the first compile, which a single rotation never makes
    _SOURCES_AT_IMPORT: list[tuple[str, int, int, int]] | None = _source_files()
except OSError:
    _SOURCES_AT_IMPORT = None


@functools.cache
def _cache_key() -> str | None:
    """Hash of this package's source as loaded, or None if the files changed since."""
    import hashlib
    import importlib
    import sys

    import numba

    if not _SOURCES_AT_IMPORT:
        return None
    # no package version: the source it would stand for is hashed whole
    digest = hashlib.sha256(f"numba {numba.__version__} -O{sys.flags.optimize}".encode())
    try:
        for path, *_ in _SOURCES_AT_IMPORT:
            relative = os.path.relpath(path, _HERE)
            # loaded now if not yet: a module loaded later could be a later edit
            module = ".".join([__name__, *os.path.splitext(relative)[0].split(os.sep)])
            importlib.import_module(module.removesuffix(".__init__"))
            with open(path, "rb") as f:
                source = f.read()
            digest.update(f"\0{relative}\0{len(source)}\0".encode())
            digest.update(source)
        if _source_files() != _SOURCES_AT_IMPORT:
            return None
    except Exception:  # unreadable, or a module that fails to load: no key to trust
        return None
    return digest.hexdigest()[:16]


def _cache_roots() -> Iterator[str]:
    """Where this copy's key directories may go, in numba's order of preference."""
    import numba
    from numba.core.caching import _CacheLocator
    from numba.misc.appdirs import AppDirs

    copy = _CacheLocator.get_suitable_cache_subpath(os.path.join(_HERE, "__init__.py"))
    if numba.config.CACHE_DIR:
        yield os.path.join(numba.config.CACHE_DIR, copy)
    yield os.path.join(_HERE, "__pycache__")
    yield os.path.join(AppDirs(appname="numba", appauthor=False).user_cache_dir, copy)


@functools.cache
def _cache_dir() -> str | None:
    """This process's directory of compiled kernels, or None to compile in memory only."""
    import tempfile

    key = _cache_key()
    if key is None:
        return None
    for root in _cache_roots():
        path = os.path.join(root, _KEY_PREFIX + key)
        try:
            os.makedirs(root, exist_ok=True)
            try:
                os.mkdir(path)
                new = True
            except FileExistsError:
                new = False
            # permission bits do not stop root: only a write tells
            tempfile.TemporaryFile(dir=path).close()
            os.utime(path)  # its mtime says when a key was last used
        except OSError:
            continue
        if new:
            _prune(root)
        return path
    return None


def _prune(root: str) -> None:
    """Delete all but the most recently used key directories of ``root``."""
    import re
    import shutil

    pattern = re.compile(re.escape(_KEY_PREFIX) + "[0-9a-f]{16}")
    used = []
    with contextlib.suppress(OSError), os.scandir(root) as entries:
        for entry in entries:
            if pattern.fullmatch(entry.name) and entry.is_dir(follow_symlinks=False):
                used.append((entry.stat(follow_symlinks=False).st_mtime_ns, entry.path))
    for _, path in sorted(used, reverse=True)[_KEYS_KEPT:]:
        # a process still using it only misses the cache, and makes it anew to save
        shutil.rmtree(path, ignore_errors=True)


@functools.cache
def _disk_cache() -> Any:
    """numba's function cache, in :func:`_cache_dir` and stamped with the key; None if none."""
    directory = _cache_dir()
    if directory is None:
        return None
    from numba.core import caching

    stamp = _cache_key()  # not None: the directory is named by it

    class Locator(caching._CacheLocator):
        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno

        def get_cache_path(self) -> str:
            return directory

        def get_source_stamp(self) -> str | None:
            return stamp

        def get_disambiguator(self) -> str:
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            return cls(py_func, py_file)

    class Impl(caching.CompileResultCacheImpl):
        _locator_classes = [Locator]

    class Cache(caching.FunctionCache):
        _impl_class = Impl

        def load_overload(self, sig: Any, target_context: Any) -> Any:
            # numba's own load first refreshes the whole target context, installing every
            # registry of implementations (0.6 s, half of it numba.np.arraymath importing
            # scipy.linalg to probe for BLAS): what compiling needs, and compiling still
            # does it. Machine code loaded from the disk needs only numba's runtime.
            from numba.core.runtime import rtsys

            try:
                rtsys.initialize(target_context)
                with self._guard_against_spurious_io_errors():
                    return self._load_overload(sig, target_context)
            except Exception:  # an entry damaged or deleted meanwhile: compiled afresh
                return None
            return None  # the guard swallowed a spurious I/O error

        def save_overload(self, sig: Any, data: Any) -> None:
            with contextlib.suppress(Exception):  # the code runs from memory all the same
                super().save_overload(sig, data)

    return Cache
