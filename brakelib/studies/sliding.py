"""Simulated negative sliding of sampled brakes: does the contact slide backwards on the
settled motion? The simulation behind eq. (21)'s verdict.

Eq. (21) predicts mu_crit, the friction above which the limit cycle grows until the
sliding ratio zeta (eq. 2) turns negative on part of each period (negative sliding, the
paper's condition for chaotic squeal, section 2.3); :mod:`brakelib.studies.linear`
evaluates it per sample. Here each sample is simulated instead
(:func:`brakelib.model.equations.simulate`, adaptive DOPRI5 at ``rtol``, from the preset's
initial state): after ``t_transient`` the motion is sampled ``samples_per_period`` times
per squeal period over ``t_total`` from the integrator's dense output, and the sample
slides negatively where zeta < 0 at any sampled time. An excursion shorter than the
sampling interval can be missed, so the simulated occurrence is a lower bound at that
resolution (64 points per period by default: a zeta < 0 phase shorter than 1/64 of a
period).

Horizons are squeal periods of each sample (:class:`~brakelib.dynamics.system.Periods`)
or seconds. A sample whose trajectory escapes to infinity is ``unbounded``, one whose
integration fails ``failed``; neither has a verdict. The samples run through
:func:`brakelib.dynamics.sweep.sweep` (serial, a local pool or Dask), one task each.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from brakelib.dynamics.sweep import FAILED, OK, UNBOUNDED, sweep
from brakelib.dynamics.system import Periods
from brakelib.model.equations import simulate

__all__ = ["SlidingResult", "simulated_negative_sliding", "DEFAULT_TRANSIENT", "DEFAULT_TOTAL",
           "SAMPLES_PER_PERIOD"]

#: Default horizons, squeal periods of each sample: the transient discarded, the record.
DEFAULT_TRANSIENT, DEFAULT_TOTAL = Periods(150), Periods(50)
#: Default sampling of the record, points per squeal period.
SAMPLES_PER_PERIOD = 64


@dataclass(frozen=True)
class SlidingResult:
    """Per sample: ``negative`` (zeta < 0 at some sampled time of the record),
    ``fraction`` of the record's samples with zeta < 0, ``min_zeta`` the smallest zeta
    (NaN without a result), ``status`` ("ok", "unbounded", "failed"); ``seconds`` the
    wall time."""

    negative: np.ndarray
    fraction: np.ndarray
    min_zeta: np.ndarray
    status: np.ndarray
    seconds: float

    @property
    def defined(self) -> np.ndarray:
        return self.status == OK


def _one(params, t_transient, t_total, samples_per_period: int, rtol: float) -> dict:
    sys_ = params.as_system()
    t_tr, t_to = sys_.seconds(t_transient, "t_transient"), sys_.seconds(t_total, "t_total")
    n_out = max(2, int(round(samples_per_period * t_to / float(sys_.time_scale))) + 1)
    try:
        sim = simulate(params, t_tr + t_to, t_transient=t_tr, n_out=n_out, method="dopri5", rtol=rtol,
                       atol=rtol * 1e-6)
    except RuntimeError as e:
        if "diverged" in str(e) or "escaped" in str(e):
            return {"unbounded": True}
        raise
    return {"unbounded": False, "fraction": sim.negative_sliding_fraction, "min_zeta": float(sim.zeta.min())}


def simulated_negative_sliding(samples, t_transient=DEFAULT_TRANSIENT, t_total=DEFAULT_TOTAL, *,
                               samples_per_period: int = SAMPLES_PER_PERIOD, rtol: float = 1e-6,
                               backend: str = "local", client=None, n_workers: int | None = 1) -> SlidingResult:
    """Whether each sample of ``samples`` (:class:`~brakelib.studies.scatter.Samples`)
    slides negatively on its simulated, settled motion (see the module docstring).

    Parameters
    ----------
    samples : Samples
        The sampled brakes.
    t_transient, t_total : float or Periods
        Transient discarded and record examined (s, or squeal periods of each sample).
    samples_per_period : int
        Sampling of the record, points per squeal period, >= 4.
    rtol : float
        The adaptive integrator's relative tolerance, in (0, 1e-2].
    backend, client, n_workers
        Where the samples run (:func:`brakelib.dynamics.sweep.sweep`; ``n_workers`` 1:
        serially in this process).

    Returns
    -------
    SlidingResult
        The verdict, the fraction of the record with zeta < 0 and the smallest zeta of
        each sample, with its status.

    Raises
    ------
    ValueError
        For ``samples_per_period`` < 4 or ``rtol`` outside (0, 1e-2].

    Examples
    --------
    The real brake at 10% damping slides negatively (eq. 21: mu_crit 0.334 < mu_s = 0.8):

    >>> import brakelib
    >>> from brakelib.studies.scatter import sample, scatter_from_mapping
    >>> brake = brakelib.real().with_damping(0.1)
    >>> s = sample(scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.01}}, brake), brake, 2)
    >>> simulated_negative_sliding(s, Periods(50), Periods(20)).negative.tolist()
    [True, True]
    """
    if int(samples_per_period) != samples_per_period or samples_per_period < 4:
        raise ValueError(f"samples_per_period={samples_per_period!r}: must be an integer >= 4")
    if not 0 < rtol <= 1e-2:
        raise ValueError(f"rtol={rtol!r}: must be > 0 and <= 0.01")
    t0 = time.perf_counter()
    n = samples.n
    res = sweep(partial(_one, t_transient=t_transient, t_total=t_total, samples_per_period=int(samples_per_period),
                        rtol=float(rtol)), [samples.params(i) for i in range(n)], backend=backend, client=client,
                n_workers=n_workers)
    frac, zmin = np.full(n, np.nan), np.full(n, np.nan)
    status = np.array(res.status, dtype=object)
    for i, (st, v) in enumerate(zip(res.status, res.results)):
        if st == OK:
            frac[i], zmin[i] = v["fraction"], v["min_zeta"]
    status[[i for i, s in enumerate(res.status) if s not in (OK, UNBOUNDED)]] = FAILED
    return SlidingResult(np.nan_to_num(frac, nan=0.0) > 0, frac, zmin, status.astype(str),
                         time.perf_counter() - t0)
