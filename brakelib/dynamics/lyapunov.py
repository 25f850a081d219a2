"""Lyapunov spectra (all n exponents) by the variational equations, section 2.3 / 3.

Method (Benettin et al. 1980; Wolf et al. 1985, the paper's ref. [42]): integrate the
state y and m tangent vectors Q, dQ/dt = J(y) Q, with the one integrator core
(:mod:`brakelib.dynamics.integrate`), and re-orthonormalise Q by modified Gram-Schmidt
on a time interval. The logarithms of the Gram-Schmidt norms (the diagonal of R in
Q R), summed over time and divided by the elapsed time, converge to the exponents
lambda_1 >= ... >= lambda_m (m = n: the spectrum; m = 1: lambda_1 alone, the cheap
indicator of maps and onsets; :func:`lyapunov_batch` runs many parameter points on
threads).

Integrators. Default: the adaptive Dormand-Prince 5(4) pair, its error norm covering
the state and the tangent columns in the re-orthonormalised frame, tolerance
:data:`RTOL`; Gram-Schmidt every ``renorm_every`` x the system's step (for the brake
10 default_dt, ~1 ms for the fundamental model), whichever number of steps that is.
``method="rk4"`` (the default when a fixed step ``dt`` is given): classical RK4 with
Gram-Schmidt every ``renorm_every`` steps, as before. The kernel is split into named,
resumable steps (:func:`transient_kernel`, :func:`_interval`, :func:`gram_schmidt`,
:func:`_record_running`, :func:`lyapunov_kernel`); chunked calls, which feed the tqdm
progress bars, give the same numbers bit for bit.

Why an explicit pair on a stiff model (benchmarks/RESULTS.md, one run of
``make bench``): on state + one tangent vector, from the same attractor point over the
same span and rtol, LSODA (ODEPACK's Adams/BDF switching, through numbalsoda with a
compiled right-hand side) is 1.5-2.4x faster than this engine on the fundamental
model, whose stick band (8.5e3 1/s against a 1.43 s period) holds an explicit pair at
its stability limit, and 1.7-2.0x slower on the real brake (1.6e5 1/s against 0.35 ms:
only ~50 limited steps a period); CVODE BDF through its Python callback is 6-30x
slower than either; a Rosenbrock-W method (ROS34PW2) in these kernels won 1.4-3x at
the fundamental model's indicator tolerance only, lost wherever accuracy is needed
and tripled the compile time. All agree within the standard errors. The engine stays
DOPRI5 for every system; an LSODA path for lambda_1 alone on the fundamental model is
the measured gain left (numbalsoda ships no wheels and has no step callback, so a
full spectrum would restart it at every Gram-Schmidt).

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

Alignment. The tangent frame starts as the identity, in the state's mixed units (m
and m/s): its first renormalisations record a one-off stretching of about
ln(omega) nats (the velocity a unit displacement implies) plus the turning of each
vector onto its Lyapunov direction. That is a bias B / T of every exponent, not
noise: for the real brake at 10% damping B ~ 8 nats, +23 1/s on 1000 squeal periods
(the first of 20 blocks read lambda_1 = 690 1/s, the others 55 +- 11). So after the
transient the frame is integrated for ``t_align`` (default :data:`ALIGN_FRACTION` of
the measured time) and its stretching discarded (:func:`restart_measurement`).

Chaos test (:func:`chaos_test`, :attr:`LyapunovSpectrum.chaotic`): lambda_1 positive
beyond two standard errors on the whole record and on its second half (``sustained``:
transient chaos that settles is not chaos), and, for a full spectrum of a flow,
beyond the measured zero exponent: lambda_1 > |lambda_z| + 2 hypot(s_1, s_z). There
is no floor scaled to the contraction rate.

Convergence (``check=True``, :func:`convergence_check`): the same system measured again
from the end of the run at rtol / :data:`CHECK_FACTOR` over :data:`CHECK_SHARE` of
the record; the result's ``converged`` says whether every exponent agrees within
:func:`check_bound` combined standard errors (a 5% family-wise bound), and a
RuntimeWarning says when not.
"""
from __future__ import annotations

import math
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.solver import SolverDefaults, SolverOptions, resolve, take_options
from brakelib.dynamics.system import Periods, System, as_system

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_exponent1", "lyapunov_batch", "lyapunov_spectrum_system",
           "Diverged",
           "ToleranceScan", "tolerance_scan", "agreement",
           "lyapunov_kernel", "transient_kernel", "chaos_test", "convergence_check", "ConvergenceCheck",
           "restart_measurement",
           "kaplan_yorke", "gram_schmidt"]

LN2 = math.log(2.0)
#: Relative mismatch of sum(exponents) and trace_mean above which a RuntimeWarning
#: says the step is too large. RK4 underestimates contraction once h |rate| ~ 1: the
#: sum rule is the practical step-size check for the stiff stick zone.
SUM_RULE_TOL = 0.01
#: Default relative tolerance of adaptive spectra (:func:`lyapunov_spectrum`): the
#: loosest tolerance converged on both of the paper's brakes. The tolerance scan of
#: the real brake at 10% damping (15000 squeal periods) gives lambda_1 = 31 +- 6.5,
#: 47 +- 3, 54 +- 2, 58 +- 2 1/s at rtol 3e-5, 3e-6, 3e-7, 3e-8: the friction
#: reversal through the stick band needs rtol <= 3e-7. The fundamental model is
#: converged from 3e-5 on (its chapter shows rtol against rtol / 100) and costs about
#: 3x more steps at 1e-7. Every spectrum can check itself (``check=True``).
RTOL = 1e-7
#: Default tolerance of lambda_1 *indicator* maps and batches (:func:`lyapunov_batch`,
#: :mod:`brakelib.studies.maps`): a map point is a sign, read on a grid of
#: thousands, at a third of the cost of :data:`RTOL`; verdicts on single points are
#: re-measured at :data:`RTOL` (the real-brake chapter's neighbourhood sub-grid).
INDICATOR_RTOL = 3e-5
#: Default horizons of :func:`lyapunov_spectrum`, in squeal periods. 3000 periods put
#: the real brake's lambda_1 standard error near 12% of its value (1000 give ~20%).
T_TRANSIENT = Periods(200)
T_TOTAL = Periods(3000)
#: Alignment: the tangent frame is integrated for this fraction of t_total before the
#: measurement starts, and its stretching discarded (module docstring, "Alignment").
ALIGN_FRACTION = 0.05
#: Convergence check (:func:`convergence_check`): the finer run's tolerance factor,
#: its share of the measured time, and the agreement bound in combined standard errors.
CHECK_FACTOR = 100.0
CHECK_SHARE = 0.5
CHECK_LEVEL = 0.05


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


