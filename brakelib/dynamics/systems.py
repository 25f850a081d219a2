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


# -- normal forms with closed-form periodic orbits (brakelib.dynamics.orbits, continuation)

@njit(cache=True)
def stuart_landau_rhs(y, p, out):
    """Hopf normal form (Stuart-Landau), p = [mu, omega, a, b]: in w = x + i y,
    w' = (mu + i omega) w + (a + i b) |w|^2 w. For mu a < 0 the circle
    r^2 = -mu / a is a periodic orbit of period 2 pi / (omega + b r^2) with
    nontrivial Floquet multiplier exp(-2 mu T); the Hopf point mu = 0 has first
    Lyapunov coefficient l1 = 2 a / omega with Kuznetsov's normalisation <q, q> = 1."""
    mu, w, a, b = p[0], p[1], p[2], p[3]
    r2 = y[0] * y[0] + y[1] * y[1]
    out[0] = mu * y[0] - w * y[1] + (a * y[0] - b * y[1]) * r2
    out[1] = w * y[0] + mu * y[1] + (b * y[0] + a * y[1]) * r2


@njit(cache=True)
def stuart_landau_jac(y, p, J):
    mu, w, a, b = p[0], p[1], p[2], p[3]
    x, v = y[0], y[1]
    r2 = x * x + v * v
    J[0, 0] = mu + a * r2 + (a * x - b * v) * 2.0 * x
    J[0, 1] = -w - b * r2 + (a * x - b * v) * 2.0 * v
    J[1, 0] = w + b * r2 + (b * x + a * v) * 2.0 * x
    J[1, 1] = mu + a * r2 + (b * x + a * v) * 2.0 * v


@njit(cache=True)
def bautin_rhs(y, p, out):
    """Bautin (generalised Hopf) normal form, p = [mu, beta, omega]:
    r' = r (mu + beta r^2 - r^4), phi' = omega. Cycles r^2 = (beta +- sqrt(beta^2 +
    4 mu)) / 2; for beta > 0 they meet in a fold of cycles at mu = -beta^2 / 4,
    r^2 = beta / 2; the Hopf point mu = 0 is subcritical (l1 = 2 beta / omega)."""
    mu, be, w = p[0], p[1], p[2]
    r2 = y[0] * y[0] + y[1] * y[1]
    g = mu + be * r2 - r2 * r2
    out[0] = g * y[0] - w * y[1]
    out[1] = w * y[0] + g * y[1]


@njit(cache=True)
def bautin_jac(y, p, J):
    mu, be, w = p[0], p[1], p[2]
    x, v = y[0], y[1]
    r2 = x * x + v * v
    g = mu + be * r2 - r2 * r2
    dg = be - 2.0 * r2  # dg/d(r2)
    J[0, 0] = g + x * dg * 2.0 * x
    J[0, 1] = -w + x * dg * 2.0 * v
    J[1, 0] = w + v * dg * 2.0 * x
    J[1, 1] = g + v * dg * 2.0 * v


def stuart_landau_system(mu=1.0, omega=2.0, a=-1.0, b=0.5):
    """The Stuart-Landau oscillator as a :class:`brakelib.dynamics.system.System`."""
    from brakelib.dynamics.system import System

    return System(rhs=stuart_landau_rhs, jac=stuart_landau_jac, p=np.array([mu, omega, a, b], dtype=float),
                  y0=np.array([0.1, 0.0]), dt=2e-3, time_scale=2 * np.pi / abs(omega), limit=1e6,
                  state_names=("x", "y"), equilibrium=np.zeros(2), label="Stuart-Landau")


def bautin_system(mu=-0.1, beta=1.0, omega=1.0):
    """The Bautin normal form as a :class:`brakelib.dynamics.system.System`."""
    from brakelib.dynamics.system import System

    return System(rhs=bautin_rhs, jac=bautin_jac, p=np.array([mu, beta, omega], dtype=float),
                  y0=np.array([0.9, 0.0]), dt=2e-3, time_scale=2 * np.pi / abs(omega), limit=1e6,
                  state_names=("x", "y"), equilibrium=np.zeros(2), label="Bautin")


# -- normal forms of codimension-two points of equilibria (brakelib.dynamics.hopf_curve)

@njit(cache=True)
def bogdanov_takens_rhs(y, p, out):
    """Bogdanov-Takens normal form, p = [b1, b2]: x' = y, y' = b1 + b2 x + x^2 - x y
    (Kuznetsov 2004, sec. 8.4, s = -1). On the equilibrium x = 0 (b1 = 0) the
    Jacobian [[0, 1], [b2, 0]] has eigenvalues +-sqrt(b2): the Hopf curve is b1 = 0,
    b2 < 0 (omega^2 = -b2), the neutral-saddle curve b1 = 0, b2 > 0, and they meet in
    the Bogdanov-Takens point (0, 0)."""
    out[0] = y[1]
    out[1] = p[0] + p[1] * y[0] + y[0] * y[0] - y[0] * y[1]


@njit(cache=True)
def bogdanov_takens_jac(y, p, J):
    J[0, 0] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = p[1] + 2.0 * y[0] - y[1]
    J[1, 1] = -y[0]


