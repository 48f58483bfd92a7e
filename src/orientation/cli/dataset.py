"""``orientation convert`` on a dataset: a directory or glob of Parquet and CSV files in, a
Parquet dataset out, one output part per input file, on this machine or on a Dask cluster.

Nothing is lost and nothing is written twice:

* a part is written to a temporary file in the output directory and renamed over its name
  only once it is complete, so a part is either there whole or not at all;
* its Parquet footer holds its row count, a checksum of the converted columns (BLAKE2b of
  their float64 values), the conversion asked for and the size and time of its input;
* a re-run skips every part whose footer says the same conversion of the same input and
  whose rows and checksum verify, and redoes the others;
* a part is a pure function of its input file, so a task rerun after a worker process
  died (Dask reschedules it) writes the same bytes: the result is the single-machine one.

Both engines run the same function on each part (:func:`convert_part`): ``local`` one part
after another in this process, ``dask`` as one task per part on a ``distributed`` cluster
(a local one of worker processes, or the one at ``--scheduler ADDRESS``, whose workers must
all read the input and write the output directory at the same paths).
"""

from __future__ import annotations

import glob
import os
import sys
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .._arrow_numpy import numbers
from .errors import InputError
from .io import is_dataset

__all__ = ["is_dataset", "dataset_command", "convert_part", "Job", "parts"]

_META = b"orientation.part"
_BATCH = 1 << 20  # rows read and converted at a time: peak memory bounded by this, not the part


@dataclass(frozen=True)
class Job:
    """The conversion of every part, as plain values (pickled to the workers)."""

    source: str
    targets: tuple[str, ...]
    degrees: bool | None
    precision: int | None
    gimbal: str
    gimbal_column: str | None
    columns: tuple[str, ...] | None
    input_format: str | None

    def plan(self) -> Any:
        from .pipeline import Plan
        from .representations import lookup

        return Plan(
            lookup(self.source), [lookup(t) for t in self.targets], degrees=self.degrees, precision=self.precision,
            gimbal=self.gimbal, gimbal_column=self.gimbal_column,
        )  # fmt: skip


def parts(pattern: str, output: str) -> list[tuple[str, str]]:
    """``(input file, output part)`` of every Parquet and CSV file of a directory (recursively) or glob."""
    from .io import FORMATS

    if os.path.isdir(pattern):
        root = pattern
        found = [os.path.join(d, n) for d, _, names in os.walk(pattern) for n in names]
    else:
        root = pattern[: min((pattern.index(c) for c in "*?[" if c in pattern), default=len(pattern))]
        root = root if root.endswith(os.sep) else os.path.dirname(root)
        found = glob.glob(pattern, recursive=True)
    files = sorted(f for f in found if os.path.isfile(f) and FORMATS.get(os.path.splitext(f)[1].lower()) in ("csv", "parquet"))
    if not files:
        raise InputError(f"{pattern}: no Parquet or CSV files there")
    out = []
    for f in files:
        relative = os.path.splitext(os.path.relpath(f, root or "."))[0]
        out.append((f, os.path.join(output, relative + ".parquet")))
    names = [o for _, o in out]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"two input files would write the same part {twice[0]} (a .csv and a .parquet of one name?)")
    return out


def _identity(path: str, job: Job) -> dict[str, Any]:
    import json

    st = os.stat(path)
    identity = {"job": asdict(job), "input": os.path.abspath(path), "size": st.st_size, "mtime_ns": st.st_mtime_ns}
    return json.loads(json.dumps(identity))  # as a footer gives it back: tuples as lists


def _batches(path: str, job: Job, cols: list[str]) -> tuple[Any, Any]:
    """The schema and an iterator of record batches of one input file.

    A CSV file's other columns pass through as the text they are (as the single-file
    command keeps them), its orientation columns are read as float64."""
    from .io import file_format

    fmt = file_format(path, job.input_format)
    if fmt == "parquet":
        import pyarrow.parquet as pq

        f = pq.ParquetFile(path)
        return f.schema_arrow, f.iter_batches(batch_size=_BATCH)
    import pyarrow as pa
    import pyarrow.csv as pcsv

    with pcsv.open_csv(path, read_options=pcsv.ReadOptions(block_size=1 << 16)) as header:
        names = header.schema.names
    where = set(_find(header.schema, cols, path))
    types = {n: (pa.float64() if i in where else pa.string()) for i, n in enumerate(names)}
    reader = pcsv.open_csv(
        path, read_options=pcsv.ReadOptions(block_size=64 << 20), convert_options=pcsv.ConvertOptions(column_types=types)
    )
    return reader.schema, iter(reader)


