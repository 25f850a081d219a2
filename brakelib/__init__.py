"""brakelib: the two-mode brake squeal model of Meehan, "Prediction and suppression of
chaotic instability in brake squeal", as a small, tested, numba-backed library.

The package is grouped so the design shows:

- :mod:`brakelib.model`: the paper's physics (parameters, presets, friction law,
  equations of motion, stability, limit cycle, chaos criteria; eqs. 1-22);
- :mod:`brakelib.dynamics`: tools for any compiled system (integrator core, Lyapunov
  spectra, Poincare sections, bifurcation diagrams, onsets, sweeps, maps);
- :mod:`brakelib.design`: design tools (suppression, Table 2);
- :mod:`brakelib.book`: the book's bookkeeping (paper numbers, claims, plot style);
- :mod:`brakelib.cli`: the ``brakelib`` command line.

Short paths stay available: ``brakelib.fundamental()``, ``brakelib.Params`` and the
modules by their concept, e.g. ``from brakelib import criteria, lyapunov``.
"""
from __future__ import annotations

import importlib

__version__ = "0.2.0"

#: The model's names at the top level, imported on first use (so that importing
#: :mod:`brakelib.dynamics` loads no brake module).
SHORT_NAMES = {"Params": "brakelib.model.params", "fundamental": "brakelib.model.presets",
               "real": "brakelib.model.presets", "preset": "brakelib.model.presets"}

#: Short module names a reader uses, and where each lives.
SHORT_PATHS = {
    "params": "brakelib.model.params", "presets": "brakelib.model.presets", "friction": "brakelib.model.friction",
    "equations": "brakelib.model.equations", "stability": "brakelib.model.stability",
    "limit_cycle": "brakelib.model.limit_cycle", "criteria": "brakelib.model.criteria",
    "integrate": "brakelib.dynamics.integrate", "lyapunov": "brakelib.dynamics.lyapunov",
    "poincare": "brakelib.dynamics.poincare", "bifurcation": "brakelib.dynamics.bifurcation",
    "onset": "brakelib.dynamics.onset", "sweep": "brakelib.dynamics.sweep", "maps": "brakelib.studies.maps",
    "systems": "brakelib.dynamics.systems", "suppression": "brakelib.design.suppression",
    "paper": "brakelib.book.paper", "report": "brakelib.book.report", "plotting": "brakelib.book.plotting",
    "notebook": "brakelib.book.notebook",
}

__all__ = ["Params", "fundamental", "real", "preset", "__version__", *SHORT_PATHS]


def __getattr__(name: str):
    """``brakelib.<concept>`` and ``brakelib.Params``/``fundamental``/``real``/``preset``
    import their module on first use (PEP 562)."""
    if name in SHORT_PATHS:
        value = importlib.import_module(SHORT_PATHS[name])
    elif name in SHORT_NAMES:
        value = getattr(importlib.import_module(SHORT_NAMES[name]), name)
    else:
        raise AttributeError(f"module 'brakelib' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(SHORT_PATHS) | set(SHORT_NAMES))
