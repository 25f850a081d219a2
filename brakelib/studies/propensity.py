"""Squeal propensity: how often a brake squeals under part-to-part scatter and over
an operating matrix, as ``brakelib propensity`` computes it (issue 19).

One study draws n brakes from a scatter description
(:mod:`brakelib.studies.scatter`; scrambled Sobol QMC or Monte Carlo), evaluates the
outcomes asked for, and reports each occurrence with its 95% Wilson interval and its
convergence (:mod:`brakelib.studies.occurrence`):

- ``instability``: an eigenvalue of the linearisation with a positive real part
  (eqs. 6-8, structural damping; :mod:`brakelib.studies.linear`);
- ``stiffness_coupling``: mu_s above eq. (19)'s mu_crit;
- ``negative_sliding``: mu_s above eq. (21)'s mu_crit;
- ``chaos``: lambda_1's verdict (:mod:`brakelib.studies.chaos`; costly, opt-in);
- ``negative_sliding_simulated``: zeta < 0 on the simulated, settled motion
  (:mod:`brakelib.studies.sliding`; a simulation per sample, opt-in): eq. (21)'s
  verdict checked sample by sample.

Optionally the Sobol indices of the smooth outputs (:mod:`brakelib.studies.sensitivity`)
and the robust suppression table (:mod:`brakelib.studies.robust`).

Cost (measured on 2 shared cores of an AMD EPYC, numba kernels cached): the three
closed-form outcomes of 10^5 samples of the real brake with 5 scattered parameters,
a correlation and a 3-cell matrix take 3.2-3.7 s (sampling 0.5 s, the batched 4 x 4
eigenvalues 1.4-1.9 s, eq. (19) 0.01 s, eq. (21)'s compiled kernel 1.3 s). The chaos
outcome (default horizons, 150 + 500 squeal periods, chunks of 16, kernels compiled)
ran at 23 samples per second for the README's brake (1000 samples in 43 s) and 27 for
the real brake at 10% damping under the book's scatter (256 in 9.3 s), 2026-12-18;
shorter horizons scale it down proportionally. (An earlier figure here, 0.18 samples
per second, timed 32 samples together with the batch kernel's compilation.)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from brakelib.dynamics.solver import take_options
from brakelib.model.params import Params
from brakelib.studies.occurrence import Convergence, Occurrence, convergence, occurrence, wilson_interval
from brakelib.studies.scatter import Samples, Scatter, sample

__all__ = ["OUTCOMES", "CLOSED_FORM", "PropensityResult", "MatrixOccurrence", "propensity"]

OUTCOMES = ("instability", "stiffness_coupling", "negative_sliding", "chaos", "negative_sliding_simulated")
CLOSED_FORM = OUTCOMES[:3]


@dataclass(frozen=True)
class MatrixOccurrence:
    """One outcome's occurrence over some axes of the operating matrix, pooled over the
    others (their cells' samples added up): ``axes`` the axis names, ``values`` one
    array of values per axis, and arrays of shape (len(values[0]), len(values[1]), ...):
    ``k`` samples with the outcome, ``n`` samples with a verdict, ``occurrence`` k / n
    and its 95% Wilson interval ``ci_low``, ``ci_high`` (NaN where n = 0)."""

    outcome: str
    axes: tuple[str, ...]
    values: tuple[np.ndarray, ...]
    k: np.ndarray
    n: np.ndarray
    occurrence: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray


@dataclass(frozen=True)
class PropensityResult:
    """A study's results: ``n`` samples, ``outcomes`` name -> :class:`Occurrence`,
    ``convergence`` name -> :class:`Convergence`, ``cells`` the occurrence of each
    outcome per matrix cell (list of dicts, empty without a matrix), ``sobol`` a
    :class:`~brakelib.studies.sensitivity.SobolTable` or None, ``robust`` a list of
    :class:`~brakelib.studies.robust.RobustChange`, ``chaos`` the
    :class:`~brakelib.studies.chaos.ChaosResult` or None, ``sliding`` the
    :class:`~brakelib.studies.sliding.SlidingResult` or None, ``sobol_lambda1`` the Sobol
    indices of lambda_1 (a SobolTable) or None, ``seconds`` wall time,
    ``timings`` per stage (s)."""

    n: int
    sampler: str
    seed: int
    outcomes: dict
    convergence: dict
    cells: list = field(default_factory=list)
    sobol: object = None
    robust: list = field(default_factory=list)
    chaos: object = None
    sliding: object = None
    sobol_lambda1: object = None
    seconds: float = 0.0
    timings: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """``{samples, sampler, seed, outcomes: {NAME: {occurrence, ci_low, ci_high, n, k,
        undefined}}, cells, sobol: {OUTPUT: {PARAM: {S1, S1_conf, ST, ST_conf}}},
        robust_suppression: [...], seconds, timings}``."""
        d = {"samples": self.n, "sampler": self.sampler, "seed": self.seed,
             "outcomes": {k: o.as_dict() for k, o in self.outcomes.items()},
             "cells": self.cells,
             "sobol": ({} if self.sobol is None else self.sobol.as_dict())
             | ({} if self.sobol_lambda1 is None else self.sobol_lambda1.as_dict()),
             "robust_suppression": [r.as_dict() for r in self.robust],
             "seconds": self.seconds, "timings": self.timings}
        if self.chaos is not None and self.chaos.store:
            d["store"] = self.chaos.store
        return d

    def by_matrix(self, outcome: str, axes: Sequence[str]) -> MatrixOccurrence:
        """The occurrence of ``outcome`` over the matrix axes ``axes`` (in that order),
        pooled over the other axes; ValueError for an outcome not computed or an axis
        not in the matrix."""
        if outcome not in self.outcomes:
            raise ValueError(f"outcome={outcome!r}: not computed here; computed: {', '.join(self.outcomes)}")
        names = list(self.cells[0]["cell"]) if self.cells else []
        bad = [a for a in axes if a not in names]
        if bad or not axes:
            raise ValueError(f"axes={list(axes)!r}: must be among the matrix axes ({', '.join(names) or 'no matrix'})")
        values = tuple(np.array(sorted({c["cell"][a] for c in self.cells})) for a in axes)
        k, n = np.zeros(tuple(v.size for v in values)), np.zeros(tuple(v.size for v in values))
        for c in self.cells:
            at = tuple(int(np.searchsorted(v, c["cell"][a])) for v, a in zip(values, axes))
            k[at] += c["outcomes"][outcome]["k"]
            n[at] += c["outcomes"][outcome]["n"]
        with np.errstate(invalid="ignore", divide="ignore"):
            occ = np.where(n > 0, k / np.maximum(n, 1), np.nan)
            lo, hi = wilson_interval(k, np.maximum(n, 1))
        return MatrixOccurrence(outcome, tuple(axes), values, k.astype(int), n.astype(int), occ,
                                np.where(n > 0, lo, np.nan), np.where(n > 0, hi, np.nan))

    def text(self) -> str:
        lines = [o.text() for o in self.outcomes.values()]
        if self.cells:
            lines.append("per matrix cell:")
            for c in self.cells:
                cell = ", ".join(f"{k}={v:g}" for k, v in c["cell"].items())
                occ = ", ".join(f"{k} {100 * v['occurrence']:.1f}%" for k, v in c["outcomes"].items()
                                if v["occurrence"] is not None)
                lines.append(f"  {cell} ({c['n']} samples): {occ}")
        if self.sobol is not None:
            lines.append(self.sobol.text())
        if self.sobol_lambda1 is not None:
            lines.append(self.sobol_lambda1.text())
        if self.robust:
            lines.append(f"robust suppression (instability below {100 * self.robust[0].target:g}% at 95% "
                         "confidence) beside eq. (19)'s deterministic change:")
            lines += ["  " + r.text() for r in self.robust]
        return "\n".join(lines)


def _per_cell(samples: Samples, verdicts: dict, defined: dict) -> list:
    if len(samples.cells) <= 1:
        return []
    out = []
    for j, c in enumerate(samples.cells):
        sel = samples.cell == j
        occ = {k: occurrence(k, v[sel], defined[k][sel]).as_dict() for k, v in verdicts.items()}
        for v in occ.values():
            if v["n"] == 0:
                v["occurrence"] = v["ci_low"] = v["ci_high"] = None
        out.append({"cell": c, "n": int(sel.sum()), "outcomes": occ})
    return out


def _timed(timings: dict, key: str, fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, its wall time stored in ``timings[key]`` (s)."""
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    timings[key] = time.perf_counter() - t
    return out


def _closed_form(samples: Samples, closed: Sequence[str], timings: dict) -> tuple[dict, dict]:
    """The closed-form verdicts of every sample (:mod:`brakelib.studies.linear`) and
    where each is defined (eq. 21 is not everywhere)."""
    verdicts, defined = {}, {}
    if not closed:
        return verdicts, defined
    from brakelib.studies.linear import linear_outputs

    lin = _timed(timings, "closed_form", linear_outputs, samples.values, eq21="negative_sliding" in closed)
    for o in closed:
        if o == "negative_sliding":
            verdicts[o], defined[o] = lin.negative_sliding, lin.negative_sliding_defined
        else:
            verdicts[o], defined[o] = getattr(lin, o), np.ones(samples.n, bool)
    return verdicts, defined


def _sobol_tables(brake, scatter, seed, sobol, sobol_n, sobol_lambda1_n, chaos_kw, say, timings):
    """The Sobol tables of the closed-form outputs and of lambda_1 (None where not asked for)."""
    table = table_l1 = None
    if sobol:
        from brakelib.studies.sensitivity import brake_sensitivity

        say(f"Sobol indices: {sobol_n} base samples x ({len(scatter.names)} + 2) closed-form evaluations")
        table = _timed(timings, "sobol", brake_sensitivity, scatter, brake, n=sobol_n, seed=seed)
    if sobol_lambda1_n > 0:
        from brakelib.studies.sensitivity import lambda1_sensitivity

        say(f"Sobol indices of lambda_1: {sobol_lambda1_n} base samples x ({len(scatter.names)} + 2) runs")
        hz = {k: v for k, v in (chaos_kw or {}).items() if k in ("t_transient", "t_total", "chunk")}
        table_l1 = _timed(timings, "sobol_lambda1", lambda1_sensitivity, scatter, brake, n=sobol_lambda1_n,
                          seed=seed, **hz)
    return table, table_l1


#: :func:`propensity`'s keyword shortcuts and their defaults
_STUDY_PLAIN = {"sobol": False, "sobol_n": 1024, "sobol_lambda1_n": 0, "robust": False, "target": 0.01, "store": None,
                "resume": False, "chaos_kw": None, "sliding_kw": None, "progress": None}


def propensity(brake: Params, scatter: Scatter, n: int = 10_000, outcomes: Sequence[str] = CLOSED_FORM, *,
               sampler: str = "sobol", seed: int = 0, matrix: bool = False, **options) -> PropensityResult:
    """Run a propensity study (see the module docstring).

    ``brake`` the nominal brake, ``scatter`` its scatter, ``n`` samples, ``outcomes``
    among :data:`OUTCOMES`; ``sampler`` "sobol" or "mc" and ``seed`` (reproducible);
    ``matrix`` spread the samples over the scatter's operating matrix; ``sobol`` also
    the Sobol indices (``sobol_n`` base samples); ``sobol_lambda1_n`` > 0 those of
    lambda_1 too, from that many base samples (n (d + 2) lambda_1 runs, horizons from
    ``chaos_kw``; :func:`~brakelib.studies.sensitivity.lambda1_sensitivity`); ``robust`` the robust suppression
    table (``target`` occurrence, a fraction); ``store``/``resume`` the chaos
    outcome's resumable Zarr store; ``chaos_kw`` passed to
    :func:`~brakelib.studies.chaos.chaos_outcomes` (horizons, chunk, rtol, on_chunk, backend);
    ``sliding_kw`` passed to :func:`~brakelib.studies.sliding.simulated_negative_sliding`;
    ``progress(message)`` receives a line before each long stage. All but
    ``brake``, ``scatter``, ``n``, ``outcomes``, ``sampler``, ``seed`` and ``matrix``
    are keywords of ``**options`` (defaults: no Sobol indices, ``sobol_n`` 1024,
    ``sobol_lambda1_n`` 0, no robust table, ``target`` 0.01, no store); an unknown
    keyword is a TypeError.
    """
    _, kw = take_options("propensity", options, plain=_STUDY_PLAIN, solver_fields=())
    chaos_kw, sobol_n, sobol_lambda1_n = kw["chaos_kw"], kw["sobol_n"], kw["sobol_lambda1_n"]
    bad = [o for o in outcomes if o not in OUTCOMES]
    if bad or not outcomes:
        raise ValueError(f"outcome={', '.join(bad) or '(none)'}: must be among {', '.join(OUTCOMES)}")
    say = kw["progress"] or (lambda msg: None)
    t0 = time.perf_counter()
    timings = {}
    samples = _timed(timings, "sampling", sample, scatter, brake, n, sampler=sampler, seed=seed, matrix=matrix)
    verdicts, defined = _closed_form(samples, [o for o in outcomes if o in CLOSED_FORM], timings)
    chaos = sliding = None
    if "chaos" in outcomes:
        from brakelib.studies.chaos import chaos_outcomes

        identity = {"brake": brake.as_dict(), "scatter": scatter.with_means(brake).as_dict(), "sampler": sampler,
                    "seed": int(seed), "samples": int(n), "matrix": bool(matrix)}
        chaos = _timed(timings, "chaos", chaos_outcomes, samples, store=kw["store"], resume=kw["resume"],
                       identity=identity, **(chaos_kw or {}))
        verdicts["chaos"], defined["chaos"] = chaos.chaotic, chaos.defined
    if "negative_sliding_simulated" in outcomes:
        from brakelib.studies.sliding import simulated_negative_sliding

        say(f"simulated negative sliding: one simulation for each of {samples.n} samples")
        sliding = _timed(timings, "negative_sliding_simulated", simulated_negative_sliding, samples,
                         **(kw["sliding_kw"] or {}))
        verdicts["negative_sliding_simulated"] = sliding.negative
        defined["negative_sliding_simulated"] = sliding.defined
    occ = {k: occurrence(k, verdicts[k], defined[k]) for k in outcomes}
    conv = {k: convergence(k, verdicts[k], defined[k]) for k in outcomes}
    table, table_l1 = _sobol_tables(brake, scatter, seed, kw["sobol"], sobol_n, sobol_lambda1_n, chaos_kw, say,
                                    timings)
    rows = []
    if kw["robust"]:
        from brakelib.studies.robust import robust_suppression

        say("robust suppression: 6 parameters x 2 directions, a bisection each")
        rows = _timed(timings, "robust", robust_suppression, samples, target=kw["target"])
    return PropensityResult(samples.n, sampler, int(seed), occ, conv, _per_cell(samples, verdicts, defined), table,
                            rows, chaos, sliding, table_l1, time.perf_counter() - t0, timings)
