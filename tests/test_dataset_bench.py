"""The dataset benchmark as a smoke test: a tiny dataset through every contender (no timing asserted)."""

from __future__ import annotations

import pytest

pytest.importorskip("distributed", reason="the dataset benchmark needs the 'dask' extra")
pytest.importorskip("polars", reason="the dataset benchmark needs the 'polars' extra")

from benchmarks import dataset_bench  # noqa: E402


def test_every_contender_runs(capsys):
    dataset_bench.main(["--rows", "3000", "--files", "3", "--polars-rows", "2000"])
    out = capsys.readouterr().out
    for name in ("pyarrow read+write", "convert --engine local", "convert --engine dask (2 workers)", "orientation.to_euler", "by hand"):
        assert name in out
    assert "dataset 3,000 rows" in out
