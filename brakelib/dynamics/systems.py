"""Reference systems with brakelib's ``rhs(y, p, out)`` / ``jac(y, p, J)`` signature,
for validating :mod:`brakelib.lyapunov` and :mod:`brakelib.poincare`: Lorenz and Rossler (see ROSSLER_P),
Lorenz
(sigma, rho, beta = ``LORENZ_P``; spectrum 0.9056, 0, -14.5723 1/s), the damped
linear oscillator x'' + 2 zeta w x' + w^2 x = 0 (both exponents -zeta w when
underdamped) and the diagonal system y' = diag(p) y (exponents p).

Define your own systems the same way (``@njit`` functions with these signatures).
The generic kernels that take a system as an argument are compiled once per process
(numba cannot reuse their disk cache across processes, see
:data:`brakelib.integrate._CACHE_SYSTEM_ARGS`); the brake model's kernels are cached.
"""
import numpy as np
from numba import njit


@njit(cache=True)
def lorenz_rhs(y, p, out):
    s, r, b = p[0], p[1], p[2]
    out[0] = s * (y[1] - y[0])
    out[1] = y[0] * (r - y[2]) - y[1]
    out[2] = y[0] * y[1] - b * y[2]


@njit(cache=True)
def lorenz_jac(y, p, J):
    s, r, b = p[0], p[1], p[2]
    J[0, 0] = -s
    J[0, 1] = s
    J[0, 2] = 0.0
    J[1, 0] = r - y[2]
    J[1, 1] = -1.0
    J[1, 2] = -y[0]
    J[2, 0] = y[1]
    J[2, 1] = y[0]
    J[2, 2] = -b


LORENZ_P = np.array([10.0, 28.0, 8.0 / 3.0])


@njit(cache=True)
def osc_rhs(y, p, out):
    """x'' + 2 zeta w x' + w^2 x = 0, p = [zeta, w]."""
    out[0] = y[1]
    out[1] = -2.0 * p[0] * p[1] * y[1] - p[1] * p[1] * y[0]


@njit(cache=True)
def osc_jac(y, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[1] * p[1]
    J[1, 1] = -2.0 * p[0] * p[1]


@njit(cache=True)
def diag_rhs(y, p, out):
    for i in range(y.shape[0]):
        out[i] = p[i] * y[i]


@njit(cache=True)
def diag_jac(y, p, J):
    for i in range(y.shape[0]):
        for j in range(y.shape[0]):
            J[i, j] = p[i] if i == j else 0.0


@njit(cache=True)
def rossler_rhs(y, p, out):
    """Rossler: x' = -y - z, y' = x + a y, z' = b + z (x - c), p = [a, b, c]."""
    out[0] = -y[1] - y[2]
    out[1] = y[0] + p[0] * y[1]
    out[2] = p[1] + y[2] * (y[0] - p[2])


@njit(cache=True)
def rossler_jac(y, p, J):
    J[0, 0] = 0.0
    J[0, 1] = -1.0
    J[0, 2] = -1.0
    J[1, 0] = 1.0
    J[1, 1] = p[0]
    J[1, 2] = 0.0
    J[2, 0] = y[2]
    J[2, 1] = 0.0
    J[2, 2] = y[0] - p[2]


#: a = b = 0.2, c = 5.7: spectrum ~0.0714, 0, -5.394 (Sprott, Chaos and Time-Series Analysis).
ROSSLER_P = np.array([0.2, 0.2, 5.7])
