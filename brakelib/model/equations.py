"""Equations of motion of the two-mode brake squeal model, eqs. (1)-(5).

State y = [y_a, y_b, dy_a/dt, dy_b/dt] (m, m, m/s, m/s). With the sliding ratio of
eq. (2), zeta = (V_c,o + delta_a cos(theta) dy_a/dt) / V with V_c,o = V sin(theta_A),
eq. (3)-(4) read

    m_a y_a'' + c_a y_a' + k_a y_a = -F_N sin(theta) - F_f cos(theta)
    m_b y_b'' + c_b y_b' + k_b y_b = F_N
    F_N = k_H (y_a sin(theta) - y_b),   F_f = delta_a mu(zeta) (N + F_N)

with mu from eq. (5). The paper's contact is bilateral (N + F_N may go negative,
i.e. tensile); ``Params.unilateral`` clamps the contact force at zero instead.

This module provides the compiled right-hand side and its analytical Jacobian
(for :mod:`brakelib.integrate`), the static equilibrium, the linearised M, C, K
about it, and :func:`simulate`, the reader-level trajectory call.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
from numba import njit

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.solver import SolverDefaults, SolverOptions, resolve, take_options
from brakelib.dynamics.system import System
from brakelib.model.families import brake_family
from brakelib.model.friction import dmu_kernel, mu_kernel
from brakelib.model.params import (I_AL, I_BE, I_CA, I_CB, I_CT, I_DA, I_KA, I_KB, I_KH, I_MA, I_MB, I_MUK,  # noqa: F401
                                   I_MUS, I_N, I_ST, I_UNI, I_V, I_Z0, NPAR, SYSTEM_BUILDER, pack)
from brakelib.model.presets import Params, preset_default


__all__ = ["pack", "rhs", "jac", "equilibrium", "Equilibrium", "linearise", "Linearisation",
           "simulate", "Simulation", "sliding_ratio", "contact_force", "friction_coefficient",
           "initial_state", "blowup_limit", "BLOWUP_FACTOR", "state_scale", "NSTATE", "squeal_period", "default_atol",
           "RTOL", "SIMULATE_RTOL", "SIMULATE_ATOL", "SIMULATE_FIELDS"]

NSTATE = 4


# error_model="numpy": the divisions (by V, m_a, m_b > 0, validated in Params) cannot
# raise, which lets numba drop reference counting around the calls (see the
# "Performance" note in brakelib.integrate); results are unchanged.
@njit(cache=True, error_model="numpy")
def rhs(y, p, out):
    """Eqs. (2)-(5) as a first-order system: out = dy/dt (SI units)."""
    st, ct, da = p[I_ST], p[I_CT], p[I_DA]
    zeta = p[I_Z0] + da * ct * y[2] / p[I_V]
    fn = p[I_KH] * (y[0] * st - y[1])
    if p[I_UNI] > 0.0 and p[I_N] + fn < 0.0:
        fn = -p[I_N]
    ff = da * mu_kernel(zeta, p[I_MUS], p[I_MUK], p[I_AL], p[I_BE]) * (p[I_N] + fn)
    out[0] = y[2]
    out[1] = y[3]
    out[2] = (-p[I_CA] * y[2] - p[I_KA] * y[0] - fn * st - ff * ct) / p[I_MA]
    out[3] = (-p[I_CB] * y[3] - p[I_KB] * y[1] + fn) / p[I_MB]


@njit(cache=True, error_model="numpy")
def jac(y, p, J):
    """Analytical Jacobian d(rhs)/dy of :func:`rhs` (4 x 4, written into J)."""
    st, ct, da, kh = p[I_ST], p[I_CT], p[I_DA], p[I_KH]
    zeta = p[I_Z0] + da * ct * y[2] / p[I_V]
    fn = kh * (y[0] * st - y[1])
    g = 1.0  # d(F_N)/d(k_H (y_a sin - y_b)): 0 once the contact has separated
    if p[I_UNI] > 0.0 and p[I_N] + fn < 0.0:
        fn = -p[I_N]
        g = 0.0
    mu = mu_kernel(zeta, p[I_MUS], p[I_MUK], p[I_AL], p[I_BE])
    dmu = dmu_kernel(zeta, p[I_MUS], p[I_MUK], p[I_AL], p[I_BE])
    load = p[I_N] + fn
    ma, mb = p[I_MA], p[I_MB]
    J[0, 0] = 0.0
    J[0, 1] = 0.0
    J[0, 2] = 1.0
    J[0, 3] = 0.0
    J[1, 0] = 0.0
    J[1, 1] = 0.0
    J[1, 2] = 0.0
    J[1, 3] = 1.0
    # F_f = da mu load: dF_f/dy_a = da mu g kh st, dF_f/dy_b = -da mu g kh,
    # dF_f/dv_a = da dmu (da ct / V) load = dmu ct load / V
    J[2, 0] = (-p[I_KA] - g * kh * st * st - ct * da * mu * g * kh * st) / ma
    J[2, 1] = (g * kh * st + ct * da * mu * g * kh) / ma
    J[2, 2] = (-p[I_CA] - ct * ct * dmu * load / p[I_V]) / ma
    J[2, 3] = 0.0
    J[3, 0] = g * kh * st / mb
    J[3, 1] = (-p[I_KB] - g * kh) / mb
    J[3, 2] = 0.0
    J[3, 3] = -p[I_CB] / mb


def sliding_ratio(params: Params, v_a) -> np.ndarray:
    """Eq. (2): zeta = (V_c,o + delta_a cos(theta) dy_a/dt) / V (dimensionless)."""
    return (params.V_c + params.delta_a * math.cos(params.theta) * np.asarray(v_a)) / params.V


def contact_force(params: Params, y_a, y_b) -> np.ndarray:
    """Total contact force N + F_N of eq. (4), N (clamped at 0 if unilateral)."""
    total = params.N + params.k_H * (np.asarray(y_a) * math.sin(params.theta) - np.asarray(y_b))
    return np.maximum(total, 0.0) if params.unilateral else total


def friction_coefficient(params: Params, v_a) -> np.ndarray:
    """mu(zeta(t)) of eq. (5) along a velocity history."""
    from brakelib.model.friction import mu

    return mu(sliding_ratio(params, v_a), params)


@dataclass(frozen=True)
class Equilibrium:
    """Static equilibrium (dy/dt = 0) of eqs. (3)-(4): ``y`` = (y_a, y_b, 0, 0), m
    and m/s, with the equilibrium sliding ratio ``zeta0`` = sin(theta_A), friction
    ``mu0`` = mu(zeta_0) and the contact load ``contact_force`` N + F_N there (N)."""

    y: np.ndarray
    zeta0: float
    mu0: float
    contact_force: float


def equilibrium(params: Params) -> Equilibrium:
    """Solve K(mu_0) y = -delta_a mu_0 N cos(theta) e_a for the static state.

    At rest zeta = sin(theta_A) and mu = mu_0 is constant, so eqs. (3)-(4) are linear
    in (y_a, y_b).

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    Equilibrium
        ``y`` (4,): y_a, y_b (m) and zero velocities; ``zeta0``, ``mu0``,
        ``contact_force`` (N).

    Raises
    ------
    ValueError
        The static stiffness matrix is singular (no unique equilibrium).

    Examples
    --------
    >>> import brakelib
    >>> eq = equilibrium(brakelib.fundamental())
    >>> [round(float(v), 4) for v in eq.y], round(eq.zeta0, 4), round(eq.mu0, 4)
    ([1.0424, 0.3319, 0.0, 0.0], 0.189, 0.4985)
    """
    from brakelib.model.friction import mu

    z0 = math.sin(params.theta_A)
    mu0 = mu(z0, params)
    K = _stiffness(params, mu0)
    F = np.array([-params.delta_a * mu0 * params.N * math.cos(params.theta), 0.0])
    if abs(np.linalg.det(K)) < 1e-14 * np.abs(K).max() ** 2:
        raise ValueError("static stiffness matrix is singular: no unique equilibrium")
    ya, yb = np.linalg.solve(K, F)
    y = np.array([ya, yb, 0.0, 0.0])
    return Equilibrium(y=y, zeta0=z0, mu0=mu0, contact_force=float(contact_force(params, ya, yb)))


def _stiffness(params: Params, mu_val: float) -> np.ndarray:
    s, c, d, kh = math.sin(params.theta), math.cos(params.theta), params.delta_a, params.k_H
    return np.array([
        [params.k_a + kh * s * s + d * mu_val * kh * s * c, -kh * s - d * mu_val * kh * c],
        [-kh * s, params.k_b + kh],
    ])


@dataclass(frozen=True)
class Linearisation:
    """M y'' + C y' + K y = 0 about the equilibrium (2 x 2 matrices, SI units).

    ``C`` includes the friction-slope damping cos^2(theta) N mu'(zeta_0) / V on
    mode a; ``C_structural`` is diag(c_a, c_b) alone. ``K`` is the friction-coupled
    stiffness of eq. (8), K_11 = k_a + k_H f(mu, theta). ``A`` is the 4 x 4
    first-order matrix (equal to the Jacobian of :func:`rhs` at equilibrium).
    """

    M: np.ndarray
    C: np.ndarray
    C_structural: np.ndarray
    K: np.ndarray
    A: np.ndarray
    mu: float
    friction_slope_damping: float


def linearise(params: Params, mu_value: float | None = None) -> Linearisation:
    """Linearise eqs. (3)-(5) about the static equilibrium.

    ``mu_value`` replaces mu_0 = mu(sin theta_A) in the stiffness (the paper's
    closed forms use mu_s there); the friction-slope damping uses mu'(zeta_0).
    """
    from brakelib.model.friction import dmu_dzeta

    eq = equilibrium(params)
    m = eq.mu0 if mu_value is None else float(mu_value)
    M = np.diag([params.m_a, params.m_b])
    Cs = np.diag([params.c_a, params.c_b])
    slope = math.cos(params.theta) ** 2 * eq.contact_force * dmu_dzeta(eq.zeta0, params) / params.V
    C = Cs + np.diag([slope, 0.0])
    K = _stiffness(params, m)
    return Linearisation(M=M, C=C, C_structural=Cs, K=K, A=first_order_matrix(M, C, K), mu=m,
                         friction_slope_damping=slope)


def first_order_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The 4 x 4 matrix A of dz/dt = A z, z = [y, y'], for M y'' + C y' + K y = 0."""
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])


