"""One verdict per brake: what the criteria say, what the simulation shows, and whether
the two agree.

The closed-form criteria of section 2.3 (eqs. 18-21) are *necessary* conditions for
chaos (the paper calls them conservative): above mu_crit chaos is possible, below it
it is not predicted. A simulation at the brake's own mu_s then shows one motion. The
two are consistent unless the simulation is chaotic where the criteria rule chaos out
(mu_s below every mu_crit). The motion is read from three results of the same point,
so that they cannot contradict each other on the page:

- the Lyapunov spectrum's verdict (:func:`brakelib.dynamics.lyapunov.chaos_test`) and its
  convergence check: *chaotic* when lambda_1 passes the test;
- otherwise the Poincare section's period (:func:`brakelib.dynamics.bifurcation.estimate_period`):
  *periodic* (p points), *quasi-periodic* when the section does not repeat and the
  spectrum has two zero exponents (a torus), *decaying* when lambda_1 < 0 beyond its
  error (no self-sustained squeal), and *not settled* when the section does not repeat
  although no exponent says chaos or a torus: a transient, reported as such (and
  re-measured by the caller over a longer record), never counted as aperiodic motion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brakelib.dynamics import poincare
from brakelib.dynamics.bifurcation import estimate_period
from brakelib.model import equations, presets

__all__ = ["Motion", "Verdict", "classify_motion", "reconcile", "oscillation_frequency", "section_plane", "motion_at"]


@dataclass(frozen=True)
class Motion:
    """The motion at one parameter point.

    Attributes
    ----------
    kind : str
        "chaotic", "periodic", "quasi-periodic", "decaying", "no section" (the plane is
        not crossed) or "not settled".
    period : int
        Section period (points among the last 64; 0 aperiodic, < 0 none or transient).
    frequency_hz : float
        Oscillation frequency from the section's mean return time, Hz (NaN without
        crossings).
    text : str
        One sentence.
    """

    kind: str
    period: int
    frequency_hz: float
    text: str


@dataclass(frozen=True)
class Verdict:
    """The reconciled statement of :func:`reconcile`.

    Attributes
    ----------
    criteria : str
        What eqs. (19)/(21) say at mu_s.
    motion : Motion
        What the simulation shows at mu_s.
    consistent : bool
        False only when the simulation is chaotic below every critical friction.
    text : str
        "criteria: ...; simulated at mu_s = ...: ...", with the agreement.
    """

    criteria: str
    motion: Motion
    consistent: bool
    text: str


def oscillation_frequency(times, crossings_per_cycle: int = 2) -> float:
    """Frequency, Hz, from the crossing times of a section counted in both directions
    (``crossings_per_cycle`` = 2: a loop crosses the plane twice). NaN for fewer than
    three crossings."""
    t = np.asarray(times, dtype=float)
    if t.size < 3:
        return math.nan
    return float(1.0 / (crossings_per_cycle * np.mean(np.diff(t))))


def classify_motion(spec, period: int, frequency_hz: float, k: float = 2.0) -> Motion:
    """Read the motion at a point from its spectrum and section (module docstring).

    Parameters
    ----------
    spec : LyapunovSpectrum
        The full spectrum at the point.
    period : int
        Its section's period (:func:`brakelib.dynamics.bifurcation.estimate_period`).
    frequency_hz : float
        Its oscillation frequency (:func:`oscillation_frequency`), Hz.
    k : float
        Standard errors for "zero" and "negative".

    Returns
    -------
    Motion
    """
    lam, err = np.asarray(spec.exponents, float), np.asarray(spec.stderr, float)
    f = f" at {frequency_hz:.4g} Hz" if math.isfinite(frequency_hz) else ""
    conv = "" if spec.converged in (None, True) else " (its convergence check failed)"
    if spec.chaotic:
        return Motion("chaotic", period, frequency_hz,
                      f"chaotic squeal{f}, lambda_1 = {lam[0]:.4g} +- {err[0]:.2g} 1/s{conv}")
    if lam[0] < -k * err[0]:
        return Motion("decaying", period, frequency_hz,
                      f"no sustained squeal: every exponent negative (lambda_1 = {lam[0]:.4g} 1/s), the motion decays")
    if period > 0:
        return Motion("periodic", period, frequency_hz,
                      f"periodic squeal{f}, period {period} on the section (both crossing directions)")
    if period == -1:
        return Motion("no section", period, frequency_hz,
                      "the motion does not reach the section plane, so its period is not read; no exponent shows "
                      f"chaos (lambda_1 = {lam[0]:.4g} +- {err[0]:.2g} 1/s)")
    zeros = int(np.sum(np.abs(lam) <= k * err)) if lam.size >= 2 else 0
    if period == 0 and zeros >= 2:
        return Motion("quasi-periodic", period, frequency_hz,
                      f"quasi-periodic squeal{f} (two zero exponents: a torus), the section never repeats")
    return Motion("not settled", period, frequency_hz,
                  f"not settled{f}: the section has not repeated on the record while no exponent shows chaos or a "
                  "torus, a transient that a longer run would resolve")


def reconcile(mu_s: float, mu_crit: float | None, equation: str | None, motion: Motion) -> Verdict:
    """The one statement of a brake: criteria, simulation and their agreement.

    Parameters
    ----------
    mu_s : float
        The brake's static friction.
    mu_crit : float or None
        The lowest critical friction of eqs. (19)/(21) (None: neither defined).
    equation : str or None
        Which equation gave it, e.g. "eq. 19".
    motion : Motion
        What the simulation shows at ``mu_s`` (:func:`classify_motion`).

    Returns
    -------
    Verdict
    """
    if mu_crit is None:
        crit = "criteria: no critical friction (eqs. 19, 21): chaos not predicted"
        possible = False
    else:
        possible = mu_s > mu_crit
        crit = (f"criteria: chaos possible above mu = {mu_crit:.4g} ({equation})" if possible else
                f"criteria: chaos not predicted below mu = {mu_crit:.4g} ({equation})")
    sim = f"simulated at mu_s = {mu_s:.4g}: {motion.text}"
    consistent = not (motion.kind == "chaotic" and not possible)
    if motion.kind == "chaotic":
        agree = "the two agree" if possible else "the two disagree: chaos where the criteria rule it out"
    elif possible:
        agree = "consistent: the criteria are necessary conditions, and chaos is not reached at this mu_s"
    else:
        agree = "the two agree"
    return Verdict(criteria=crit, motion=motion, consistent=consistent, text=f"{crit}; {sim}; {agree}.")


def section_plane(params) -> float:
    """The section plane y_b, m: the paper's (0.6 m fundamental, 0 real) for the paper's
    brakes (:func:`brakelib.model.presets.is_paper_brake`), else the plane through the
    brake's static equilibrium, as :mod:`brakelib.studies.maps` takes it: a kHz brake
    whose motion is microns never reaches y_b = 0.6 m, and its section was empty."""
    for name in ("fundamental", "real"):
        if presets.is_paper_brake(params, name):
            return float(presets.preset_default(presets.preset(name), "plane_y_b"))
    return float(equations.equilibrium(params).y[1])


def motion_at(params, spec, t_transient: float, n_points: int = 256, plane: float | None = None, dt=None):
    """The motion of a brake at its own mu_s, read from its spectrum and its section.

    Parameters
    ----------
    params : Params
        The brake.
    spec : LyapunovSpectrum
        Its full spectrum (:func:`brakelib.dynamics.lyapunov.lyapunov_spectrum`).
    t_transient : float
        Discarded before the section, s; a section that has "not settled" is measured
        again after 4 x ``t_transient`` more, from where the first one ended.
    n_points : int
        Section points.
    plane : float, optional
        The plane y_b, m (default :func:`section_plane`).
    dt : float, optional
        A fixed RK4 step, s (default the adaptive integrator).

    Returns
    -------
    tuple of (Motion, PoincareSection)
        The motion (:func:`classify_motion`) and the section it was read from.
    """
    y_b = section_plane(params) if plane is None else float(plane)

    def read(sec):
        return classify_motion(spec, estimate_period(sec.points, sec.index), oscillation_frequency(sec.times))

    sec = poincare.poincare_section(params, "y_b", y_b, direction=0, t_transient=t_transient, n_points=n_points, dt=dt)
    motion = read(sec)
    if motion.kind == "not settled":  # a transient: measured again over a four times longer one
        sec = poincare.poincare_section(params, "y_b", y_b, direction=0, t_transient=4 * t_transient,
                                        y0=sec.final_state, n_points=n_points, dt=dt)
        motion = read(sec)
    return motion, sec
