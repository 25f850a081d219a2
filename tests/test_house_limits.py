"""The house's size limits (issue 16): no function body in brakelib longer than 60 lines
(its docstring not counted) other than the compiled kernels, and no public function with
more than 8 parameters other than kernels (the list of exceptions below is empty and may
only shrink: a new function over the limit fails)."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "brakelib"
MAX_LINES = 60
MAX_PARAMS = 8

#: public functions over MAX_PARAMS, with their count: none today (the solver-options
#: record and keyword shortcuts brought the last under the limit); a new one fails
OVER_PARAMS: dict[str, int] = {}


def _is_kernel(node: ast.FunctionDef) -> bool:
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def _body_lines(node: ast.FunctionDef) -> int:
    body = node.body
    first = body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        if len(body) == 1:
            return 0
        first = body[1]
    return node.end_lineno - first.lineno + 1


def _n_params(node: ast.FunctionDef) -> int:
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
    return len([n for n in names if n not in ("self", "cls")])


def _functions(tree: ast.AST):
    """Every function with whether it is public: module-level or a method of a public
    class, its name not starting with an underscore."""
    def walk(node, public_scope):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield child, public_scope and not child.name.startswith("_")
                yield from walk(child, False)
            elif isinstance(child, ast.ClassDef):
                yield from walk(child, public_scope and not child.name.startswith("_"))
            else:
                yield from walk(child, public_scope)
    yield from walk(tree, True)


def _scan():
    long, many = [], {}
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        for node, public in _functions(ast.parse(path.read_text(encoding="utf-8"))):
            if _is_kernel(node):
                continue
            if _body_lines(node) > MAX_LINES:
                long.append(f"{rel}:{node.name} ({_body_lines(node)} lines)")
            if public and _n_params(node) > MAX_PARAMS:
                many[f"{rel}:{node.name}"] = _n_params(node)
    return long, many


def test_no_function_body_over_60_lines():
    long, _ = _scan()
    assert not long, f"function bodies over {MAX_LINES} lines (docstring excluded): {long}"


def test_no_new_public_function_over_8_parameters():
    _, many = _scan()
    grown = {k: v for k, v in many.items() if v > OVER_PARAMS.get(k, MAX_PARAMS)}
    assert not grown, f"public functions over {MAX_PARAMS} parameters (new, or more than listed): {grown}"


def test_the_list_of_exceptions_is_current():
    """A function brought under the limit (or removed) leaves the list."""
    _, many = _scan()
    stale = sorted(k for k in OVER_PARAMS if k not in many)
    assert not stale, f"no longer over {MAX_PARAMS} parameters, remove from OVER_PARAMS: {stale}"


@pytest.mark.parametrize("source, lines, params", [
    ("def f(a, b):\n    '''doc\n    more'''\n    x = 1\n    return x\n", 2, 2),
    ("def f(self, *a, b=1, **k):\n    return 0\n", 1, 3),
])
def test_the_scanner_counts_body_lines_and_parameters(source, lines, params):
    node = ast.parse(source).body[0]
    assert (_body_lines(node), _n_params(node)) == (lines, params)
