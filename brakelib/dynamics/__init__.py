"""Tools for any compiled autonomous system ``rhs(y, p, out)`` / ``jac(y, p, J)``
(:mod:`~brakelib.dynamics.system`), independent of the brake model (importing any of
them loads no module of :mod:`brakelib.model`, :mod:`brakelib.studies`,
:mod:`brakelib.design`, :mod:`brakelib.book` or :mod:`brakelib.cli`: tests/test_layering.py):

- :mod:`~brakelib.dynamics.integrate`: the one integrator core (RK4, DOPRI5, tangents);
- :mod:`~brakelib.dynamics.solver`: the integrator's settings as one record (:class:`SolverOptions`) and
  the one place they are decided (:func:`resolve`);
- :mod:`~brakelib.dynamics.kernels`: the registry of disk-cached specialised kernels;
- :mod:`~brakelib.dynamics.lyapunov`: Lyapunov spectra (eqs. 16-17);
- :mod:`~brakelib.dynamics.zero_one`: the 0-1 test for chaos of any scalar time series (Gottwald-Melbourne);
- :mod:`~brakelib.dynamics.poincare`: Poincare sections;
- :mod:`~brakelib.dynamics.bifurcation`: periods and bifurcation diagrams;
- :mod:`~brakelib.dynamics.onset`: chaos onsets by bisection;
- :mod:`~brakelib.dynamics.sweep`: parameter sweeps, serial, process pool or Dask;
- :mod:`~brakelib.dynamics.store`: a sweep streamed to a labelled, resumable Zarr store;
- :mod:`~brakelib.dynamics.systems`: reference systems with exact answers (Lorenz, linear).
"""
from brakelib.dynamics.kernels import fork_safe_threads as _fork_safe_threads

_fork_safe_threads()

from brakelib.dynamics.solver import ResolvedSolver, SolverDefaults, SolverOptions, resolve  # noqa: E402

__all__ = ["SolverOptions", "SolverDefaults", "ResolvedSolver", "resolve"]