def initial_state(params: Params, v_a0: float | None = None) -> np.ndarray:
    """Equilibrium displaced by a sprag-mode velocity v_a0 (m/s).

    Parameters
    ----------
    params : Params
        The brake.
    v_a0 : float, optional
        The initial sprag mode velocity, m/s. Default: Table 1's (0.01 m/s
        fundamental, 0.001 m/s real brake), chosen from the preset name, else 1% of V.

    Returns
    -------
    ndarray, shape (4,)
        (y_a, y_b, v_a, v_b): the equilibrium's displacements (m), v_a = ``v_a0``,
        v_b = 0 (m/s).

    Raises
    ------
    ValueError
        As :func:`equilibrium`.
    """
    if v_a0 is None:
        v_a0 = preset_default(params, "v_a0")
        v_a0 = 0.01 * params.V if v_a0 is None else v_a0
    y = equilibrium(params).y.copy()
    y[2] += v_a0
    return y


def natural_period(params: Params) -> float:
    """Sprag mode natural period 2 pi / sqrt(k_a / m_a), s (sets the default step)."""
    return 2 * math.pi / math.sqrt(params.k_a / params.m_a)


def stick_rate(params: Params) -> float:
    """Largest rate of the stick zone, |d(friction damping)/dv| / m_a ~ mu_s alpha N
    cos^2(theta) / (V m_a), 1/s. RK4 is stable only for dt below ~2.78 / rate."""
    return params.mu_s * params.alpha_mu * params.N * math.cos(params.theta) ** 2 / (params.V * params.m_a)


