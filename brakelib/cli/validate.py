"""One validation layer for the command line and parameter files.

Everything a user types reaches the library through here: option values (type,
finiteness, range), ``--set NAME=VALUE`` pairs and TOML parameter files (structure,
types), output paths (checked before any computation starts) and work sizes (step
counts and output memory, estimated with :mod:`brakelib.dynamics.budget` before
anything is allocated or integrated). A bad input raises :class:`UsageError` whose
message names the input and the allowed range; :func:`brakelib.cli.main` prints it
as one line and exits with status 2.
"""
from __future__ import annotations

import argparse
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any, Callable

from brakelib.model.params import FIELDS

__all__ = ["UsageError", "add_backend_options", "backend_client", "number", "integer", "finite", "parse_set", "read_params_file", "ParamChanges",
           "check_output_path", "EXTRA_NAMES", "allowed", "SWEEPABLE", "MAX_FILE_BYTES"]

#: Names accepted by ``--set`` and parameter files besides the fields of Table 1,
#: with their allowed values.
EXTRA_NAMES = {
    "theta_deg": "0 < theta_deg < 90 (degrees)",
    "theta_A_deg": "0 <= theta_A_deg < 90 (degrees)",
    "unilateral": "true or false",
}
_DEGREES = {"theta_deg": lambda v: 0 < v < 90, "theta_A_deg": lambda v: 0 <= v < 90}
#: Pairs of names that set the same field (radians, degrees).
_SAME_FIELD = (("theta", "theta_deg"), ("theta_A", "theta_A_deg"))
#: Parameters a sweep (bifurcation, onset) can vary continuously, with what they mean.
SWEEPABLE = tuple(k for k in FIELDS if k != "delta_a") + ("theta_deg", "theta_A_deg", "damping")
#: Largest parameter file read, bytes (a parameter file is a few lines).
MAX_FILE_BYTES = 1 << 20


class UsageError(Exception):
    """A user-input error: reported in one line naming the input, exit status 2."""


def allowed(name: str) -> str:
    """The allowed range of parameter ``name`` in words, with its unit."""
    if name in FIELDS:
        f = FIELDS[name]
        return f"{f.allowed}" + (f" ({f.unit})" if f.unit not in ("1", "") else "")
    return EXTRA_NAMES.get(name, "")


def _to_float(text: str) -> float:
    v = float(text)  # numbers only: never evaluated as code
    return v


def finite(option: str, value: Any, rule: str) -> float:
    """``value`` as a finite float, else UsageError naming ``option`` and ``rule``."""
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise UsageError(f"{option}={value!r}: not a number; must be {rule}") from None
    if not math.isfinite(v):
        raise UsageError(f"{option}={value!r}: must be a finite number, {rule}")
    return v


def number(option: str, *, lo: float | None = None, hi: float | None = None, lo_open: bool = False,
           hi_open: bool = False, unit: str = "") -> Callable[[str], float]:
    """An argparse ``type`` for a finite float in [lo, hi] (open ends if asked)."""
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    rule = " and ".join(parts)
    rule_u = (rule + (f" ({unit})" if unit else "")).strip()

    def parse(text: str) -> float:
        try:
            v = _to_float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; must be a finite number {rule_u}".rstrip()) \
                from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number {rule_u}".rstrip())
        if lo is not None and (v <= lo if lo_open else v < lo):
            raise argparse.ArgumentTypeError(f"{text!r}: must be {rule_u}")
        if hi is not None and (v >= hi if hi_open else v > hi):
            raise argparse.ArgumentTypeError(f"{text!r}: must be {rule_u}")
        return v

    parse.__name__ = option
    return parse


def integer(option: str, *, lo: int = 0, hi: int | None = None) -> Callable[[str], int]:
    """An argparse ``type`` for an integer in [lo, hi]; accepts integral floats
    such as ``1e4`` (so ``--n-out 1e10`` reaches the size check with its value)."""
    rule = f">= {lo}" + (f" and <= {hi}" if hi is not None else "")

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            try:
                f = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"{text!r} is not an integer; must be an integer {rule}") from None
            if not (math.isfinite(f) and f == int(f)):
                raise argparse.ArgumentTypeError(f"{text!r} is not an integer; must be an integer {rule}") from None
            v = int(f)
        if v < lo or (hi is not None and v > hi):
            raise argparse.ArgumentTypeError(f"{text!r}: must be an integer {rule}")
        return v

    parse.__name__ = option
    return parse


def _known(name: str, where: str) -> None:
    if name not in FIELDS and name not in EXTRA_NAMES:
        raise UsageError(f"{where}: unknown parameter {name!r}; valid: {', '.join(list(FIELDS) + list(EXTRA_NAMES))}")


def _value(name: str, value: Any, where: str, text: bool = False) -> Any:
    """A parameter value from a TOML file (number or bool) or, with ``text``, from
    ``--set`` (a string)."""
    rule = allowed(name)
    if name == "unilateral":
        if isinstance(value, bool):
            return value
        if text:
            low = value.strip().lower()
            if low in ("true", "1", "yes", "on"):
                return True
            if low in ("false", "0", "no", "off"):
                return False
        raise UsageError(f"{where}: unilateral={value!r}: must be true or false")
    if text:
        try:
            v = _to_float(value)
        except ValueError:
            raise UsageError(f"{where}: {name}={value!r}: not a number; allowed: {rule}") from None
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UsageError(f"{where}: {name}={value!r}: not a number ({type(value).__name__}); allowed: {rule}")
    else:
        try:
            v = float(value)
        except OverflowError:
            raise UsageError(f"{where}: {name}={value}: too large for a float; allowed: {rule}") from None
    if not math.isfinite(v):
        raise UsageError(f"{where}: {name}={value!r}: must be finite; allowed: {rule}")
    if name in _DEGREES and not _DEGREES[name](v):
        raise UsageError(f"{where}: {name}={value!r}: must be {rule}")
    return v