@njit(cache=False, nogil=True)  # rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS; nogil: lyapunov_batch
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


@njit(cache=False, nogil=True)  # rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS; nogil: lyapunov_batch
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


@njit(cache=True)
def restart_measurement(block_sums_out, block_times_out, running_out, running_t_out, acc):
    """Forget what the measurement accumulated (block sums, times, running estimate,
    trace integral, clock and interval count), keeping the state, the tangent frame Q
    and the step: called after the tangent-vector alignment phase."""
    block_sums_out[:] = 0.0
    block_times_out[:] = 0.0
    running_out[:] = 0.0
    running_t_out[:] = 0.0
    acc[ACC_T] = 0.0
    acc[ACC_R] = 0.0
    acc[ACC_RUN] = 0.0
    acc[ACC_TRACE] = 0.0


def kaplan_yorke(exponents) -> float:
    """Kaplan-Yorke (Lyapunov) dimension of a spectrum.

    j + S_j / |lambda_(j+1)| with j the largest index whose partial sum S_j >= 0
    (exponents sorted descending). 0 if lambda_1 < 0, n if the total sum is >= 0.
    It does not depend on the base of the exponents (1/s or bits/s).

    Parameters
    ----------
    exponents : array_like
        A full Lyapunov spectrum, any order.

    Returns
    -------
    float
        The dimension, in [0, n].

    Examples
    --------
    >>> round(kaplan_yorke([0.9056, 0.0, -14.5723]), 4)  # Lorenz
    2.0621
    """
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
    ``chaotic`` (:func:`chaos_test`), ``chaos_threshold``
    (the value lambda_1 had to exceed), ``window_lambda1`` (lambda_1 per block), ``sustained``, and the
    settings: ``t_transient``, ``t_total`` (s, measured span after the transient),
    ``dt`` (RK4 step, or the adaptive method's first trial step), ``renorm_every``,
    ``n_blocks``, ``steps`` (accepted steps, transient included), ``final_state``,
    ``method``, ``rtol``/``atol`` (adaptive), ``renorm_interval`` (time between
    Gram-Schmidt), ``n_vectors`` (tangent vectors: n, or 1 for lambda_1 alone),
    ``t_align`` (s, the discarded tangent alignment), ``convergence`` (a
    :class:`ConvergenceCheck`, or None when not checked), ``converged`` and
    ``start_state`` (the state after the transient, where the measurement began).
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
    t_align: float = 0.0
    convergence: "ConvergenceCheck | None" = None
    start_state: np.ndarray | None = field(default=None, repr=False)

    @property
    def lambda1(self) -> float:
        """Largest exponent, 1/s."""
        return float(self.exponents[0])

    @property
    def converged(self) -> bool | None:
        """The convergence check's verdict (None: not checked, see ``check=True``)."""
        return None if self.convergence is None else self.convergence.converged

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
            "t_align": self.t_align, "converged": self.converged,
            "convergence": None if self.convergence is None else self.convergence.as_dict(),
        }
        if not math.isfinite(d["sum_check"]):
            d["sum_check"] = None
            d["kaplan_yorke_dimension"] = None
            d["reason"] = "lambda_1 only (one tangent vector): no sum rule or Kaplan-Yorke dimension"
        return d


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


class Diverged(RuntimeError):
    """A run whose trajectory diverged (left the system's bound ``limit``): a result of
    the model at those parameters, not a solver failure (:func:`lyapunov_batch`
    returns None for such a point)."""