def squeal_period(params: Params) -> float:
    """The brake's own time scale, s: 2 pi / Im(lambda) of the linearised mode with
    the largest growth rate Re(lambda) > 0 (the squeal mode, eqs. (6)-(8)), or the
    sprag period :func:`natural_period` where no oscillatory mode is unstable.
    Horizons given as :class:`brakelib.dynamics.system.Periods` count this period
    (fundamental model at mu_s = 0.85: 1.434 s; real brake: 0.35 ms)."""
    try:
        ev = np.linalg.eigvals(linearise(params).A)
    except (ValueError, np.linalg.LinAlgError):
        return natural_period(params)
    unstable = ev[(ev.real > 0) & (np.abs(ev.imag) > 0)]
    if unstable.size == 0 or not np.all(np.isfinite(ev)):
        return natural_period(params)
    lead = unstable[np.argmax(unstable.real)]
    return float(2 * math.pi / abs(lead.imag))


#: Default relative tolerance of the adaptive integrator for the brake.
RTOL = 1e-6


def default_atol(params: Params, rtol: float = RTOL) -> float:
    """Absolute tolerance scaled to the brake: 1e-3 rtol times the smaller of the
    static deflection N / k_a (m) and the velocity scale V (m/s), so that a
    component near zero is held to the same relative accuracy in any brake."""
    return 1e-3 * rtol * min(params.N / params.k_a, params.V)


