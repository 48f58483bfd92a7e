"""The ``orientation`` command: convert, show and interpolate orientations.

Installed as the console script ``orientation`` (also ``python -m orientation``). Every
error is one line on stderr and exit status 2. Heavy modules (numba through the batch
kernels, pyarrow, tqdm) are imported only by the commands that use them.
"""

from __future__ import annotations

import sys
from typing import Any

import click

from .errors import InputError

__all__ = ["cli", "main"]


def _catalogue() -> str:
    import textwrap

    from . import poses
    from .representations import catalogue

    lines = ["Representations (--from, --to):"]
    for title, rows in ((None, catalogue()), ("Poses and trajectory files (--from, --to):", poses.catalogue())):
        lines += ["", title] if title else []
        for name, summary in rows:
            first = f"  {name:12s} " if name else "  "
            lines += textwrap.wrap(summary, 88, initial_indent=first, subsequent_indent=" " * len(first))
    return "\n".join(lines)


class _Group(click.Group):
    def format_epilog(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        formatter.write("\n" + _catalogue() + "\n")


class _Command(click.Command):
    def format_epilog(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        if self.epilog:
            formatter.write("\n" + self.epilog.strip("\n") + "\n")
        formatter.write("\n" + _catalogue() + "\n")


_VALUES = {"ignore_unknown_options": True, "help_option_names": ["-h", "--help"]}

_CONVERT_EXAMPLES = """
Examples:
  orientation convert --from euler:ZYX --degrees 30 20 10 --to quat,matrix
  orientation convert --from quat:xyzw 0 0 0.7071067811865476 0.7071067811865476 --to rotvec
  orientation convert --from unity 10 20 30 --to ros
  orientation convert --from quat --to euler:ZYX,matrix -i poses.csv -o angles.csv
  cat poses.csv | orientation convert --from quat --to euler:zyx --degrees -i - -o - > out.csv
  orientation convert --from matrix --to quat -i frames.npy -o quats.parquet --skip-invalid
  orientation convert --from quat --to euler:ZYX -i 'logs/*.parquet' -o angles/ --engine dask
  orientation convert --from tum --to kitti groundtruth.txt poses.txt
  orientation convert --from euroc --to pose:quat,matrix4x4 -i data.csv -o poses.parquet
  orientation convert --from tum --to tum traj.txt moved.txt --apply-transform "0 0 1 1 0 0 0"
"""


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="orientation")
def cli() -> None:
    """Convert between every representation of 3D orientations.

    Quaternions are scalar-first (w, x, y, z) unless a name says xyzw; products are
    Hamilton's; rotations are active and act on column vectors; angles are radians
    unless --degrees (a named convention uses its own unit).
    """


def _common(fn: Any) -> Any:
    fn = click.option("--precision", type=click.IntRange(0, 17), metavar="N", help="Round output to N decimals.")(fn)
    fn = click.option(
        "--degrees/--radians", "degrees", default=None,
        help="Unit of every angle in and out (default radians; a named convention's own unit).",
    )(fn)  # fmt: skip
    return fn


@cli.command(cls=_Command, context_settings=_VALUES, epilog=_CONVERT_EXAMPLES)
@click.option("-f", "--from", "source", required=True, metavar="REP", help="Representation of the input.")
@click.option("-t", "--to", "targets", default="quat", show_default=True, metavar="REP[,REP...]",
              help="Representations to write, comma-separated.")
@_common
@click.option("-i", "--input", "input_path", metavar="FILE", help="Read a CSV, .npy or Parquet file ('-': stdin).")
@click.option("-o", "--output", "output_path", metavar="FILE", help="Write a file ('-': stdout) instead of text.")
@click.option("--in-place", is_flag=True, help="Replace the input file with the output (once it is all read).")
@click.option("--input-format", type=click.Choice(["csv", "npy", "parquet"]), help="Default: from the extension.")
@click.option("--output-format", type=click.Choice(["csv", "npy", "parquet"]), help="Default: from the extension.")
@click.option("--columns", metavar="A,B,...", help="Input column names of the representation, in its order.")
@click.option("--keep-input", is_flag=True, help="Keep the input columns in the output too.")
@click.option("--skip-invalid", is_flag=True, help="Skip bad rows and report how many, instead of stopping.")
@click.option("--gimbal", type=click.Choice(["warn", "error", "ignore"]), default="warn", show_default=True,
              help="Rows at gimbal lock when writing Euler angles.")
@click.option("--gimbal-column", metavar="NAME", help="Add a 0/1 column NAME marking rows at gimbal lock.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no warnings.")
@click.option("--csv-engine", type=click.Choice(["auto", "arrow", "python"]), default="auto", show_default=True,
              help="pyarrow.csv when installed (fast), or the csv module.")
@click.option("--engine", type=click.Choice(["local", "dask"]), default="local", show_default=True,
              help="For a dataset (-i DIR or GLOB, -o DIR): this process, or a Dask cluster.")
@click.option("--scheduler", metavar="ADDRESS", help="With --engine dask: an existing cluster (default: a local one).")
@click.option("--apply-transform", metavar="NUMBERS",
              help="Poses: multiply every pose by this fixed transform: 7 numbers (tx ty tz qw qx qy qz), 12 "
                   "([R | t] row by row) or 16 (4x4 row by row), or those of --transform-from.")
@click.option("--apply-side", type=click.Choice(["left", "right"]), default="left", show_default=True,
              help="Poses: left gives A*T (a new world frame), right T*A (a new body frame).")
@click.option("--transform-from", metavar="REP", help="Poses: the pose representation of --apply-transform.")
@click.argument("values", nargs=-1)
def convert(values: tuple[str, ...], **opts: Any) -> None:
    """Convert orientations from one representation to others.

    The numbers of one orientation come as VALUES on the command line (printed back as
    text), or from a file with --input (CSV with a header naming the columns, .npy, or
    Parquet). Other columns of a file pass through untouched.

    Poses and trajectory files (below): with a trajectory format on either side, VALUES
    are IN [OUT], the files to read and write (or give -i, -o).
    """
    from . import poses
    from .io import is_dataset

    if poses.is_pose(opts["source"]) or any(poses.is_pose(t) for t in opts["targets"].split(",")):
        if opts["engine"] != "local" or opts["scheduler"]:
            raise InputError("--engine and --scheduler convert datasets of rotations; poses are converted here")
        poses.convert_command(values, **opts)
        return
    for flag in ("apply_transform", "transform_from"):
        if opts.pop(flag):
            raise InputError(f"--{flag.replace('_', '-')} applies to poses; --from and --to name rotations")
    opts.pop("apply_side")
    if opts["engine"] != "local" or opts["scheduler"] or is_dataset(opts["input_path"]):
        from . import dataset

        return dataset.dataset_command(values, **opts)
    from .commands import convert_command

    convert_command(values, **opts)


@cli.command(cls=_Command, context_settings=_VALUES, epilog="""
Examples:
  orientation show
  orientation show --from euler:ZYX --degrees 90 90 0
  orientation show --from unity 10 20 30
""")
@click.option("-f", "--from", "source", default="axis-angle", show_default=True, metavar="REP",
              help="Representation of VALUES.")
@_common
@click.argument("values", nargs=-1)
def show(values: tuple[str, ...], source: str, degrees: bool | None, precision: int | None) -> None:
    """One orientation in every representation, every Euler sequence and named convention.

    Without VALUES: the sample orientation, 2 rad about the axis (1, 2, 3).
    """
    from .commands import show_command

    show_command(values, source, degrees, precision)


@cli.command(cls=_Command, context_settings=_VALUES, epilog="""
Examples:
  orientation interpolate --from euler:ZYX --degrees 0,0,0 90,0,0 --steps 5
  orientation interpolate --from quat "1 0 0 0" "0 0 0 1" --steps 100 --method nlerp -o path.csv
  orientation interpolate --from unity 0,0,0 0,170,0 --steps 9 --method euler --to unity,quat
  orientation interpolate --from tum -i groundtruth.txt --rate 30 -o resampled.txt
  orientation interpolate --from euroc -i data.csv --times stamps.txt --path screw --to tum -o at_stamps.txt
""")
@click.option("-f", "--from", "source", required=True, metavar="REP", help="Representation of START and END.")
@click.option("-t", "--to", "targets", metavar="REP[,REP...]", help="Representations to write (default: --from).")
@click.option("-n", "--steps", type=click.IntRange(2), default=11, show_default=True,
              help="Number of orientations, both ends included.")
@click.option("-m", "--method", type=click.Choice(["slerp", "nlerp", "euler"]), default="slerp", show_default=True,
              help="Geodesic slerp, normalised lerp, or component-wise lerp of Euler angles.")
@click.option("--euler-seq", default="ZYX", show_default=True, metavar="SEQ",
              help="Sequence for --method euler when --from has no Euler angles.")
@_common
@click.option("-o", "--output", "output_path", default="-", metavar="FILE", help="Write a file (default: stdout).")
@click.option("--output-format", type=click.Choice(["csv", "npy", "parquet"]), help="Default: from the extension.")
@click.option("-i", "--input", "input_path", metavar="FILE", help="Poses: the trajectory to resample.")
@click.option("--times", "times_path", metavar="FILE", help="Poses: resample at these times (seconds, one a line).")
@click.option("--rate", type=float, metavar="HZ", help="Poses: resample at HZ poses a second from the first time.")
@click.option("--path", type=click.Choice(["decoupled", "screw"]), default="decoupled", show_default=True,
              help="Poses: slerp and a straight line apart, or along the screw (ScLERP).")
@click.option("--extrapolate", is_flag=True, help="Poses: allow times beyond the ends (never clamped).")
@click.argument("start", required=False)
@click.argument("end", required=False)
def interpolate(start: str | None, end: str | None, **opts: Any) -> None:
    """STEPS orientations from START to END, with a column t in [0, 1].

    START and END are the numbers of one orientation each, separated by commas or
    spaces (quote them). Poses: --from a trajectory format or pose representation,
    -i FILE, and --times FILE or --rate HZ resample it (PoseSlerp).
    """
    from . import poses

    if poses.is_pose(opts["source"]):
        from .resample import interpolate_command as resample

        resample(start=start, end=end, **opts)
        return
    for flag in ("input_path", "times_path", "rate"):
        if opts.pop(flag) is not None:
            raise InputError(f"--{flag.removesuffix('_path')} resamples poses; --from {opts['source']} names rotations")
    if opts.pop("extrapolate") or opts.pop("path") != "decoupled":
        raise InputError("--path and --extrapolate apply to poses")
    if start is None or end is None:
        raise InputError("give START and END, the numbers of one orientation each")
    from .commands import interpolate_command

    interpolate_command(start, end, **opts)


@cli.command(epilog="""\b
Examples:
  orientation explore
  orientation explore --port 8765 --no-browser
""")
@click.option("-p", "--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="Port on 127.0.0.1 (0: a free one).")
@click.option("--no-browser", is_flag=True, help="Do not open the page in a browser.")
def explore(port: int, no_browser: bool) -> None:
    """A local web page to explore orientations, served on 127.0.0.1 until Ctrl-C.

    Every representation side by side and editable, a 3D view, Euler sliders with the
    gimbal and its lock, and slerp against Euler interpolation.
    """
    from ..explore import serve

    try:
        serve(port, open_browser=not no_browser)
    except _Interrupted:  # Ctrl-C or SIGTERM is how the server is meant to stop
        click.echo("orientation explore: stopped")


class _Interrupted(BaseException):
    """Ctrl-C or SIGTERM, raised in the main thread so that temporary output files are removed.

    Not a KeyboardInterrupt, which click would answer with a blank line of its own.
    """


def _interrupt_cleanly() -> dict[int, Any]:
    """Make SIGINT and SIGTERM unwind as :class:`_Interrupted`; a second one ends the process at once."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}

    def stop(signum: int, frame: Any) -> None:
        signal.signal(signum, signal.SIG_DFL)
        raise _Interrupted(signum)

    return {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status (2 for any error, with a one-line message)."""
    import signal

    args = sys.argv[1:] if argv is None else list(argv)
    handlers = _interrupt_cleanly()
    try:
        result = cli.main(args=args, prog_name="orientation", standalone_mode=False)
    except (click.ClickException, InputError) as exc:
        message = exc.format_message() if isinstance(exc, click.ClickException) else str(exc)
        sys.stderr.write(f"orientation: error: {' '.join(message.split())}\n")
        return 2
    except (_Interrupted, click.exceptions.Abort, KeyboardInterrupt):
        sys.stderr.write("orientation: interrupted\n")
        return 130
    except OSError as exc:
        where = f": {exc.filename}" if exc.filename else ""
        sys.stderr.write(f"orientation: error: {exc.strerror or exc}{where}\n")
        return 2
    finally:
        for s, handler in handlers.items():
            signal.signal(s, handler)
    return result if isinstance(result, int) else 0
