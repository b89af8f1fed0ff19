"""A Sphinx directive, ``.. validation-checks::``, that lists every check of the test suite from its docstrings.

The tests name their outside reference (an analytic solution, a standard's table, a published peer, an
independent second method, a conservation law) and their tolerance in their docstrings, as the house rules ask;
this page reads them from ``tests/test_*.py`` at build time, so it cannot drift from what the suite checks. The
text goes in as plain text (no reStructuredText parsing), so a docstring cannot break the build.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

TESTS = Path(__file__).resolve().parent.parent / "tests"


def _tests_of(path: Path) -> tuple[str, list[tuple[str, str]]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in tree.body:
        bodies = [node] if isinstance(node, ast.FunctionDef) else (
            [n for n in node.body if isinstance(n, ast.FunctionDef)] if isinstance(node, ast.ClassDef) else [])
        for function in bodies:
            if function.name.startswith("test_"):
                found.append((function.name, ast.get_docstring(function) or ""))
    return ast.get_docstring(tree) or "", found


def _paragraphs(text: str) -> list[nodes.Node]:
    return [nodes.paragraph(text=" ".join(block.split())) for block in re.split(r"\n\s*\n", text) if block.strip()]


class ValidationChecks(SphinxDirective):
    """Per test module: its docstring (the references), then each test with its docstring (check, tolerance)."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        out: list[nodes.Node] = []
        total = documented = 0
        for path in sorted(TESTS.glob("test_*.py")):
            self.env.note_dependency(str(path))
            module_doc, tests = _tests_of(path)
            if not tests:
                continue
            section = nodes.section(ids=[nodes.make_id(f"checks-{path.stem}")])
            section += nodes.title(text=path.name)
            section.extend(_paragraphs(module_doc))
            items = nodes.definition_list()
            for name, doc in tests:
                total += 1
                documented += bool(doc)
                item = nodes.definition_list_item()
                item += nodes.term(text=name)
                definition = nodes.definition()
                definition.extend(_paragraphs(doc) or [nodes.paragraph(text=name[5:].replace("_", " ") + ".")])
                item += definition
                items += item
            section += items
            out.append(section)
        summary = nodes.paragraph(text=f"{total} tests in {len(out)} files; {documented} state their reference "
                                       "and tolerance in a docstring, the others by their name and their "
                                       "module's docstring.")
        return [summary, *out]


def setup(app):
    app.add_directive("validation-checks", ValidationChecks)
    return {"parallel_read_safe": True, "version": "1"}
