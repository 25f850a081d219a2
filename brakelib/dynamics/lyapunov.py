"""Lyapunov spectra (all n exponents) by the variational equations, section 2.3 / 3.

Method (Benettin et al. 1980; Wolf et al. 1985, the paper's ref. [42]): integrate the
state y and m tangent vectors Q, dQ/dt = J(y) Q, with the one integrator core
(:mod:`brakelib.dynamics.integrate`), and re-orthonormalise Q by modified Gram-Schmidt
on a time interval. The logarithms of the Gram-Schmidt norms (the diagonal of R in
Q R), summed over time and divided by the elapsed time, converge to the exponents
lambda_1 >= ... >= lambda_m (m = n: the spectrum; m = 1: lambda_1 alone, the cheap
indicator of maps and onsets; :func:`lyapunov_batch` runs many parameter points in one
parallel compiled call).

Integrators. Default: the adaptive Dormand-Prince 5(4) pair, its error norm covering
the state and the tangent columns in the re-orthonormalised frame, tolerance
:data:`RTOL`; Gram-Schmidt every ``renorm_every`` x the system's step (for the brake
10 default_dt, ~1 ms for the fundamental model), whichever number of steps that is.
``method="rk4"`` (the default when a fixed step ``dt`` is given): classical RK4 with
Gram-Schmidt every ``renorm_every`` steps, as before. The kernel is split into named,
resumable steps (:func:`transient_kernel`, :func:`_interval`, :func:`gram_schmidt`,
:func:`_record_running`, :func:`lyapunov_kernel`); chunked calls, which feed the tqdm
progress bars, give the same numbers bit for bit.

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
with RK4, :func:`brakelib.model.default_dt` (based on N) is then too large for the
variational equations (the contraction exponent and even lambda_1 change with dt;
the real brake needs about default_dt / 8). The adaptive pair finds its own step
there. A ``RuntimeWarning`` is raised when sum(exponents) and ``trace_mean`` disagree
by more than ``SUM_RULE_TOL`` (full spectra only).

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
from numba import njit, prange

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.system import Periods, as_system

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_exponent1", "lyapunov_batch", "lyapunov_spectrum_system",
           "ToleranceScan", "tolerance_scan", "agreement",
           "lyapunov_kernel", "transient_kernel",
           "kaplan_yorke", "gram_schmidt"]

LN2 = math.log(2.0)
#: Relative mismatch of sum(exponents) and trace_mean above which a RuntimeWarning
#: says the step is too large. RK4 underestimates contraction once h |rate| ~ 1: the
#: sum rule is the practical step-size check for the stiff stick zone.
SUM_RULE_TOL = 0.01
#: Default relative tolerance of adaptive spectra. Exponents are time averages of log
#: stretching rates; the tangent error enters them only through that average. At
#: rtol 3e-5 the sum rule holds to 0.3% on the real brake at 10% damping (1.4% at
#: 1e-4, which fails SUM_RULE_TOL) and the fundamental model's spectrum agrees with a
#: tight reference within its standard errors (benchmarks/RESULTS.md). Sections keep
#: the system's tighter rtol (their points are compared to 1e-3 of their spread).
RTOL = 3e-5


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


# Resumable kernel state, a float64 array ``acc`` carried between chunked calls (so
# that a progress bar or a chunked run gives bit-identical results):
ACC_T, ACC_TRACE, ACC_H, ACC_STEPS, ACC_RUN, ACC_R, ACC_HMAX = range(7)
ACC_SIZE = 7


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def transient_kernel(rhs, jac, n, y, p, method, rtol, atol, hmin, limit, t_stop, t_end, max_steps, ws, J, acc):
    """Advance the state alone (ws[0] = f(y) on entry) from acc[ACC_T] until t_stop,
    the last step landing exactly on ``t_end`` (>= t_stop): chunk ends do not shorten
    steps, so chunked and single calls agree bit for bit. RK4 takes whole steps of
    acc[ACC_H]. Returns a status code of :mod:`brakelib.dynamics.integrate`."""
    t = acc[ACC_T]
    h = acc[ACC_H]
    steps = 0
    status = _int.OK
    if method == _int.RK4:
        n_fixed = int(round(t_stop / h)) - int(round(t / h))
        for s in range(n_fixed):
            _int.rk4_step(rhs, jac, n, 0, y, p, h, ws, J)
            steps += 1
            if _int.diverged(y, n, limit):
                status = _int.DIVERGED
                break
        t = t_stop if status == _int.OK else t + steps * h
    else:
        while t < t_stop:
            if acc[ACC_STEPS] + steps >= max_steps:
                status = _int.STEP_LIMIT
                break
            h_try = h
            last = t + h_try >= t_end
            if last:
                h_try = t_end - t
            h_taken, h_prop = _int._dopri_step(rhs, jac, n, 0, y, p, h_try, rtol, atol, hmin, ws, J, False)
            if h_taken < 0:
                status = _int.STEP_UNDERFLOW
                break
            steps += 1
            if _int.diverged(y, n, limit):
                status = _int.DIVERGED
                break
            if last and h_taken == h_try:
                t = t_end
                h = max(h, h_prop)
            else:
                t += h_taken
                h = h_prop
    acc[ACC_T] = t
    acc[ACC_H] = h
    acc[ACC_STEPS] += steps
    return status


@njit(cache=True)
def reset_tangent(z, n, m):
    """Q = the first m columns of the identity (n x m, row-major in z[n:])."""
    for i in range(n):
        for k in range(m):
            z[n + i * m + k] = 1.0 if i == k else 0.0


@njit(cache=True, inline="always")
def _trace(J, n):
    tr = 0.0
    for i in range(n):
        tr += J[i, i]
    return tr


@njit(cache=False, inline="always")
def _interval(rhs, jac, n, m, z, p, method, rtol, atol, hmin, limit, tau, max_steps, ws, J, acc):
    """Integrate state + m tangent vectors over one renormalisation interval: RK4
    round(tau / h) fixed steps, DOPRI5 steps until at least ``tau`` has elapsed
    (never shortened: an interval shorter than the step is one step; steps at most
    acc[ACC_HMAX], so that every block of the measurement gets intervals). Adds the
    time integral of trace J (at each step's end point, where the last stage left J)
    to acc[ACC_TRACE]. Returns (status, elapsed)."""
    h = acc[ACC_H]
    elapsed = 0.0
    tr = 0.0
    steps = 0
    status = _int.OK
    if method == _int.RK4:
        for s in range(int(round(tau / h))):
            _int.rk4_step(rhs, jac, n, m, z, p, h, ws, J)
            steps += 1
            if _int.diverged(z, n, limit):
                status = _int.DIVERGED
                break
            tr += h * _trace(J, n)
            elapsed += h
    else:
        while elapsed < tau:
            if acc[ACC_STEPS] + steps >= max_steps:
                status = _int.STEP_LIMIT
                break
            h_taken, h = _int._dopri_step(rhs, jac, n, m, z, p, min(h, acc[ACC_HMAX]), rtol, atol, hmin, ws, J,
                                          True)
            if h_taken < 0:
                status = _int.STEP_UNDERFLOW
                break
            steps += 1
            if _int.diverged(z, n, limit):
                status = _int.DIVERGED
                break
            tr += h_taken * _trace(J, n)
            elapsed += h_taken
    acc[ACC_H] = h
    acc[ACC_STEPS] += steps
    acc[ACC_TRACE] += tr
    return status, elapsed


@njit(cache=True, inline="always")
def _refresh_tangent_derivative(z, n, m, ws, J):
    """ws[0][n:] = J Q after Gram-Schmidt changed Q (J is at the current state)."""
    for i in range(n):
        for k in range(m):
            acc = 0.0
            for j in range(n):
                acc += J[i, j] * z[n + j * m + k]
            ws[0, n + i * m + k] = acc


@njit(cache=True, inline="always")
def _record_running(running_out, running_t_out, r, n_ren, t, t_total, method, block_sums_out, b, m, acc):
    """Running estimate (sum of log norms / elapsed time) at R evenly spaced
    renormalisations (RK4: by index r of n_ren) or times (DOPRI5: of t_total)."""
    n_run = running_out.shape[0]
    r_next = int(acc[ACC_RUN])
    while r_next < n_run:
        if method == _int.RK4:
            due = (r + 1) * n_run >= (r_next + 1) * n_ren
        else:
            due = t * n_run >= (r_next + 1) * t_total
        if not due:
            break
        running_t_out[r_next] = t
        for k in range(m):
            tot = 0.0
            for bb in range(b + 1):
                tot += block_sums_out[bb, k]
            running_out[r_next, k] = tot / t
        r_next += 1
    acc[ACC_RUN] = r_next


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def lyapunov_kernel(rhs, jac, n, m, z, p, method, rtol, atol, hmin, limit, tau, t_total, n_ren, r_stop, t_stop,
                    n_blocks, max_steps, ws, J, block_sums_out, block_times_out, running_out, running_t_out, logs,
                    acc):
    """Benettin/Wolf measurement of m exponents, resumable.

    ``z`` = [y (n), Q (n x m row-major)], ws[0] = dz/dt at z on the first call
    (after :func:`reset_tangent`). Each interval of length ``tau`` (see
    :func:`_interval`) ends with modified Gram-Schmidt, whose log norms are added to
    one of ``n_blocks`` blocks of ``block_sums_out`` (n_blocks, m), the interval to
    ``block_times_out``. RK4: n_ren intervals of round(tau / h) steps, block r
    n_blocks // n_ren, this call stops at interval ``r_stop``. DOPRI5: intervals
    until ``t_total`` (the last one shortened to it, overshooting by < one step),
    block = the fraction of t_total at the interval's start, this call stops at time
    ``t_stop``. Chunked and single calls give identical results. ``running_out``
    (R, m) / ``running_t_out`` (R,) receive the running estimate; ``logs`` (m,) is
    scratch; ``acc`` the resumable state (ACC_*; zero except ACC_H = the step).
    Returns a status code."""
    while True:
        r = int(acc[ACC_R])
        t0 = acc[ACC_T]
        if method == _int.RK4:
            if r >= r_stop:
                break
            span = tau
        else:
            if t0 >= t_stop or t0 >= t_total:
                break
            span = min(tau, t_total - t0)
        status, elapsed = _interval(rhs, jac, n, m, z, p, method, rtol, atol, hmin, limit, span, max_steps, ws, J,
                                    acc)
        if status != _int.OK:
            return status
        acc[ACC_T] = t0 + elapsed
        for k in range(m):
            logs[k] = 0.0
        if not gram_schmidt(z, n, m, logs):
            return _int.DIVERGED
        if method == _int.RK4:
            b = (r * n_blocks) // n_ren
        else:
            b = min(int(t0 / t_total * n_blocks), n_blocks - 1)
        for k in range(m):
            block_sums_out[b, k] += logs[k]
        block_times_out[b] += elapsed
        _refresh_tangent_derivative(z, n, m, ws, J)
        _record_running(running_out, running_t_out, r, n_ren, acc[ACC_T], t_total, method, block_sums_out, b, m, acc)
        acc[ACC_R] = r + 1
    return _int.OK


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
    ``dt`` (RK4 step, or the adaptive method's first trial step), ``renorm_every``,
    ``n_blocks``, ``steps`` (accepted steps, transient included), ``final_state``,
    ``method``, ``rtol``/``atol`` (adaptive), ``renorm_interval`` (time between
    Gram-Schmidt), ``n_vectors`` (tangent vectors: n, or 1 for lambda_1 alone).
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
    method: str = "rk4"
    rtol: float = math.nan
    atol: float = math.nan
    renorm_interval: float = math.nan
    n_vectors: int = 0

    @property
    def lambda1(self) -> float:
        """Largest exponent, 1/s."""
        return float(self.exponents[0])

    def as_dict(self) -> dict:
        """JSON-ready summary (the CLI's keys)."""
        d = {
            "exponents": self.exponents.tolist(), "exponents_bits": self.exponents_bits.tolist(),
            "stderr": self.stderr.tolist(), "kaplan_yorke_dimension": self.kaplan_yorke_dimension,
            "trace_mean": self.trace_mean, "sum_check": self.sum_check, "zero_index": self.zero_index,
            "chaotic": self.chaotic, "sustained": self.sustained, "chaos_threshold": self.chaos_threshold,
            "t_transient": self.t_transient, "t_total": self.t_total, "dt": self.dt,
            "renorm_every": self.renorm_every, "n_blocks": self.n_blocks, "method": self.method,
            "rtol": self.rtol if self.method != "rk4" else None, "atol": self.atol if self.method != "rk4" else None,
            "renorm_interval": self.renorm_interval, "n_vectors": self.n_vectors, "steps": self.steps,
        }
        if not math.isfinite(d["sum_check"]):
            d["sum_check"] = None
            d["kaplan_yorke_dimension"] = None
            d["reason"] = "lambda_1 only (one tangent vector): no sum rule or Kaplan-Yorke dimension"
        return d


def _method(method, dt) -> str:
    """Default method: "rk4" when a fixed step ``dt`` is given, else "dopri5"."""
    if method is None:
        return "rk4" if dt is not None else "dopri5"
    _int.method_code(method)
    return method


def _chunks(n: int, progress: bool, parts: int = 100) -> list[tuple[int, int]]:
    if not progress or n <= 1:
        return [(0, n)]
    edges = np.unique(np.linspace(0, n, min(parts, n) + 1).astype(int))
    return list(zip(edges[:-1], edges[1:]))


def _bar(progress, total, desc, unit):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit=unit, leave=False)


@dataclass
class _Run:
    """Arrays of one measurement (kernel outputs)."""

    z: np.ndarray
    ws: np.ndarray
    J: np.ndarray
    block_sums: np.ndarray
    block_times: np.ndarray
    running: np.ndarray
    running_t: np.ndarray
    logs: np.ndarray
    acc: np.ndarray


def _new_run(y0, n, m, n_blocks, n_running, h) -> _Run:
    z = np.zeros(n + n * m)
    z[:n] = y0
    ws, J = _int.new_workspace(n, m)
    acc = np.zeros(ACC_SIZE)
    acc[ACC_H] = h
    acc[ACC_HMAX] = math.inf
    return _Run(z=z, ws=ws, J=J, block_sums=np.zeros((n_blocks, m)), block_times=np.zeros(n_blocks),
                running=np.zeros((n_running, m)), running_t=np.zeros(n_running), logs=np.zeros(m), acc=acc)


def _fail(label, status, run: _Run, phase: str, dt_info: str):
    msg = _int.STATUS_MESSAGES[status]
    raise RuntimeError(f"lyapunov_spectrum({label}): {'diverged' if status == _int.DIVERGED else 'stopped'} "
                       f"during the {phase} after {int(run.acc[ACC_STEPS])} steps (t = {run.acc[ACC_T]:.6g}, "
                       f"{dt_info}): {msg}")


def _run_transient(rhs, jac, n, run: _Run, p, code, rtol, atol, hmin, limit, t_transient, max_steps, progress,
                   label, dt_info):
    """Step 1: the state alone over t_transient (ws[0] ends holding f(y))."""
    kern = _kernels.kernel("lyapunov_transient", transient_kernel, rhs, jac, n)
    y = run.z[:n]
    _int.init_workspace(rhs, jac, n, 0, y, p, run.ws, run.J)
    if t_transient <= 0:
        return
    if code == _int.RK4:
        n_fixed = int(round(t_transient / run.acc[ACC_H]))
        stops = [k * run.acc[ACC_H] for k in np.unique(np.linspace(0, n_fixed, 51 if progress else 2).astype(int))[1:]]
    else:
        stops = list(np.linspace(0.0, t_transient, 51)[1:]) if progress else [t_transient]
    bar = _bar(progress, len(stops), f"transient ({label})", "chunk")
    for ts in stops:
        status = kern(y, p, code, rtol, atol, hmin, limit, float(ts), float(t_transient), max_steps, run.ws, run.J,
                      run.acc)
        if status != _int.OK:
            _fail(label, status, run, "transient", dt_info)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    run.acc[ACC_T] = 0.0


def _run_measurement(rhs, jac, n, m, run: _Run, p, code, rtol, atol, hmin, limit, tau, t_total, n_ren, n_blocks,
                     max_steps, progress, label, dt_info):
    """Step 2: state + m tangent vectors (Q = identity columns) over t_total (RK4:
    n_ren intervals)."""
    kern = _kernels.kernel("lyapunov", lyapunov_kernel, rhs, jac, n)
    reset_tangent(run.z, n, m)
    _int.init_workspace(rhs, jac, n, m, run.z, p, run.ws, run.J)
    steps_before = run.acc[ACC_STEPS]
    bar = _bar(progress, 100, f"spectrum ({label})", "%")
    for r0, r1 in _chunks(n_ren, progress):
        status = kern(m, run.z, p, code, rtol, atol, hmin, limit, tau, t_total, n_ren, r1, t_total * r1 / n_ren,
                      n_blocks, max_steps, run.ws, run.J, run.block_sums, run.block_times, run.running, run.running_t,
                      run.logs, run.acc)
        if status != _int.OK:
            _fail(label, status, run, "measurement", dt_info)
        if bar is not None:
            bar.update(100 * (r1 - r0) / n_ren)
    if bar is not None:
        bar.close()
    return int(run.acc[ACC_STEPS] - steps_before)


def _summarise(run: _Run, n, m, n_blocks, rel_tol, label, dt_info, warn_sum_rule=True):
    """Step 3: exponents, standard errors, chaos tests and the sum rule."""
    T = run.block_times.sum()
    raw = run.block_sums.sum(axis=0) / T
    # Gram-Schmidt already orders the exponents (column k gets the k-th largest
    # rate); the sort only guards against ties at finite time.
    order = np.argsort(-raw, kind="stable")
    lam = raw[order]
    blocks = (run.block_sums / run.block_times[:, None])[:, order]
    stderr = blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)
    tm = float(run.acc[ACC_TRACE] / T)
    # the floor of the chaos test: rel_tol |lambda_n|; with fewer than n vectors the
    # mean trace (the sum of all n exponents, dominated by lambda_n) stands in
    floor = rel_tol * abs(lam[-1] if m == n else tm)
    thr = float(2 * stderr[0] + floor)
    chaotic = bool(lam[0] > thr)
    w = blocks[:, 0]
    tail = w[n_blocks // 2:]
    tail_err = tail.std(ddof=1) / math.sqrt(tail.size)
    sustained = bool(chaotic and tail.mean() > 2 * tail_err + floor)
    sum_check = float(lam.sum() - tm) if m == n else math.nan
    if warn_sum_rule and m == n and abs(sum_check) > SUM_RULE_TOL * max(abs(tm), 1e-300):
        warnings.warn(f"lyapunov_spectrum({label}): sum of exponents {lam.sum():.6g} differs from the mean "
                      f"Jacobian trace {tm:.6g} by more than {SUM_RULE_TOL:.0%}: {dt_info} does not resolve the "
                      "fastest contraction (stiff stick zone); reduce dt (RK4) or rtol (adaptive)",
                      RuntimeWarning, stacklevel=4)
    return dict(exponents=lam, exponents_bits=lam / LN2, stderr=stderr, block_estimates=blocks,
                running_times=run.running_t.copy(), running=run.running[:, order], trace_mean=tm,
                sum_check=sum_check, zero_index=int(np.argmin(np.abs(lam))),
                kaplan_yorke_dimension=kaplan_yorke(lam) if m == n else math.nan, chaotic=chaotic,
                chaos_threshold=thr, window_lambda1=w.copy(), sustained=sustained)


def _validate(t_transient, t_total, y0, renorm_every, n_blocks, n_vectors, rtol, atol):
    """Clear errors for bad horizons, start state, block and vector counts and
    tolerances; returns (renorm_every, n_blocks, number of tangent vectors)."""
    if not (isinstance(t_transient, (int, float, np.floating)) and t_transient >= 0 and math.isfinite(t_transient)):
        raise ValueError(f"t_transient={t_transient!r}: must be finite and >= 0")
    if not (isinstance(t_total, (int, float, np.floating)) and t_total > 0 and math.isfinite(t_total)):
        raise ValueError(f"t_total={t_total!r}: must be finite and > 0")
    if not np.all(np.isfinite(y0)):
        raise ValueError("y0 must be finite")
    renorm_every, n_blocks = int(renorm_every), int(n_blocks)
    if renorm_every < 1:
        raise ValueError(f"renorm_every={renorm_every!r}: must be >= 1")
    if n_blocks < 2:
        raise ValueError(f"n_blocks={n_blocks!r}: must be >= 2")
    m = y0.size if n_vectors is None else int(n_vectors)
    if not 1 <= m <= y0.size:
        raise ValueError(f"n_vectors={n_vectors!r}: must be in 1..{y0.size}")
    _int.check_tolerances(rtol, atol)
    return renorm_every, n_blocks, m


def _intervals(code, h, t_transient, t_total, renorm_every, renorm_interval, n_blocks):
    """(renorm_every, interval tau, number of intervals n_ren). RK4: tau is a whole
    number of steps (``renorm_interval`` rounded to steps, else ``renorm_every``) and
    the step count is checked against the budget; adaptive: tau = renorm_interval
    (default renorm_every x the first step), at most half a block so that every
    block gets intervals."""
    from brakelib.dynamics import budget

    if code == _int.RK4:
        if renorm_interval is not None:
            renorm_every = max(1, int(round(float(renorm_interval) / h)))
        tau = renorm_every * h
        n_ren = max(int(round(t_total / tau)), n_blocks)
        budget.check_steps(t_transient + n_ren * tau, h, name="t_transient + t_total", per_step=1)
        return renorm_every, tau, n_ren
    tau = renorm_every * h if renorm_interval is None else float(renorm_interval)
    if not (math.isfinite(tau) and tau > 0):
        raise ValueError(f"renorm_interval={renorm_interval!r}: must be finite and > 0")
    tau = min(tau, t_total / (2 * n_blocks))
    return renorm_every, tau, max(int(round(t_total / tau)), n_blocks)


def lyapunov_spectrum_system(rhs, jac, y0, p, *, t_transient: float, t_total: float, dt: float | None = None,
                             method: str | None = None, rtol: float = 1e-6, atol: float = 1e-9,
                             renorm_every: int = 10, renorm_interval: float | None = None, n_blocks: int = 20,
                             limit: float = math.inf, n_running: int = 200, rel_tol: float = 1e-4,
                             n_vectors: int | None = None, progress: bool = False, max_steps: int | None = None,
                             label: str = "system", warn_sum_rule: bool = True) -> LyapunovSpectrum:
    """Lyapunov spectrum of any compiled system ``rhs(y, p, out)``, ``jac(y, p, J)``.

    ``t_transient`` (discarded, state only) and ``t_total`` (measured, after the
    transient) in the system's time unit. ``method``: "dopri5" (adaptive, error
    control on the state and every tangent column, tolerances ``rtol``/``atol``; ``dt``
    is the first trial step, default :func:`brakelib.dynamics.integrate.initial_step`)
    or "rk4" (fixed step ``dt``); default "rk4" when ``dt`` is given, else "dopri5".
    Gram-Schmidt every ``renorm_interval`` time units (default ``renorm_every`` x
    ``dt``, or x the first trial step); ``n_blocks`` blocks for the standard error;
    ``n_vectors`` (default n) tangent vectors: 1 gives lambda_1 alone at a fraction
    of the cost (then ``sum_check`` and the Kaplan-Yorke dimension are NaN and the
    chaos floor uses |trace_mean|). ``t_total`` covers a whole number of intervals,
    at least n_blocks (RK4: exact; adaptive: each interval ends on the first step
    past it). ``progress`` shows tqdm bars (results identical). Raises
    ``RuntimeError`` if the trajectory diverges (not finite / beyond ``limit``) or
    the step bound :data:`brakelib.dynamics.budget.MAX_STEPS` is reached.
    """
    from brakelib.dynamics import budget

    y0 = np.array(y0, dtype=float).ravel()
    n = y0.size
    p = np.ascontiguousarray(p, dtype=float)
    method = _method(method, dt)
    code = _int.method_code(method)
    renorm_every, n_blocks, m = _validate(t_transient, t_total, y0, renorm_every, n_blocks, n_vectors, rtol, atol)
    horizon = t_transient + t_total
    if dt is None:
        h = _int.initial_step(rhs, y0, p, horizon, rtol, atol)
    else:
        h = float(dt)
        budget.check_step(h, horizon)
    renorm_every, tau, n_ren = _intervals(code, h, t_transient, t_total, renorm_every, renorm_interval, n_blocks)
    max_steps = budget.MAX_STEPS if max_steps is None else int(max_steps)
    hmin = 1e-14 * max(horizon, 1e-300)
    dt_info = f"dt = {h:.3g}" if code == _int.RK4 else f"rtol = {rtol:.3g}, atol = {atol:.3g}"
    n_running = max(1, min(int(n_running), n_ren))
    run = _new_run(y0, n, m, n_blocks, n_running, h)
    if code != _int.RK4:
        run.acc[ACC_HMAX] = t_total / (2 * n_blocks)
    _run_transient(rhs, jac, n, run, p, code, float(rtol), float(atol), hmin, float(limit), float(t_transient),
                   max_steps, progress, label, dt_info)
    t_tr_done = float(run.acc[ACC_T]) if code != _int.RK4 else int(round(t_transient / h)) * h
    run.acc[ACC_T] = 0.0
    t_meas = n_ren * tau if code == _int.RK4 else float(t_total)
    _run_measurement(rhs, jac, n, m, run, p, code, float(rtol), float(atol), hmin, float(limit), float(tau), t_meas,
                     n_ren, n_blocks, max_steps, progress, label, dt_info)
    summary = _summarise(run, n, m, n_blocks, rel_tol, label, dt_info, warn_sum_rule)
    steps = int(run.acc[ACC_STEPS])
    return LyapunovSpectrum(**summary, t_transient=t_tr_done, t_total=float(run.block_times.sum()), dt=h,
                            renorm_every=renorm_every, n_blocks=n_blocks, steps=steps,
                            final_state=run.z[:n].copy(), method=method, rtol=float(rtol), atol=float(atol),
                            renorm_interval=float(tau), n_vectors=m)


def lyapunov_spectrum(system, t_transient=Periods(200), t_total=Periods(1000), dt: float | None = None, *,
                      method: str | None = None, rtol: float | None = None, atol: float | None = None,
                      renorm_every: int = 10, renorm_interval: float | None = None, n_blocks: int = 20, y0=None,
                      n_running: int = 200, rel_tol: float = 1e-4, n_vectors: int | None = None,
                      progress: bool = False, max_steps: int | None = None) -> LyapunovSpectrum:
    """Lyapunov spectrum of ``system`` (a :class:`~brakelib.dynamics.system.System` or
    a :class:`brakelib.Params`, i.e. the brake model of eqs. (1)-(5)).

    Horizons: seconds (the system's time unit) or :class:`~brakelib.dynamics.system.Periods`
    counts of the system's time scale (the brake's squeal period): ``t_transient``
    (default 200 periods) discarded from ``y0`` (default: the system's start state,
    for the brake :func:`brakelib.model.initial_state`), then ``t_total`` (default
    1000 periods) measured. ``method`` "dopri5" (adaptive; the default unless ``dt``
    is given) with ``rtol`` (default :data:`RTOL`) and ``atol`` (default the
    system's :attr:`System.atol` scaled by rtol / :attr:`System.rtol`), or "rk4" with the fixed step ``dt`` (default the system's
    step; for the brake :func:`brakelib.model.default_dt`, the stick-zone stability
    limit). Adaptive runs start from the system's step and renormalise every
    ``renorm_every`` system steps (``renorm_interval`` in s overrides). ``n_vectors``
    = 1 computes lambda_1 alone. ``max_steps`` bounds an adaptive run (default
    :func:`brakelib.dynamics.budget.adaptive_step_bound` of the horizon: a run that
    needs more raises RuntimeError instead of running for hours). Exponents in 1/s
    (module docstring: units, chaos test).
    """
    from brakelib.dynamics import budget

    sys_ = as_system(system)
    method = _method(method, dt)
    dt = sys_.dt if dt is None else float(dt)
    y = np.array(sys_.y0 if y0 is None else y0, dtype=float)
    if y.shape != (sys_.n,):
        raise ValueError(f"y0={y0!r}: must be {sys_.n} numbers ({', '.join(sys_.state_names)})")
    if method == "rk4":
        sys_.check_fixed_step(dt)
    if renorm_interval is None and method != "rk4":
        renorm_interval = renorm_every * sys_.dt
    rtol = RTOL if rtol is None else rtol
    if atol is None:
        atol = sys_.atol * rtol / sys_.rtol if sys_.rtol > 0 else sys_.atol
    t_tr, t_to = sys_.seconds(t_transient, "t_transient"), sys_.seconds(t_total, "t_total")
    if max_steps is None and method != "rk4":
        max_steps = budget.adaptive_step_bound(t_tr + t_to, sys_.dt, rtol, rtol_ref=RTOL)
    return lyapunov_spectrum_system(sys_.rhs, sys_.jac, y, sys_.p, t_transient=t_tr, t_total=t_to, dt=dt,
                                    method=method, rtol=rtol, atol=atol, max_steps=max_steps,
                                    renorm_every=renorm_every, renorm_interval=renorm_interval, n_blocks=n_blocks,
                                    limit=sys_.limit, n_running=n_running, rel_tol=rel_tol, n_vectors=n_vectors,
                                    progress=progress, label=sys_.label)


def lyapunov_exponent1(system, t_transient=Periods(200), t_total=Periods(1000), **kwargs) -> LyapunovSpectrum:
    """lambda_1 alone (one tangent vector): :func:`lyapunov_spectrum` with
    ``n_vectors=1``, about n times cheaper per step than the full spectrum. The
    result's ``exponents`` has one entry; see :func:`lyapunov_spectrum`."""
    return lyapunov_spectrum(system, t_transient, t_total, n_vectors=1, **kwargs)


def agreement(a: LyapunovSpectrum, b: LyapunovSpectrum, k: float = 2.0) -> np.ndarray:
    """Per exponent, whether spectra ``a`` and ``b`` (of one system, e.g. at two
    tolerances or steps) agree within ``k`` combined standard errors."""
    return np.abs(a.exponents - b.exponents) <= k * np.hypot(a.stderr, b.stderr)


@dataclass(frozen=True)
class ToleranceScan:
    """Spectra of one system at a sequence of tightening tolerances (see
    :func:`tolerance_scan`): ``rtols`` (loosest first), ``spectra`` (one
    :class:`LyapunovSpectrum` each), ``seconds`` (wall time of each)."""

    rtols: tuple
    spectra: tuple
    seconds: tuple

    def agrees(self, i: int, j: int) -> bool:
        """Spectra i and j agree: every exponent within two combined standard errors."""
        return bool(np.all(agreement(self.spectra[i], self.spectra[j])))

    @property
    def converged_rtol(self) -> float | None:
        """The loosest rtol whose spectrum agrees with every tighter one (None: the
        tightest two disagree, so no tolerance of the scan is converged)."""
        n = len(self.rtols)
        for i in range(n - 1):
            if all(self.agrees(i, j) for j in range(i + 1, n)):
                return float(self.rtols[i])
        return None

    def text(self) -> str:
        """One line per tolerance: the exponents +- standard errors (1/s), steps, seconds."""
        def ex(s):
            return ", ".join(f"{e:.3g} +- {err:.2g}" if abs(e) >= 1e4 else f"{e:.1f} +- {err:.1f}"
                             for e, err in zip(s.exponents, s.stderr))
        return "\n".join(f"rtol {r:7.0e}: [{ex(s)}] 1/s, {s.steps} steps, {t:.1f} s"
                         for r, s, t in zip(self.rtols, self.spectra, self.seconds))


def tolerance_scan(system, rtols=(3e-5, 3e-6, 3e-7, 3e-8), t_transient=Periods(200), t_total=Periods(1000),
                   **kwargs) -> ToleranceScan:
    """:func:`lyapunov_spectrum` of ``system`` at each of ``rtols`` (tightening), on the
    same horizons and start state, to show which tolerance a published spectrum needs:
    a tolerance is converged when its exponents agree with every tighter one within
    two combined standard errors (:attr:`ToleranceScan.converged_rtol`). On the real
    brake at 10% damping over 15000 squeal periods, rtol 3e-5 gives lambda_1 = 31 +- 6
    and a zero exponent of -11 +- 4 1/s, against 58 +- 2 and -1 +- 3 at 3e-8: the
    friction reversal through the stick band (about 0.4 us) needs a tight tolerance
    where the fundamental model does not."""
    rt = tuple(float(r) for r in rtols)
    if len(rt) < 2 or any(not (math.isfinite(r) and r > 0) for r in rt):
        raise ValueError(f"rtols={rtols!r}: need at least two finite tolerances > 0")
    if any(b >= a for a, b in zip(rt, rt[1:])):
        raise ValueError(f"rtols={rtols!r}: must decrease (loosest first)")
    import time

    spectra, secs = [], []
    for r in rt:
        t0 = time.perf_counter()
        spectra.append(lyapunov_spectrum(system, t_transient, t_total, rtol=r, **kwargs))
        secs.append(time.perf_counter() - t0)
    return ToleranceScan(rtols=rt, spectra=tuple(spectra), seconds=tuple(secs))


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def batch_point(rhs, jac, n, m, i, Z, P, method, rtol, atol, hmin, limit, t_tr, tau, t_to, n_ren, n_blocks,
                max_steps, WS, JJ, BS, BT, RUN, RUNT, LOGS, ACC, STATUS):
    """Point i of a batch (the body of :func:`lyapunov_batch_kernel`): :func:`transient_kernel`
    over t_tr[i], then :func:`lyapunov_kernel` over t_to[i] in intervals of tau[i], on
    row i of every array (Z (B, n + n m), P (B, npar), WS (B, 10, dim), JJ (B, n, n),
    BS (B, n_blocks, m), BT (B, n_blocks), RUN (B, R, m), RUNT (B, R), LOGS (B, m),
    ACC (B, ACC_SIZE), STATUS (B,); atol, hmin, limit (B,) per point). The same
    arithmetic as the serial calls, so the results are identical."""
    z = Z[i]
    y = z[:n]
    _int.init_workspace(rhs, jac, n, 0, y, P[i], WS[i], JJ[i])
    st = _int.OK
    if t_tr[i] > 0.0:
        st = transient_kernel(rhs, jac, n, y, P[i], method, rtol, atol[i], hmin[i], limit[i], t_tr[i], t_tr[i],
                              max_steps, WS[i], JJ[i], ACC[i])
    if st == _int.OK:
        ACC[i, ACC_T] = 0.0
        reset_tangent(z, n, m)
        _int.init_workspace(rhs, jac, n, m, z, P[i], WS[i], JJ[i])
        st = lyapunov_kernel(rhs, jac, n, m, z, P[i], method, rtol, atol[i], hmin[i], limit[i], tau[i], t_to[i],
                             n_ren[i], n_ren[i], t_to[i], n_blocks, max_steps, WS[i], JJ[i], BS[i], BT[i], RUN[i],
                             RUNT[i], LOGS[i], ACC[i])
    STATUS[i] = st


@njit(cache=False, parallel=True)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def lyapunov_batch_kernel(rhs, jac, n, m, Z, P, method, rtol, atol, hmin, limit, t_tr, tau, t_to, n_ren, n_blocks,
                          max_steps, WS, JJ, BS, BT, RUN, RUNT, LOGS, ACC, STATUS):
    """One compiled call over a batch of parameter points, parallel over the points
    (numba ``prange``): :func:`batch_point` for each. A specialised wrapper (e.g.
    :mod:`brakelib.model.compiled`) must hold its own ``prange`` loop: a ``prange``
    inside a called function runs serially."""
    for i in prange(Z.shape[0]):
        batch_point(rhs, jac, n, m, i, Z, P, method, rtol, atol, hmin, limit, t_tr, tau, t_to, n_ren, n_blocks,
                    max_steps, WS, JJ, BS, BT, RUN, RUNT, LOGS, ACC, STATUS)


def _fork_safe_threads() -> None:
    """Pick a fork-safe numba threading layer before the first parallel call, unless
    the user chose one (NUMBA_THREADING_LAYER): GNU OpenMP, numba's default where TBB
    is absent, kills any process forked after it ran (the process pools of
    :mod:`brakelib.dynamics.sweep` fork)."""
    import os

    import numba

    if "NUMBA_THREADING_LAYER" not in os.environ and numba.config.THREADING_LAYER == "default":
        numba.config.THREADING_LAYER = "forksafe"


def _batch_arrays(syss, y0s, n, m, n_blocks, R, t_to) -> dict:
    """The per-point kernel arrays of :func:`lyapunov_batch_kernel`, stacked."""
    runs = [_new_run(np.asarray(s.y0 if y0s is None else y0s[i], dtype=float), n, m, n_blocks, R, s.dt)
            for i, s in enumerate(syss)]
    B = len(syss)
    A = {"Z": np.stack([r.z for r in runs]), "WS": np.stack([r.ws for r in runs]), "JJ": np.stack([r.J for r in runs]),
         "BS": np.zeros((B, n_blocks, m)), "BT": np.zeros((B, n_blocks)), "RUN": np.zeros((B, R, m)),
         "RUNT": np.zeros((B, R)), "LOGS": np.zeros((B, m)), "ACC": np.stack([r.acc for r in runs])}
    A["ACC"][:, ACC_HMAX] = t_to / (2 * n_blocks)
    return A


def lyapunov_batch(systems, t_transient=Periods(200), t_total=Periods(1000), *, n_vectors: int = 1,
                   rtol: float | None = None, atol: float | None = None, renorm_every: int = 10,
                   n_blocks: int = 20, n_running: int = 50, rel_tol: float = 1e-4, y0s=None,
                   raise_on_divergence: bool = False) -> list:
    """Adaptive lambda_1 (``n_vectors`` = 1, default) or spectra of many parameter
    points of one model in ONE compiled call, parallel over the points (numba
    ``prange``, threads: set ``NUMBA_NUM_THREADS``). ``systems``: Systems or Params
    sharing rhs/jac (e.g. a grid of brakes); horizons in s or
    :class:`~brakelib.dynamics.system.Periods` of each point's own time scale.
    Returns one :class:`LyapunovSpectrum` per point (identical to
    ``lyapunov_spectrum(s, t_transient, t_total, n_vectors=n_vectors, ...)``), or
    None for a point whose trajectory diverged (unless ``raise_on_divergence``)."""
    from brakelib.dynamics import budget

    _fork_safe_threads()
    syss = [as_system(s) for s in systems]
    if not syss:
        return []
    s0 = syss[0]
    if any(s.rhs is not s0.rhs or s.jac is not s0.jac for s in syss):
        raise ValueError("lyapunov_batch: every system must share one rhs/jac (one model, many parameters)")
    n, B = s0.n, len(syss)
    m = int(n_vectors)
    if not 1 <= m <= n:
        raise ValueError(f"n_vectors={n_vectors!r}: must be in 1..{n}")
    if int(n_blocks) < 2:
        raise ValueError(f"n_blocks={n_blocks!r}: must be >= 2")
    rt = RTOL if rtol is None else rtol
    ats = np.array([s.atol * rt / s.rtol if atol is None else float(atol) for s in syss])
    for at in ats:
        _int.check_tolerances(rt, at)
    t_tr = np.array([s.seconds(t_transient, "t_transient") for s in syss])
    t_to = np.array([s.seconds(t_total, "t_total") for s in syss])
    if np.any(t_to <= 0):
        raise ValueError(f"t_total={t_total!r}: must be > 0")
    tau = np.minimum([renorm_every * s.dt for s in syss], t_to / (2 * int(n_blocks)))
    n_ren = np.maximum(np.round(t_to / tau).astype(np.int64), int(n_blocks))
    R = max(1, min(int(n_running), int(n_ren.min())))
    A = _batch_arrays(syss, y0s, n, m, int(n_blocks), R, t_to)
    Z, WS, JJ, BS, BT, RUN, RUNT, LOGS, ACC = (A[k] for k in ("Z", "WS", "JJ", "BS", "BT", "RUN", "RUNT", "LOGS", "ACC"))
    STATUS = np.zeros(B, dtype=np.int64)
    Pm = np.stack([np.ascontiguousarray(s.p, dtype=float) for s in syss])
    hmin = 1e-14 * np.maximum(t_tr + t_to, 1e-300)
    limit = np.array([float(s.limit) for s in syss])
    kern = _kernels.kernel("lyapunov_batch", lyapunov_batch_kernel, s0.rhs, s0.jac, n)
    max_steps = max(budget.adaptive_step_bound(a + b, s.dt, rt, rtol_ref=RTOL) for a, b, s in zip(t_tr, t_to, syss))
    kern(m, Z, Pm, _int.DOPRI5, float(rt), ats, hmin, limit, t_tr, tau, t_to, n_ren, int(n_blocks), max_steps,
         WS, JJ, BS, BT, RUN, RUNT, LOGS, ACC, STATUS)
    out = []
    for i, s in enumerate(syss):
        run = _Run(z=Z[i], ws=WS[i], J=JJ[i], block_sums=BS[i], block_times=BT[i], running=RUN[i], running_t=RUNT[i],
                   logs=LOGS[i], acc=ACC[i])
        if STATUS[i] != _int.OK:
            if raise_on_divergence or STATUS[i] != _int.DIVERGED:
                _fail(s.label, int(STATUS[i]), run, "batch", f"rtol = {rt:.3g}")
            out.append(None)
            continue
        summary = _summarise(run, n, m, int(n_blocks), rel_tol, s.label, f"rtol = {rt:.3g}")
        out.append(LyapunovSpectrum(**summary, t_transient=float(t_tr[i]), t_total=float(BT[i].sum()), dt=s.dt,
                                    renorm_every=int(renorm_every), n_blocks=int(n_blocks), steps=int(ACC[i, ACC_STEPS]),
                                    final_state=Z[i, :n].copy(), method="dopri5", rtol=float(rt), atol=float(ats[i]),
                                    renorm_interval=float(tau[i]), n_vectors=m))
    return out
