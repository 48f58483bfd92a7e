"""A newcomer's first steps: what ``make demo``, ``make test``, ``make bench`` and ``make docs`` install and show.

``make -n -B`` prints every command a target would run, without running one.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTRAS = {"demo": None, "test": "test", "bench": "bench", "docs": "docs"}


def planned(target: str) -> list[str]:
    """The commands ``make TARGET`` would run in a fresh clone."""
    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    p = subprocess.run(["make", "-n", "-B", target], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    return p.stdout.splitlines()


@pytest.mark.parametrize("target", sorted(EXTRAS))
def test_each_target_installs_only_its_extras_into_the_one_venv(target: str) -> None:
    plan = planned(target)
    installs = [line for line in plan if " -m pip install " in line]
    if target == "bench":
        # the tensor peers (roma, kornia, jaxlie), installed only where torch is, beside it
        peers = [line for line in installs if "-e '.[tensor-bench]'" in line]
        assert len(peers) == 1 and any('-c "import torch"' in line for line in plan), plan
        installs = [line for line in installs if line not in peers]
    assert len(installs) == 1, installs
    assert installs[0].startswith(".venv/bin/python -m pip install ")
    spec = re.search(r"-e '([^']*)'", installs[0]).group(1)
    wanted = EXTRAS[target]
    assert spec == (f".[{wanted}]" if wanted else ".")


def test_the_runtime_alone_runs_the_demo() -> None:
    """What ``make demo`` runs needs none of the test or bench extras."""
    blocked = ["pyarrow", "scipy", "pytest", "hypothesis", "mpmath", "mujoco", "pybullet", "panda3d"]
    code = (
        "import sys; sys.modules.update(dict.fromkeys(%r))\n"
        "from orientation.__main__ import main\n"
        "assert main([]) == 0\n"
        "assert main(['convert', '--from', 'euler:ZYX', '--degrees', '30', '20', '10', '--to', 'quat,matrix']) == 0\n"
    ) % blocked
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "quat (qw, qx, qy, qz)" in p.stdout and "Round trips" in p.stdout


def test_the_demo_shows_a_call_of_the_command_where_it_is_installed() -> None:
    calls = [line for line in planned("demo") if line.startswith(".venv/bin/orientation ")]
    assert calls and " convert " in calls[0]


def test_the_quick_start_says_where_the_command_lives() -> None:
    with open(os.path.join(ROOT, "README.md")) as f:
        readme = f.read()
    quick = readme.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    assert ".venv/bin/orientation" in quick and "source .venv/bin/activate" in quick
    for target, extras in EXTRAS.items():
        line = next(line for line in quick.splitlines() if line.startswith(f"make {target}"))
        assert (extras or "package alone") in line, line