def parse_set(item: str) -> tuple[str, Any]:
    """``NAME=VALUE`` of ``--set`` -> (name, value)."""
    if "=" not in item:
        raise UsageError(f"--set {item!r}: expected NAME=VALUE, e.g. --set mu_s=0.85")
    name, text = item.split("=", 1)
    name = name.strip()
    _known(name, f"--set {item!r}")
    return name, _value(name, text.strip(), "--set", text=True)


@dataclass
class ParamChanges:
    """Parameter changes gathered from a file and ``--set``, in order, with where
    each came from (for error messages and the brake's label)."""

    values: dict[str, Any] = field(default_factory=dict)
    source: dict[str, str] = field(default_factory=dict)

    def add(self, name: str, value: Any, where: str) -> None:
        for rad, deg in _SAME_FIELD:
            if name in (rad, deg):
                other = deg if name == rad else rad
                if other in self.values:
                    if self.source[other] == where:
                        raise UsageError(f"{where}: give {rad} or {deg}, not both (both set the same angle; "
                                         f"allowed: {allowed(rad)} or {allowed(deg)})")
                    # a later source (--set after the file) replaces the same angle
                    del self.values[other], self.source[other]
        self.values.pop(name, None)
        self.values[name] = value
        self.source[name] = where

    def describe(self) -> str:
        """``name=value (source)`` for each change, for messages."""
        return ", ".join(f"{k}={v!r} ({self.source[k]})" for k, v in self.values.items())


def read_params_file(path: str, changes: ParamChanges) -> str | None:
    """Read a TOML parameter file into ``changes``; returns its ``preset`` (or None).

    The file is flat (``NAME = VALUE`` lines, optional ``preset = "real"``) or has
    one ``[params]`` table holding them; nothing else is accepted, so a key can
    never be silently ignored.
    """
    where = f"--params {path}"
    if not path:
        raise UsageError("--params '': empty file name")
    if os.path.isdir(path):
        raise UsageError(f"{where}: is a directory, not a TOML file")
    if os.path.exists(path) and not os.path.isfile(path):
        raise UsageError(f"{where}: not a regular file (a TOML file is expected)")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise UsageError(f"{where}: {e.strerror or e}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise UsageError(f"{where}: larger than the bound of {MAX_FILE_BYTES} bytes for a parameter file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"{where}: not a UTF-8 text file (TOML is UTF-8 text)") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"{where}: invalid TOML ({e})") from None
    preset = data.pop("preset", None)
    if "params" in data:
        table = data.pop("params")
        if not isinstance(table, dict):
            raise UsageError(f"{where}: 'params' must be a [params] table, got {type(table).__name__}")
        if data:
            raise UsageError(f"{where}: top-level key(s) {', '.join(map(repr, data))} beside the [params] table "
                             "would be ignored; move them into [params]")
        if "preset" in table:
            if preset is not None:
                raise UsageError(f"{where}: 'preset' given twice (top level and in [params])")
            preset = table.pop("preset")
        data = table
    for k, v in data.items():
        if isinstance(v, dict):
            raise UsageError(f"{where}: table [{k}] is not allowed: the file must hold NAME = VALUE lines or one "
                             "[params] table of them")
        _known(k, where)
        changes.add(k, _value(k, v, where), where)
    if preset is not None and not isinstance(preset, str):
        raise UsageError(f"{where}: preset={preset!r}: must be a string, one of fundamental, real")
    return preset


def check_output_path(option: str, path: str | None, suffixes: tuple[str, ...] | None = None) -> None:
    """Refuse an output path that cannot be written, before any work is done."""
    if path is None:
        return
    if not path.strip():
        raise UsageError(f"{option} {path!r}: empty file name")
    if suffixes is not None and os.path.splitext(path)[1].lower() not in suffixes:
        raise UsageError(f"{option} {path}: file name must end in {' or '.join(suffixes)}")
    if os.path.isdir(path):
        raise UsageError(f"{option} {path}: is a directory")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise UsageError(f"{option} {path}: directory {parent} does not exist")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise UsageError(f"{option} {path}: file is not writable")
    if not os.path.exists(path) and not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: directory {parent} is not writable")


def add_backend_options(p: argparse.ArgumentParser, what: str) -> None:
    """``--backend``, ``--scheduler`` and ``--workers`` (where ``what`` runs), as
    ``brakelib map`` and ``brakelib propensity`` take them."""
    p.add_argument("--backend", choices=["local", "dask"], default="local",
                   help=f"where {what} run: this machine, or a Dask cluster")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--workers", type=int, default=None,
                   help="local processes, or workers of a temporary Dask LocalCluster (default: CPU count)")


def backend_client(args: argparse.Namespace):
    """Check ``--backend``/``--scheduler``/``--workers`` (:func:`add_backend_options`);
    the connected ``distributed.Client`` for ``--scheduler``, else None. UsageError for
    a bad combination, a missing ``distributed`` or a scheduler that does not answer."""
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers={args.workers}: must be >= 1")
    if args.scheduler and args.backend != "dask":
        raise UsageError("--scheduler needs --backend dask")
    if args.backend != "dask":
        return None
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UsageError("--backend dask needs the 'distributed' package") from None
    if not args.scheduler:
        return None
    from distributed import Client

    try:
        return Client(args.scheduler, timeout="10s")
    except OSError as e:
        raise UsageError(f"--scheduler {args.scheduler}: cannot connect ({e})") from None
