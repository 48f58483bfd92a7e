"""How the command reads files: header names as people write them, and the line of every message.

The line numbers expected here are counted by the test from the lines it writes, the
way a text editor numbers them.
"""

from __future__ import annotations

import csv
import os
import subprocess
import time

import numpy as np
import pytest

from orientation import ops

from .test_cli import ENGINES, fails, fed, ok, read_csv, run

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402

Q = [[1.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5], [0.0, 0.0, 0.6, 0.8]]


def write(path: str, lines: list[str], ending: str = "\n", last: bool = True) -> None:
    """``lines``, each ended by ``ending`` (the last one too, if ``last``)."""
    with open(path, "w", newline="") as f:
        f.write(ending.join(lines) + (ending if last else ""))


# -- header names ---------------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("header", ["qw, qx, qy, qz", "QW,QX,QY,QZ", " Qw ,qX,  qy,qz  "])
def test_headers_match_whatever_their_case_and_spaces(tmp_path: object, engine: str, header: str) -> None:
    src, dst = os.path.join(tmp_path, "in.csv"), os.path.join(tmp_path, "out.csv")
    write(src, [header + ", Note"] + [",".join(map(repr, q)) + ",n" for q in Q])
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst, "--csv-engine", engine)
    with open(dst, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == [" Note", "rx", "ry", "rz"]  # the other column as it was spelled
    assert [r[0] for r in rows[1:]] == ["n"] * len(Q)
    got = np.array([[float(v) for v in r[1:]] for r in rows[1:]])
    assert np.array_equal(got, ops.rotvec_from_quat(np.array(Q)))


def test_parquet_column_names_match_the_same_way(tmp_path: object) -> None:
    src, dst = os.path.join(tmp_path, "in.parquet"), os.path.join(tmp_path, "out.npy")
    q = np.array(Q)
    pq.write_table(pa.table({name: q[:, i] for i, name in enumerate(["QW", " qx", "Qy ", "qZ"])}), src)
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst)
    assert np.array_equal(np.load(dst), ops.rotvec_from_quat(q))


@pytest.mark.parametrize("engine", ENGINES)
def test_two_columns_that_both_match_are_an_error(tmp_path: object, engine: str) -> None:
    src, dst = os.path.join(tmp_path, "in.csv"), os.path.join(tmp_path, "out.csv")
    write(src, ["qw,QW,qx,qy,qz", "1,0,0,0,1"])
    err = fails("convert", "--from", "quat", "-i", src, "-o", dst, "--csv-engine", engine)
    assert "'qw'" in err and "'QW'" in err and "--columns" in err
    # --columns naming one exactly settles it
    ok("convert", "--from", "quat", "--to", "rotvec", "--columns", "QW,qx,qy,qz", "-i", src, "-o", dst,
       "--csv-engine", engine)  # fmt: skip
    names, values = read_csv(dst)
    assert names == ["qw", "rx", "ry", "rz"]
    assert values.tolist() == [[1.0] + ops.rotvec_from_quat(np.array([0.0, 0.0, 0.0, 1.0])).tolist()]
    err = fails("convert", "--from", "quat", "--columns", "Qw,qx,qy,qz", "-i", src, "-o", dst, "--csv-engine", engine)
    assert "'qw'" in err and "'QW'" in err


# -- line numbers -----------------------------------------------------------------------------------


class Text:
    """A CSV written line by line that remembers where each record starts, as an editor numbers lines."""

    def __init__(self, header: str) -> None:
        self.lines, self.rows = [header], 0

    def blank(self) -> None:
        self.lines.append("")

    def record(self, *lines: str) -> tuple[int, int]:
        """Add a record (several lines for a quoted field with line breaks); its row and first line."""
        self.rows += 1
        self.lines.extend(lines)
        return self.rows, len(self.lines) - len(lines) + 1

    def save(self, path: str, ending: str = "\n", last: bool = True) -> None:
        write(path, self.lines, ending, last)


def at(place: tuple[int, int]) -> str:
    return f"row {place[0]} (line {place[1]})"


