"""Sphinx configuration of orientation's documentation site (``make docs``).

Sources: the README (overview), every ``docs/*.md`` (MyST), the API reference generated
from the docstrings (autodoc, autosummary, napoleon for the numpydoc sections), the
command's ``--help`` (click), the conventions table from ``orientation.conventions``'
registry, and the gallery, which runs ``examples/plot_*.py`` (sphinx-gallery, matplotlib's
Agg backend). Everything generated goes to ``docs/_generated`` (git-ignored).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import orientation  # noqa: E402

HERE = Path(__file__).resolve().parent
GENERATED = HERE / "_generated"

project = "orientation"
copyright = "the orientation authors"
release = version = orientation.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]

# -- Markdown (MyST) --------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# -- API reference ----------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {
    "members": True,
    "member-order": "bysource",
    "special-members": "__call__, __pow__, __abs__",
}
# types are in the docstrings' Parameters and Returns, with shapes; signatures stay readable
autodoc_typehints = "none"
autodoc_inherit_docstrings = False
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_use_ivar = True
add_module_names = False

# -- gallery ----------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": str(GENERATED / "gallery"),
    "filename_pattern": r"/plot_",
    "image_scrapers": ("matplotlib",),
    "download_all_examples": False,
    "write_computation_times": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
}

# -- HTML -------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"orientation {release}"
html_show_sourcelink = False


# -- generated pages --------------------------------------------------------------------------


def _write(path: Path, text: str) -> None:
    """Write ``text`` only when it changed, so an unchanged page is not rebuilt."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _command_page(app: object) -> None:
    """The command's page: ``orientation --help`` and each command's, as a terminal shows them."""
    from click.testing import CliRunner

    from orientation.cli import cli

    runner = CliRunner()
    page = [
        "# Command reference",
        "",
        "The help of `orientation` and of each of its commands, as `--help` prints it (this page",
        "is generated from the command itself). The guide is [The command line](../cli.md).",
    ]
    for name in [None, *cli.commands]:
        args = ["--help"] if name is None else [name, "--help"]
        result = runner.invoke(cli, args, prog_name="orientation", terminal_width=100)
        if result.exit_code != 0:
            raise RuntimeError(f"orientation {' '.join(args)} exited with {result.exit_code}: {result.output}")
        title = "orientation" if name is None else f"orientation {name}"
        page += ["", f"## `{title}`", "", "```text", result.output.rstrip("\n"), "```"]
    _write(GENERATED / "command.md", "\n".join(page) + "\n")


def _conventions_table(app: object, docname: str, source: list[str]) -> None:
    """The conventions page shows the table made by ``conventions.table()`` from the registry.

    docs/conventions.md keeps a copy for readers of the Markdown file (a test checks it is
    current); the site replaces that copy with the registry's own table at build time.
    """
    if docname != "conventions":
        return
    from sphinx.util import logging

    from orientation import conventions

    fresh = conventions.table()
    head = fresh.splitlines()[0]
    lines = source[0].split("\n")
    if head not in lines:
        logging.getLogger(__name__).warning(
            "docs/conventions.md has no table headed %r to replace with conventions.table()", head,
            location=docname,
        )
        return
    start = lines.index(head)
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    source[0] = "\n".join(lines[:start] + fresh.split("\n") + lines[end:])


def _skip_foreign(app: object, what: str, name: str, obj: object, skip: bool, options: object) -> bool | None:
    """Members that another library defines on our subclasses (matplotlib's ``Artist.set``)."""
    module = getattr(obj, "__module__", None)
    if isinstance(module, str) and not module.startswith("orientation"):
        return True
    return None


_FIELD_SECTIONS = {"Parameters", "Other Parameters", "Returns", "Yields", "Receives", "Raises", "Warns", "Attributes"}
_FIELD_HEAD = re.compile(r"\*{0,2}\w+(\s*,\s*\*{0,2}\w+)*(\s+:.*)?")


def _prose_after_fields(app: object, what: str, name: str, obj: object, options: object, lines: list[str]) -> None:
    """A paragraph after a docstring's parameters is prose, not more parameters: it gets a Notes heading.

    The docstrings here often end a Parameters (or Returns) section with a paragraph at
    the section's indentation; numpydoc readers would take its lines for parameter names.
    """
    section = None
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.strip() and i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            section = line.strip()
            i += 2
            continue
        paragraph = i + 1 < len(lines) and lines[i + 1].strip() and not lines[i + 1][0].isspace()
        if (
            section in _FIELD_SECTIONS and line and not line[0].isspace() and not lines[i - 1].strip()
            and not _FIELD_HEAD.fullmatch(line) and (paragraph or line.rstrip().endswith("."))
        ):  # fmt: skip
            lines[i:i] = ["Notes", "-----"]
            section = "Notes"
            i += 2
        i += 1


def _nearest_targets(domain_cls: type) -> type:
    """The Python domain, choosing among several targets of a short name instead of warning.

    ``Rotation`` in a docstring of ``orientation.plot`` matches ``orientation.Rotation``
    (also under its canonical name ``orientation.rotation.Rotation``) and the scipy
    drop-in's ``orientation.scipy.Rotation``: the one nearest the referring module wins,
    and between equally near ones the shortest name (the public ``orientation.Rotation``).
    """

    class NearestTargets(domain_cls):  # type: ignore[misc,valid-type]
        def find_obj(self, env, modname, classname, name, type, searchmode=0):  # type: ignore[no-untyped-def]
            matches = super().find_obj(env, modname, classname, name, type, searchmode)
            if len(matches) < 2:
                return matches
            seen, unique = set(), []
            for full, entry in sorted(matches, key=lambda m: (m[1].aliased, len(m[0]))):
                if (entry.docname, entry.node_id) not in seen:
                    seen.add((entry.docname, entry.node_id))
                    unique.append((full, entry))
            here = (modname or "").split(".")

            def nearness(match: tuple[str, object]) -> tuple[int, int]:
                parts = match[0].split(".")
                common = next((k for k, (a, b) in enumerate(zip(parts, here)) if a != b), min(len(parts), len(here)))
                return (-common, len(parts))

            return sorted(unique, key=nearness)[:1]

    return NearestTargets


def setup(app: object) -> dict[str, bool]:
    from sphinx.domains.python import PythonDomain

    app.add_domain(_nearest_targets(PythonDomain), override=True)
    app.connect("autodoc-skip-member", _skip_foreign)
    app.connect("autodoc-process-docstring", _prose_after_fields, priority=100)
    app.connect("builder-inited", _command_page)
    app.connect("source-read", _conventions_table)
    return {"parallel_read_safe": True}
