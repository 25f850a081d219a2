"""brakelib: the two-mode brake squeal model of Meehan, "Prediction and suppression of
chaotic instability in brake squeal", as a small, tested, numba-backed library.

Modules follow the paper's concepts: :mod:`presets` (Table 1), :mod:`friction`
(eqs. 5, 9, 10, 22), :mod:`model` (eqs. 1-4), :mod:`stability` (eqs. 6-14),
:mod:`limit_cycle` (eqs. 15, 20), :mod:`criteria` (eqs. 18-21), :mod:`integrate`
(the integrator core), :mod:`lyapunov`, :mod:`poincare`, :mod:`bifurcation`,
:mod:`onset`, :mod:`sweep` and :mod:`suppression`.
"""
from .presets import Params, fundamental, real, preset

__version__ = "0.1.0"
__all__ = ["Params", "fundamental", "real", "preset", "__version__"]
