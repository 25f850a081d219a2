"""Results computed once per run of the chapters, shared by every chapter that asks.

Some results do not depend on the chapter that needs them: the fundamental model's
exact chaos boundary is drawn by the bifurcation chapter and by Figure 11 of the
suppression chapter, the real brake's Neimark-Sacker curve by both as well. Each
chapter keeps its own call (so it runs alone, and a reader sees where the curve comes
from) and wraps it in :func:`computed`: within one run of the chapters (``make book``,
the nbval step of ``make test``, ``make refresh-notebooks``) the first chapter to ask
computes it and every later one loads it.

How. The Makefile points :data:`ENV` at a directory of its own for each such run and
empties it when the run starts, so every run computes each result once and nothing is
reused from an earlier run (nbval in ``make test`` recomputes what it checks). A result
is pickled there under a key: the SHA-256 of the function's module and name, its
pickled arguments and the library's source files. A chapter that asks while another
computes the same key waits for that result (a lock file per key, ``fcntl.flock``)
instead of computing it too. Without :data:`ENV` (a notebook run by hand, ``make run``,
the unit tests) every call computes. The arguments must pickle to the same bytes for
the same inputs, as :class:`brakelib.Params`, numbers, strings, tuples and numpy arrays
do; the result is what the function returns, bit for bit (it is deterministic).
"""
from __future__ import annotations

import fcntl
import hashlib
import os
import pickle
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

__all__ = ["ENV", "computed", "cache_dir"]

#: The environment variable naming this run's result directory.
ENV = "BRAKELIB_RESULT_CACHE"


@lru_cache(maxsize=1)
def _source_hash() -> str:
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def cache_dir() -> Path | None:
    """This run's result directory (:data:`ENV`), or None when results are not shared."""
    d = os.environ.get(ENV, "").strip()
    return Path(d) if d else None


def _key(func: Callable, args: tuple, kwargs: dict) -> str:
    h = hashlib.sha256()
    h.update(f"{func.__module__}.{func.__qualname__}".encode())
    h.update(pickle.dumps((args, sorted(kwargs.items())), protocol=4))
    h.update(_source_hash().encode())
    return h.hexdigest()[:32]


def computed(func: Callable, *args, **kwargs) -> Any:
    """``func(*args, **kwargs)``, computed once per run of the chapters (module docstring).

    Parameters
    ----------
    func : callable
        A module-level function of brakelib (its module and name are part of the key).
    *args, **kwargs
        Its arguments; they must pickle.

    Returns
    -------
    object
        What ``func`` returns: computed here, or loaded from this run's directory where
        another chapter computed it with the same arguments.

    Raises
    ------
    TypeError
        Arguments that do not pickle (named), or a ``func`` that is not a module-level function.

    Examples
    --------
    Without :data:`ENV` it is the call itself:

    >>> import math
    >>> computed(math.hypot, 3.0, 4.0)
    5.0
    """
    if not callable(func) or "<" in getattr(func, "__qualname__", "<"):
        raise TypeError(f"computed: {func!r} is not a module-level function")
    d = cache_dir()
    if d is None:
        return func(*args, **kwargs)
    try:
        key = _key(func, args, kwargs)
    except (pickle.PicklingError, TypeError, AttributeError) as e:
        raise TypeError(f"computed({func.__qualname__}): its arguments do not pickle ({e})") from None
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"{func.__qualname__}-{key}.pkl"
    with open(d / f"{path.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            return pickle.loads(path.read_bytes())
        result = func(*args, **kwargs)
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(pickle.dumps(result, protocol=4))
        os.replace(tmp, path)
        return result