def convert(src: str, *extra: str, stdin: bool = False) -> tuple[int, str]:
    """Exit status and stderr of a conversion of ``src`` (read through a pipe if ``stdin``)."""
    if stdin:
        with open(src, "rb") as f:
            p = run("convert", "--from", "quat", "--to", "rotvec", "-i", "-", "-o", os.devnull, *extra, stdin=f.read())
    else:
        p = run("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", os.devnull, *extra)
    return p.returncode, p.stderr.decode()


READS = [(e, s) for e in ENGINES for s in (False, True)]


@pytest.mark.parametrize("ending, last", [("\n", True), ("\r\n", False)])
@pytest.mark.parametrize("engine, stdin", READS)
def test_a_bad_value_after_blank_lines_and_a_quoted_line_break(
    tmp_path: object, engine: str, stdin: bool, ending: str, last: bool
) -> None:
    src = os.path.join(tmp_path, "in.csv")
    t = Text("id,qw,qx,qy,qz")
    t.record("a,1,0,0,0")
    t.blank()
    t.record('"b', 'c",0.5,0.5,0.5,0.5')
    t.blank()
    nan = t.record("d,1,nan,0,0")
    t.record("e,0,1,0,0")
    t.save(src, ending, last)
    status, err = convert(src, "--csv-engine", engine, stdin=stdin)
    assert status == 2 and f"{at(nan)}: column qx is nan" in err, err


@pytest.mark.parametrize("engine, stdin", READS)
def test_a_short_row_before_a_bad_value(tmp_path: object, engine: str, stdin: bool) -> None:
    src = os.path.join(tmp_path, "in.csv")
    t = Text("qw,qx,qy,qz")
    t.record("1,0,0,0")
    short = t.record("1,2")
    t.blank()
    t.record("1,nan,0,0")
    t.record("0,1,0,0")
    t.save(src)
    status, err = convert(src, "--csv-engine", engine, stdin=stdin)
    assert status == 2 and f"{at(short)}: 2 fields where the header has 4" in err, err
    status, err = convert(src, "--csv-engine", engine, "--skip-invalid", stdin=stdin)
    assert status == 0 and f"skipped 2 invalid rows of 4 (first: {at(short)}: 2 fields" in err, err


@pytest.mark.parametrize("engine, stdin", READS)
def test_a_bad_value_before_a_short_row(tmp_path: object, engine: str, stdin: bool) -> None:
    src = os.path.join(tmp_path, "in.csv")
    t = Text("qw,qx,qy,qz")
    t.blank()
    zero = t.record("0,0,0,0")
    t.record("1,2,3")
    t.record("0,1,0,0")
    t.save(src)
    for extra, status_wanted, text in (((), 2, f"{at(zero)}: quat: "), (("--skip-invalid",), 0, f"(first: {at(zero)}: quat: ")):
        status, err = convert(src, "--csv-engine", engine, *extra, stdin=stdin)
        assert status == status_wanted and text in err, err


@pytest.mark.parametrize("engine, stdin", READS)
def test_lines_far_into_a_file_of_many_blocks(tmp_path: object, engine: str, stdin: bool) -> None:
    """Quoted line breaks, blank lines and short rows all through a file several of pyarrow's blocks long."""
    from orientation.cli.io import BLOCK_BYTES

    src = os.path.join(tmp_path, "in.csv")
    rng = np.random.default_rng(5)
    t, size, short = Text("note,qw,qx,qy,qz"), 0, None
    q = ",".join(map(repr, [0.5, 0.5, 0.5, 0.5]))
    while size < 3 * BLOCK_BYTES:
        kind = rng.integers(0, 40)
        if kind == 0:
            t.blank()
        elif kind == 1:
            t.record('"two', f'lines",{q}')  # some of these straddle a block's end
        elif kind == 2 and short is None and size > BLOCK_BYTES:
            short = t.record("x,1,2")
        else:
            t.record(f"n{t.rows},{q}")
        size += len(t.lines[-1]) + 1
    zero = t.record("z,0,0,0,0")
    t.record(f"last,{q}")
    t.save(src)
    status, err = convert(src, "--csv-engine", engine, stdin=stdin)
    assert status == 2 and f"{at(short)}: 3 fields where the header has 5" in err, err
    status, err = convert(src, "--csv-engine", engine, "--skip-invalid", stdin=stdin)
    assert status == 0 and f"skipped 2 invalid rows of {t.rows} (first: {at(short)}: " in err, err
    write(src, [line for line in t.lines if line != "x,1,2"])  # one row and one line fewer before the zero
    status, err = convert(src, "--csv-engine", engine, stdin=stdin)
    assert status == 2 and f"{at((zero[0] - 1, zero[1] - 1))}: quat: " in err, err