STEPS_PER_PERIOD = 1600


def default_dt(params: Params) -> float:
    """The default fixed RK4 step, s: min(T / 1600, 1 / stick rate), T the sprag period.

    Two limits: RK4 is stable only for dt < 2.78 / rate in the stiff stick zone
    (:func:`stick_rate`; this binds for the fundamental model), and the friction
    reversal at zeta = 0 must be resolved: in the real brake at 10% damping the
    sliding ratio crosses the stick band |zeta| < zeta_c in about 0.4 us, a tenth of
    T/200 (the paper's "at least 100 steps per period" is not enough there: section
    points jitter by 1e-3 and the Lyapunov sum rule fails at T/200). 1600 steps per
    period is the coarsest step at which the book's step-halving checks agree.

    The stick rate is estimated with the static load N. When the dynamic contact
    force k_H (y_a sin(theta) - y_b) dominates N (e.g. Figure 11a's case with 0.8% of
    the nominal N), the true rate is higher: pass a smaller ``dt`` explicitly. A step
    that is too coarse makes the integration diverge (raised as an error) or the
    Lyapunov sum rule fail (warned).

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    float
        The step, s.
    """
    return min(natural_period(params) / STEPS_PER_PERIOD, 1.0 / stick_rate(params))


#: The blow-up limit in units of :func:`state_scale` (see :func:`blowup_limit`).
BLOWUP_FACTOR = 1e3


def state_scale(params: Params) -> float:
    """A typical magnitude of the state: the static deflection N / k_a plus the
    velocity scale V (m, m/s; the two are added as numbers). Finite-difference steps
    (e.g. the first Lyapunov coefficient) and the blow-up limit are set from it."""
    return params.N / params.k_a + params.V


def blowup_limit(params: Params) -> float:
    """|state| above which an integration is declared divergent: 1e3 times the
    static deflection N / k_a plus the velocity scale V (m, m/s).

    Any bounded motion of this model stays orders of magnitude below: on the paper's
    two brakes the largest state on an attractor is a few times V. A trajectory that
    passes it is escaping (the bilateral-contact model can pump energy through a
    tensile contact force), and catching it early matters: with the earlier bound of
    1e6, a real-brake point at 10% damping (p = 27.9 psi, mu_s = 0.435) whose
    velocities grew by about 1.5x per 0.01 s, with the step count growing with them,
    ran for over 4 minutes before it could be called divergent; at 1e3 it is called
    in about 0.12 s of model time. On Figure 11a's 30%-damping, 0.8%-load map, 37 of
    1600 points grow the same way (by about 4.5x per 100 s) and are now reported as
    unbounded instead of being averaged over a growing transient."""
    return BLOWUP_FACTOR * state_scale(params)


