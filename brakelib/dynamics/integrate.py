"""The one integrator core: compiled Runge-Kutta steps for an autonomous system and,
optionally, its tangent (variational) equations.

Every time-domain result in brakelib (trajectories, Poincare sections, bifurcation
diagrams, Lyapunov spectra) is computed by :func:`advance`. It works on a flat state
``z = [y (n), Q (n x m, row-major)]`` where ``dy/dt = f(y)`` and ``dQ/dt = J(y) Q``
(the variational equations used for Lyapunov spectra, Benettin et al. 1980). With
``m = 0`` only the state is integrated.

A *system* is a pair of compiled functions ``rhs(y, p, out)`` and ``jac(y, p, J)``
with ``p`` a float64 parameter array; :mod:`brakelib.model` provides the brake's,
tests provide exactly solvable ones (Lorenz, linear oscillators).

Two methods share the driver interface:

- ``RK4`` (method 0): classical fixed-step fourth-order Runge-Kutta.
- ``DOPRI5`` (method 1): the Dormand-Prince 5(4) embedded pair with the standard
  step-size controller (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4), RMS
  error norm with ``atol + rtol |y|`` on the state and, when tangent vectors are
  integrated, on the tangent columns relative to their own size or to the frame
  (:func:`_dopri_try`):
  the step then resolves the tangent dynamics too, including the stiff contraction
  that the state alone never excites. Dense output of order 4 (:func:`dopri_dense`).

:func:`advance_to` runs either method to a fixed end time; :func:`flow_and_monodromy`
returns the time-T flow and its fundamental matrix (monodromy matrices).

Workspace layout (``ws``, shape (:data:`WS_ROWS`, dim) = (11, dim), from
:func:`new_workspace`): on entry to :func:`advance`, ``ws[0]`` must hold ``dz/dt`` at
``z`` (call :func:`init_workspace`). On return ``ws[0]`` holds the derivative at the
new point, ``ws[8]`` the old state and ``ws[9]`` the old derivative, so callers can
interpolate inside the step without extra right-hand-side evaluations
(:func:`hermite_between` after RK4, :func:`dopri_dense` after DOPRI5, which also reads
the stages in ``ws[1..5]``); ``ws[1..7]`` are stage scratch rows and ``ws[10, 0]``
holds the previous accepted error norm of the PI step control. Kernels never allocate.

Performance. numba prunes reference-count operations on arrays *before* LLVM inlines
calls, and it cannot prune them across a call to a compiled function that may raise.
Every array argument or row view (``ws[0]``, ``z[:n]``) handed across such a call
costs an atomic incref/decref pair, which on a 20-dim tangent step was half the run
time. Hence :func:`deriv`, :func:`init_workspace`, :func:`rk4_step`,
:func:`_dopri_try`, :func:`_dopri_step`, :func:`advance` and :func:`advance_to` are
inlined into their callers at the numba-IR level (``inline="always"``). For the same
reason a system's ``rhs``/``jac`` that divide should be compiled with
``error_model="numpy"`` (under the default "python" model every float division may
raise ZeroDivisionError); :mod:`brakelib.model` does so. Results are unchanged bit
for bit (no fastmath, no reordering).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

RK4 = 0
DOPRI5 = 1
METHODS = {"rk4": RK4, "dopri5": DOPRI5}

# Status codes returned by compiled drivers; the Python layer turns them into errors.
OK = 0
DIVERGED = 1
STEP_UNDERFLOW = 2
STEP_LIMIT = 3
NO_CROSSING = 4  # a section driver reached its time bound before the crossing it counts to
STATUS_MESSAGES = {
    STEP_LIMIT: "step count bound reached (brakelib.dynamics.budget.adaptive_step_bound, or max_steps): the "
    "motion needs far more steps than a resolved bounded one; it is growing without bound, or the tolerance is "
    "too tight, or the horizon too long for this system",
    DIVERGED: "integration diverged (state not finite or beyond the blow-up limit); "
    "reduce the step dt (the stick zone is stiff) or check the parameters",
    STEP_UNDERFLOW: "adaptive step size fell below the minimum; the problem is too stiff for "
    "the requested tolerance",
    NO_CROSSING: "the section was not crossed often enough within the time bound (the orbit does not return to it)",
}

WS_ROWS = 11  # ws[10, 0]: the previous accepted error norm (PI step control)

# Kernels that take the system functions (rhs, jac) as arguments are not cached on
# disk: numba keys their cache entries on the *identity* of the dispatcher objects,
# so an entry written by one process never matches in the next (each process added
# new overloads and recompiled), and reloaded entries whose dispatchers have been
# garbage collected make later cache writes fail ("underlying object has vanished").
# Callers that need fast start-up wrap them in a cached kernel that names the system
# functions as globals (see brakelib.lyapunov / brakelib.poincare); the wrapper's
# cache then contains these kernels compiled in.
_CACHE_SYSTEM_ARGS = False


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def deriv(rhs, jac, n, m, z, p, out, J):
    """dz/dt for z = [y, Q]: out[:n] = f(y), out[n:] = J(y) Q (Q is n x m row-major)."""
    rhs(z[:n], p, out[:n])
    if m > 0:
        jac(z[:n], p, J)
        for i in range(n):
            for k in range(m):
                s = 0.0
                for j in range(n):
                    s += J[i, j] * z[n + j * m + k]
                out[n + i * m + k] = s


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def init_workspace(rhs, jac, n, m, z, p, ws, J):
    """Fill ws[0] with dz/dt at z (required before the first :func:`advance`)."""
    deriv(rhs, jac, n, m, z, p, ws[0], J)


# Dormand-Prince 5(4) tableau.
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4, _E5, _E6, _E7 = (
    71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0,
)


# Dormand-Prince continuous extension of order 4 (Hairer, Norsett & Wanner II.6;
# the coefficients of scipy's RK45.P): y(t + s h) = y + h sum_i k_i sum_j P[i, j] s^(j+1).
_P = np.array([
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0, -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0, 87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0, 701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
])


@njit(cache=True)
def dopri_dense(ws, i, h, s):
    """Component i at the fraction s of the last accepted DOPRI5 step (4th order).
    After :func:`advance`: k1 = ws[9], k2..k6 = ws[1..5], k7 = ws[0], old state ws[8]."""
    acc = 0.0
    for r in range(7):
        if r == 0:
            kr = ws[9, i]
        elif r == 6:
            kr = ws[0, i]
        else:
            kr = ws[r, i]
        q = 0.0
        sp = s
        for j in range(4):
            q += _P[r, j] * sp
            sp *= s
        acc += kr * q
    return ws[8, i] + h * acc


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def rk4_step(rhs, jac, n, m, z, p, h, ws, J):
    """One classical RK4 step of z in place (ws[0] holds dz/dt at z on entry and at
    the new z on return; ws[8], ws[9] the old state and derivative)."""
    dim = z.shape[0]
    k1, k2, k3, k4, tmp = ws[0], ws[1], ws[2], ws[3], ws[4]
    for i in range(dim):
        tmp[i] = z[i] + 0.5 * h * k1[i]
    deriv(rhs, jac, n, m, tmp, p, k2, J)
    for i in range(dim):
        tmp[i] = z[i] + 0.5 * h * k2[i]
    deriv(rhs, jac, n, m, tmp, p, k3, J)
    for i in range(dim):
        tmp[i] = z[i] + h * k3[i]
    deriv(rhs, jac, n, m, tmp, p, k4, J)
    old, fold = ws[8], ws[9]
    for i in range(dim):
        old[i] = z[i]
        fold[i] = k1[i]
        z[i] = z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    deriv(rhs, jac, n, m, z, p, ws[0], J)




@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def _dopri_try(rhs, jac, n, m, z, p, h, ws, J, rtol, atol, frame):
    """One Dormand-Prince trial step from z into ws[7]; returns the error norm: the
    larger of the RMS norms of the state error (scale ``atol + rtol |y|``) and, with
    m > 0 tangent vectors, of the tangent error. ``frame`` False: each column scaled
    by ``atol + rtol max|column|`` (relative to the column: fundamental matrices,
    whose columns grow at different rates); True: every column scaled by ``atol +
    rtol max|Q|`` (relative to the frame: Lyapunov vectors re-orthonormalised every
    step or so, where every column starts at unit length, so that a contracting
    column is held to the accuracy its log norm needs, not to rtol of itself)."""
    dim = z.shape[0]
    k1, k2, k3, k4, k5, k6, tmp, y5 = ws[0], ws[1], ws[2], ws[3], ws[4], ws[5], ws[6], ws[7]
    for i in range(dim):
        tmp[i] = z[i] + h * _A21 * k1[i]
    deriv(rhs, jac, n, m, tmp, p, k2, J)
    for i in range(dim):
        tmp[i] = z[i] + h * (_A31 * k1[i] + _A32 * k2[i])
    deriv(rhs, jac, n, m, tmp, p, k3, J)
    for i in range(dim):
        tmp[i] = z[i] + h * (_A41 * k1[i] + _A42 * k2[i] + _A43 * k3[i])
    deriv(rhs, jac, n, m, tmp, p, k4, J)
    for i in range(dim):
        tmp[i] = z[i] + h * (_A51 * k1[i] + _A52 * k2[i] + _A53 * k3[i] + _A54 * k4[i])
    deriv(rhs, jac, n, m, tmp, p, k5, J)
    for i in range(dim):
        tmp[i] = z[i] + h * (_A61 * k1[i] + _A62 * k2[i] + _A63 * k3[i] + _A64 * k4[i] + _A65 * k5[i])
    deriv(rhs, jac, n, m, tmp, p, k6, J)
    for i in range(dim):
        y5[i] = z[i] + h * (_B1 * k1[i] + _B3 * k3[i] + _B4 * k4[i] + _B5 * k5[i] + _B6 * k6[i])
    deriv(rhs, jac, n, m, y5, p, tmp, J)  # k7 (FSAL) in tmp
    err = 0.0
    for i in range(n):
        e = h * (_E1 * k1[i] + _E3 * k3[i] + _E4 * k4[i] + _E5 * k5[i] + _E6 * k6[i] + _E7 * tmp[i])
        sc = atol + rtol * max(abs(z[i]), abs(y5[i]))
        if sc > 0.0:  # sc = 0 only with atol = 0 at an exact zero, where e = 0 too
            err += (e / sc) ** 2
    err = err / n
    if m > 0:
        # tangent vectors: each column's error relative to that column's size, so a
        # contracting direction (lambda_n << 0) is resolved as well as the growing one
        errt = 0.0
        qm = 0.0
        if frame:
            for j in range(n, n + n * m):
                qm = max(qm, abs(z[j]), abs(y5[j]))
        for k in range(m):
            cm = qm
            if not frame:
                for i in range(n):
                    j = n + i * m + k
                    cm = max(cm, abs(z[j]), abs(y5[j]))
            sc = atol + rtol * cm
            if not sc > 0.0:
                continue
            for i in range(n):
                j = n + i * m + k
                e = h * (_E1 * k1[j] + _E3 * k3[j] + _E4 * k4[j] + _E5 * k5[j] + _E6 * k6[j] + _E7 * tmp[j])
                errt += (e / sc) ** 2
        err = max(err, errt / (n * m))
    return math.sqrt(err)


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def advance(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, ws, J):
    """Advance z in place by one (accepted) step; returns (h_taken, h_next).

    ``method`` is RK4 (``h`` is the fixed step, returned twice) or DOPRI5 (``h`` is a
    first try; the step is shrunk until the error norm is <= 1). A DOPRI5 step that
    cannot be accepted above ``hmin`` returns h_taken = -1.

    Inlined into the caller (numba IR inlining): see "Performance" in the module
    docstring.
    """
    if method == RK4:
        rk4_step(rhs, jac, n, m, z, p, h, ws, J)
        return h, h
    return _dopri_step(rhs, jac, n, m, z, p, h, rtol, atol, hmin, ws, J, False)


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def _dopri_step(rhs, jac, n, m, z, p, h, rtol, atol, hmin, ws, J, frame):
    """The DOPRI5 branch of :func:`advance`: trial steps until one is accepted, with
    Hairer's PI step-size control (dopri5.f: exponents 0.2 - 0.75 beta and beta =
    0.04, safety 0.9, step ratio in [0.2, 10], no growth right after a rejection),
    which damps the accept/reject oscillation at the stability boundary of a stiff
    zone. The previous accepted error norm lives in ws[10, 0] (0 = none yet)."""
    dim = z.shape[0]
    rejected = False
    while True:
        err = _dopri_try(rhs, jac, n, m, z, p, h, ws, J, rtol, atol, frame)
        fac11 = err ** 0.17
        if err <= 1.0:
            old = ws[10, 0] if ws[10, 0] > 0.0 else 1e-4
            fac = max(0.1, min(5.0, fac11 / old ** 0.04 / 0.9))
            h_next = h / fac
            if rejected:
                h_next = min(h_next, h)
            ws[10, 0] = max(err, 1e-4)
            for i in range(dim):
                ws[8, i] = z[i]
                ws[9, i] = ws[0, i]
                z[i] = ws[7, i]
                ws[0, i] = ws[6, i]
            return h, h_next
        rejected = True
        h = h / min(5.0, fac11 / 0.9)
        if h < hmin:
            return -1.0, h


@njit(cache=True, inline="always")
def hermite_between(y0, f0, y1, f1, h, s):
    """Cubic Hermite interpolation between (y0, f0) and (y1, f1) over a step h."""
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * f0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * f1


@njit(cache=True)
def diverged(z, n, limit):
    """True when a state component is not finite or beyond ``limit`` in magnitude."""
    for i in range(n):
        v = z[i]
        if not (abs(v) <= limit):  # catches NaN
            return True
    return False


@njit(cache=_CACHE_SYSTEM_ARGS)
def integrate_sampled(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, limit, t_out, Z_out, ws, J):
    """Integrate from t = 0 and record z[:n] at the increasing times ``t_out`` (>= 0)
    into the rows of ``Z_out`` by Hermite interpolation inside each step.
    Returns (status, number of accepted steps)."""
    t = 0.0
    k = 0
    nout = t_out.shape[0]
    while k < nout and t_out[k] <= 0.0:
        for i in range(n):
            Z_out[k, i] = z[i]
        k += 1
    steps = 0
    t_end = t_out[nout - 1]
    while k < nout:
        if method == RK4 and t + h > t_end:
            h_try = t_end - t
        else:
            h_try = h
        h_taken, h_next = advance(rhs, jac, n, m, z, p, h_try, method, rtol, atol, hmin, ws, J)
        if h_taken < 0:
            return STEP_UNDERFLOW, steps
        steps += 1
        if diverged(z, n, limit):
            return DIVERGED, steps
        t_new = t + h_taken
        while k < nout and t_out[k] <= t_new:
            s = (t_out[k] - t) / h_taken
            for i in range(n):
                if method == RK4:
                    Z_out[k, i] = hermite_between(ws[8, i], ws[9, i], z[i], ws[0, i], h_taken, s)
                else:
                    Z_out[k, i] = dopri_dense(ws, i, h_taken, s)
            k += 1
        t = t_new
        if method != RK4:
            h = h_next
            if t + h > t_end:
                h = max(t_end - t, hmin)
    return OK, steps


@njit(cache=_CACHE_SYSTEM_ARGS)
def sampled_kernel(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, limit, t_out, Z_out, ws, J):
    """:func:`integrate_sampled` from a fresh workspace (:func:`init_workspace` first):
    the one compiled entry point of a sampled trajectory, which a model registers
    specialised with :mod:`brakelib.dynamics.kernels` (kind "sampled") so that numba's
    disk cache serves a fresh process. Returns (status, number of accepted steps)."""
    init_workspace(rhs, jac, n, m, z, p, ws, J)
    return integrate_sampled(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, limit, t_out, Z_out, ws, J)


@njit(cache=_CACHE_SYSTEM_ARGS, inline="always")
def advance_to(rhs, jac, n, m, z, p, t, t_end, h, method, rtol, atol, hmin, limit, max_steps, ws, J):
    """Advance z (ws[0] = dz/dt at z on entry) from time t to ``t_end`` exactly.

    RK4: round((t_end - t) / h) fixed steps of h. DOPRI5: ``h`` is the first try, the
    last step is shortened to land on t_end. No more than ``max_steps`` steps.
    Returns (status, steps, t reached, h_next: the controller's proposal for the next
    step, not shortened by the end point)."""
    steps = 0
    if method == RK4:
        n_fixed = int(round((t_end - t) / h))
        if n_fixed > max_steps:
            return STEP_LIMIT, 0, t, h
        for s in range(n_fixed):
            rk4_step(rhs, jac, n, m, z, p, h, ws, J)
            steps += 1
            if diverged(z, n, limit):
                return DIVERGED, steps, t + steps * h, h
        return OK, steps, t_end if n_fixed > 0 else t, h
    h_next = h
    while t < t_end:
        if steps >= max_steps:
            return STEP_LIMIT, steps, t, h_next
        h_try = h_next
        last = t + h_try >= t_end
        if last:
            h_try = t_end - t
        h_taken, h_prop = _dopri_step(rhs, jac, n, m, z, p, h_try, rtol, atol, hmin, ws, J, False)
        if h_taken < 0:
            return STEP_UNDERFLOW, steps, t, h_next
        steps += 1
        if diverged(z, n, limit):
            return DIVERGED, steps, t + h_taken, h_next
        if last and h_taken == h_try:
            t = t_end
            h_next = max(h_next, h_prop)
        else:
            t = t + h_taken
            h_next = h_prop
    return OK, steps, t, h_next


@njit(cache=_CACHE_SYSTEM_ARGS)
def flow_kernel(rhs, jac, n, z, p, t_end, h, rtol, atol, hmin, limit, max_steps, ws, J):
    """Integrate z = [y, Phi] (n + n*n, Phi = I on entry) from 0 to ``t_end`` with
    DOPRI5, error control on state and tangent columns. Returns (status, steps, t)."""
    init_workspace(rhs, jac, n, n, z, p, ws, J)
    status, steps, t, h_next = advance_to(rhs, jac, n, n, z, p, 0.0, t_end, h, DOPRI5, rtol, atol, hmin, limit,
                                          max_steps, ws, J)
    return status, steps, t


def initial_step(rhs, y, p, t_span: float, rtol: float, atol: float) -> float:
    """A first trial step for DOPRI5 (Hairer, Norsett & Wanner II.4, first stage of
    their starting-step algorithm): 0.01 |y| / |f(y)| in the tolerance-scaled RMS norm,
    at most t_span / 10 (the controller corrects it within a few steps)."""
    y = np.asarray(y, dtype=float)
    f = np.zeros_like(y)
    rhs(y, p, f)
    sc = atol + rtol * np.abs(y)
    sc = np.where(sc > 0, sc, rtol * max(float(np.abs(y).max()), 1e-300))
    d0 = float(np.sqrt(np.mean((y / sc) ** 2)))
    d1 = float(np.sqrt(np.mean((f / sc) ** 2)))
    h = 1e-6 * t_span if d0 < 1e-5 or d1 < 1e-5 or not math.isfinite(d1) else 0.01 * d0 / d1
    return float(min(h, t_span / 10.0))


@dataclass(frozen=True)
class Flow:
    """The time-T flow map of a system and its derivative.

    ``y`` (n,): the state phi_T(y0); ``monodromy`` (n, n): the fundamental matrix
    Phi(T) = d phi_T / d y0 (the monodromy matrix when T is the period of a closed
    orbit through y0; its eigenvalues are the Floquet multipliers); ``t`` (= T),
    ``steps`` accepted DOPRI5 steps, ``rtol``/``atol`` used."""

    y: np.ndarray
    monodromy: np.ndarray
    t: float
    steps: int
    rtol: float
    atol: float


#: The keywords :func:`flow_and_monodromy` takes beyond its tolerances, and their defaults.
FLOW_OPTIONS = {"h0": None, "limit": math.inf, "max_steps": None}


def flow_and_monodromy(rhs, jac, y0, p, T: float, rtol: float = 1e-10, atol: float = 1e-12, **options) -> Flow:
    """The time-T flow of a system and its fundamental matrix (monodromy matrix).

    Integrates dy/dt = f(y; p) and the variational equations dPhi/dt = J(y) Phi,
    Phi(0) = I, from t = 0 to the fixed time ``T`` with the adaptive DOPRI5 pair of
    this module, the error norm covering every column of Phi relative to its size
    (see :func:`_dopri_try`). Used for Floquet multipliers of periodic orbits
    (eq. (17) region of the paper: the stability of the limit cycle).

    Parameters
    ----------
    rhs, jac : callable
        Compiled ``rhs(y, p, out)`` and ``jac(y, p, J)`` as in
        :mod:`brakelib.dynamics.system` (a System's ``rhs``, ``jac``).
    y0 : array_like, shape (n,)
        Start state (finite), in the system's state units (the brake's: m, m/s).
    p : array_like
        The float64 parameter vector (a System's ``p``).
    T : float
        End time, > 0, in the system's time unit (s for the brake).
    rtol, atol : float
        Tolerances of the error norm: 1e-15 <= rtol < 1, atol >= 0 (state units).
    **options
        ``h0`` (first trial step, in the system's time unit; default
        :func:`initial_step`), ``limit`` (blow-up bound on |y|; default no bound),
        ``max_steps`` (bound on accepted steps; default
        :data:`brakelib.dynamics.budget.MAX_STEPS`): :data:`FLOW_OPTIONS`. This
        engine sits below :mod:`brakelib.dynamics.solver` (which builds on it), so it
        takes its tolerances as numbers rather than a ``SolverOptions``.

    Returns
    -------
    Flow
        ``y`` (n,): the state phi_T(y0); ``monodromy`` (n, n): Phi(T); ``t`` (= T);
        ``steps``: accepted DOPRI5 steps; ``rtol``, ``atol``: the tolerances used.

    Raises
    ------
    ValueError
        ``y0`` empty or not finite, ``T`` not finite and > 0, a tolerance out of
        range, or ``h0`` not a step that advances time within ``T``.
    TypeError
        A keyword other than those of :data:`FLOW_OPTIONS` (named).
    RuntimeError
        The integration diverged, the step fell below 1e-14 T, or ``max_steps``
        was reached.

    See Also
    --------
    brakelib.dynamics.orbits.periodic_orbit : closed orbits and their Floquet multipliers.

    Examples
    --------
    The linear oscillator x'' + x = 0 (zeta = 0, w = 1) rotates by T: its monodromy
    over T = pi is -I.

    >>> import numpy as np
    >>> from brakelib.dynamics import systems
    >>> f = flow_and_monodromy(systems.osc_rhs, systems.osc_jac, [1.0, 0.0], np.array([0.0, 1.0]), np.pi)
    >>> np.round(f.y, 6) + 0.0, np.round(f.monodromy, 6) + 0.0
    (array([-1.,  0.]), array([[-1.,  0.],
           [ 0., -1.]]))
    """
    from brakelib.dynamics import budget

    unknown = sorted(set(options) - set(FLOW_OPTIONS))
    if unknown:
        raise TypeError(f"flow_and_monodromy() got an unexpected keyword argument {unknown[0]!r}")
    h0, limit, max_steps = (options.get(k, v) for k, v in FLOW_OPTIONS.items())
    y0 = np.array(y0, dtype=float).ravel()
    n = y0.size
    if n < 1 or not np.all(np.isfinite(y0)):
        raise ValueError(f"y0={y0!r}: must be a non-empty vector of finite numbers")
    T = float(T)
    if not (math.isfinite(T) and T > 0):
        raise ValueError(f"T={T!r}: must be finite and > 0 (system time unit)")
    check_tolerances(rtol, atol)
    p = np.ascontiguousarray(p, dtype=float)
    h = initial_step(rhs, y0, p, T, rtol, atol) if h0 is None else float(h0)
    budget.check_step(h, T, name="h0")
    z = np.zeros(n + n * n)
    z[:n] = y0
    z[n::n + 1] = 1.0
    ws, J = new_workspace(n, n)
    mx = budget.MAX_STEPS if max_steps is None else int(max_steps)
    status, steps, t = flow_kernel(rhs, jac, n, z, p, T, h, float(rtol), float(atol), 1e-14 * T, float(limit), mx,
                                   ws, J)
    if status != OK:
        raise RuntimeError(f"flow_and_monodromy: {STATUS_MESSAGES[status]} (t = {t:.6g} of T = {T:.6g}, "
                           f"{steps} steps)")
    return Flow(y=z[:n].copy(), monodromy=z[n:].reshape(n, n).copy(), t=float(t), steps=int(steps),
                rtol=float(rtol), atol=float(atol))


def check_tolerances(rtol: float, atol: float) -> None:
    """Clear errors for tolerances outside 0 < rtol < 1 (not below 1e-15), atol >= 0."""
    if not (isinstance(rtol, (int, float, np.floating)) and math.isfinite(rtol) and 1e-15 <= rtol < 1):
        raise ValueError(f"rtol={rtol!r}: must be in [1e-15, 1)")
    if not (isinstance(atol, (int, float, np.floating)) and math.isfinite(atol) and atol >= 0):
        raise ValueError(f"atol={atol!r}: must be finite and >= 0")


def new_workspace(n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Allocate the (ws, J) pair the kernels need for an n-state system with m
    tangent vectors."""
    dim = n + n * m
    return np.zeros((WS_ROWS, dim)), np.zeros((n, n))


def method_code(method: str) -> int:
    """Map a method name ("rk4" or "dopri5") to its kernel code, with a clear error."""
    try:
        return METHODS[method]
    except KeyError:
        raise ValueError(f"method={method!r}: must be one of {', '.join(METHODS)}") from None
