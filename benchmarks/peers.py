"""Peers run side by side with brakelib's engine in one run (issue 17, items 1 and 4).

Imported by bench.py (``make bench`` installs the peers: benchmarks/requirements.txt).

1. The stiff question, on the extended system (state + one tangent vector, the
   8-dim system behind every lambda_1 map point and onset of the book): brakelib's
   DOPRI5 kernel against two well-kept solvers that switch to or are stiff methods,
   from the same point on the attractor over the same span and at the same rtol:

   - LSODA (ODEPACK, switching between Adams and BDF on its own stiffness test)
     through numbalsoda, whose right-hand side is a numba ``cfunc`` that calls
     brakelib's compiled model (so no Python runs per evaluation);
   - CVODE BDF (SUNDIALS) through scikit-sundae, with a numba-compiled right-hand
     side called from its Python callback, and its own finite-difference Jacobian
     (the way a user would first call it).

   Each peer integrates the unrenormalised tangent vector v (lambda_1 alone needs no
   Gram-Schmidt; its growth e^(lambda_1 t) stays far inside double range over these
   spans) and reports the finite-time exponent ln(|v(T)| / |v(t_a)|) / (T - t_a)
   after the same alignment t_a brakelib discards. brakelib reports its own
   estimate with its standard error, which is the scale on which the three agree
   or not: on a chaotic attractor, solvers of different error patterns follow
   different trajectories after a few Lyapunov times, so "equal accuracy" can only
   mean "the same exponent within its statistical error".

2. Lorenz, full spectrum over 2100 time units at rtol 1e-6: brakelib against
   pynamicalsys 1.7.0 (a numba-based Python toolkit; its adaptive RK45 with QR
   renormalisation), both judged against Sprott's [0.9056, 0, -14.5723] within two
   of their own standard errors (batch means of the running estimate over 20 blocks
   for pynamicalsys, which reports none).
"""
from __future__ import annotations

import math
import time

import numpy as np
from numba import carray, cfunc, njit

from brakelib import integrate as I
from brakelib import lyapunov as L
from brakelib import model
from brakelib.model.params import NPAR

SPROTT_LORENZ = np.array([0.9056, 0.0, -14.5723])


@njit(cache=True)
def _extended(z, p, out, J):
    """d/dt [y, v] = [f(y), J(y) v] for the brake (4 + 4): the engine's own tangent
    derivative (:func:`brakelib.dynamics.integrate.deriv`, one vector)."""
    I.deriv(model.rhs, model.jac, 4, 1, z, p, out, J)


def _lsoda_rhs():
    """The extended system as an LSODA cfunc; ``data`` = [packed parameters, 16 slots of
    Jacobian scratch], so that an evaluation allocates nothing."""
    from numbalsoda import lsoda_sig

    @cfunc(lsoda_sig)
    def rhs(t, u, du, data):
        d = carray(data, (NPAR + 16,))
        _extended(carray(u, (8,)), d[:NPAR], carray(du, (8,)), d[NPAR:].reshape((4, 4)))

    return rhs


def _finite_time(v_a, v_b, span):
    return math.log(np.linalg.norm(v_b) / np.linalg.norm(v_a)) / span


