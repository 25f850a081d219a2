"""Closed-form squeal limit cycle, eq. (15), and the negative-sliding threshold, eq. (20).

Eq. (15) balances, over one sinusoidal cycle of the sprag mode velocity, the power of
the bilinear friction law eq. (9): with x = omega_i t_c (t_c the time at which the
sliding ratio reaches the friction peak zeta_c),

    sin(2x) - 2x = 2 pi (zeta_c V c_si / (k_Fi N) + k_mu2) / (k_mu1 - k_mu2)
    A_a omega_i = (V_c,o - zeta_c V) / (cos(theta) cos(x))

The left side falls monotonically from 0 (x = 0) to -pi (x = pi/2), so a limit cycle
exists when the right side lies in (-pi, 0). Eq. (20): the oscillation reaches
negative sliding (zeta < 0) when A_a omega_i >= V_c,o / cos(theta), which needs
V_c,o > zeta_c V.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from brakelib.model.friction import k_mu1, k_mu2, zeta_c
from brakelib.model.presets import Params
from brakelib.model.stability import DEFAULT_NORMALISATION, check_finite, modal_analysis

__all__ = ["LimitCycle", "limit_cycle", "negative_sliding_phase", "phase_from_balance", "SimulatedAmplitude",
           "simulated_amplitude"]


@dataclass(frozen=True)
class LimitCycle:
    """Eq. (15) result. ``exists`` False (with ``reason``, and None amplitudes) when no balance is possible.
    ``phase`` x = omega_i t_c (rad), ``velocity_amplitude`` A_a omega_i (m/s),
    ``omega`` the squeal frequency (rad/s), ``displacement_amplitude`` A_a (m),
    ``negative_sliding`` whether eq. (20) holds, ``balance`` the right side of eq. (15)."""

    exists: bool
    reason: str
    phase: float | None
    velocity_amplitude: float | None
    omega: float
    displacement_amplitude: float | None
    negative_sliding: bool
    balance: float


def phase_from_balance(balance: float) -> float:
    """Solve sin(2x) - 2x = balance for x in [0, pi/2] (balance in [-pi, 0])."""
    if not -math.pi <= balance <= 0.0:
        raise ValueError(f"balance={balance!r}: eq. (15) needs -pi <= balance <= 0")
    if balance == 0.0:
        return 0.0
    return brentq(lambda x: math.sin(2 * x) - 2 * x - balance, 0.0, math.pi / 2, xtol=1e-15, rtol=1e-15)


def negative_sliding_phase(params: Params) -> float:
    """x_crit = omega_i t_c = acos(1 - zeta_c V / V_c,o), eq. (21); requires V_c,o > zeta_c V."""
    zc = zeta_c(params)
    if not params.V_c > zc * params.V:
        raise ValueError(
            f"V_c,o = V sin(theta_A) = {params.V_c:.4g} m/s <= zeta_c V = {zc * params.V:.4g} m/s: "
            "the bilinear limit cycle cannot reach negative sliding (eq. 20)"
        )
    return math.acos(1.0 - zc * params.V / params.V_c)


def limit_cycle(params: Params, mu: float | None = None, normalisation: str = DEFAULT_NORMALISATION) -> LimitCycle:
    """Eq. (15) for the least stable mode at friction ``mu`` (default mu_s), with
    c_si from eq. (13) under ``normalisation`` (:data:`brakelib.model.stability.NORMALISATIONS`),
    k_mu1, k_mu2 from eq. (22), zeta_c from eq. (10). Velocities in m/s, omega in
    rad/s. Raises ValueError (naming the parameters) where eq. (15) overflows."""
    ma = modal_analysis(params, mu, normalisation)
    i = ma.unstable_mode
    kF = float(ma.k_F[i].real)
    zc, k1, k2 = zeta_c(params), k_mu1(params), k_mu2(params)
    balance = check_finite("the balance of eq. (15)",
                           2 * math.pi * (zc * params.V * ma.c_si / (kF * params.N) + k2) / (k1 - k2), params,
                           ("m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "theta", "mu_s", "mu_k", "alpha_mu",
                            "beta_mu", "theta_A", "N", "V"))
    omega = abs(math.sqrt(abs(ma.lam2[i].real)))
    if balance > 0:
        return LimitCycle(False, "effective damping is positive on the sliding branch: no squeal",
                          None, None, omega, None, False, balance)
    if balance < -math.pi:
        return LimitCycle(False, "negative damping exceeds what the stick zone can balance: no bounded "
                          "sinusoidal limit cycle", None, None, omega, None, True, balance)
    x = phase_from_balance(balance)
    amp = (params.V_c - zc * params.V) / (math.cos(params.theta) * math.cos(x))
    neg = params.V_c > zc * params.V and amp >= params.V_c / math.cos(params.theta)
    return LimitCycle(True, "", x, amp, omega, amp / omega, neg, balance)


@dataclass(frozen=True)
class SimulatedAmplitude:
    """Amplitude of a simulated squeal oscillation: ``velocity_amplitude`` is half the
    peak-to-peak sprag velocity over the final ``window`` seconds (m/s);
    ``growth_time`` the first time the running peak |dy_a/dt - mean| reaches
    ``fraction`` of it (s), or None if it never does."""

    velocity_amplitude: float
    growth_time: float | None
    window: float
    fraction: float


def simulated_amplitude(sim, window: float | None = None, fraction: float = 0.95) -> SimulatedAmplitude:
    """Measure the limit-cycle amplitude and growth time of a :class:`~brakelib.model.Simulation`.

    ``window`` defaults to the last 10% of the run.
    """
    t, v = sim.t, sim.v_a
    window = 0.1 * (t[-1] - t[0]) if window is None else float(window)
    tail = t >= t[-1] - window
    mean = 0.5 * (v[tail].max() + v[tail].min())
    amp = 0.5 * (v[tail].max() - v[tail].min())
    hit = np.nonzero(np.abs(v - mean) >= fraction * amp)[0]
    return SimulatedAmplitude(velocity_amplitude=float(amp), growth_time=float(t[hit[0]]) if hit.size else None,
                              window=window, fraction=fraction)
