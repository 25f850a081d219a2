"""Support for the book's notebooks: checking papermill parameters on entry.

Each chapter has one cell tagged ``parameters`` whose source starts with
``# Parameters of this page``; papermill inserts the values given with ``-p NAME
VALUE`` in a cell starting with ``# Parameters`` right after it. A misspelt name
would silently create an unused variable and a mistyped value would fail deep
inside a computation, so the first cell after the parameters calls
:func:`check_parameters`, which compares the two cells and raises one
``ValueError`` naming the parameter, what it expects and the valid names.

Types come from the defaults of the parameters cell (a float parameter takes any
finite number, an integer one an integral number, a list a list whose items match
the default's items, a tuple a sequence of the same length) or from an annotation
there, e.g. ``theta_A: str | float = "text"``. Numbers that arrive as strings (YAML
1.1 reads ``3.0e7`` as a string) are read as numbers, also inside dictionaries.
"""
from __future__ import annotations

import ast
import math
from typing import Any, MutableMapping, Sequence

__all__ = ["check_parameters", "assigned_names", "declared_parameters", "conform"]

OWN_HEADER = "# Parameters of this page"
PAPERMILL_HEADER = "# Parameters"
#: Names papermill itself may inject (``--inject-paths``); always accepted.
PAPERMILL_NAMES = ("PAPERMILL_INPUT_PATH", "PAPERMILL_OUTPUT_PATH")

_TYPES = {"float": float, "int": int, "str": str, "bool": bool, "list": list, "tuple": tuple,
          "dict": dict, "None": type(None)}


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


def declared_parameters(source: str) -> dict[str, tuple[Any, tuple[type, ...] | None]]:
    """``name -> (default, allowed types or None)`` for the literal assignments of a
    parameters cell (tuple unpacking ``a, b = 1, 2`` included)."""
    out: dict[str, tuple[Any, tuple[type, ...] | None]] = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value is not None:
            names = [t.strip() for t in ast.unparse(node.annotation).split("|")]
            types = tuple(_TYPES[n] for n in names if n in _TYPES) or None
            out[node.target.id] = (_literal(node.value), types)
        elif isinstance(node, ast.Assign):
            value = _literal(node.value)
            for t in node.targets:
                if isinstance(t, ast.Name):
                    out[t.id] = (value, None)
                elif isinstance(t, ast.Tuple) and isinstance(value, tuple) and len(value) == len(t.elts):
                    for e, v in zip(t.elts, value):
                        if isinstance(e, ast.Name):
                            out[e.id] = (v, None)
    return out


def _literal(node):
    try:
        return ast.literal_eval(node)
    except ValueError:
        return None  # not a literal: no type to check against


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _describe(default) -> str:
    if isinstance(default, bool):
        return "True or False"
    if isinstance(default, int):
        return "an integer"
    if isinstance(default, float):
        return "a finite number"
    if isinstance(default, str):
        return "a string"
    if isinstance(default, dict):
        return "a mapping NAME: VALUE"
    if isinstance(default, tuple):
        return f"a sequence of {len(default)} values"
    if isinstance(default, list):
        kinds = {bool: "True/False values", int: "integers", float: "numbers", str: "strings"}
        return "a list" + (f" of {kinds[type(default[0])]}" if default and type(default[0]) in kinds else "")
    return "a value"


def conform(name: str, value: Any, default: Any, types: tuple[type, ...] | None = None) -> Any:
    """``value`` checked against (and converted to) the kind of ``default``; raises
    ``ValueError`` naming ``name``, what is expected and the default."""
    def fail(what: str):
        raise ValueError(f"notebook parameter {name} = {value!r}: expected {what} (default {default!r})")

    if types is not None:
        for kind in types:
            try:
                return conform(name, value, kind() if kind is not type(None) else None)
            except (ValueError, TypeError):
                continue
        fail(" or ".join(t.__name__ for t in types))
    if default is None:
        if isinstance(value, str) and _number(value) is not None:
            return _number(value)
        return value
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
        fail("True or False")
    if isinstance(default, (int, float)):
        v = _number(value) if isinstance(value, str) else value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            fail(_describe(default))
        if not math.isfinite(v):
            fail("a finite number")
        if isinstance(default, int):
            if float(v) != int(v):
                fail("an integer")
            return int(v)
        return float(v)
    if isinstance(default, str):
        if isinstance(value, str):
            return value
        fail("a string")
    if isinstance(default, dict):
        if not isinstance(value, dict):
            fail("a mapping NAME: VALUE")
        return {k: (_number(v) if isinstance(v, str) and _number(v) is not None else v) for k, v in value.items()}
    if isinstance(default, (list, tuple)):
        if isinstance(value, (str, bytes, dict)) or not isinstance(value, (list, tuple)):
            fail(_describe(default))
        if isinstance(default, tuple):
            if len(value) != len(default):
                fail(_describe(default))
            return tuple(conform(f"{name}[{i}]", v, d) for i, (v, d) in enumerate(zip(value, default)))
        if default:
            return [conform(f"{name}[{i}]", v, default[0]) for i, v in enumerate(value)]
        return list(value)
    return value


def check_parameters(history: Sequence[str], namespace: MutableMapping[str, Any] | None = None) -> list[str]:
    """Raise ``ValueError`` if papermill injected a name the parameters cell does not
    define, or (with ``namespace``, the notebook's ``globals()``) a value of the wrong
    kind; injected numbers written as strings are converted in ``namespace``.
    ``history`` is IPython's input list ``In``. Returns the injected names.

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
    names = [n for n in (assigned_names(injected[-1]) if injected else []) if n not in PAPERMILL_NAMES]
    unknown = [n for n in names if n not in declared]
    if unknown:
        raise ValueError(f"unknown notebook parameter(s) {', '.join(map(repr, unknown))}; "
                         f"this notebook's parameters are: {', '.join(declared)}")
    if namespace is not None:
        defaults = declared_parameters(own[-1])
        for n in names:
            if n in defaults and n in namespace:
                default, types = defaults[n]
                namespace[n] = conform(n, namespace[n], default, types)
    return names
