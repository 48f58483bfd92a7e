"""The bodies of the commands, kept apart from the argument declarations in ``__init__``."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from . import io, writers
from .errors import InputError
from .pipeline import Plan, Report, convert_values, parse_numbers, run
from .representations import Representation, lookup, parse_list

__all__ = ["convert_command", "show_command", "interpolate_command"]


def _text(x: float) -> str:
    return repr(float(x))


def _print_values(plan: Plan, outs: list[np.ndarray], locked: dict[str, bool]) -> None:
    for t, a in zip(plan.targets, outs):
        label = f"{t.name} ({', '.join(t.columns)})"
        if t.shape == (3, 3):
            rows = a.reshape(3, 3)
            print(f"{label}:")
            for row in rows:
                print("  " + " ".join(_text(v) for v in row))
        else:
            note = "  (gimbal lock)" if locked.get(t.name) else ""
            print(f"{label}: {' '.join(_text(v) for v in a)}{note}")


def _warn(report: Report, plan: Plan, quiet: bool) -> None:
    for line in report.messages(plan):
        if not quiet or not line.startswith("warning"):
            sys.stderr.write(f"orientation: {line}\n")


def _progress(reader: Any, quiet: bool) -> Any:
    """A tqdm bar on stderr for files that take more than a moment; off in pipes and with --quiet."""
    if quiet or not sys.stderr.isatty() or reader.total is None:
        return None
    from tqdm import tqdm

    return tqdm(
        total=reader.total, unit=reader.unit, unit_scale=True, delay=1.0, file=sys.stderr,
        desc="converting", leave=False,
    )  # fmt: skip


def _write_rows(
    path: str, fmt: str | None, names: list[str], columns: list[np.ndarray], tail: tuple[int, ...]
) -> None:
    """A small table (one row of values, or an interpolation) to a file or stdout."""
    fmt = io.file_format(path, fmt, "--output-format")
    sink = writers.Sink(path, streamable=fmt != "npy")
    writer = None
    try:
        writer = writers.open_writer(sink, fmt, [], names, [], tail, "auto")
        writer.write(None, columns)
        writer.close()
        sink.commit()
    except BaseException:
        if writer is not None:
            writer.abort()
        sink.abort()
        raise


def convert_command(values: tuple[str, ...], **o: Any) -> None:
    source = lookup(o["source"])
    targets = parse_list(o["targets"])
    if o["keep_input"]:
        targets = [source] + [t for t in targets if t.name != source.name]
    plan = Plan(
        source, targets, degrees=o["degrees"], precision=o["precision"], gimbal=o["gimbal"],
        gimbal_column=o["gimbal_column"], skip_invalid=o["skip_invalid"],
    )  # fmt: skip
    names = plan.columns()
    if len(set(names)) != len(names):
        raise InputError(f"the output would name a column twice: {','.join(names)}")
    if o["input_path"] is None:
        if o["in_place"]:
            raise InputError("--in-place replaces the input file: give -i FILE")
        if not values:
            raise InputError(f"give the {source.width} numbers of {source.name} on the command line, or --input FILE")
        outs, locked = convert_values(plan, parse_numbers(values, source))
        if o["output_path"]:
            flat = [a.reshape(1, -1)[:, j] for a in outs for j in range(a.reshape(1, -1).shape[1])]
            _write_rows(o["output_path"], o["output_format"], names, flat, _tail(plan))
        else:
            _print_values(plan, outs, locked)
        return
    if values:
        raise InputError(f"got numbers on the command line ({' '.join(values)}) and --input; give one or the other")
    _convert_file(plan, o)


def _tail(plan: Plan) -> tuple[int, ...]:
    if len(plan.targets) == 1 and not plan.gimbal_column:
        return plan.targets[0].shape
    return (len(plan.columns()) + len(plan.flags()),)


def _convert_file(plan: Plan, o: Any) -> None:
    in_path, out_path = o["input_path"], o["output_path"] or "-"
    if o["in_place"]:
        if in_path == "-":
            raise InputError("--in-place replaces the input file; standard input is none: give -i FILE")
        out_path = o["output_path"] or in_path
    in_fmt = io.file_format(in_path, o["input_format"])
    out_fmt = io.file_format(out_path, o["output_format"], "--output-format")
    names = [c.strip() for c in o["columns"].split(",")] if o["columns"] else None
    reader = io.open_reader(in_path, in_fmt, plan.source, names, o["csv_engine"])
    writer, sink, bar = None, None, None
    try:
        out_names = plan.columns()
        rest = list(zip(reader.rest_names, getattr(reader, "rest_types", [None] * len(reader.rest_names))))
        clash = sorted(set(reader.rest_names) & set(out_names + plan.flags()))
        if clash and out_fmt != "npy":
            raise InputError(f"output column {clash[0]!r} is also a column of the input; rename it or use --columns")
        sink = writers.Sink(out_path, streamable=out_fmt != "npy", source=reader.stat, in_place=o["in_place"])
        if rest and out_fmt == "npy" and not o["quiet"]:
            sys.stderr.write(f"orientation: .npy holds numbers only; dropping the columns {','.join(reader.rest_names)}\n")
        bar = _progress(reader, o["quiet"])
        writer = writers.open_writer(sink, out_fmt, rest, out_names, plan.flags(), _tail(plan), o["csv_engine"])
        cols = names or _input_columns(reader, plan.source)
        report = run(reader, writer, plan, cols, (lambda n: bar.update(n - bar.n)) if bar else None)
        writer.close()
        sink.commit()
    except BaseException:
        if writer is not None:
            writer.abort()
        if sink is not None:
            sink.abort()
        raise
    finally:
        if bar is not None:
            bar.close()
        reader.close()
    _warn(report, plan, o["quiet"])


def _input_columns(reader: Any, rep: Representation) -> list[str]:
    return list(getattr(reader, "names", rep.columns))


def show_command(values: tuple[str, ...], source: str, degrees: bool | None, precision: int | None) -> None:
    from .show import sample, show

    rep = lookup(source)
    if values:
        try:
            q = rep.to_quat(parse_numbers(values, rep), rep.degrees(degrees))
        except ValueError as exc:
            raise InputError(f"{rep.name}: {exc}") from None
    else:
        q, rep = sample(), lookup("axis-angle")
    print(show(q, rep, 6 if precision is None else precision))


def interpolate_command(start: str, end: str, **o: Any) -> None:
    from .. import euler, interpolation

    source = lookup(o["source"])
    targets = parse_list(o["targets"]) if o["targets"] else [source]
    plan = Plan(source, targets, degrees=o["degrees"], precision=o["precision"], gimbal="ignore")
    a, b = parse_numbers([start], source), parse_numbers([end], source)
    deg = source.degrees(o["degrees"])
    t = np.linspace(0.0, 1.0, o["steps"])
    try:
        qa, qb = source.to_quat(a, deg), source.to_quat(b, deg)
        if o["method"] == "euler":
            via = source if source.gimbal is not None else lookup(f"euler:{o['euler_seq']}")
            dv = via.degrees(o["degrees"])
            ea, eb = (a, b) if via is source else (via.from_quat(qa, dv), via.from_quat(qb, dv))
            q = via.to_quat(euler.interpolate_euler(ea, eb, t, degrees=dv), dv)
        else:
            fn = interpolation.slerp if o["method"] == "slerp" else interpolation.nlerp
            q = fn(qa, qb, t)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    outs, _ = _outputs_of(plan, q)
    columns = [t] + [x[:, j] for x in outs for j in range(x.shape[1])]
    _write_rows(o["output_path"], o["output_format"], ["t"] + plan.columns(), columns, (1 + len(plan.columns()),))


def _outputs_of(plan: Plan, q: np.ndarray) -> Any:
    from .pipeline import _outputs

    return _outputs(plan, q)