@dataclass(frozen=True)
class Simulation:
    """A trajectory of eqs. (1)-(5).

    Attributes: ``t`` (s), ``y`` (shape (len(t), 4): y_a, y_b in m, velocities in
    m/s), ``zeta`` sliding ratio, ``mu`` friction coefficient, ``contact_force``
    N + F_N (N), ``steps`` accepted integrator steps, and diagnostics the paper does
    not report: ``min_contact_force`` (N; negative means the bilateral contact went
    tensile, i.e. the pad would have separated), ``tensile_fraction`` and
    ``negative_sliding_fraction`` (fractions of the sampled time with N + F_N < 0 and
    with zeta < 0, after ``t_transient``).
    """

    t: np.ndarray
    y: np.ndarray
    zeta: np.ndarray
    mu: np.ndarray
    contact_force: np.ndarray
    steps: int
    method: str
    dt: float
    params: Params
    min_contact_force: float
    tensile_fraction: float
    negative_sliding_fraction: float

    @property
    def v_a(self) -> np.ndarray:
        """Sprag mode velocity dy_a/dt, m/s."""
        return self.y[:, 2]


#: :func:`simulate`'s default tolerances (DOPRI5; atol in state units, not rescaled)
SIMULATE_RTOL = 1e-8
SIMULATE_ATOL = 1e-12
#: the :class:`~brakelib.dynamics.solver.SolverOptions` fields simulate takes (the
#: sampled run has no step bound)
SIMULATE_FIELDS = ("method", "dt", "rtol", "atol", "min_step")
#: simulate's solver defaults: RK4 unless a method is given, rtol and atol as above (the
#: bare System it resolves against carries the atol), minimum step 1e-14 t_end
_SIMULATE_RULES = SolverDefaults(method="rk4", rtol=SIMULATE_RTOL, scale_atol=False)


