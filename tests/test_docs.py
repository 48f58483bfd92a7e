"""The documentation build's own rules (docs/conf.py); ``make docs`` builds the site itself."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

CONF = Path(__file__).parents[1] / "docs" / "conf.py"


@pytest.fixture(scope="module")
def conf():
    spec = importlib.util.spec_from_file_location("docs_conf", CONF)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def notes(conf, doc: str) -> list[str]:
    lines = doc.strip("\n").split("\n")
    conf._prose_after_fields(None, "function", "f", None, None, lines)
    return lines


def test_a_paragraph_after_the_parameters_gets_a_notes_heading(conf):
    lines = notes(conf, """Summary.

Parameters
----------
x : float
    The value.

``x`` may also be an array (a
paragraph of two lines).
""")
    i = lines.index("``x`` may also be an array (a")
    assert lines[i - 2 : i] == ["Notes", "-----"] and lines.count("Notes") == 1


def test_a_one_line_sentence_after_the_returns_gets_a_notes_heading(conf):
    lines = notes(conf, "Summary.\n\nReturns\n-------\nRotation\n    The result.\n\nSee the module for the conventions.")
    assert lines[-3:-1] == ["Notes", "-----"]


@pytest.mark.parametrize("head", ["y : float", "y", "a, b : array_like, shape (..., 3)", "*args", "**kwargs : dict"])
def test_parameters_separated_by_blank_lines_stay_parameters(conf, head):
    doc = f"Summary.\n\nParameters\n----------\nx : float\n    The value.\n\n{head}\n    Another.\n"
    assert "Notes" not in notes(conf, doc)


def test_prose_outside_field_sections_is_left_alone(conf):
    doc = "Summary.\n\nA paragraph that is\ntwo lines long.\n\nNotes\n-----\nMore prose\non two lines.\n"
    assert notes(conf, doc).count("Notes") == 1
