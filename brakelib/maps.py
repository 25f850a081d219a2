"""Maps of the largest Lyapunov exponent over two parameters, and the simulated chaos
onsets read off them (Figure 11's markers; the maps themselves go beyond the paper).

Each grid point is one :func:`brakelib.lyapunov.lyapunov_spectrum`, evaluated through
:func:`brakelib.sweep.sweep`, so a map runs on a local process pool or a Dask cluster
with identical results. The onset along a column is the smallest value of the row
parameter at which the motion is chaotic (lambda_1 > 2 stderr, see
:mod:`brakelib.lyapunov`), known to within the grid spacing.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from .lyapunov import lyapunov_spectrum
from .presets import Params
from .sweep import sweep

__all__ = ["lambda1_point", "LyapunovMap", "lyapunov_map"]


def lambda1_point(base: Params, t_transient: float, t_total: float, dt: float | None = None,
                  **values) -> tuple[float, float, bool, bool]:
    """(lambda_1 in 1/s, its standard error, chaotic, unbounded) at
    ``base.replace(**values)`` (``dt`` None: :func:`brakelib.model.default_dt`).

    A trajectory that escapes to infinity (possible in the bilateral-contact model when
    the static load N is small: the tensile contact force reverses the friction and
    pumps energy) is reported as unbounded, with lambda_1 = stderr = 0 and chaotic
    False, instead of aborting the whole map. Module-level so that sweeps can pickle it.
    """
    try:
        s = lyapunov_spectrum(base.replace(**values), t_transient=t_transient, t_total=t_total, dt=dt)
    except RuntimeError as e:
        if "diverged" not in str(e):
            raise
        return 0.0, 0.0, False, True
    return float(s.exponents[0]), float(s.stderr[0]), bool(s.chaotic), False


@dataclass(frozen=True)
class LyapunovMap:
    """lambda_1 (1/s) on the grid ``x`` (columns, parameter ``x_name``) by ``y`` (rows,
    ``y_name``): arrays of shape (len(y), len(x)); ``unbounded`` marks points whose
    trajectory escaped to infinity (lambda_1 = 0 there, see :func:`lambda1_point`);
    ``seconds`` wall time."""

    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    lambda1: np.ndarray
    stderr: np.ndarray
    chaotic: np.ndarray
    unbounded: np.ndarray
    seconds: float
    t_transient: float
    t_total: float

    def onsets(self) -> list:
        """Per column: the smallest y at which the motion is chaotic, or None."""
        out = []
        for j in range(self.x.size):
            rows = np.nonzero(self.chaotic[:, j])[0]
            out.append(float(self.y[rows[0]]) if rows.size else None)
        return out

    @property
    def resolution(self) -> float:
        """Grid spacing of y: the onsets' uncertainty."""
        return float(np.min(np.diff(np.sort(self.y)))) if self.y.size > 1 else float("inf")


def lyapunov_map(base: Params, x_name: str, x, y_name: str, y, *, t_transient: float, t_total: float,
                 dt: float | None = None, backend: str = "local", client=None, n_workers: int | None = None,
                 progress: bool = False) -> LyapunovMap:
    """lambda_1 over the grid x by y (any :meth:`Params.replace` names, e.g.
    ``theta_deg`` and ``mu_s``), through :func:`brakelib.sweep.sweep`. ``dt`` (s)
    fixes the step for every point (default: each point's ``default_dt``)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    t0 = time.perf_counter()
    func = partial(lambda1_point, base, t_transient, t_total, dt)
    res = sweep(func, {y_name: y, x_name: x}, backend=backend, client=client, n_workers=n_workers,
                progress=progress)
    arr = np.array(res.results, dtype=object).reshape(y.size, x.size, 4)
    return LyapunovMap(x_name=x_name, x=x, y_name=y_name, y=y, lambda1=arr[..., 0].astype(float),
                       stderr=arr[..., 1].astype(float), chaotic=arr[..., 2].astype(bool),
                       unbounded=arr[..., 3].astype(bool),
                       seconds=time.perf_counter() - t0, t_transient=t_transient, t_total=t_total)
