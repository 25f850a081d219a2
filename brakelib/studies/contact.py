"""Does the paper's chaos survive a contact that can open?

The paper's model is bilateral: the contact force N + F_N of eq. (4), with
F_N = k_H (y_a sin(theta) - y_b), may go negative, i.e. the pad is *pulled* onto the
disc. A real pad separates. :attr:`brakelib.Params.unilateral` clamps the contact
force at zero (free flight while N + F_N < 0: no normal force, no friction); the
vector field stays continuous across the separation, so the variational equations
with the piecewise Jacobian give the Lyapunov exponents without a saltation matrix.

This module runs the same brake both ways and compares what the book concludes:

- :func:`contact_loads`: how far the bilateral model leaves its assumption (the
  smallest contact force, N, and the share of time it is tensile) and, with the
  unilateral contact, the share of time the pad is off the disc;
- :func:`compare_contacts`: at each damping scale, the full spectrum of each contact
  model at two tolerances (``rtol`` and ``rtol / fine_factor``; their agreement in
  the combined standard errors of :func:`brakelib.dynamics.lyapunov.check_bound` is
  the convergence statement) and the motion read from spectrum and section together
  (:func:`brakelib.studies.verdict.motion_at`); a conclusion *survives* when both contact
  models show the same kind of motion.

Why two tolerances and not ``check=True``: the library's check reruns at rtol / 100,
and there the adaptive step collapses at the separation, where the Jacobian jumps
(the engine locates no contact events); rtol / 10 still resolves it.

The linear results (eqs. 6-21, Table 2) are linearisations about the static
equilibrium, where the pad is pressed on with N > 0: they are the same for both
contact models by construction.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from brakelib.studies.verdict import Motion, motion_at
from brakelib.dynamics import lyapunov
from brakelib.dynamics.system import Periods
from brakelib.model.equations import simulate
from brakelib.model.params import Params

__all__ = ["ContactLoads", "contact_loads", "ContactRun", "ContactCase", "compare_contacts", "Neighbourhood",
           "unilateral_neighbourhood"]


@dataclass(frozen=True)
class ContactLoads:
    """Contact force statistics over a record (see :func:`contact_loads`).

    Attributes
    ----------
    min_contact_force : float
        Smallest N + F_N of the bilateral model, N (negative: tensile).
    tensile_fraction : float
        Share of the bilateral record with N + F_N < 0.
    separated_fraction : float
        Share of the unilateral record with the pad off the disc (N + F_N <= 0).
    preload : float
        The static normal load N, N.
    """

    min_contact_force: float
    tensile_fraction: float
    separated_fraction: float
    preload: float


def contact_loads(params: Params, t_transient=Periods(300), t_record=Periods(300), n_out: int = 20001) -> ContactLoads:
    """The bilateral contact's smallest force and tensile share, and the unilateral
    contact's separated share, over ``t_record`` after ``t_transient``.

    Parameters
    ----------
    params : Params
        The brake (its ``unilateral`` flag is ignored: both models are run).
    t_transient, t_record : float or Periods
        Discarded and recorded time, s or squeal periods.
    n_out : int
        Samples of the record.

    Returns
    -------
    ContactLoads
        The bilateral model's smallest force and tensile share, the unilateral one's
        separated share.
    """
    sys_ = params.as_system()
    t0 = sys_.seconds(t_transient, "t_transient")
    t1 = t0 + sys_.seconds(t_record, "t_record")
    if not t1 > t0:
        raise ValueError(f"t_record={t_record!r}: must be > 0")
    bil = simulate(params.replace(unilateral=False), t1, t_transient=t0, n_out=int(n_out), method="dopri5")
    uni = simulate(params.replace(unilateral=True), t1, t_transient=t0, n_out=int(n_out), method="dopri5")
    return ContactLoads(float(bil.min_contact_force), float(bil.tensile_fraction),
                        float(np.mean(uni.contact_force <= 0.0)), float(params.N))


@dataclass(frozen=True)
class ContactRun:
    """One contact model at one point: its spectrum at ``rtol``, the same at
    ``rtol / fine_factor``, whether every exponent agrees (``converged``, within
    ``bound`` combined standard errors), whether both spectra met the sum rule
    (``sum_rule_ok``: sum of exponents within 1% of the mean Jacobian trace; where not,
    the stiff contraction exponent is under-resolved, lambda_1 much less so), and the
    motion."""

    spectrum: lyapunov.LyapunovSpectrum
    fine: lyapunov.LyapunovSpectrum
    bound: float
    motion: Motion
    sum_rule_ok: bool

    @property
    def agreement(self) -> np.ndarray:
        """Per exponent, whether the two tolerances agree within ``bound``."""
        return lyapunov.agreement(self.spectrum, self.fine, self.bound)

    @property
    def converged(self) -> bool:
        return bool(np.all(self.agreement))


@dataclass(frozen=True)
class ContactCase:
    """The bilateral and unilateral runs of one brake (one damping scale)."""

    damping: float
    bilateral: ContactRun
    unilateral: ContactRun

    @property
    def survives(self) -> bool | None:
        """Whether both contact models show the same kind of motion; None when either
        has not settled on its record (no verdict to compare)."""
        kinds = (self.bilateral.motion.kind, self.unilateral.motion.kind)
        if "not settled" in kinds:
            return None
        return kinds[0] == kinds[1]


def _spectrum(params: Params, t_transient, t_total, rtol: float):
    """The spectrum and whether it met the sum rule (its warning recorded, not shown)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        spec = lyapunov.lyapunov_spectrum(params, t_transient, t_total, rtol=rtol)
    return spec, not any("sum of exponents" in str(w.message) for w in caught)


