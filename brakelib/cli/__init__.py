"""The ``brakelib`` command line (also ``python -m brakelib``).

Subcommands live in sibling modules, each with ``register(subparsers)``; they share
the parameter options of :func:`add_param_options` and the output helpers here.
Errors in user input exit with status 2 and one line naming the parameter.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from typing import Any, Callable, Sequence

from brakelib.model.presets import FIELDS, PRESETS, Params, preset

__all__ = ["main", "add_param_options", "params_from_args", "emit"]

_EXTRA_NAMES = ("theta_deg", "theta_A_deg", "unilateral")


class UsageError(Exception):
    """A user-input error: reported in one line, exit status 2."""


def _parse_value(name: str, text: str) -> Any:
    if name == "unilateral":
        low = text.strip().lower()
        if low in ("true", "1", "yes", "on"):
            return True
        if low in ("false", "0", "no", "off"):
            return False
        raise UsageError(f"unilateral={text!r}: must be true or false")
    try:
        value = float(text)  # numbers only: never evaluated as code
    except ValueError:
        raise UsageError(f"{name}={text!r}: not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"{name}={text!r}: must be finite")
    return value


def _check_name(name: str) -> None:
    if name not in FIELDS and name not in _EXTRA_NAMES:
        raise UsageError(f"unknown parameter {name!r}; valid: {', '.join(list(FIELDS) + list(_EXTRA_NAMES))}")


def add_param_options(p: argparse.ArgumentParser, output: bool = True) -> None:
    """--preset, --set NAME=VALUE, --params FILE.toml, --json (and -o FILE)."""
    p.add_argument("--preset", choices=sorted(PRESETS), default=None,
                   help="base parameter set (Table 1 column); default fundamental, or the file's 'preset'")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                   help="override one parameter (repeatable), e.g. --set mu_s=0.85 --set theta_deg=20")
    p.add_argument("--params", metavar="FILE.toml", help="TOML file of NAME = VALUE overrides (optional 'preset')")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    if output:
        p.add_argument("-o", "--output", metavar="FILE", help="also write the JSON result to FILE")


def params_from_args(args: argparse.Namespace) -> Params:
    """Build the parameter record: preset, then the TOML file, then each --set."""
    changes: dict[str, Any] = {}
    base_name = args.preset
    if args.params:
        try:
            with open(args.params, "rb") as fh:
                data = tomllib.load(fh)
        except OSError as e:
            raise UsageError(f"--params {args.params}: {e.strerror}") from None
        except tomllib.TOMLDecodeError as e:
            raise UsageError(f"--params {args.params}: invalid TOML ({e})") from None
        data = dict(data.get("params", data))
        file_preset = data.pop("preset", None)
        if base_name is None and file_preset is not None:
            base_name = str(file_preset)
        for k, v in data.items():
            _check_name(k)
            if k == "unilateral":
                if not isinstance(v, bool):
                    raise UsageError(f"unilateral={v!r}: must be true or false")
            elif isinstance(v, bool) or not isinstance(v, (int, float)):
                raise UsageError(f"{k}={v!r}: not a number")
            changes[k] = v
    for item in args.sets:
        if "=" not in item:
            raise UsageError(f"--set {item!r}: expected NAME=VALUE")
        name, text = item.split("=", 1)
        name = name.strip()
        _check_name(name)
        changes[name] = _parse_value(name, text)
    try:
        return preset(base_name or "fundamental", **changes)
    except ValueError as e:
        raise UsageError(str(e)) from None


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        try:
            obj = obj.item()
        except (TypeError, ValueError):
            obj = obj.tolist()
            return _jsonable(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def emit(args: argparse.Namespace, payload: dict, text: Callable[[], str]) -> None:
    """Print ``payload`` as JSON (--json) or ``text()``; write JSON to -o FILE if given."""
    payload = _jsonable(payload)
    if getattr(args, "output", None):
        with open(args.output, "w") as fh:
            json.dump(payload, fh, indent=2)
            fh.write("\n")
    if args.json:
        print(json.dumps(payload, indent=2))
    else:
        print(text())


def build_parser() -> argparse.ArgumentParser:
    from brakelib import __version__
    from . import core

    parser = argparse.ArgumentParser(prog="brakelib", description="Brake squeal chaos: Meehan's two-mode model.")
    parser.add_argument("--version", action="version", version=f"brakelib {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    core.register(sub)
    for modname in ("dynamics", "suppress", "continuation"):
        try:
            mod = __import__(f"brakelib.cli.{modname}", fromlist=["register"])
        except ModuleNotFoundError as e:
            if e.name != f"brakelib.cli.{modname}":
                raise
            continue
        mod.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except UsageError as e:
        print(f"brakelib {args.command}: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
