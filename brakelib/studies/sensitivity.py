"""Variance-based sensitivity: first-order and total Sobol indices, with bootstrap
confidence intervals, of the smooth outputs of a scattered brake.

Estimator: ``scipy.stats.sobol_indices`` (Saltelli et al. 2010: the first-order index
by Saltelli's estimator, the total index by Jansen's, from the two independent sample
matrices A, B and the d mixed matrices A_B^(i), n (d + 2) model runs, n a power of two
drawn by scrambled Sobol QMC), and its ``bootstrap`` for the 95% intervals (percentile
bootstrap over the n rows; ``*_conf`` is the interval's half-width, as SALib reports).
The tests check it on the Ishigami function against the analytic indices.

The brake outputs (:func:`brake_sensitivity`): the largest real part of the
eigenvalues of the linearisation (1/s), mu_crit of eqs. (19) and (21), and the squeal frequency
(Hz), each a closed form of :mod:`brakelib.studies.linear`. Sobol indices assume
independent inputs: correlations of the scatter file are left out here (the indices
are those of the independent marginals) and the operating matrix is not sampled (the
brake's own operating point). An output undefined at some sample (eq. 19 has no root
there) gets no indices, with the reason.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import stats

from brakelib.dynamics.system import Periods
from brakelib.model.params import FIELDS, Params

__all__ = ["SobolIndex", "SobolTable", "sobol_indices", "brake_sensitivity", "lambda1_sensitivity", "BRAKE_OUTPUTS"]

#: The smooth outputs of :func:`brake_sensitivity`: name -> (attribute of
#: LinearOutputs, unit).
BRAKE_OUTPUTS = {"max_real_eigenvalue": ("max_real", "1/s"), "mu_crit_19": ("mu_crit_19", "1"),
                 "mu_crit_21": ("mu_crit_21", "1"),
                 "squeal_frequency": ("frequency_hz", "Hz")}


@dataclass(frozen=True)
class SobolIndex:
    """One parameter's indices of one output: ``S1`` first order, ``ST`` total, each
    with its 95% bootstrap interval (``*_low``, ``*_high``) and half-width ``*_conf``."""

    S1: float
    S1_low: float
    S1_high: float
    ST: float
    ST_low: float
    ST_high: float

    @property
    def S1_conf(self) -> float:
        return (self.S1_high - self.S1_low) / 2

    @property
    def ST_conf(self) -> float:
        return (self.ST_high - self.ST_low) / 2

    def as_dict(self) -> dict:
        return {"S1": self.S1, "S1_conf": self.S1_conf, "ST": self.ST, "ST_conf": self.ST_conf}


@dataclass(frozen=True)
class SobolTable:
    """The indices of each output: ``indices`` output -> parameter -> SobolIndex (None
    with ``reasons[output]`` where the output is undefined somewhere), ``n`` base
    samples (n (d + 2) runs)."""

    indices: dict
    reasons: dict
    n: int

    def ranking(self, output: str) -> list[str]:
        """Parameters by decreasing total index of ``output``."""
        table = self.indices.get(output) or {}
        return sorted(table, key=lambda k: -table[k].ST)

    def as_dict(self) -> dict:
        out = {}
        for o, table in self.indices.items():
            if table is None:
                out[o] = None
                out[f"{o}_reason"] = self.reasons[o]
            else:
                out[o] = {k: table[k].as_dict() for k in self.ranking(o)}
        return out

    def text(self) -> str:
        lines = [f"Sobol indices ({self.n} base samples; S1 first order, ST total, 95% bootstrap half-widths):"]
        for o, table in self.indices.items():
            if table is None:
                lines.append(f"  {o}: undefined ({self.reasons[o]})")
                continue
            parts = [f"{k} S1={t.S1:.2f}+-{t.S1_conf:.2f} ST={t.ST:.2f}+-{t.ST_conf:.2f}"
                     for k, t in ((k, table[k]) for k in self.ranking(o))]
            lines.append(f"  {o}: " + "; ".join(parts))
        return "\n".join(lines)


def sobol_indices(func: Callable[[np.ndarray], np.ndarray], dists: Sequence, names: Sequence[str],
                  outputs: Sequence[str], n: int = 1024, seed: int = 0, n_resamples: int = 200) -> SobolTable:
    """First-order and total Sobol indices of ``func`` (x of shape (d, m) -> outputs
    of shape (len(outputs), m)) for independent inputs with the frozen
    ``scipy.stats`` distributions ``dists``; ``n`` base samples (rounded up to a power
    of two), ``seed`` the QMC seed, ``n_resamples`` bootstrap resamples."""
    if len(dists) != len(names) or not names:
        raise ValueError("sobol_indices: need one distribution per name, at least one")
    n = 1 << max(1, math.ceil(math.log2(max(int(n), 2))))
    undefined = np.zeros(len(outputs), int)

    # scipy 1.17 fails on one input and one output (its indices become scalars): the
    # output is then given twice and the copy dropped
    twice = len(names) == 1 and len(outputs) == 1

    def wrapped(x):
        y = np.atleast_2d(np.asarray(func(x), dtype=float))
        bad = ~np.isfinite(y)
        undefined[:] += bad.sum(axis=1)
        y = np.where(bad, 0.0, y)
        return np.vstack([y, y]) if twice else y

    res = stats.sobol_indices(func=wrapped, n=n, dists=list(dists), rng=np.random.default_rng(seed))
    # scipy's SobolResult.bootstrap takes no generator and resamples from numpy's global
    # RandomState: seeded here from ``seed`` (and the caller's state put back), the
    # intervals are the same on every run, as the indices are
    state = np.random.get_state()
    try:
        np.random.seed(int(seed) % 2**32)
        with warnings.catch_warnings():  # an undefined (zeroed) or constant output: reported below, not warned
            warnings.simplefilter("ignore")
            boot = res.bootstrap(confidence_level=0.95, n_resamples=int(n_resamples))
    finally:
        np.random.set_state(state)
    # (outputs, inputs) whatever scipy squeezed: one output or one input gives it 1-D arrays
    shape = (len(outputs) + twice, len(names))
    s1, st = (np.reshape(a, shape) for a in (res.first_order, res.total_order))
    s1l, s1h, stl, sth = (np.reshape(a, shape) for a in (
        boot.first_order.confidence_interval.low, boot.first_order.confidence_interval.high,
        boot.total_order.confidence_interval.low, boot.total_order.confidence_interval.high))
    indices, reasons = {}, {}
    for j, o in enumerate(outputs):
        if undefined[j]:
            indices[o], reasons[o] = None, (f"not finite at {undefined[j]} of {n * (len(names) + 2)} evaluations "
                                            "(e.g. eq. 19 has no root there)")
            continue
        if not np.all(np.isfinite(s1[j])):
            indices[o], reasons[o] = None, "zero variance: the output does not change over the scatter"
            continue
        # a parameter without effect gives the same index in every resample, where the BCa
        # interval is undefined (NaN): its interval is then the point itself
        ci = lambda v, lo_hi: lo_hi if math.isfinite(lo_hi) else v  # noqa: E731
        indices[o] = {k: SobolIndex(float(s1[j, i]), ci(float(s1[j, i]), float(s1l[j, i])),
                                    ci(float(s1[j, i]), float(s1h[j, i])), float(st[j, i]),
                                    ci(float(st[j, i]), float(stl[j, i])), ci(float(st[j, i]), float(sth[j, i])))
                      for i, k in enumerate(names)}
    return SobolTable(indices, reasons, n)


def brake_sensitivity(scatter, brake: Params, n: int = 1024, seed: int = 0, n_resamples: int = 200) -> SobolTable:
    """Sobol indices of :data:`BRAKE_OUTPUTS` over the scattered parameters of
    ``scatter`` (independent marginals, no matrix) around ``brake``."""
    from brakelib.studies.linear import linear_outputs

    sc = scatter.with_means(brake)
    names = sc.names
    if not names:
        raise ValueError("sensitivity: the scatter file scatters no parameter")

    def func(x):
        m = x.shape[1]
        v = {k: np.full(m, float(getattr(brake, k))) for k in FIELDS}
        for i, k in enumerate(names):
            v[k] = x[i]
        out = linear_outputs(v)
        return np.vstack([getattr(out, attr) for attr, _ in BRAKE_OUTPUTS.values()])

    return sobol_indices(func, [m.frozen() for m in sc.marginals], names, list(BRAKE_OUTPUTS), n=n, seed=seed,
                         n_resamples=n_resamples)


def lambda1_sensitivity(scatter, brake: Params, n: int = 64, seed: int = 0, n_resamples: int = 200,
                        t_transient=Periods(150), t_total=Periods(500), chunk: int = 64) -> SobolTable:
    """Sobol indices of lambda_1 (1/s) over the scattered parameters of ``scatter``
    (independent marginals, no matrix) around ``brake``.

    Parameters
    ----------
    scatter : Scatter
        The scatter (:mod:`brakelib.studies.scatter`).
    brake : Params
        The nominal brake.
    n : int
        Base samples (rounded up to a power of two): n (d + 2) lambda_1 runs, d the
        scattered parameters.
    seed, n_resamples : int
        The QMC seed and the bootstrap resamples.
    t_transient, t_total : float or Periods
        Each run's horizons (s, or squeal periods), as the chaos outcome's
        (:mod:`brakelib.studies.chaos`).
    chunk : int
        Runs per parallel batch call (:func:`brakelib.dynamics.lyapunov.lyapunov_batch`).

    Returns
    -------
    SobolTable
        The output ``lambda1``; undefined, with the reason, where a run escaped to
        infinity (lambda_1 has no value there).

    Raises
    ------
    ValueError
        If the scatter scatters no parameter.
    """
    from brakelib.dynamics.lyapunov import lyapunov_batch

    sc = scatter.with_means(brake)
    names = sc.names
    if not names:
        raise ValueError("sensitivity: the scatter file scatters no parameter")

    def func(x):
        pts = [brake.replace(**{k: float(x[i, j]) for i, k in enumerate(names)}) for j in range(x.shape[1])]
        lam = []
        for a in range(0, len(pts), max(1, int(chunk))):
            specs = lyapunov_batch(pts[a:a + chunk], t_transient, t_total)
            lam += [math.nan if sp is None else sp.lambda1 for sp in specs]
        return np.array([lam])

    return sobol_indices(func, [m.frozen() for m in sc.marginals], names, ["lambda1"], n=n, seed=seed,
                         n_resamples=n_resamples)
