"""One registry of compiled, disk-cached kernels specialised to known systems.

numba caches a kernel on disk keyed on its arguments' types; a kernel that receives
``rhs``/``jac`` as arguments is keyed on the *identity* of those dispatchers, so its
cache never hits in a new process (see :mod:`brakelib.dynamics.integrate`). A model
that wants fast start-up therefore compiles wrappers that name its rhs/jac as globals
(:mod:`brakelib.model.compiled` does so for the brake) and registers them here. The
generic tools ask :func:`kernel` for the kernel of a given kind and system, and get
the specialised one when registered or the generic one bound to the system otherwise:
the results are identical, only the start-up cost differs.
"""
from __future__ import annotations

from functools import partial
from typing import Callable

__all__ = ["register", "kernel", "registered", "fork_safe_threads"]

_REGISTRY: dict[tuple[str, int, int], tuple[object, object, Callable]] = {}


def register(kind: str, rhs, jac, specialised: Callable) -> None:
    """Register ``specialised`` as the ``kind`` kernel of the system (rhs, jac).

    ``specialised`` takes the generic kernel's arguments without the leading
    ``(rhs, jac, n)``."""
    _REGISTRY[(kind, id(rhs), id(jac))] = (rhs, jac, specialised)


def registered(kind: str, rhs, jac) -> bool:
    """Whether a specialised ``kind`` kernel is registered for (rhs, jac)."""
    entry = _REGISTRY.get((kind, id(rhs), id(jac)))
    return entry is not None and entry[0] is rhs and entry[1] is jac


def kernel(kind: str, generic: Callable, rhs, jac, n: int) -> Callable:
    """The ``kind`` kernel for the system (rhs, jac) of dimension n: the registered,
    disk-cached one if any, else ``generic`` with (rhs, jac, n) bound."""
    if registered(kind, rhs, jac):
        return _REGISTRY[(kind, id(rhs), id(jac))][2]
    return partial(generic, rhs, jac, n)


def fork_safe_threads() -> None:
    """Pick a fork-safe numba threading layer before any parallel kernel runs, unless
    the user chose one (``NUMBA_THREADING_LAYER``, or ``numba.config.THREADING_LAYER``
    set before brakelib is imported). GNU OpenMP, numba's default where TBB is absent,
    kills a process forked after a parallel kernel ran in its parent, if the child runs
    one too (the process pools of :mod:`brakelib.dynamics.sweep` fork): so the layer is
    chosen once, when :mod:`brakelib.dynamics` is imported, not at the first batch
    call, which the closed forms' parallel kernels (eq. 21 over many samples) can
    precede. Called by ``brakelib.dynamics.__init__``."""
    import os

    import numba

    if "NUMBA_THREADING_LAYER" not in os.environ and numba.config.THREADING_LAYER == "default":
        numba.config.THREADING_LAYER = "forksafe"