@njit(cache=True)
def fold_hopf_rhs(y, p, out):
    """Fold-Hopf (zero-Hopf) normal form, truncated, p = [b1, b2, omega]: in
    (xi, u + i v), xi' = b1 + xi^2 + u^2 + v^2, (u + i v)' = (b2 + xi + i omega) (u + i v)
    (Kuznetsov 2004, sec. 8.5, s = theta = 1, vartheta = 0). Equilibria xi = +-sqrt(-b1),
    u = v = 0, with eigenvalues 2 xi and b2 + xi +- i omega: the Hopf curve is
    b2 = -xi, i.e. b1 = -b2^2, and the real eigenvalue 2 xi vanishes where it meets
    the fold b1 = 0, at the zero-Hopf point (0, 0)."""
    r2 = y[1] * y[1] + y[2] * y[2]
    g = p[1] + y[0]
    out[0] = p[0] + y[0] * y[0] + r2
    out[1] = g * y[1] - p[2] * y[2]
    out[2] = p[2] * y[1] + g * y[2]


@njit(cache=True)
def fold_hopf_jac(y, p, J):
    g = p[1] + y[0]
    J[0, 0] = 2.0 * y[0]
    J[0, 1] = 2.0 * y[1]
    J[0, 2] = 2.0 * y[2]
    J[1, 0] = y[1]
    J[1, 1] = g
    J[1, 2] = -p[2]
    J[2, 0] = y[2]
    J[2, 1] = p[2]
    J[2, 2] = g


def bogdanov_takens(b1=-0.5, b2=-1.0):
    """The Bogdanov-Takens normal form as a :class:`brakelib.dynamics.system.System`,
    started on the equilibrium branch x = (-b2 - sqrt(b2^2 - 4 b1)) / 2 (the one
    through x = 0 at b1 = 0 for b2 < 0)."""
    from brakelib.dynamics.system import System

    disc = b2 * b2 - 4.0 * b1
    if not disc >= 0:
        raise ValueError(f"b1={b1!r}, b2={b2!r}: no equilibrium (needs b2^2 >= 4 b1)")
    x = (-b2 - np.sqrt(disc)) / 2.0
    return System(rhs=bogdanov_takens_rhs, jac=bogdanov_takens_jac, p=np.array([b1, b2], dtype=float),
                  y0=np.array([x, 0.0]), dt=1e-2, time_scale=2 * np.pi, limit=1e6, state_names=("x", "y"),
                  equilibrium=np.array([x, 0.0]), label="Bogdanov-Takens")


def fold_hopf(b1=-0.5, b2=0.5, omega=1.0):
    """The truncated fold-Hopf normal form as a :class:`brakelib.dynamics.system.System`,
    started on the equilibrium xi = -sqrt(-b1), u = v = 0 (b1 < 0)."""
    from brakelib.dynamics.system import System

    if not b1 < 0:
        raise ValueError(f"b1={b1!r}: must be < 0 (no equilibrium otherwise)")
    xi = -np.sqrt(-b1)
    return System(rhs=fold_hopf_rhs, jac=fold_hopf_jac, p=np.array([b1, b2, omega], dtype=float),
                  y0=np.array([xi, 0.0, 0.0]), dt=1e-2, time_scale=2 * np.pi / abs(omega), limit=1e6,
                  state_names=("xi", "u", "v"), equilibrium=np.array([xi, 0.0, 0.0]), label="fold-Hopf")


@njit(cache=True)
def double_hopf_rhs(y, p, out):
    """Two uncoupled Stuart-Landau oscillators, p = [a, b]: in w1 = y0 + i y1 and
    w2 = y2 + i y3, w1' = (a + i) w1 - |w1|^2 w1, w2' = (b + 2 i) w2 - |w2|^2 w2. The
    origin's eigenvalues are a +- i and b +- 2i: the Hopf curve of the first pair is
    a = 0, and the second pair reaches the imaginary axis on it at the double-Hopf
    point (0, 0)."""
    r1 = y[0] * y[0] + y[1] * y[1]
    r2 = y[2] * y[2] + y[3] * y[3]
    out[0] = (p[0] - r1) * y[0] - y[1]
    out[1] = y[0] + (p[0] - r1) * y[1]
    out[2] = (p[1] - r2) * y[2] - 2.0 * y[3]
    out[3] = 2.0 * y[2] + (p[1] - r2) * y[3]


@njit(cache=True)
def double_hopf_jac(y, p, J):
    for i in range(4):
        for j in range(4):
            J[i, j] = 0.0
    r1 = y[0] * y[0] + y[1] * y[1]
    r2 = y[2] * y[2] + y[3] * y[3]
    J[0, 0] = p[0] - r1 - 2.0 * y[0] * y[0]
    J[0, 1] = -1.0 - 2.0 * y[0] * y[1]
    J[1, 0] = 1.0 - 2.0 * y[1] * y[0]
    J[1, 1] = p[0] - r1 - 2.0 * y[1] * y[1]
    J[2, 2] = p[1] - r2 - 2.0 * y[2] * y[2]
    J[2, 3] = -2.0 - 2.0 * y[2] * y[3]
    J[3, 2] = 2.0 - 2.0 * y[3] * y[2]
    J[3, 3] = p[1] - r2 - 2.0 * y[3] * y[3]


def double_hopf(a=-0.5, b=-0.5):
    """Two uncoupled Stuart-Landau oscillators (:func:`double_hopf_rhs`) as a
    :class:`brakelib.dynamics.system.System`, at the origin."""
    from brakelib.dynamics.system import System

    return System(rhs=double_hopf_rhs, jac=double_hopf_jac, p=np.array([a, b], dtype=float),
                  y0=np.full(4, 0.1), dt=1e-2, time_scale=2 * np.pi, limit=1e6,
                  state_names=("x1", "y1", "x2", "y2"), equilibrium=np.zeros(4), label="double Hopf")
