"""How the command reads files: header names as people write them, and the line of every message.

The line numbers expected here are counted by the test from the lines it writes, the
way a text editor numbers them.
"""

from __future__ import annotations

import csv
import os

import numpy as np
import pytest

from orientation import ops

from .test_cli import ENGINES, fails, ok, read_csv, run

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402

Q = [[1.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5], [0.0, 0.0, 0.6, 0.8]]


def write(path: str, lines: list[str]) -> None:
    with open(path, "w", newline="") as f:
        f.write("".join(line + "\n" for line in lines))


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