@pytest.mark.parametrize("engine", ENGINES)
def test_text_that_is_not_utf8_is_placed(tmp_path: object, engine: str) -> None:
    src = os.path.join(tmp_path, "in.csv")
    with open(src, "wb") as f:
        f.write(b'id,qw,qx,qy,qz\n1,1,0,0,0\n\n"a\xff",1,0,0,0\n')
    err = fails("convert", "--from", "quat", "-i", src, "-o", os.devnull, "--csv-engine", engine)
    assert "line 4 (byte 0xff): not UTF-8 text" in err
    with open(src, "wb") as f:
        f.write(b"i\xe9,qw,qx,qy,qz\n1,1,0,0,0\n")
    err = fails("convert", "--from", "quat", "-i", src, "-o", os.devnull, "--csv-engine", engine)
    assert "line 1 (byte 0xe9): the header is not UTF-8 text" in err


def test_gimbal_lock_errors_name_the_line(tmp_path: object) -> None:
    src = os.path.join(tmp_path, "e.csv")
    t = Text("ZYX_1,ZYX_2,ZYX_3")
    t.record("10,20,30")
    t.blank()
    t.record("1,2")
    locked = t.record("10,90,30")
    t.save(src)
    err = fails("convert", "--from", "euler:ZYX", "--degrees", "--to", "euler:ZYX", "-i", src, "-o", os.devnull,
                "--gimbal", "error", "--skip-invalid")  # fmt: skip
    assert f"{at(locked)}: at gimbal lock" in err


def test_an_error_while_a_pipe_is_still_open() -> None:
    """The next block is being awaited from a pipe that stays open: the error still ends the run cleanly."""
    from orientation.cli.io import BLOCK_BYTES

    body = b"qw,qx,qy,qz\n1,nan,0,0\n" + b"0.5,0.5,0.5,0.5\n" * (2 * BLOCK_BYTES // 16)
    with fed(["convert", "--from", "quat", "-i", "-", "-o", os.devnull], body) as proc:
        status = proc.wait(timeout=60)  # the pipe is not closed before the command ends
        err = proc.stderr.read().decode()
    assert status == 2 and err == "orientation: error: -: row 1 (line 2): column qx is nan: expected a finite number\n"


def test_rows_from_a_pipe_come_out_while_it_is_still_open() -> None:
    """A block is converted once it has arrived, not once more blocks have: output keeps up with a slow pipe."""
    from orientation.cli.io import BLOCK_BYTES

    body = b"qw,qx,qy,qz\n" + b"0.5,0.5,0.5,0.5\n" * (BLOCK_BYTES // 16 + 1000)
    with fed(["convert", "--from", "quat", "--to", "rotvec", "-i", "-", "-o", "-"], body, subprocess.PIPE) as proc:
        os.set_blocking(proc.stdout.fileno(), False)
        deadline, out = time.monotonic() + 60, b""
        while time.monotonic() < deadline and out.count(b"\n") < 1000 and proc.poll() is None:
            out += proc.stdout.read() or b""
            time.sleep(0.01)
        assert proc.poll() is None  # still waiting for the rest of its input
    lines = out.decode().splitlines()
    assert len(lines) >= 1000 and lines[0] == "rx,ry,rz"
    assert [float(v) for v in lines[1].split(",")] == ops.rotvec_from_quat(np.full((1, 4), 0.5))[0].tolist()
