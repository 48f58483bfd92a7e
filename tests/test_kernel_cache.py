"""The kernels' disk cache: an edit anywhere in the kernels' source reaches the compiled code,
and a process that can write no cache still computes, silently.

The tests copy the package to a temporary folder, add a kernel in one new file of
``_kernels/`` and the scalar function it calls in another (numba stamps a cache entry with
the file of its own function only, which is how an edit to a callee used to be missed),
and run the copy in fresh processes: the cheapest kernel that crosses files, about a
second per process.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np

import orientation

PACKAGE = Path(orientation.__file__).parent
X = [0.25, -3.0, 1e300]

CALLEE = '''from . import scalar


@scalar
def bump(x):
    return x + {step}
'''

LOOP = '''from . import kernel
from .probe_callee import bump


@kernel
def bump_rows(x, out):
    for i in range(x.shape[0]):
        out[i] = bump(x[i])
'''

RUN = f'''
import json
import numpy as np
import orientation
from orientation._kernels import probe_loop
x = np.array({X!r})
out = np.empty_like(x)
probe_loop.bump_rows(x, out)
stats = probe_loop.bump_rows.compiled().stats
print(json.dumps({{"package": orientation.__file__, "out": out.tolist(),
                  "hits": sum(stats.cache_hits.values()), "cache": stats.cache_path}}))
'''


def _copy(root: Path, step: str = "1.0") -> Path:
    """A copy of the package under ``root``, with the probe kernel calling ``x + step``; its ``_kernels``."""
    shutil.copytree(PACKAGE, root / "orientation", ignore=shutil.ignore_patterns("__pycache__"))
    kernels = root / "orientation" / "_kernels"
    (kernels / "probe_loop.py").write_text(LOOP)
    (kernels / "probe_callee.py").write_text(CALLEE.format(step=step))
    return kernels


def _env(root: Path, home: Path, **numba: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_") and k != "PYTHONPATH"}
    env.update(
        PYTHONPATH=str(root), PYTHONDONTWRITEBYTECODE="1", HOME=str(home), XDG_CACHE_HOME=str(home / "cache"),
        ORIENTATION_INTERPRETED_ELEMENTS="0",  # the probe's tiny arrays compiled, not interpreted
    )  # fmt: skip
    env.update({f"NUMBA_{k}": v for k, v in numba.items()})
    return env


def _run(root: Path, env: dict[str, str], script: str = RUN) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", script], env=env, cwd=root, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0 and done.stderr == "", done.stderr
    result = json.loads(done.stdout)
    assert Path(result["package"]).parent == root / "orientation"  # the copy ran, not the checkout
    return result


def _bumped(step: float) -> list[float]:
    return (np.array(X) + step).tolist()


def test_an_edited_callee_in_another_file_reaches_the_kernel(tmp_path):
    # a checkout: nothing configured, so the cache goes beside the source
    kernels = _copy(tmp_path)
    env = _env(tmp_path, tmp_path / "home")
    first = _run(tmp_path, env)
    assert first["out"] == _bumped(1.0) and first["hits"] == 0
    assert Path(first["cache"]).parent == kernels / "__pycache__"
    again = _run(tmp_path, env)
    assert again["out"] == _bumped(1.0) and again["hits"] == 1  # the cache is used...

    (kernels / "probe_callee.py").write_text(CALLEE.format(step="2.0"))  # same size
    edited = _run(tmp_path, env)
    assert edited["out"] == _bumped(2.0) and edited["hits"] == 0  # ...and not when stale
    assert edited["cache"] != first["cache"]


def test_an_edit_before_the_first_compile_keeps_the_process_off_the_disk(tmp_path):
    kernels = _copy(tmp_path)
    edit_then_run = RUN.replace(
        "x = ", f"open({str(kernels / 'probe_callee.py')!r}, 'w').write({CALLEE.format(step='2.0')!r})\nx = "
    )
    during = _run(tmp_path, _env(tmp_path, tmp_path / "home"), edit_then_run)
    assert during["out"] == _bumped(1.0)  # the code this process loaded...
    assert during["cache"] is None  # ...is not the source on disk any more: memory only


def test_an_edit_after_the_first_compile_is_cached_under_its_own_key(tmp_path):
    # the key is settled at the first compile: every kernel module is loaded then, so one
    # that would have been loaded only later, after an edit, cannot be saved under that key
    kernels = _copy(tmp_path)
    env = _env(tmp_path, tmp_path / "home")
    key_then_edit = (
        "import orientation._kernels\n"
        "orientation._kernels._cache_dir()\n"
        f"open({str(kernels / 'probe_callee.py')!r}, 'w').write({CALLEE.format(step='2.0')!r})\n"
    ) + RUN
    during = _run(tmp_path, env, key_then_edit)
    assert during["out"] == _bumped(1.0) and during["cache"] is not None
    after = _run(tmp_path, env)
    assert after["out"] == _bumped(2.0) and after["hits"] == 0
    (kernels / "probe_callee.py").write_text(CALLEE.format(step="1.0"))
    back = _run(tmp_path, env)
    assert (back["out"], back["hits"], back["cache"]) == (_bumped(1.0), 1, during["cache"])


def test_an_entry_that_cannot_be_read_or_saved_is_compiled_in_memory(tmp_path):
    kernels = _copy(tmp_path)
    env = _env(tmp_path, tmp_path / "home")
    first = _run(tmp_path, env)
    indexes = sorted(Path(first["cache"]).glob("*.nbi"))
    assert len(indexes) == 2  # the kernel's and its callee's
    for index in indexes:  # a folder in place of each index: neither read nor replaced, even by root
        index.unlink()
        index.mkdir()
    damaged = _run(tmp_path, env)
    assert (damaged["out"], damaged["hits"], damaged["cache"]) == (_bumped(1.0), 0, first["cache"])


def test_copies_of_different_source_sharing_one_cache_directory_run_their_own(tmp_path):
    shared = tmp_path / "numba-cache"
    one, two = tmp_path / "one", tmp_path / "two"
    _copy(one, "1.0")
    _copy(two, "2.0")
    env_one = _env(one, tmp_path / "home", CACHE_DIR=str(shared))
    env_two = _env(two, tmp_path / "home", CACHE_DIR=str(shared))
    a, b = _run(one, env_one), _run(two, env_two)
    assert (a["out"], a["hits"]) == (_bumped(1.0), 0)
    assert (b["out"], b["hits"]) == (_bumped(2.0), 0)
    for result in (a, b):  # a user's NUMBA_CACHE_DIR holds the keyed directories
        assert Path(result["cache"]).parent.parent == shared


def test_an_upgrade_in_place_runs_the_new_kernels(tmp_path):
    # an installed wheel: the package folder is not writable (a file where numba would make
    # __pycache__ stops root too), so the cache goes to the user's; the upgrade replaces the
    # folder's files by others of the same names, sizes and times
    def install(step: str) -> None:
        shutil.rmtree(tmp_path / "orientation", ignore_errors=True)
        kernels = _copy(tmp_path, step)
        (kernels / "__pycache__").write_text("")
        for path in kernels.iterdir():
            os.utime(path, ns=(1_700_000_000 * 10**9, 1_700_000_000 * 10**9))

    env = _env(tmp_path, tmp_path / "home")
    install("1.0")
    old = _run(tmp_path, env)
    assert old["out"] == _bumped(1.0) and old["hits"] == 0
    assert Path(old["cache"]).is_relative_to(tmp_path / "home" / "cache" / "numba")
    install("2.0")
    new = _run(tmp_path, env)
    assert new["out"] == _bumped(2.0) and new["hits"] == 0


def _tree(root: Path) -> list[tuple[str, bytes]]:
    return sorted((str(p.relative_to(root)), p.read_bytes() if p.is_file() else b"") for p in root.rglob("*"))


def _writable(root: Path, on: bool) -> None:
    for path in [root, *root.rglob("*")]:
        mode = path.stat().st_mode
        path.chmod(mode | stat.S_IWUSR if on else mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def test_with_no_writable_cache_kernels_compile_in_memory_silently(tmp_path):
    from scipy.spatial.transform import Rotation as ScipyRotation

    kernels = _copy(tmp_path)
    # unwritable for root too: paths under a file, and a file where __pycache__ would go
    (kernels / "__pycache__").write_text("")
    nowhere = Path(os.devnull)
    env = _env(tmp_path, nowhere / "home", CACHE_DIR=str(nowhere / "numba"))
    q = np.random.default_rng(7).standard_normal((5, 4))
    script = RUN + (
        "from orientation import Rotation\n"  # a kernel of the library as well: the failure
        f"print(json.dumps(Rotation.from_quat(np.array({q.tolist()!r})).as_matrix().tolist()))\n"
    )
    before = _tree(tmp_path)
    _writable(tmp_path, False)
    try:
        done = subprocess.run(
            [sys.executable, "-c", script],
            env=env, cwd=tmp_path, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
    finally:
        _writable(tmp_path, True)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    probe, matrices = map(json.loads, done.stdout.splitlines())
    assert probe["out"] == _bumped(1.0) and probe["cache"] is None
    expected = ScipyRotation.from_quat(q, scalar_first=True).as_matrix()
    np.testing.assert_allclose(matrices, expected, rtol=0, atol=8 * np.finfo(np.float64).eps)
    assert _tree(tmp_path) == before  # nothing written anywhere in the package


def test_a_new_key_deletes_all_but_the_most_recently_used(tmp_path):
    kernels = _copy(tmp_path)
    root = kernels / "__pycache__"
    root.mkdir()
    keys = [root / f"kernels-{i:016x}" for i in range(6)]
    for i, path in enumerate(keys):
        path.mkdir()
        (path / "entry.nbi").write_text("")
        os.utime(path, (1e9 + i, 1e9 + i))
    strangers = [root / "kernels-not-a-key", root / "kernels-00000000000000000", root / "trig.cpython-311.pyc"]
    for path in strangers[:2]:
        path.mkdir()
    strangers[2].write_text("")
    script = "import json, orientation, orientation._kernels as k\n"
    script += "print(json.dumps({'package': orientation.__file__, 'dir': k._cache_dir()}))"
    made = Path(_run(tmp_path, _env(tmp_path, tmp_path / "home"), script)["dir"])
    assert made.parent == root and made not in keys
    assert sorted(p for p in root.iterdir() if p not in strangers) == sorted([made, *keys[-3:]])
    assert all(p.exists() for p in strangers)


def test_kernels_read_only_the_files_their_cache_key_hashes():
    # the key hashes the files of _kernels/: a constant a kernel imported from elsewhere in
    # the package would be frozen into compiled code that an edit to it does not refresh.
    # The exceptions, both from the C extension and held by no compiled code: exact.py takes
    # libm's fma for interpreted calls only (compiled kernels emit the instruction), and
    # __init__.py the C row loops, which a kernel's call runs instead of the compiled code.
    for path in sorted((PACKAGE / "_kernels").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 2 and node.module == "_single":
                assert path.name in ("exact.py", "__init__.py"), f"{path.name} imports from the C extension"
                continue
            if isinstance(node, ast.ImportFrom):
                assert node.level <= 1 and (node.level == 1 or node.module.split(".")[0] != "orientation"), (
                    f"{path.name} imports from outside _kernels: from {'.' * node.level}{node.module or ''}"
                )
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    assert alias.name.split(".")[0] != "orientation", f"{path.name} imports {alias.name}"