def _find(schema: Any, names: list[str], path: str) -> list[int]:
    """Indices of the columns ``names``, matched whatever their case (as one file is)."""
    keys = [n.strip().casefold() for n in schema.names]
    found = []
    for n in names:
        k = n.strip().casefold()
        if k not in keys:
            raise InputError(f"{path}: no column {n!r}; it has {', '.join(schema.names)} (name them with --columns)")
        found.append(keys.index(k))
    return found


def _digest() -> Any:
    import hashlib

    return hashlib.blake2b(digest_size=16)


def _update(digest: Any, columns: list[np.ndarray]) -> None:
    for c in columns:
        digest.update(memoryview(np.ascontiguousarray(c, dtype=np.float64)))  # no copy of a contiguous column


def verified(part: str, identity: dict[str, Any], names: list[str]) -> bool:
    """Whether ``part`` is a complete result of ``identity``: its footer says so and its rows
    and checksum verify."""
    import json

    import pyarrow.parquet as pq

    try:
        f = pq.ParquetFile(part)
        meta = json.loads((f.metadata.metadata or {}).get(_META, b"null"))
        if not meta or meta["identity"] != identity or f.metadata.num_rows != meta["rows"]:
            return False
        digest = _digest()
        for batch in f.iter_batches(batch_size=_BATCH, columns=names):
            _update(digest, [numbers(c) for c in batch.columns])
        return digest.hexdigest() == meta["checksum"]
    except Exception:  # unreadable, truncated, another file of that name: not complete
        return False


def convert_part(path: str, part: str, job: Job, resume: bool = True) -> dict[str, Any]:
    """Convert one input file into one output part, atomically; skip it if already complete.

    Returns ``{"part", "rows", "skipped", "locked"}``. InputError naming the file and row
    at the first bad row.
    """
    import json
    import uuid

    import pyarrow as pa
    import pyarrow.parquet as pq

    from .pipeline import _outputs
    from .representations import lookup

    plan = job.plan()
    identity = _identity(path, job)
    names = plan.columns()
    if resume and verified(part, identity, names):
        return {"part": part, "rows": pq.ParquetFile(part).metadata.num_rows, "skipped": True, "locked": {}}
    source = plan.source
    cols = list(job.columns or source.columns)
    if len(cols) != source.width:
        raise InputError(f"--columns: {source.name} takes {source.width} columns ({', '.join(source.columns)}), got {len(cols)}")
    schema, batches = _batches(path, job, cols)
    where = _find(schema, cols, path)
    rest = [i for i in range(len(schema.names)) if i not in where]
    clash = sorted({schema.names[i] for i in rest} & set(names + plan.flags()))
    if clash:
        raise InputError(f"output column {clash[0]!r} is also a column of {path}; rename it or use --columns")
    deg = source.degrees(plan.degrees)
    os.makedirs(os.path.dirname(part) or ".", exist_ok=True)
    tmp = f"{part}.tmp-{uuid.uuid4().hex}"
    writer, rows, digest, locked = None, 0, _digest(), {n: 0 for n in (t.name for t in plan.targets if t.gimbal)}
    from ..arrow import BadRowError, convert_rows

    try:
        for batch in batches:
            values = np.column_stack([numbers(batch.column(i)) for i in where]).astype(np.float64, copy=False)
            try:
                q = convert_rows(values, source, lookup("quat"), degrees=deg)
            except BadRowError as exc:
                raise InputError(f"{path}: row {rows + exc.row + 1}: {exc.reason}") from None
            outs, locks = _outputs(plan, q)
            any_lock = np.zeros(len(q), dtype=bool)
            for name, mask in locks.items():
                locked[name] += int(np.count_nonzero(mask))
                any_lock |= mask
            if plan.gimbal == "error" and any_lock.any():
                raise InputError(f"{path}: row {rows + int(np.flatnonzero(any_lock)[0]) + 1}: at gimbal lock (--gimbal error)")
            columns = [c for a in outs for c in np.ascontiguousarray(a.reshape(len(q), -1).T)]
            _update(digest, columns)
            arrays = [batch.column(i) for i in rest] + [pa.array(c) for c in columns]
            fields = [schema.field(i) for i in rest] + [pa.field(n, pa.float64()) for n in names]
            if plan.gimbal_column:
                arrays.append(pa.array(any_lock.astype(np.uint8)))
                fields.append(pa.field(plan.gimbal_column, pa.uint8()))
            out = pa.record_batch(arrays, schema=pa.schema(fields))
            if writer is None:
                writer = pq.ParquetWriter(tmp, out.schema)
            writer.write_batch(out)
            rows += len(q)
        if writer is None:  # an empty input: an empty part of the right columns
            fields = [schema.field(i) for i in rest] + [pa.field(n, pa.float64()) for n in names]
            writer = pq.ParquetWriter(tmp, pa.schema(fields))
        meta = {"identity": identity, "rows": rows, "checksum": digest.hexdigest()}
        writer.add_key_value_metadata({_META: json.dumps(meta)})
        writer.close()
        writer = None
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, part)
    except BaseException:
        if writer is not None:
            writer.close()
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return {"part": part, "rows": rows, "skipped": False, "locked": locked}


