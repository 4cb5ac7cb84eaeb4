"""Directives that write pages of the documentation from the code itself.

- ``.. inerter-validation::`` — every test module's oracle and every test in it, with the
  tolerances its assertions use (read from the tests' source with :mod:`ast`: the
  ``rtol``/``atol``/``rel``/``abs`` arguments and the numbers an error is compared
  against), so the validation page cannot drift from the suite.
- ``.. inerter-cli::`` — every command's ``--help``, as click prints it.
- ``.. inerter-samples::`` — the shipped sample files (:data:`inerter.samples.SAMPLES`).
"""
from __future__ import annotations

import ast
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList

TESTS = Path(__file__).resolve().parents[2] / "tests"
TOL_KEYWORDS = {"rtol", "atol", "rel", "abs", "tol", "decimal"}


def _number(node):
    """The value of a numeric literal (``1e-9``, ``-3``, ``2 * 1e-6``), else None."""
    try:
        v = ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        if isinstance(node, ast.BinOp):
            a, b = _number(node.left), _number(node.right)
            if a is not None and b is not None:
                ops = {ast.Mult: a * b, ast.Div: a / b if b else None}
                return ops.get(type(node.op))
        return None
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def tolerances(func: ast.AST) -> list:
    """The tolerances a test states: keyword tolerances and the small constants an
    expression is asserted to stay below (``assert err < 1e-9``)."""
    found = []
    for node in ast.walk(func):
        if isinstance(node, ast.keyword) and node.arg in TOL_KEYWORDS:
            v = _number(node.value)
            if v is not None:
                found.append(f"{node.arg}={v:g}")
        elif isinstance(node, ast.Assert) and isinstance(node.test, ast.Compare):
            cmp = node.test
            for op, right in zip(cmp.ops, cmp.comparators):
                v = _number(right)
                if isinstance(op, (ast.Lt, ast.LtE)) and v is not None and 0 < abs(v) < 1:
                    found.append(f"< {v:g}")
    seen, out = set(), []
    for f in found:
        if f not in seen:
            seen.add(f)
            out.append(f)
    return out


def _sentence(name: str, doc: str | None) -> str:
    if doc:
        first = " ".join(doc.strip().split("\n\n")[0].split())
        return first
    words = name[len("test_"):].replace("_", " ")
    return words[:1].upper() + words[1:] + "."


def _cell(text: str) -> str:
    """One table cell of RST: one line, bars and a Markdown fence's backticks escaped."""
    return " ".join(text.replace("|", r"\|").replace("```", r"\`\`\`").split())


def validation_rst() -> list:
    lines = []
    for path in sorted(TESTS.glob("test_*.py")):
        tree = ast.parse(path.read_text())
        mod_doc = ast.get_docstring(tree) or ""
        tests = [n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
                 and n.name.startswith("test")]
        for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)
                    and n.name.startswith("Test")):
            tests += [n for n in cls.body if isinstance(n, ast.FunctionDef)
                      and n.name.startswith("test")]
        if not tests:
            continue
        title = f"``tests/{path.name}``"
        lines += [title, "^" * len(title), ""]
        if mod_doc:
            lines += [" ".join(mod_doc.split("\n\n")[0].split()), ""]
        lines += [".. list-table::", "   :header-rows: 1", "   :widths: 30 50 20", "",
                  "   * - test", "     - what it checks", "     - tolerances"]
        for t in tests:
            slow = any(isinstance(d, ast.Attribute) and d.attr == "slow" for d in
                       (getattr(dec, "func", dec) for dec in t.decorator_list))
            tol = ", ".join(tolerances(t)) or "(exact / structural)"
            lines += [f"   * - ``{t.name}``" + (" (slow)" if slow else ""),
                      f"     - {_cell(_sentence(t.name, ast.get_docstring(t)))}",
                      f"     - {_cell(tol)}"]
        lines.append("")
    return lines


def cli_rst() -> list:
    import click

    from inerter.cli import cli

    lines = []
    for name in sorted(cli.commands):
        cmd = cli.commands[name]
        sub = click.Context(cmd, info_name=f"inerter {name}", parent=None,
                            terminal_width=88, max_content_width=88)
        title = f"``inerter {name}``"
        lines += [title, "~" * len(title), "", ".. code-block:: text", ""]
        lines += ["   " + ln if ln.strip() else "" for ln in cmd.get_help(sub).splitlines()]
        lines.append("")
    return lines


def samples_rst() -> list:
    from inerter.samples import SAMPLES

    lines = [".. list-table::", "   :header-rows: 1", "", "   * - file", "     - what it is"]
    for name, what in SAMPLES.items():
        lines += [f"   * - ``{name}``", f"     - {_cell(what)}"]
    return lines + [""]


class _Generated(Directive):
    has_content = False
    make = staticmethod(list)

    def run(self):
        node = nodes.section()
        node.document = self.state.document
        self.state.nested_parse(StringList(self.make(), source="<inerter_docs>"),
                                self.content_offset, node, match_titles=True)
        return node.children


class Validation(_Generated):
    make = staticmethod(validation_rst)


class CommandLine(_Generated):
    make = staticmethod(cli_rst)


class Samples(_Generated):
    make = staticmethod(samples_rst)


def setup(app):
    app.add_directive("inerter-validation", Validation)
    app.add_directive("inerter-cli", CommandLine)
    app.add_directive("inerter-samples", Samples)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
