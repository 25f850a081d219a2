"""Support for the book's notebooks: checking papermill parameters on entry.

Each chapter has one cell tagged ``parameters`` whose source starts with
``# Parameters of this page``; papermill inserts the values given with ``-p NAME
VALUE`` in a cell starting with ``# Parameters`` right after it. A misspelt name
would silently create an unused variable, so the first cell after the parameters
calls :func:`check_parameters`, which compares the two cells' assignment targets and
raises a ``ValueError`` naming the unknown parameter and listing the valid ones.
"""
from __future__ import annotations

import ast
from typing import Sequence

__all__ = ["check_parameters", "assigned_names"]

OWN_HEADER = "# Parameters of this page"
PAPERMILL_HEADER = "# Parameters"


def assigned_names(source: str) -> list[str]:
    """Names assigned at the top level of ``source`` (in order)."""
    names: list[str] = []
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, (ast.AnnAssign, ast.AugAssign)) else [])
        for t in targets:
            for n in ast.walk(t):
                if isinstance(n, ast.Name) and n.id not in names:
                    names.append(n.id)
    return names


def check_parameters(history: Sequence[str]) -> list[str]:
    """Raise ``ValueError`` if papermill injected a name the parameters cell does not
    define. ``history`` is IPython's input list ``In``. Returns the injected names.

    Runners that execute cells without recording history (nbval does) leave nothing
    to compare, and inject no parameters either: then this checks nothing and
    returns an empty list.
    """
    own = [s for s in history if s.lstrip().startswith(OWN_HEADER)]
    if not own:
        return []
    declared = assigned_names(own[-1])
    injected = [s for s in history
                if s.lstrip().startswith(PAPERMILL_HEADER) and not s.lstrip().startswith(OWN_HEADER)]
    names = assigned_names(injected[-1]) if injected else []
    unknown = [n for n in names if n not in declared]
    if unknown:
        raise ValueError(f"unknown notebook parameter(s) {', '.join(map(repr, unknown))}; "
                         f"this notebook's parameters are: {', '.join(declared)}")
    return names