def _client(scheduler: str | None) -> tuple[Any, Any]:
    try:
        import distributed
    except ImportError:
        raise InputError("--engine dask needs dask and distributed: pip install 'orientation[dask]'") from None
    if scheduler:
        return distributed.Client(scheduler), None
    cluster = distributed.LocalCluster(
        n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    return distributed.Client(cluster), cluster


def run(todo: list[tuple[str, str]], job: Job, engine: str, scheduler: str | None) -> list[dict[str, Any]]:
    """Every part converted (or verified) by ``engine``; results in the order of ``todo``."""
    if engine == "local":
        return [convert_part(i, o, job) for i, o in todo]
    client, cluster = _client(scheduler)
    try:
        futures = client.map(convert_part, [i for i, _ in todo], [o for _, o in todo], job=job, pure=False)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _clean(output: str) -> None:
    """Temporary files left by a process that died while writing a part."""
    for d, _, names in os.walk(output):
        for n in names:
            if ".parquet.tmp-" in n:
                os.remove(os.path.join(d, n))


def dataset_command(values: tuple[str, ...], **o: Any) -> None:
    """``orientation convert -i DIR|GLOB -o DIR [--engine local|dask] [--scheduler ADDRESS]``."""
    from .io import need_arrow

    need_arrow("converting a dataset")
    if values:
        raise InputError(f"got numbers on the command line ({' '.join(values)}) and --input; give one or the other")
    for flag, what in (("in_place", "--in-place"), ("skip_invalid", "--skip-invalid")):
        if o.get(flag):
            raise InputError(f"{what} is not available when converting a dataset")
    if o.get("output_format") not in (None, "parquet"):
        raise InputError(f"a dataset is written as Parquet; got --output-format {o['output_format']}")
    out = o.get("output_path")
    if not out or out == "-" or os.path.isfile(out):
        raise InputError(f"converting a dataset writes a directory of Parquet parts: give -o DIR, got {out or 'none'}")
    if o.get("scheduler") and o.get("engine") != "dask":
        raise InputError("--scheduler is the address of a Dask scheduler: use it with --engine dask")
    from .representations import lookup, parse_list

    source = lookup(o["source"])
    targets = parse_list(o["targets"])
    if o["keep_input"]:
        targets = [source] + [t for t in targets if t.name != source.name]
    names = [t.name for t in targets]
    job = Job(
        source.name, tuple(names), o["degrees"], o["precision"], o["gimbal"], o["gimbal_column"],
        tuple(c.strip() for c in o["columns"].split(",")) if o["columns"] else None, o["input_format"],
    )  # fmt: skip
    columns = [c for t in targets for c in t.columns]
    if len(set(columns)) != len(columns):
        raise InputError(f"the output would name a column twice: {','.join(columns)}")
    todo = parts(o["input_path"], out)
    os.makedirs(out, exist_ok=True)
    _clean(out)
    done = run(todo, job, o.get("engine") or "local", o.get("scheduler"))
    _clean(out)
    if not o["quiet"]:
        rows = sum(d["rows"] for d in done)
        skipped = sum(d["skipped"] for d in done)
        sys.stderr.write(
            f"orientation: {len(done)} parts, {rows} rows in {out}"
            + (f" ({skipped} parts already complete, verified and kept)" if skipped else "")
            + "\n"
        )
        for name in {n for d in done for n in d["locked"]}:
            n = sum(d["locked"].get(name, 0) for d in done)
            if n and o["gimbal"] == "warn":
                sys.stderr.write(f"orientation: warning: {n} of {rows} rows are at gimbal lock for {name}; --gimbal ignore silences this\n")