def _best(fn, repeats):
    best, out = math.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def stiff_peers(cases, repeats=2):
    """For each case (label, Params, t_transient s, t_total s, rtol): brakelib's
    lambda_1 (DOPRI5), LSODA's and CVODE BDF's finite-time exponent over the same
    span from the same attractor point; wall seconds (best of ``repeats``) and
    brakelib's step count."""
    from numbalsoda import lsoda
    from sksundae.cvode import CVODE

    lsoda_rhs = _lsoda_rhs()
    rows = []
    for label, prm, t_tr, t_to, rtol in cases:
        p = model.pack(prm)
        y0 = L.lyapunov_spectrum(prm, t_transient=t_tr, t_total=1e-3 * t_to, n_vectors=1).start_state
        L.lyapunov_spectrum(prm, t_transient=0.0, t_total=1e-3 * t_to, y0=y0, n_vectors=1, rtol=rtol)
        t_ours, ours = _best(lambda: L.lyapunov_spectrum(prm, t_transient=0.0, t_total=t_to, y0=y0, n_vectors=1,
                                                         rtol=rtol), repeats)
        t_al = ours.t_align
        atol = ours.atol
        z0 = np.r_[y0, 1.0, 0.0, 0.0, 0.0]
        t_eval = np.array([0.0, t_al, t_al + t_to])
        data = np.r_[p, np.zeros(16)]
        lsoda(lsoda_rhs.address, z0, t_eval[:2], data=data, rtol=rtol, atol=atol, mxstep=10 ** 9)

        def run_lsoda():
            u, ok = lsoda(lsoda_rhs.address, z0, t_eval, data=data, rtol=rtol, atol=atol, mxstep=10 ** 9)
            if not ok:
                raise RuntimeError(f"LSODA failed on {label}")
            return u

        t_ls, u = _best(run_lsoda, repeats)
        J = np.empty((4, 4))

        def cv_rhs(t, z, zp):
            _extended(z, p, zp, J)

        def run_cvode():
            sol = CVODE(cv_rhs, method="BDF", rtol=rtol, atol=atol, max_num_steps=10 ** 9).solve(t_eval, z0)
            if not sol.success:
                raise RuntimeError(f"CVODE failed on {label}: {sol.message}")
            return sol

        t_cv, sol = _best(run_cvode, repeats)
        rows.append({
            "label": label, "rtol": rtol, "t_total": t_to, "t_align": t_al,
            "ours": (t_ours, float(ours.exponents[0]), float(ours.stderr[0]), int(ours.steps)),
            "lsoda": (t_ls, _finite_time(u[1, 4:], u[2, 4:], t_to)),
            "cvode": (t_cv, _finite_time(sol.y[1, 4:], sol.y[2, 4:], t_to)),
        })
    return rows


def _batch_stderr(history, n_blocks=20):
    """Standard error of the exponents from pynamicalsys's running estimate
    (rows: t, lambda_1..n): batch means over ``n_blocks`` equal blocks of time."""
    t, run = history[:, 0], history[:, 1:]
    edges = np.linspace(t[0], t[-1], n_blocks + 1)
    idx = np.searchsorted(t, edges)
    idx[-1] = t.size - 1
    s = run[idx] * t[idx, None]
    blocks = np.diff(s, axis=0) / np.diff(t[idx])[:, None]
    return blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)


def lorenz_peers(repeats=3):
    """Lorenz full spectrum over 2100 time units at rtol 1e-6 (atol 1e-8): brakelib
    (QR every 0.1) and pynamicalsys 1.7.0 (RK45, QR per step), best of ``repeats``."""
    from pynamicalsys import ContinuousDynamicalSystem

    from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs

    kw = dict(t_transient=0.0, t_total=2100.0, rtol=1e-6, atol=1e-8, renorm_interval=0.1)
    L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, **{**kw, "t_total": 10.0})
    t_ours, ours = _best(lambda: L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, **kw),
                         repeats)
    ds = ContinuousDynamicalSystem(model="lorenz system")
    ds.integrator("rk45", atol=1e-8, rtol=1e-6)
    u0 = np.array([1.0, 1.0, 1.0])
    ds.lyapunov(u0, 10.0, parameters=LORENZ_P)
    t_pd, _ = _best(lambda: ds.lyapunov(u0, 2100.0, parameters=LORENZ_P), repeats)
    hist = ds.lyapunov(u0, 2100.0, parameters=LORENZ_P, return_history=True)
    return {"ours": (t_ours, ours.exponents, ours.stderr, int(ours.steps), kw),
            "pynamicalsys": (t_pd, hist[-1, 1:], _batch_stderr(hist))}


def within(values, reference, stderr, k=2.0):
    """Whether every value is within k standard errors of its reference."""
    return bool(np.all(np.abs(np.asarray(values) - reference) <= k * np.asarray(stderr)))