def simulate(params: Params, t_end: float, *, y0=None, n_out: int = 4001, t_transient: float = 0.0, t_out=None,
             solver: SolverOptions | None = None, **options) -> Simulation:
    """Integrate eqs. (1)-(5) from ``y0`` (default :func:`initial_state`) to ``t_end`` (s).

    Samples at ``n_out`` evenly spaced times in [t_transient, t_end] (or at the
    given ``t_out``) by interpolation inside steps: cubic Hermite for RK4, the
    4th-order dense output for DOPRI5
    (:func:`brakelib.dynamics.integrate.integrate_sampled`).

    Parameters
    ----------
    params : Params
        The brake.
    t_end : float
        End time, > 0, s.
    y0 : array_like, optional
        Start state (y_a, y_b in m, v_a, v_b in m/s); default :func:`initial_state`.
    n_out : int
        Number of evenly spaced samples (ignored with ``t_out``).
    t_transient : float
        Start of the sampled window and of the diagnostics, 0 <= t_transient < t_end, s.
    t_out : array_like, optional
        Increasing sample times >= 0, s, ending in [t_transient, t_end].
    solver : SolverOptions, optional
        Method default "rk4" (fixed step) or "dopri5" (the adaptive pair); ``dt``
        the RK4 step or DOPRI5's first trial step, s, default :func:`default_dt`;
        rtol default :data:`SIMULATE_RTOL` and atol :data:`SIMULATE_ATOL` (state
        units; DOPRI5 only); minimum step default 1e-14 ``t_end``; no step bound
        (``max_steps`` is an unknown keyword).
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step`` (fields of
        ``solver``).

    Returns
    -------
    Simulation
        ``t`` (s), ``y`` (len(t), 4), ``zeta``, ``mu``, ``contact_force`` (N),
        ``steps``, ``method``, ``dt``, ``params`` and the diagnostics
        ``min_contact_force``, ``tensile_fraction``, ``negative_sliding_fraction``.

    Raises
    ------
    ValueError
        A bad ``t_end``, ``t_transient``, ``y0``, ``t_out``, step, tolerance or
        method, or a field given both in ``solver`` and as a shortcut.
    TypeError
        An unknown keyword (``max_steps`` too).
    RuntimeError
        The integration diverged or the adaptive step underflowed.

    See Also
    --------
    brake_system : the brake as a System, for the tools of :mod:`brakelib.dynamics`.

    Examples
    --------
    >>> import brakelib
    >>> sim = simulate(brakelib.fundamental(), 1.0, n_out=11)
    >>> sim.y.shape, sim.method, float(sim.t[-1])
    ((11, 4), 'rk4', 1.0)
    """
    solver, _ = take_options("simulate", options, solver, solver_fields=SIMULATE_FIELDS)
    if not (math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end={t_end!r}: must be > 0 (s)")
    if not 0 <= t_transient < t_end:
        raise ValueError(f"t_transient={t_transient!r}: must satisfy 0 <= t_transient < t_end")
    from brakelib.dynamics import budget

    y = initial_state(params) if y0 is None else np.array(y0, dtype=float)
    if y.shape != (NSTATE,) or not np.all(np.isfinite(y)):
        raise ValueError(f"y0={y0!r}: must be 4 finite numbers (y_a, y_b, v_a, v_b)")
    p = pack(params)
    rs = resolve(solver, System(rhs=rhs, jac=jac, p=p, y0=y, dt=default_dt(params), atol=SIMULATE_ATOL),
                 t_end, _SIMULATE_RULES)
    budget.check_step(rs.h, t_end)
    if rs.code == _int.RK4:
        budget.check_steps(t_end, rs.h, name="t_end")
    if t_out is None:
        t_out = np.linspace(t_transient, t_end, int(n_out))
    else:
        t_out = np.asarray(t_out, dtype=float)
        if t_out.ndim != 1 or t_out.size < 1 or np.any(np.diff(t_out) <= 0) or t_out[0] < 0:
            raise ValueError("t_out must be increasing times >= 0")
        if t_out[-1] > t_end or t_out[-1] < t_transient:
            raise ValueError(f"t_out must end in [t_transient, t_end] = [{t_transient}, {t_end}] s")
    ws, J = _int.new_workspace(NSTATE, 0)
    Y = np.empty((t_out.size, NSTATE))
    # the disk-cached kernel that brakelib.model.compiled registers for rhs/jac
    kern = _kernels.kernel("sampled", _int.sampled_kernel, rhs, jac, NSTATE)
    status, steps = kern(0, y, p, *rs.kernel_args(), blowup_limit(params), t_out, Y, ws, J)
    if status != _int.OK:
        raise RuntimeError(f"simulate({params.name}, mu_s={params.mu_s}): {_int.STATUS_MESSAGES[status]}")
    zeta = sliding_ratio(params, Y[:, 2])
    fc = contact_force(params, Y[:, 0], Y[:, 1])
    sel = t_out >= t_transient
    return Simulation(
        t=t_out, y=Y, zeta=zeta, mu=friction_coefficient(params, Y[:, 2]), contact_force=fc, steps=int(steps),
        method=rs.method, dt=rs.h, params=params, min_contact_force=float(fc[sel].min()),
        tensile_fraction=float(np.mean(fc[sel] < 0)), negative_sliding_fraction=float(np.mean(zeta[sel] < 0)),
    )


#: Names of the state coordinates, in order (Poincare planes are named by them).
STATE_NAMES = ("y_a", "y_b", "v_a", "v_b")


def brake_system(params: Params):
    """Eqs. (1)-(5) for ``params`` as a :class:`brakelib.dynamics.system.System`:
    the compiled rhs/jac, the packed parameters, Table 1's start state
    (:func:`initial_state`), the default RK4 step (:func:`default_dt`), the squeal
    period as time scale (s, :func:`squeal_period`), the state scale and blow-up limit, the paper's
    plane y_b for a preset, the static equilibrium and the adaptive tolerances
    (:data:`RTOL`, :func:`default_atol`).

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    System
        The brake as a :class:`brakelib.dynamics.system.System` (also
        ``params.as_system()``); its named parameters are those of
        :func:`brakelib.model.families.brake_family`.

    Raises
    ------
    ValueError
        As :func:`equilibrium`.
    """
    plane = preset_default(params, "plane_y_b")
    return System(rhs=rhs, jac=jac, p=pack(params), y0=initial_state(params), dt=default_dt(params),
                  time_scale=squeal_period(params), rtol=RTOL, atol=default_atol(params),
                  stiff_rate=stick_rate(params), limit=blowup_limit(params), scale=state_scale(params),
                  state_names=STATE_NAMES,
                  plane_defaults={} if plane is None else {"y_b": plane}, equilibrium=equilibrium(params).y.copy(),
                  label=f"{params.name}, mu_s={params.mu_s}", family=partial(brake_family, params))


SYSTEM_BUILDER["brake_system"] = brake_system