def _run(params: Params, t_transient, t_total, rtol: float, fine_factor: float) -> ContactRun:
    spec, ok = _spectrum(params, t_transient, t_total, rtol)
    fine, ok_fine = _spectrum(params, t_transient, t_total, rtol / fine_factor)
    bound = lyapunov.check_bound(spec.exponents.size, spec.n_blocks)
    motion, _ = motion_at(params, spec, params.as_system().seconds(t_transient))
    return ContactRun(spec, fine, bound, motion, ok and ok_fine)


def compare_contacts(params: Params, scales=(1.0, 0.5, 0.1), t_transient=lyapunov.T_TRANSIENT,
                     t_total=lyapunov.T_TOTAL, rtol: float = lyapunov.RTOL, fine_factor: float = 10.0) -> list:
    """Bilateral against unilateral contact at each damping scale (module docstring).

    Parameters
    ----------
    params : Params
        The brake at nominal damping (the paper's real brake: ``brakelib.real()``).
    scales : sequence of float
        Damping scales (both modal dampings, :meth:`Params.with_damping`).
    t_transient, t_total : float or Periods
        The spectra's horizons.
    rtol : float
        Relative tolerance of the spectra; the check runs at ``rtol / fine_factor``.
    fine_factor : float
        > 1.

    Returns
    -------
    list of ContactCase
        One per scale.

    Raises
    ------
    ValueError
        For a scale that is not a finite number > 0 or ``fine_factor`` <= 1.
    """
    if not (isinstance(fine_factor, (int, float)) and math.isfinite(fine_factor) and fine_factor > 1):
        raise ValueError(f"fine_factor={fine_factor!r}: must be a finite number > 1")
    cases = []
    for s in scales:
        if not (isinstance(s, (int, float, np.floating)) and math.isfinite(s) and s > 0):
            raise ValueError(f"scales: {s!r} must be a finite number > 0")
        b = params.with_damping(float(s))
        cases.append(ContactCase(float(s), _run(b.replace(unilateral=False), t_transient, t_total, rtol, fine_factor),
                                 _run(b.replace(unilateral=True), t_transient, t_total, rtol, fine_factor)))
    return cases


@dataclass(frozen=True)
class Neighbourhood:
    """Full spectra of the unilateral contact on a grid around one point (see
    :func:`unilateral_neighbourhood`): ``c_b`` (N s/m, at the point's damping) by
    ``damping`` (scale) and the spectrum at each, row-major over damping."""

    c_b: np.ndarray
    damping: np.ndarray
    spectra: tuple

    @property
    def chaotic(self) -> int:
        """How many grid points are chaotic (:func:`brakelib.dynamics.lyapunov.chaos_test`)."""
        return sum(bool(s.chaotic) for s in self.spectra)

    @property
    def lambda1_range(self) -> tuple[float, float]:
        lam = [s.lambda1 for s in self.spectra]
        return float(min(lam)), float(max(lam))


def unilateral_neighbourhood(params: Params, scale: float = 0.1, rel: float = 0.01, scales=(0.09, 0.11), n: int = 3,
                             t_transient=lyapunov.T_TRANSIENT, t_total=lyapunov.T_TOTAL) -> Neighbourhood:
    """The unilateral contact's spectra around ``params`` at damping ``scale``: c_b
    within +- ``rel`` of its value there and the damping scale over ``scales`` (both
    dampings scaled, each column keeping its c_b / c_a), on an n x n grid, as the
    real-brake chapter's neighbourhood of the bilateral model.

    Parameters
    ----------
    params : Params
        The brake at nominal damping.
    scale : float
        The point's damping scale, > 0.
    rel : float
        Relative half-width of the c_b range, 0 < rel < 1.
    scales : (float, float)
        The damping-scale range.
    n : int
        Grid points per axis, >= 1.
    t_transient, t_total : float or Periods
        The spectra's horizons.

    Returns
    -------
    Neighbourhood
        The grid and the spectrum at each of its points.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale={scale!r}: must be a finite number > 0")
    if not (math.isfinite(rel) and 0 < rel < 1):
        raise ValueError(f"rel={rel!r}: must be in (0, 1)")
    if int(n) < 1:
        raise ValueError(f"n={n!r}: must be >= 1")
    cb0 = params.c_b * scale
    cbs = np.linspace(cb0 * (1 - rel), cb0 * (1 + rel), int(n))
    ds = np.linspace(float(scales[0]), float(scales[1]), int(n))
    specs = []
    for d in ds:
        for cb in cbs:
            brake = params.replace(c_b=cb / scale, unilateral=True).with_damping(float(d))
            specs.append(_spectrum(brake, t_transient, t_total, lyapunov.RTOL)[0])
    return Neighbourhood(cbs, ds, tuple(specs))
