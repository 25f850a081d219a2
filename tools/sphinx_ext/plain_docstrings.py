"""Let the API page read brakelib's docstrings as the plain text they are written in.

The docstrings write absolute values and norms as ``|x|``, which reStructuredText
would take for substitution references (an error per use). Before autodoc parses a
docstring, every ``|`` outside double-backtick literals is escaped.
"""
import re

_LITERAL = re.compile(r"(``.*?``)")


def _escape(line: str) -> str:
    parts = _LITERAL.split(line)
    return "".join(p if p.startswith("``") else p.replace("|", r"\|") for p in parts)


def _process(app, what, name, obj, options, lines):
    lines[:] = [_escape(line) for line in lines]


def setup(app):
    app.connect("autodoc-process-docstring", _process)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