def _fail(label, status, run: _Run, phase: str, dt_info: str):
    msg = _int.STATUS_MESSAGES[status]
    error = Diverged if status == _int.DIVERGED else RuntimeError
    raise error(f"lyapunov_spectrum({label}): {'diverged' if status == _int.DIVERGED else 'stopped'} "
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


def _align_intervals(code, tau, t_align) -> int:
    """Renormalisation intervals of the alignment phase (RK4: whole intervals)."""
    if t_align <= 0:
        return 0
    return max(1, int(round(t_align / tau))) if code == _int.RK4 else 1


def _run_measurement(rhs, jac, n, m, run: _Run, p, code, rtol, atol, hmin, limit, tau, t_total, n_ren, n_blocks,
                     max_steps, progress, label, dt_info, t_align=0.0):
    """Step 2: state + m tangent vectors (Q = identity columns): first ``t_align``
    whose stretching is discarded (the frame turns onto the Lyapunov directions; see
    "Alignment" in the module docstring), then t_total measured (RK4: n_ren intervals)."""
    kern = _kernels.kernel("lyapunov", lyapunov_kernel, rhs, jac, n)
    reset_tangent(run.z, n, m)
    _int.init_workspace(rhs, jac, n, m, run.z, p, run.ws, run.J)
    n_al = _align_intervals(code, tau, t_align)
    if n_al:
        t_al = n_al * tau if code == _int.RK4 else float(t_align)
        status = kern(m, run.z, p, code, rtol, atol, hmin, limit, tau, t_al, n_al, n_al, t_al, n_blocks, max_steps,
                      run.ws, run.J, run.block_sums, run.block_times, run.running, run.running_t, run.logs, run.acc)
        if status != _int.OK:
            _fail(label, status, run, "tangent alignment", dt_info)
        restart_measurement(run.block_sums, run.block_times, run.running, run.running_t, run.acc)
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


def chaos_test(exponents, stderr, tail_mean: float, tail_err: float, flow: bool, k: float = 2.0) -> tuple:
    """The chaos verdict of a measured spectrum: (chaotic, threshold, sustained).

    lambda_1 is called positive when it exceeds ``k`` standard errors on the whole
    record *and* on its second half (``tail_mean`` +- ``tail_err``: transient chaos
    that settles onto a periodic orbit is not sustained). For a full spectrum of a
    flow (``flow``: every exponent measured, n >= 2) one exponent is exactly zero;
    its measured value lambda_z +- s_z is this run's own calibration of the finite-
    time error, so lambda_1 must also exceed |lambda_z| + k hypot(s_1, s_z). No floor
    scaled to the contraction rate: a periodic orbit's lambda_1 is a zero exponent,
    whose finite-time value telescopes to O(1/T) and whose block scatter is of the
    same order, so it does not pass (tests/test_lyapunov.py checks limit cycles).

    Parameters
    ----------
    exponents : array_like
        The measured exponents, descending (lambda_1 first), 1/s.
    stderr : array_like
        Their standard errors, 1/s.
    tail_mean, tail_err : float
        lambda_1 over the second half of the record and its standard error, 1/s.
    flow : bool
        Whether ``exponents`` is the full spectrum of a flow (then the exponent
        nearest zero among lambda_2.. is taken as the zero exponent).
    k : float
        The number of standard errors lambda_1 must exceed.

    Returns
    -------
    chaotic : bool
        lambda_1 above ``threshold`` and ``sustained``.
    threshold : float
        The value lambda_1 had to exceed, 1/s.
    sustained : bool
        ``tail_mean`` > ``k`` ``tail_err``.

    See Also
    --------
    lyapunov_spectrum : whose result's ``chaotic``, ``chaos_threshold`` and
        ``sustained`` this computes.

    Examples
    --------
    Lorenz-like numbers: lambda_1 = 0.91 +- 0.02 beyond the zero exponent 0.01 +- 0.01.

    >>> chaotic, thr, sustained = chaos_test([0.91, 0.01, -14.6], [0.02, 0.01, 0.05], 0.9, 0.03, flow=True)
    >>> chaotic, round(thr, 4), sustained
    (True, 0.0547, True)
    """
    lam, err = np.asarray(exponents, float), np.asarray(stderr, float)
    thr = k * float(err[0])
    if flow and lam.size >= 2:
        iz = 1 + int(np.argmin(np.abs(lam[1:])))
        thr = max(thr, abs(float(lam[iz])) + k * math.hypot(float(err[0]), float(err[iz])))
    sustained = bool(tail_mean > k * tail_err)
    return bool(lam[0] > thr and sustained), float(thr), sustained


def _summarise(run: _Run, n, m, n_blocks, label, dt_info, warn_sum_rule=True):
    """Step 3: exponents, standard errors, chaos test (:func:`chaos_test`) and the sum rule."""
    T = run.block_times.sum()
    raw = run.block_sums.sum(axis=0) / T
    # Gram-Schmidt already orders the exponents (column k gets the k-th largest
    # rate); the sort only guards against ties at finite time.
    order = np.argsort(-raw, kind="stable")
    lam = raw[order]
    blocks = (run.block_sums / run.block_times[:, None])[:, order]
    stderr = blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)
    tm = float(run.acc[ACC_TRACE] / T)
    w = blocks[:, 0]
    tail = w[n_blocks // 2:]
    tail_err = tail.std(ddof=1) / math.sqrt(tail.size) if tail.size > 1 else math.inf
    chaotic, thr, sustained = chaos_test(lam, stderr, float(tail.mean()), float(tail_err), flow=m == n)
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


def _validate(t_transient, t_total, y0, renorm_every, n_blocks, n_vectors):
    """Clear errors for bad horizons, start state, block and vector counts (the
    tolerances: :func:`~brakelib.dynamics.solver.resolve`); returns (renorm_every, n_blocks, number of tangent vectors)."""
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
    return renorm_every, n_blocks, m


def _align_time(t_align, t_total) -> float:
    """The alignment phase in s: ``t_align``, default :data:`ALIGN_FRACTION` x t_total."""
    if t_align is None:
        return ALIGN_FRACTION * float(t_total)
    if not (isinstance(t_align, (int, float, np.floating)) and math.isfinite(t_align) and t_align >= 0):
        raise ValueError(f"t_align={t_align!r}: must be finite and >= 0 (s)")
    return float(t_align)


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


@dataclass(frozen=True)
class SpectrumOptions:
    """How a Lyapunov spectrum is measured (the integrator's settings are a
    :class:`~brakelib.dynamics.solver.SolverOptions`); every field is also accepted as a
    keyword shortcut of :func:`lyapunov_spectrum`, :func:`lyapunov_spectrum_system`
    and :func:`lyapunov_batch`.

    Parameters
    ----------
    renorm_every : int
        Gram-Schmidt every ``renorm_every`` steps (RK4) or x the first trial step
        (adaptive), unless ``renorm_interval`` is given; >= 1.
    renorm_interval : float, optional
        Time between Gram-Schmidt, s (adaptive: at most half a block).
    n_blocks : int
        Blocks of the measured time for the standard errors (>= 2).
    n_running : int
        Points of the running estimate (at most the number of intervals).
    n_vectors : int, optional
        Tangent vectors, 1..n (default n: the spectrum; 1: lambda_1 alone, at a
        fraction of the cost: then ``sum_check`` and the Kaplan-Yorke dimension are
        NaN and the chaos test has no zero exponent to calibrate against).
    t_align : float or Periods, optional
        Tangent alignment after the transient, discarded (module docstring,
        "Alignment"); default :data:`ALIGN_FRACTION` x ``t_total``.

    See Also
    --------
    lyapunov_spectrum

    Examples
    --------
    >>> SpectrumOptions(n_vectors=1).n_blocks
    20
    """

    renorm_every: int = 10
    renorm_interval: float | None = None
    n_blocks: int = 20
    n_running: int = 200
    n_vectors: int | None = None
    t_align: float | None = None


#: the engine's solver defaults: rtol 1e-6, atol 1e-9 as given (a bare system's),
#: the first step estimated over the whole horizon
_ENGINE_RULES = SolverDefaults(scale_atol=False, first_step="estimate")
#: a System's: rtol :data:`RTOL`, its atol rescaled, first step its dt, adaptive runs
#: bounded by budget.adaptive_step_bound at :data:`INDICATOR_RTOL`
_SYSTEM_RULES = SolverDefaults(rtol=RTOL, step_bound=True, rtol_ref=INDICATOR_RTOL)
#: :func:`lyapunov_batch`'s: the same at rtol :data:`INDICATOR_RTOL`
_BATCH_RULES = replace(_SYSTEM_RULES, rtol=INDICATOR_RTOL)
_ENGINE_PLAIN = {"limit": math.inf, "progress": False, "label": "system", "warn_sum_rule": True}


def lyapunov_spectrum_system(rhs, jac, y0, p, *, t_transient: float, t_total: float,
                             solver: SolverOptions | None = None, **options) -> LyapunovSpectrum:
    """Lyapunov spectrum of any compiled system ``rhs(y, p, out)``, ``jac(y, p, J)``.

    The engine of :func:`lyapunov_spectrum`, on bare compiled functions, horizons in
    the system's time unit only. ``t_total`` covers a whole number of Gram-Schmidt
    intervals, at least ``n_blocks`` (RK4: exact; adaptive: each interval ends on
    the first step past it).

    Parameters
    ----------
    rhs, jac : callable
        Compiled ``rhs(y, p, out)`` and ``jac(y, p, J)`` (:mod:`brakelib.dynamics.system`).
    y0 : array_like, shape (n,)
        Start state (finite).
    p : array_like
        The float64 parameter vector.
    t_transient : float
        Discarded time (state only), >= 0, in the system's time unit (s).
    t_total : float
        Measured time after the transient (and the alignment), > 0 (s).
    solver : SolverOptions, optional
        "dopri5" (error control on the state and every tangent column) or "rk4"
        (fixed step ``dt``), default "rk4" when ``dt`` is given, else "dopri5";
        ``dt`` for DOPRI5 is the first trial step (default
        :func:`brakelib.dynamics.integrate.initial_step`); rtol default 1e-6, atol
        1e-9; ``max_steps`` default :data:`brakelib.dynamics.budget.MAX_STEPS`.
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); ``spectrum`` (a
        :class:`SpectrumOptions`) or its fields ``renorm_every``,
        ``renorm_interval``, ``n_blocks``, ``n_running``, ``n_vectors``, ``t_align``
        (s); and ``limit`` (blow-up bound on |y|, default inf), ``progress`` (tqdm
        bars, results identical), ``label`` (how messages name the system),
        ``warn_sum_rule`` (default True: warn when sum(exponents) and
        ``trace_mean`` differ by more than :data:`SUM_RULE_TOL`, full spectra only).

    Returns
    -------
    LyapunovSpectrum
        Exponents in 1/s (natural log), standard errors, the chaos verdict and the
        settings; ``start_state`` is the state after the transient.

    Raises
    ------
    ValueError
        A horizon, count, step, tolerance or start state out of range (named), or
        a field given both in its record and as a shortcut.
    TypeError
        An unknown keyword.
    RuntimeError
        The trajectory diverged (not finite / beyond ``limit``), the adaptive step
        underflowed, or ``max_steps`` was reached.

    See Also
    --------
    lyapunov_spectrum : the same for a System or Params, with defaults.
    brakelib.dynamics.solver.SolverOptions
    """
    from brakelib.dynamics import budget

    solver, kw = take_options("lyapunov_spectrum_system", options, solver,
                              records={"spectrum": SpectrumOptions()}, plain=_ENGINE_PLAIN)
    sp = kw["spectrum"]
    y0 = np.array(y0, dtype=float).ravel()
    n = y0.size
    p = np.ascontiguousarray(p, dtype=float)
    renorm_every, n_blocks, m = _validate(t_transient, t_total, y0, sp.renorm_every, sp.n_blocks, sp.n_vectors)
    t_align = _align_time(sp.t_align, t_total)
    horizon = t_transient + t_align + t_total
    rs = resolve(solver, System(rhs=rhs, jac=jac, p=p, y0=y0, dt=math.nan), horizon, _ENGINE_RULES)
    if solver.dt is not None:
        budget.check_step(rs.h, horizon)
    renorm_every, tau, n_ren = _intervals(rs.code, rs.h, t_transient, t_total, renorm_every, sp.renorm_interval,
                                          n_blocks)
    dt_info = f"dt = {rs.h:.3g}" if rs.code == _int.RK4 else f"rtol = {rs.rtol:.3g}, atol = {rs.atol:.3g}"
    run = _new_run(y0, n, m, n_blocks, max(1, min(int(sp.n_running), n_ren)), rs.h)
    if rs.code != _int.RK4:
        run.acc[ACC_HMAX] = t_total / (2 * n_blocks)
    limit, progress, label = float(kw["limit"]), kw["progress"], kw["label"]
    _run_transient(rhs, jac, n, run, p, rs.code, rs.rtol, rs.atol, rs.hmin, limit, float(t_transient),
                   rs.max_steps, progress, label, dt_info)
    t_tr_done = float(run.acc[ACC_T]) if rs.code != _int.RK4 else int(round(t_transient / rs.h)) * rs.h
    run.acc[ACC_T] = 0.0
    start = run.z[:n].copy()
    t_meas = n_ren * tau if rs.code == _int.RK4 else float(t_total)
    _run_measurement(rhs, jac, n, m, run, p, rs.code, rs.rtol, rs.atol, rs.hmin, limit, float(tau), t_meas,
                     n_ren, n_blocks, rs.max_steps, progress, label, dt_info, t_align)
    summary = _summarise(run, n, m, n_blocks, label, dt_info, kw["warn_sum_rule"])
    return LyapunovSpectrum(**summary, t_transient=t_tr_done, t_total=float(run.block_times.sum()), dt=rs.h,
                            renorm_every=renorm_every, n_blocks=n_blocks, steps=int(run.acc[ACC_STEPS]),
                            final_state=run.z[:n].copy(), method=rs.method, rtol=rs.rtol, atol=rs.atol,
                            renorm_interval=float(tau), n_vectors=m, t_align=t_align, start_state=start)


def lyapunov_spectrum(system, t_transient=T_TRANSIENT, t_total=T_TOTAL, *, y0=None, check: bool = False,
                      progress: bool = False, solver: SolverOptions | None = None, **options) -> LyapunovSpectrum:
    """Lyapunov spectrum of a system by the variational equations (section 2.3, eq. 16-17).

    Parameters
    ----------
    system : System or Params
        A :class:`~brakelib.dynamics.system.System`, or a :class:`brakelib.Params`
        (the brake model of eqs. 1-5).
    t_transient, t_total : float or Periods
        Discarded time (state only, from ``y0``) and measured time, in s (the
        system's time unit) or :class:`~brakelib.dynamics.system.Periods` of the
        system's time scale (the brake's squeal period). Defaults
        :data:`T_TRANSIENT`, :data:`T_TOTAL`.
    y0 : array_like, optional
        Start state; default the system's (the brake's :func:`brakelib.model.initial_state`).
    check : bool
        Also run the convergence check (:func:`convergence_check`): the result's
        ``convergence`` and ``converged``, and a RuntimeWarning when it fails.
    progress : bool
        tqdm progress bars (results identical).
    solver : SolverOptions, optional
        Default "dopri5" (adaptive) unless ``dt`` (the fixed RK4 step, s) is given;
        first step the system's dt; rtol default :data:`RTOL`, atol the system's
        scaled by rtol / :attr:`System.rtol`; ``max_steps`` (adaptive) default
        :func:`brakelib.dynamics.budget.adaptive_step_bound` of the horizon.
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); ``spectrum`` (a
        :class:`SpectrumOptions`) or its fields ``renorm_every`` (adaptive:
        Gram-Schmidt every ``renorm_every`` system steps; RK4: steps),
        ``renorm_interval`` (s, overrides ``renorm_every``), ``n_blocks``,
        ``n_running``, ``n_vectors``, ``t_align`` (float or Periods).

    Returns
    -------
    LyapunovSpectrum
        Exponents in 1/s (natural log), standard errors, the chaos verdict.

    Raises
    ------
    ValueError
        A horizon, count, tolerance or start state out of range (named), or a field
        given both in its record and as a shortcut.
    TypeError
        An unknown keyword.
    RuntimeError
        The trajectory diverged or needed more than ``max_steps`` steps.

    See Also
    --------
    lyapunov_exponent1, lyapunov_batch, tolerance_scan, chaos_test

    Examples
    --------
    >>> import numpy as np
    >>> from brakelib.dynamics import systems
    >>> from brakelib.dynamics.system import System
    >>> lorenz = System(rhs=systems.lorenz_rhs, jac=systems.lorenz_jac, p=systems.LORENZ_P,
    ...                 y0=np.ones(3), dt=0.005, rtol=1e-7, atol=1e-9)
    >>> r = lyapunov_spectrum(lorenz, 10.0, 200.0, check=True)  # doctest: +SKIP
    >>> r.chaotic, r.converged  # doctest: +SKIP
    (True, True)
    """
    import dataclasses

    sys_ = as_system(system)
    solver, kw = take_options("lyapunov_spectrum", options, solver, records={"spectrum": SpectrumOptions()})
    sp = kw["spectrum"]
    y = np.array(sys_.y0 if y0 is None else y0, dtype=float)
    if y.shape != (sys_.n,):
        raise ValueError(f"y0={y0!r}: must be {sys_.n} numbers ({', '.join(sys_.state_names)})")
    t_tr, t_to = sys_.seconds(t_transient, "t_transient"), sys_.seconds(t_total, "t_total")
    t_al = None if sp.t_align is None else sys_.seconds(sp.t_align, "t_align")
    rs = resolve(solver, sys_, t_tr + t_to + _align_time(t_al, t_to), _SYSTEM_RULES)
    if rs.method == "rk4":
        sys_.check_fixed_step(rs.h)
    if sp.renorm_interval is None and rs.method != "rk4":
        sp = replace(sp, renorm_interval=sp.renorm_every * sys_.dt)
    settings = dict(dataclasses.asdict(sp), dt=rs.h, method=rs.method, t_align=t_al, limit=sys_.limit,
                    progress=progress, label=sys_.label)
    spec = lyapunov_spectrum_system(sys_.rhs, sys_.jac, y, sys_.p, t_transient=t_tr, t_total=t_to, rtol=rs.rtol,
                                    atol=rs.atol, max_steps=rs.max_steps, **settings)
    if not check:
        return spec
    conv = convergence_check(spec, sys_, settings, solver.max_steps)
    if not conv.converged:
        warnings.warn(f"lyapunov_spectrum({sys_.label}): not converged: {conv.text()}", RuntimeWarning, stacklevel=2)
    return replace(spec, convergence=conv)


def check_bound(n_exponents: int, n_blocks: int, level: float = CHECK_LEVEL) -> float:
    """Agreement bound of :func:`convergence_check`, in combined standard errors.

    The two-sided Student-t quantile with ``n_blocks - 1`` degrees of freedom (each
    standard error comes from that many blocks) at ``level / n_exponents`` per
    exponent (Bonferroni), so that a converged spectrum of n exponents fails the
    check with probability at most ``level`` (2.09 for one exponent and 20 blocks,
    2.76 for four)."""
    from scipy.stats import t

    return float(t.ppf(1.0 - level / (2.0 * max(int(n_exponents), 1)), max(int(n_blocks) - 1, 1)))


@dataclass(frozen=True)
class ConvergenceCheck:
    """A share of a spectrum's record measured again at a finer setting (:func:`convergence_check`).

    Attributes
    ----------
    setting : str
        The check's setting, e.g. "rtol 1e-09" or "dt 2.5e-06 s".
    share : float
        The re-measured span as a fraction of the spectrum's measured time.
    reference, reference_stderr : ndarray
        The spectrum's own exponents over that span (its first blocks), 1/s.
    exponents, stderr : ndarray
        The check's exponents and standard errors over the same span, 1/s.
    sigma : ndarray
        Per exponent |difference| / combined standard error.
    bound : float
        The agreement bound in combined standard errors (:func:`check_bound`).
    converged : bool
        Every exponent within ``bound``.
    """

    setting: str
    share: float
    reference: np.ndarray
    reference_stderr: np.ndarray
    exponents: np.ndarray
    stderr: np.ndarray
    sigma: np.ndarray
    bound: float
    converged: bool

    def text(self) -> str:
        """One line: the check's setting and each exponent's difference in standard errors."""
        sig = ", ".join(f"{x:.1f}" for x in self.sigma)
        return (f"the first {self.share:.0%} of the record measured again at {self.setting}: the exponents differ "
                f"by [{sig}] combined standard errors ({'all' if self.converged else 'not all'} within "
                f"{self.bound:.2f}, a 5% family-wise bound)")

    def as_dict(self) -> dict:
        """JSON-ready form."""
        return {"setting": self.setting, "share": self.share, "reference": self.reference.tolist(),
                "reference_stderr": self.reference_stderr.tolist(), "exponents": self.exponents.tolist(),
                "stderr": self.stderr.tolist(), "sigma": self.sigma.tolist(), "bound": self.bound,
                "converged": self.converged}


def convergence_check(spec: LyapunovSpectrum, system, settings: dict, max_steps=None,
                      share: float = CHECK_SHARE) -> ConvergenceCheck:
    """Measure the first ``share`` of ``spec``'s record again at a finer setting and compare.

    The check starts from ``spec.start_state`` (where its measurement began), aligns
    its tangent vectors as ``spec`` did and measures the span of ``spec``'s first
    ``round(share x n_blocks)`` blocks at rtol / :data:`CHECK_FACTOR` (adaptive) or
    dt / 4 (RK4, a 256 x smaller local error). Both estimates follow the same
    trajectory until chaos separates them, so a difference beyond the noise is the
    coarse setting's bias. They agree when every exponent is within
    :func:`check_bound` combined standard errors.

    Parameters
    ----------
    spec : LyapunovSpectrum
        The measured spectrum (with ``start_state``).
    system : System
        Its system.
    settings : dict
        Its keyword settings (as :func:`lyapunov_spectrum` passes them).
    max_steps : int, optional
        Step bound of the check (default from its horizon).
    share : float
        The re-measured share of ``spec.t_total``, in (0, 1].

    Returns
    -------
    ConvergenceCheck
        The re-measured exponents, their distance from ``spec``'s in combined
        standard errors, the bound and the verdict ``converged``.

    Raises
    ------
    ValueError
        ``share`` outside (0, 1], or ``spec`` without a start state.
    """
    from brakelib.dynamics import budget

    if not 0 < share <= 1:
        raise ValueError(f"share={share!r}: must be in (0, 1]")
    if spec.start_state is None:
        raise ValueError("convergence_check: the spectrum has no start_state (use lyapunov_spectrum)")
    nb = spec.n_blocks
    k = min(nb, max(2, int(round(share * nb))))
    ref = spec.block_estimates[:k]
    kw = dict(settings)
    t_to = k / nb * spec.t_total  # blocks are equal shares of the measured time
    if spec.method == "rk4":
        kw["dt"] = spec.dt / 4
        rtol, atol, setting = spec.rtol, spec.atol, f"dt {spec.dt / 4:.3g} s"
    else:
        rtol, atol = spec.rtol / CHECK_FACTOR, spec.atol / CHECK_FACTOR
        setting = f"rtol {rtol:.0e}"
        if max_steps is None:
            max_steps = budget.adaptive_step_bound(t_to + spec.t_align, system.dt, rtol, rtol_ref=INDICATOR_RTOL)
    kw.update(t_align=spec.t_align, n_blocks=nb)
    fine = lyapunov_spectrum_system(system.rhs, system.jac, spec.start_state, system.p, t_transient=0.0,
                                    t_total=t_to, rtol=rtol, atol=atol, max_steps=max_steps, **kw)
    ref_mean, ref_err = ref.mean(axis=0), ref.std(axis=0, ddof=1) / math.sqrt(k)
    sigma = np.abs(ref_mean - fine.exponents) / np.maximum(np.hypot(ref_err, fine.stderr), 1e-300)
    bound = check_bound(sigma.size, k)
    return ConvergenceCheck(setting=setting, share=k / nb, reference=ref_mean, reference_stderr=ref_err,
                            exponents=fine.exponents, stderr=fine.stderr, sigma=sigma, bound=bound,
                            converged=bool(np.all(sigma <= bound)))


def lyapunov_exponent1(system, t_transient=Periods(200), t_total=Periods(1000), **kwargs) -> LyapunovSpectrum:
    """lambda_1 alone (one tangent vector): :func:`lyapunov_spectrum` with ``n_vectors=1``.

    About n times cheaper per step than the full spectrum.

    Parameters
    ----------
    system : System or Params
        The system (see :func:`lyapunov_spectrum`).
    t_transient, t_total : float or Periods
        Discarded and measured time, s or
        :class:`~brakelib.dynamics.system.Periods` of the system's time scale;
        default 200 and 1000 periods.
    **kwargs
        Any other keyword of :func:`lyapunov_spectrum` except ``n_vectors``.

    Returns
    -------
    LyapunovSpectrum
        With one exponent (``exponents`` has one entry, 1/s); ``sum_check`` and
        ``kaplan_yorke_dimension`` are NaN.

    See Also
    --------
    lyapunov_spectrum, lyapunov_batch
    """
    return lyapunov_spectrum(system, t_transient, t_total, n_vectors=1, **kwargs)


def agreement(a: LyapunovSpectrum, b: LyapunovSpectrum, k: float = 2.0, rel_floor: float = 0.0) -> np.ndarray:
    """Per exponent, whether two spectra of one system agree within ``k`` combined standard errors.

    Parameters
    ----------
    a, b : LyapunovSpectrum
        Spectra of one system, e.g. at two tolerances or steps, with the same number
        of exponents.
    k : float
        The bound, in combined standard errors hypot(s_a, s_b).
    rel_floor : float
        A floor under the combined standard error, relative to the exponent:
        max(hypot(s_a, s_b), rel_floor max(|lambda_a|, |lambda_b|)). A regular system's
        block estimates agree to round-off, so its standard errors (1e-9 1/s for
        y' = diag(-1, -2) y) fall below the integration error itself (about rtol
        relative), and without a floor two tolerances of an exactly known spectrum
        would "disagree"; :meth:`ToleranceScan.agrees` floors at the looser rtol.

    Returns
    -------
    ndarray of bool
        One entry per exponent: abs(lambda_a - lambda_b) <= k times the floored
        combined standard error.
    """
    scale = np.maximum(np.hypot(a.stderr, b.stderr), rel_floor * np.maximum(np.abs(a.exponents), np.abs(b.exponents)))
    return np.abs(a.exponents - b.exponents) <= k * scale


@dataclass(frozen=True)
class ToleranceScan:
    """Spectra of one system at a sequence of tightening tolerances (see
    :func:`tolerance_scan`): ``rtols`` (loosest first), ``spectra`` (one
    :class:`LyapunovSpectrum` each), ``seconds`` (wall time of each)."""

    rtols: tuple
    spectra: tuple
    seconds: tuple

    def agrees(self, i: int, j: int) -> bool:
        """Spectra i and j agree: every exponent within two combined standard errors,
        floored at the looser tolerance's relative precision (:func:`agreement`)."""
        return bool(np.all(agreement(self.spectra[i], self.spectra[j],
                                     rel_floor=max(self.rtols[i], self.rtols[j]))))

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
    """:func:`lyapunov_spectrum` of ``system`` at each of ``rtols`` (tightening).

    Every spectrum is measured on the same horizons and start state, to show which
    tolerance a published spectrum needs: a tolerance is converged when its exponents
    agree with every tighter one within two combined standard errors
    (:attr:`ToleranceScan.converged_rtol`). On the real brake at 10% damping over
    6000 squeal periods (the real-brake chapter, tangent frame aligned), rtol 3e-5
    gives lambda_1 = 12 +- 5 and a zero exponent of -16 +- 7 1/s, against 54 +- 2 and
    -0.3 +- 1.8 at 3e-8, and the scan is converged from 3e-7: the friction reversal
    through the stick band (about 0.4 us) needs a tight tolerance where the
    fundamental model does not.

    Parameters
    ----------
    system : System or Params
        The system (see :func:`lyapunov_spectrum`).
    rtols : sequence of float
        At least two relative tolerances > 0, strictly decreasing (loosest first).
    t_transient, t_total : float or Periods
        Discarded and measured time, s or
        :class:`~brakelib.dynamics.system.Periods` of the system's time scale;
        default 200 and 1000 periods.
    **kwargs
        Any other keyword of :func:`lyapunov_spectrum` except ``rtol``.

    Returns
    -------
    ToleranceScan
        ``rtols``, ``spectra`` (one :class:`LyapunovSpectrum` each), ``seconds`` (wall
        time of each); :attr:`ToleranceScan.converged_rtol`, :meth:`ToleranceScan.text`.

    Raises
    ------
    ValueError
        Fewer than two tolerances, one not finite and > 0, or not decreasing; and
        whatever :func:`lyapunov_spectrum` raises.

    See Also
    --------
    lyapunov_spectrum, agreement

    Examples
    --------
    The diagonal system y' = diag(-1, -2) y, whose exponents are -1 and -2 1/s:

    >>> import numpy as np
    >>> from brakelib.dynamics import systems
    >>> from brakelib.dynamics.system import System
    >>> diag = System(rhs=systems.diag_rhs, jac=systems.diag_jac, p=np.array([-1.0, -2.0]), y0=np.ones(2), dt=0.01)
    >>> scan = tolerance_scan(diag, (1e-5, 1e-7), t_transient=1.0, t_total=20.0)
    >>> scan.rtols, [np.round(s.exponents, 4) + 0.0 for s in scan.spectra]
    ((1e-05, 1e-07), [array([-1., -2.]), array([-1., -2.])])
    >>> scan.converged_rtol
    1e-05
    """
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


def lyapunov_batch(systems, t_transient=Periods(200), t_total=Periods(1000), *, y0s=None,
                   raise_on_divergence: bool = False, solver: SolverOptions | None = None, **options) -> list:
    """Adaptive lambda_1 or spectra of many parameter points of one model, in parallel.

    Each point is the single run of :func:`lyapunov_spectrum_system` (the same
    compiled kernels, which release the GIL), the points shared among
    ``numba.get_num_threads()`` threads (set ``NUMBA_NUM_THREADS``, or
    ``numba.set_num_threads`` in the calling thread). So each point gets the same
    exponents, standard errors and steps as
    ``lyapunov_spectrum(s, t_transient, t_total, n_vectors=n_vectors, rtol=r, ...)``
    with ``r`` the batch's tolerance (DOPRI5, first trial step the point's ``dt``),
    whichever other points share its batch. Threads over the single run, not one
    ``prange`` kernel over the batch: the same arithmetic without a kernel of its own,
    whose compiling took 80-130 s a model (as long as all its other kernels together).

    Parameters
    ----------
    systems : sequence of System or Params
        The points, sharing one rhs/jac (e.g. a grid of brakes).
    t_transient, t_total : float or Periods
        Discarded and measured time, s or
        :class:`~brakelib.dynamics.system.Periods` of each point's own time scale;
        default 200 and 1000 periods. ``t_total`` > 0.
    y0s : sequence of array_like, optional
        One start state per point; default each system's.
    raise_on_divergence : bool
        Raise RuntimeError for a diverged point instead of returning None for it.
    solver : SolverOptions, optional
        As in :func:`lyapunov_spectrum`, but rtol default :data:`INDICATOR_RTOL`
        (atol default each system's atol x rtol / its rtol).
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); ``spectrum`` (a
        :class:`SpectrumOptions`, default ``n_vectors=1`` and ``n_running=50``) or
        its fields ``n_vectors`` (1..n: 1 lambda_1 alone, n the spectrum),
        ``renorm_every`` (Gram-Schmidt every ``renorm_every`` x each point's step, at
        most half a block), ``renorm_interval``, ``n_blocks`` (>= 2), ``n_running``,
        ``t_align`` (float or Periods, default :data:`ALIGN_FRACTION` x ``t_total``).

    Returns
    -------
    list of LyapunovSpectrum or None
        One :class:`LyapunovSpectrum` per point (exponents in 1/s), or None for a
        point whose trajectory diverged (unless ``raise_on_divergence``); empty for
        no systems. Each carries its ``start_state``, so :func:`convergence_check`
        applies to it as to a single run's.

    Raises
    ------
    ValueError
        Systems not sharing rhs/jac, ``n_vectors``, ``n_blocks``, a tolerance or a
        horizon out of range.
    RuntimeError
        A point whose adaptive step underflowed or that reached the step bound
        (:func:`brakelib.dynamics.budget.adaptive_step_bound`), or a diverged point
        with ``raise_on_divergence``.

    See Also
    --------
    lyapunov_exponent1 : one point.
    brakelib.studies.maps.lyapunov_map : lambda_1 maps of the brake built on it.

    Examples
    --------
    Two diagonal systems y' = diag(a, -2) y, lambda_1 = a:

    >>> import numpy as np
    >>> from brakelib.dynamics import systems
    >>> from brakelib.dynamics.system import System
    >>> grid = [System(rhs=systems.diag_rhs, jac=systems.diag_jac, p=np.array([a, -2.0]), y0=np.ones(2),
    ...                dt=0.01) for a in (-1.0, -0.5)]
    >>> [np.round(r.exponents, 4) for r in lyapunov_batch(grid, 1.0, 20.0)]
    [array([-1.]), array([-0.5])]
    """
    solver, kw = take_options("lyapunov_batch", options, solver,
                              records={"spectrum": SpectrumOptions(n_vectors=1, n_running=50)})
    sp = kw["spectrum"]
    syss = [as_system(s) for s in systems]
    if not syss:
        return []
    s0 = syss[0]
    if any(s.rhs is not s0.rhs or s.jac is not s0.jac for s in syss):
        raise ValueError("lyapunov_batch: every system must share one rhs/jac (one model, many parameters)")
    m = int(sp.n_vectors)
    if not 1 <= m <= s0.n:
        raise ValueError(f"n_vectors={sp.n_vectors!r}: must be in 1..{s0.n}")
    for s in syss:  # every point's horizons and tolerances refused before any runs
        rt = resolve(solver, s, math.inf, _BATCH_RULES).rtol
        if s.seconds(t_total, "t_total") <= 0:
            raise ValueError(f"t_total={t_total!r}: must be > 0")
        s.seconds(t_transient, "t_transient")
    kw = dict(solver=replace(solver, rtol=rt), spectrum=replace(sp, n_vectors=m))

    def point(i):
        try:
            return lyapunov_spectrum(syss[i], t_transient, t_total, y0=None if y0s is None else y0s[i], **kw)
        except Diverged:
            if raise_on_divergence:
                raise
            return None

    import numba

    threads = max(1, min(len(syss), numba.get_num_threads()))
    if threads == 1:
        return [point(i) for i in range(len(syss))]
    with ThreadPoolExecutor(max_workers=threads) as pool:
        return list(pool.map(point, range(len(syss))))
