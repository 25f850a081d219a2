"""Lyapunov spectra (all n exponents) by the variational equations, section 2.3 / 3.

Method (Benettin et al. 1980; Wolf et al. 1985, the paper's ref. [42]): integrate the
state y and m = n tangent vectors Q, dQ/dt = J(y) Q, with the one integrator core's
RK4 step :func:`brakelib.integrate.rk4_step` (what :func:`~brakelib.integrate.advance`
runs for RK4), and re-orthonormalise Q by modified Gram-Schmidt every ``renorm_every``
steps. The logarithms of the Gram-Schmidt norms (the diagonal of R in Q R), summed over
time and divided by the elapsed time, converge to the exponents lambda_1 >= ... >= lambda_n.

Units. :attr:`LyapunovSpectrum.exponents` are natural-log rates, 1/s:
d = d_0 e^(lambda t). Eq. (16) of the paper is written in base 2, d = d_0 2^(lambda t),
whose exponents are lambda / ln 2 (bits/s, :attr:`LyapunovSpectrum.exponents_bits`).
The paper's quoted spectra are in natural-log units (1/s), not bits/s: with the
real brake at 10% damping (dt = default_dt / 8) this module gives
[85 +- 23, 5 +- 25, -1097, -1.616e5] 1/s, KY 2.08, against the paper's
[71, 0.0, -1062, -1.61e5], 2.07; and the sum rule (sum = mean Jacobian trace,
-1.63e5 1/s) fixes the unit of the dominant contraction exponent. For the fundamental
model (theta_A 'text', mu_s = 0.85) lambda_1..3 = [0.146, 0.001, -0.174] 1/s match the
paper's [0.142, 0.0, -0.167] (KY 2.84 vs 2.85); our lambda_4 = -830 1/s (= mean trace)
differs from the paper's -454 in either unit (-454 bits/s = -315 1/s).
The Kaplan-Yorke (Lyapunov) dimension does not depend on the base.

Errors. Total time T is split into ``n_blocks`` equal blocks; the per-block
estimates give a standard error std(blocks, ddof=1) / sqrt(n_blocks). This is a
statistical error for chaotic motion; the zero exponent of a flow converges like
1/T (a bias, not noise), so the block scatter of it is an honest finite-time bound.

Step size. The stick zone is stiff, and its rate scales with the *instantaneous*
contact load N + F_N, which for the real brake (k_H = 1.1e9 N/m) is many times N:
:func:`brakelib.model.default_dt` (based on N) is then too large for the variational
equations (the contraction exponent and even lambda_1 change with dt). A
``RuntimeWarning`` is raised when sum(exponents) and ``trace_mean`` disagree by more
than ``SUM_RULE_TOL``; the real brake needs about default_dt / 8.

Chaos test (:attr:`LyapunovSpectrum.chaotic`): lambda_1 > 2 stderr_1 + rel_tol |lambda_n|
with ``rel_tol = 1e-4`` by default. The second term is a floor scaled to the fastest
contraction rate of the system (the only natural rate scale that does not need the
user to pick units): it keeps a converged zero exponent of a periodic orbit
(lambda_1 ~ 1e-6 |lambda_n| numerically) from being called chaotic when the block
scatter happens to be tiny. ``sustained`` additionally requires lambda_1 to be
positive beyond error over the second half of the window (block) estimates, so
transient chaos that settles to a periodic orbit is reported as not sustained.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.system import as_system

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_spectrum_system", "lyapunov_kernel",
           "kaplan_yorke", "gram_schmidt"]

LN2 = math.log(2.0)
#: Relative mismatch of sum(exponents) and trace_mean above which a RuntimeWarning
#: says the step is too large. RK4 underestimates contraction once h |rate| ~ 1: the
#: sum rule is the practical step-size check for the stiff stick zone.
SUM_RULE_TOL = 0.01


@njit(cache=True)
def gram_schmidt(z, n, m, logs):
    """Modified Gram-Schmidt on the m columns of Q = z[n:] (n x m, row-major), in
    place; adds log of each column norm (diagonal of R) to ``logs``. Allocation-free.
    Returns False if a column collapsed to zero norm (rank loss)."""
    for k in range(m):
        for j in range(k):
            r = 0.0
            for i in range(n):
                r += z[n + i * m + j] * z[n + i * m + k]
            for i in range(n):
                z[n + i * m + k] -= r * z[n + i * m + j]
        s = 0.0
        for i in range(n):
            v = z[n + i * m + k]
            s += v * v
        nrm = math.sqrt(s)
        if not (nrm > 0.0) or not math.isfinite(nrm):
            return False
        logs[k] += math.log(nrm)
        inv = 1.0 / nrm
        for i in range(n):
            z[n + i * m + k] *= inv
    return True


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def lyapunov_kernel(rhs, jac, n, z, p, h, n_transient_steps, n_steps, renorm_every, n_blocks, limit, ws, J,
                    block_sums_out, block_times_out, running_out, running_t_out, logs, trace_out):
    """Benettin/Wolf spectrum kernel (fixed-step RK4).

    ``z`` has length n + n*n: z[:n] the start state, z[n:] is overwritten with the
    identity. First ``n_transient_steps`` steps of the state alone (m = 0), then
    ``n_steps`` steps of state + n tangent vectors, with modified Gram-Schmidt every
    ``renorm_every`` steps (n_steps must be a multiple). Log-norm sums go to
    ``block_sums_out[b, :]`` (shape (n_blocks, n)) and the block durations to
    ``block_times_out``; ``running_out`` (R, n) / ``running_t_out`` (R,) receive the
    running estimate (sum / elapsed time) at R evenly spaced renormalisations;
    ``logs`` (n,) is scratch; ``trace_out[0]`` receives the time-averaged trace of J
    over the measured steps. Returns (status, steps done).
    """
    m = n
    dim = n + n * m
    y = z[:n]
    # transient: state only
    _int.init_workspace(rhs, jac, n, 0, y, p, ws, J)
    for s in range(n_transient_steps):
        _int.rk4_step(rhs, jac, n, 0, y, p, h, ws, J)
        if _int.diverged(y, n, limit):
            return _int.DIVERGED, s + 1
    # tangent vectors start as the identity
    for i in range(n):
        for k in range(m):
            z[n + i * m + k] = 1.0 if i == k else 0.0
    _int.init_workspace(rhs, jac, n, m, z, p, ws, J)
    n_ren = n_steps // renorm_every
    n_run = running_out.shape[0]
    for b in range(n_blocks):
        block_times_out[b] = 0.0
        for k in range(n):
            block_sums_out[b, k] = 0.0
    for k in range(n):
        logs[k] = 0.0
    tr = 0.0
    t = 0.0
    r_next = 0
    steps = n_transient_steps
    for r in range(n_ren):
        for s in range(renorm_every):
            _int.rk4_step(rhs, jac, n, m, z, p, h, ws, J)
            steps += 1
            if _int.diverged(z, n, limit):
                return _int.DIVERGED, steps
            # J now holds the Jacobian at the new state (last stage of the step)
            for i in range(n):
                tr += J[i, i]
        t += renorm_every * h
        b = (r * n_blocks) // n_ren
        for k in range(n):
            logs[k] = 0.0
        if not gram_schmidt(z, n, m, logs):
            return _int.DIVERGED, steps
        for k in range(n):
            block_sums_out[b, k] += logs[k]
        block_times_out[b] += renorm_every * h
        # the tangent part of dz/dt at z changed: refresh it with the current J
        for i in range(n):
            for k in range(m):
                acc = 0.0
                for j in range(n):
                    acc += J[i, j] * z[n + j * m + k]
                ws[0, n + i * m + k] = acc
        # running estimate
        while r_next < n_run and (r + 1) * n_run >= (r_next + 1) * n_ren:
            running_t_out[r_next] = t
            for k in range(n):
                tot = 0.0
                for bb in range(b + 1):
                    tot += block_sums_out[bb, k]
                running_out[r_next, k] = tot / t
            r_next += 1
    trace_out[0] = tr / max(n_ren * renorm_every, 1)
    return _int.OK, steps


def kaplan_yorke(exponents) -> float:
    """Kaplan-Yorke (Lyapunov) dimension j + S_j / |lambda_(j+1)| with j the largest
    index whose partial sum S_j >= 0 (exponents sorted descending). 0 if lambda_1 < 0,
    n if the total sum is >= 0."""
    lam = np.sort(np.asarray(exponents, dtype=float))[::-1]
    s = np.cumsum(lam)
    if lam[0] < 0:
        return 0.0
    j = int(np.nonzero(s >= 0)[0].max()) + 1  # number of leading exponents with S_j >= 0
    if j >= lam.size:
        return float(lam.size)
    return float(j + s[j - 1] / abs(lam[j]))


@dataclass(frozen=True)
class LyapunovSpectrum:
    """Result of :func:`lyapunov_spectrum`.

    ``exponents`` (1/s, natural log, descending), ``exponents_bits`` (= exponents /
    ln 2, bits/s, base 2 as eq. 16), ``stderr`` (1/s, standard error over blocks),
    ``block_estimates`` (n_blocks, n), ``running_times``/``running`` (running
    estimate vs time since the end of the transient), ``trace_mean`` (time average
    of the Jacobian trace, 1/s) and ``sum_check`` = sum(exponents) - trace_mean,
    ``zero_index`` (index of the exponent nearest zero), ``kaplan_yorke_dimension``,
    ``chaotic`` (lambda_1 > 2 stderr_1 + rel_tol |lambda_n|), ``chaos_threshold``
    (the right side), ``window_lambda1`` (lambda_1 per block), ``sustained``, and the
    settings: ``t_transient``, ``t_total`` (s, measured span after the transient),
    ``dt``, ``renorm_every``, ``n_blocks``, ``final_state``.
    """

    exponents: np.ndarray
    exponents_bits: np.ndarray
    stderr: np.ndarray
    block_estimates: np.ndarray
    running_times: np.ndarray
    running: np.ndarray
    trace_mean: float
    sum_check: float
    zero_index: int
    kaplan_yorke_dimension: float
    chaotic: bool
    chaos_threshold: float
    window_lambda1: np.ndarray
    sustained: bool
    t_transient: float
    t_total: float
    dt: float
    renorm_every: int
    n_blocks: int
    steps: int
    final_state: np.ndarray = field(repr=False)

    @property
    def lambda1(self) -> float:
        """Largest exponent, 1/s."""
        return float(self.exponents[0])

    def as_dict(self) -> dict:
        """JSON-ready summary (the CLI's keys)."""
        return {
            "exponents": self.exponents.tolist(), "exponents_bits": self.exponents_bits.tolist(),
            "stderr": self.stderr.tolist(), "kaplan_yorke_dimension": self.kaplan_yorke_dimension,
            "trace_mean": self.trace_mean, "sum_check": self.sum_check, "zero_index": self.zero_index,
            "chaotic": self.chaotic, "sustained": self.sustained, "chaos_threshold": self.chaos_threshold,
            "t_transient": self.t_transient, "t_total": self.t_total, "dt": self.dt,
            "renorm_every": self.renorm_every, "n_blocks": self.n_blocks,
        }


def lyapunov_spectrum_system(rhs, jac, y0, p, *, t_transient: float, t_total: float, dt: float,
                             renorm_every: int = 10, n_blocks: int = 20, limit: float = math.inf,
                             n_running: int = 200, rel_tol: float = 1e-4, label: str = "system") -> LyapunovSpectrum:
    """Full Lyapunov spectrum of any compiled system ``rhs(y, p, out)``, ``jac(y, p, J)``.

    ``t_transient`` (discarded, state only) and ``t_total`` (measured, after the
    transient) in the system's time unit; fixed RK4 step ``dt``; renormalisation
    every ``renorm_every`` steps; ``n_blocks`` blocks for the standard error.
    ``t_total`` is rounded to a whole number of renormalisations, at least n_blocks.
    Raises ``RuntimeError`` if the trajectory diverges (not finite / beyond ``limit``).
    """
    y0 = np.array(y0, dtype=float).ravel()
    n = y0.size
    p = np.ascontiguousarray(p, dtype=float)
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt={dt!r}: must be > 0")
    if not (t_transient >= 0 and math.isfinite(t_transient)):
        raise ValueError(f"t_transient={t_transient!r}: must be >= 0")
    if not (t_total > 0 and math.isfinite(t_total)):
        raise ValueError(f"t_total={t_total!r}: must be > 0")
    renorm_every = int(renorm_every)
    n_blocks = int(n_blocks)
    if renorm_every < 1:
        raise ValueError(f"renorm_every={renorm_every!r}: must be >= 1")
    if n_blocks < 2:
        raise ValueError(f"n_blocks={n_blocks!r}: must be >= 2")
    if not np.all(np.isfinite(y0)):
        raise ValueError("y0 must be finite")
    n_tr = int(round(t_transient / dt))
    n_ren = max(int(round(t_total / (dt * renorm_every))), n_blocks)
    n_steps = n_ren * renorm_every
    z = np.zeros(n + n * n)
    z[:n] = y0
    ws, J = _int.new_workspace(n, n)
    block_sums = np.zeros((n_blocks, n))
    block_times = np.zeros(n_blocks)
    n_running = max(1, min(int(n_running), n_ren))
    running = np.zeros((n_running, n))
    running_t = np.zeros(n_running)
    logs = np.zeros(n)
    trace = np.zeros(1)
    kern = _kernels.kernel("lyapunov", lyapunov_kernel, rhs, jac, n)
    status, steps = kern(z, p, dt, n_tr, n_steps, renorm_every, n_blocks, float(limit), ws, J, block_sums,
                         block_times, running, running_t, logs, trace)
    if status != _int.OK:
        raise RuntimeError(f"lyapunov_spectrum({label}): diverged after {steps} steps "
                           f"(t = {steps * dt:.6g}, dt = {dt:.3g}): {_int.STATUS_MESSAGES[_int.DIVERGED]}")
    T = block_times.sum()
    raw = block_sums.sum(axis=0) / T
    order = np.argsort(-raw, kind="stable")
    # Gram-Schmidt already orders the exponents (column k gets the k-th largest
    # rate); the sort only guards against ties at finite time.
    lam = raw[order]
    blocks = (block_sums / block_times[:, None])[:, order]
    stderr = blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)
    running = running[:, order]
    thr = float(2 * stderr[0] + rel_tol * abs(lam[-1]))
    chaotic = bool(lam[0] > thr)
    w = blocks[:, 0]
    tail = w[n_blocks // 2:]
    tail_err = tail.std(ddof=1) / math.sqrt(tail.size)
    sustained = bool(chaotic and tail.mean() > 2 * tail_err + rel_tol * abs(lam[-1]))
    tm = float(trace[0])
    if abs(lam.sum() - tm) > SUM_RULE_TOL * max(abs(tm), 1e-300):
        warnings.warn(f"lyapunov_spectrum({label}): sum of exponents {lam.sum():.6g} differs from the mean "
                      f"Jacobian trace {tm:.6g} by more than {SUM_RULE_TOL:.0%}: the step dt = {dt:.3g} does not "
                      "resolve the fastest contraction (stiff stick zone); reduce dt", RuntimeWarning, stacklevel=3)
    return LyapunovSpectrum(
        exponents=lam, exponents_bits=lam / LN2, stderr=stderr, block_estimates=blocks,
        running_times=running_t.copy(), running=running, trace_mean=tm, sum_check=float(lam.sum() - tm),
        zero_index=int(np.argmin(np.abs(lam))), kaplan_yorke_dimension=kaplan_yorke(lam), chaotic=chaotic,
        chaos_threshold=thr, window_lambda1=w.copy(), sustained=sustained, t_transient=n_tr * dt,
        t_total=n_steps * dt, dt=dt, renorm_every=renorm_every, n_blocks=n_blocks, steps=int(steps),
        final_state=z[:n].copy(),
    )


def lyapunov_spectrum(system, t_transient: float = 300.0, t_total: float = 1500.0, dt: float | None = None, *,
                      renorm_every: int = 10, n_blocks: int = 20, y0=None, n_running: int = 200,
                      rel_tol: float = 1e-4) -> LyapunovSpectrum:
    """Lyapunov spectrum of ``system`` (a :class:`~brakelib.dynamics.system.System` or
    a :class:`brakelib.Params`, i.e. the brake model of eqs. (1)-(5)).

    ``t_transient`` discarded from ``y0`` (default: the system's start state, for the
    brake :func:`brakelib.model.initial_state`), then ``t_total`` measured (s for the
    brake; 1000 squeal periods of the fundamental model is ~1480 s). ``dt`` defaults
    to the system's step (for the brake :func:`brakelib.model.default_dt`; RK4,
    fixed). Exponents in 1/s (see the module docstring for units and the chaos test).
    """
    sys_ = as_system(system)
    dt = sys_.dt if dt is None else float(dt)
    y = np.array(sys_.y0 if y0 is None else y0, dtype=float)
    if y.shape != (sys_.n,):
        raise ValueError(f"y0={y0!r}: must be {sys_.n} numbers ({', '.join(sys_.state_names)})")
    return lyapunov_spectrum_system(sys_.rhs, sys_.jac, y, sys_.p, t_transient=t_transient, t_total=t_total, dt=dt,
                                    renorm_every=renorm_every, n_blocks=n_blocks, limit=sys_.limit,
                                    n_running=n_running, rel_tol=rel_tol, label=sys_.label)
