"""Periodic orbits by (multiple) shooting on a Poincare section, with their Floquet
multipliers.

A periodic orbit that crosses the plane z[k] = c in ``direction`` ``N`` times per
period is a fixed point of the N-th iterate of the Poincare map P. Multiple shooting
(Keller 1968; the form of AUTO's and COCO's shooting without collocation) takes one
unknown point x_i on the plane per segment, i = 1..S, each segment running N / S
crossings, and solves

    P^(N/S)(x_i) - x_(i+1) = 0,  i = 1..S  (x_(S+1) = x_1)

by Newton's method on the n - 1 free coordinates of each x_i (the plane coordinate is
fixed at c). The derivative of one segment map is obtained from the monodromy
(state-transition) matrix Phi of the variational equations dPhi/dt = J(y) Phi,
integrated by the one integrator core (:func:`brakelib.dynamics.integrate.advance`
with m = n tangent vectors) together with the state, and projected onto the plane:

    DP = (I - f(y_T) e_k^T / f_k(y_T)) Phi(T)

(f the vector field at the landing point; the correction removes the change of
return time). Its reduced (n - 1) x (n - 1) block enters the Newton matrix; the
product of the S blocks around the orbit is the linearised N-th return map, whose
eigenvalues are the orbit's nontrivial Floquet multipliers (the n-th multiplier of
the full monodromy, 1, belongs to the flow direction). Single shooting (S = 1) is the
special case; with S = N the Newton matrix is block-cyclic and stays well conditioned
where the product of N maps is not (long periods near the end of a period-doubling
cascade, strongly unstable orbits embedded in a chaotic attractor).

Crossings are located inside a step on the integrator's dense output (DOPRI5's 4th
order continuous extension, or the cubic Hermite for RK4), tangents included, by
bisection to 1e-14 of the step.

Units: times in the system's time unit (s for the brake), multipliers dimensionless,
Floquet exponents ln|m| / T in 1/time unit.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.solver import take_options
from brakelib.dynamics.system import System, as_system

__all__ = ["SegmentFlow", "PeriodicOrbit", "OrbitSettings", "section_flow", "section_flow_kernel",
           "periodic_orbit", "orbit_from_simulation", "orbit_trajectory", "reduced_map", "resection"]

S_TOL = 1e-14


@njit(cache=False, inline="always")
def _dense(ws, z, i, h, s, method):
    if method == _int.RK4:
        return _int.hermite_between(ws[8, i], ws[9, i], z[i], ws[0, i], h, s)
    return _int.dopri_dense(ws, i, h, s)


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.dynamics.integrate._CACHE_SYSTEM_ARGS
def section_flow_kernel(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, limit, t_max, k, value, direction,
                        n_cross, ws, J, ext):
    """Integrate z = [y (n), Q (n x m)] from t = 0 until the ``n_cross``-th crossing
    of z[k] = value in ``direction`` (+1 upwards, -1 downwards; a start on the plane
    does not count) and overwrite z with the full state (tangents included) at that
    crossing. ``ext`` (2, n) receives the minimum and maximum of y over the step
    end points. Returns (status, t_cross, steps, h_next); status
    :data:`~brakelib.dynamics.integrate.NO_CROSSING` where t_max came first."""
    _int.init_workspace(rhs, jac, n, m, z, p, ws, J)
    dim = z.shape[0]
    for i in range(n):
        ext[0, i] = z[i]
        ext[1, i] = z[i]
    t = 0.0
    steps = 0
    count = 0
    while t < t_max:
        h_taken, h_next = _int.advance(rhs, jac, n, m, z, p, h, method, rtol, atol, hmin, ws, J)
        if h_taken < 0:
            return _int.STEP_UNDERFLOW, t, steps, h
        steps += 1
        if _int.diverged(z, n, limit):
            return _int.DIVERGED, t, steps, h
        g0 = ws[8, k] - value
        g1 = z[k] - value
        up = g0 < 0.0 and g1 >= 0.0
        down = g0 > 0.0 and g1 <= 0.0
        if (up and direction >= 0) or (down and direction <= 0):
            count += 1
            if count == n_cross:
                lo = 0.0
                hi = 1.0
                while hi - lo > S_TOL:
                    mid = 0.5 * (lo + hi)
                    gm = _dense(ws, z, k, h_taken, mid, method) - value
                    if (gm < 0.0) == (g0 < 0.0) and gm != 0.0:
                        lo = mid
                    else:
                        hi = mid
                s = 0.5 * (lo + hi)
                # interpolate every component into ws[6] (free after the step), then copy
                for i in range(dim):
                    ws[6, i] = _dense(ws, z, i, h_taken, s, method)
                for i in range(dim):
                    z[i] = ws[6, i]
                z[k] = value
                return _int.OK, t + s * h_taken, steps, h_next
        for i in range(n):
            if z[i] < ext[0, i]:
                ext[0, i] = z[i]
            if z[i] > ext[1, i]:
                ext[1, i] = z[i]
        t = t + h_taken
        if method != _int.RK4:
            h = h_next
    return _int.NO_CROSSING, t, steps, h


@dataclass(frozen=True)
class OrbitSettings:
    """How orbits are integrated and converged.

    ``method`` "dopri5" (adaptive, ``rtol``/``atol``; default) or "rk4" (fixed step
    ``dt``, default the system's); ``atol`` None scales with the system
    (default: the system's ``atol`` scaled by ``rtol / system.rtol``);
    ``tol`` the Newton tolerance on the scaled residual (each coordinate divided by
    its extent over the orbit); ``max_iter`` Newton iterations; ``t_max_factor``:
    a segment is abandoned after this many system time scales per crossing.
    """

    method: str = "dopri5"
    rtol: float = 1e-11
    atol: float | None = None
    dt: float | None = None
    tol: float = 1e-9
    max_iter: int = 20
    t_max_factor: float = 200.0

    def __post_init__(self):
        _int.method_code(self.method)
        if not (0 < self.rtol < 1e-2):
            raise ValueError(f"rtol={self.rtol!r}: must be in (0, 1e-2)")
        if self.atol is not None and not self.atol > 0:
            raise ValueError(f"atol={self.atol!r}: must be > 0")
        if self.dt is not None and not self.dt > 0:
            raise ValueError(f"dt={self.dt!r}: must be > 0")
        if not self.tol > 0:
            raise ValueError(f"tol={self.tol!r}: must be > 0")
        if int(self.max_iter) < 1:
            raise ValueError(f"max_iter={self.max_iter!r}: must be >= 1")


@dataclass(frozen=True)
class SegmentFlow:
    """The flow from ``start`` (on the plane) to the ``crossings``-th crossing:
    ``end`` (n), ``time``, ``monodromy`` Phi (n x n, None if not computed),
    ``field_end`` f(end), ``extremes`` (2, n) min/max of the state on the way."""

    start: np.ndarray
    end: np.ndarray
    time: float
    monodromy: np.ndarray | None
    field_end: np.ndarray
    extremes: np.ndarray
    steps: int


def _system_atol(sys_: System, rtol: float) -> float:
    """The system's absolute tolerance scaled to ``rtol`` (the brake's scales with
    its static deflection and sliding velocity)."""
    return float(sys_.atol) * rtol / float(sys_.rtol)


def _atol(settings: OrbitSettings, y: np.ndarray, sys_: System) -> float:
    if settings.atol is not None:
        return float(settings.atol)
    return _system_atol(sys_, settings.rtol)


#: the orbits' integrator settings are an OrbitSettings: no SolverOptions field is taken
_NO_SOLVER = ()


def section_flow(system, y0, index: int, value: float, direction: int = 1, crossings: int = 1, *,
                 settings: OrbitSettings | None = None, **options) -> SegmentFlow:
    """Flow ``y0`` of ``system`` to its ``crossings``-th crossing of z[index] = value.

    Parameters
    ----------
    system : System or Params
        The system.
    y0 : array_like, shape (n,)
        Start state (on the plane or not).
    index : int
        The plane coordinate.
    value : float
        The plane's value, in that coordinate's unit.
    direction : {1, -1}
        Crossing direction.
    crossings : int
        Which crossing ends the segment (>= 1).
    settings : OrbitSettings, optional
        The integrator's settings (default :class:`OrbitSettings`).
    **options
        ``monodromy`` (default True: the state-transition matrix of the
        variational equations comes along, same integrator, same steps), ``p``
        (a parameter vector overriding the system's, for continuation),
        ``atol_ref`` (the state the absolute tolerance is scaled from).

    Returns
    -------
    SegmentFlow
        The landing state, time, monodromy, field and extremes.

    Raises
    ------
    TypeError
        An unknown keyword.
    RuntimeError
        On divergence, step underflow, or when no crossing occurs within the time
        limit.
    """
    _, kw = take_options("section_flow", options, plain={"monodromy": True, "p": None, "atol_ref": None},
                         solver_fields=_NO_SOLVER)
    monodromy, p, atol_ref = kw["monodromy"], kw["p"], kw["atol_ref"]
    sys_ = as_system(system)
    st = settings or OrbitSettings()
    n = sys_.n
    y = np.asarray(y0, dtype=float).ravel()
    m = n if monodromy else 0
    z = np.zeros(n + n * m)
    z[:n] = y
    for i in range(m):
        z[n + i * m + i] = 1.0
    ws, J = _int.new_workspace(n, m)
    ext = np.empty((2, n))
    code = _int.method_code(st.method)
    pa = np.ascontiguousarray(sys_.p if p is None else p, dtype=float)
    h = (sys_.dt if st.dt is None else st.dt) if code == _int.RK4 else sys_.time_scale * 1e-3
    t_max = st.t_max_factor * sys_.time_scale * crossings
    hmin = 1e-14 * sys_.time_scale
    atol = _atol(st, y if atol_ref is None else atol_ref, sys_)
    kern = _kernels.kernel("section_flow", section_flow_kernel, sys_.rhs, sys_.jac, n)
    status, t, steps, _ = kern(m, z, pa, float(h), code, st.rtol, atol, hmin, float(sys_.limit), float(t_max),
                               int(index), float(value), int(direction), int(crossings), ws, J, ext)
    if status == _int.NO_CROSSING:
        raise RuntimeError(f"section_flow({sys_.label}): no crossing {crossings} of plane {index} = {value:g} "
                           f"within t = {t_max:.4g} (the orbit does not return to the section)")
    if status != _int.OK:
        raise RuntimeError(f"section_flow({sys_.label}): {_int.STATUS_MESSAGES[status]} (t = {t:.6g})")
    f = np.empty(n)
    sys_.rhs(z[:n], pa, f)
    Phi = z[n:].reshape(n, n).copy() if monodromy else None
    return SegmentFlow(start=y.copy(), end=z[:n].copy(), time=float(t), monodromy=Phi, field_end=f,
                       extremes=ext, steps=int(steps))


def reduced_map(seg: SegmentFlow, index: int) -> np.ndarray:
    """The (n-1) x (n-1) derivative of the section map of ``seg`` in the free
    coordinates: (I - f e_k^T / f_k) Phi with row and column ``index`` removed."""
    n = seg.end.size
    f = seg.field_end
    if f[index] == 0.0:
        raise RuntimeError("the flow is tangent to the section at the landing point (f_k = 0)")
    proj = np.eye(n) - np.outer(f, np.eye(n)[index]) / f[index]
    D = proj @ seg.monodromy
    keep = [i for i in range(n) if i != index]
    return D[np.ix_(keep, keep)]


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit on the section z[``index``] = ``value`` (``plane`` names it).

    ``points`` (S, n): the shooting points on the plane (S segments); ``crossings``:
    crossings of the plane in ``direction`` per period (the period "in section
    crossings", what a Poincare map shows as distinct points); ``period``: the period
    in time; ``segment_times``; ``multipliers``: the n - 1 nontrivial Floquet
    multipliers (eigenvalues of the linearised return map, sorted by decreasing
    modulus); ``floquet``: the n eigenvalues of the full monodromy matrix
    ``monodromy`` (one is 1, the flow direction, to integration accuracy);
    ``extremes`` (2, n) min/max of each coordinate over the orbit; ``residual``
    (scaled) and ``residuals`` (Newton history, first entry is the initial guess);
    ``parameters`` the parameter vector it was computed at.

    Accuracy: multipliers are eigenvalues of a matrix whose entries carry the
    integration error (about ``rtol``) and round-off relative to its largest
    entries, so a multiplier below ~1e-8 of the largest (the stick zone's fast
    contraction, e.g. exp(-69 T) for the fundamental model) is not resolved: its
    modulus is an upper bound, not a value. Those near the unit circle, which
    decide stability and bifurcations, are accurate to about 1e-8. Collocation
    (``periodic_orbit(..., method="collocation")``,
    :mod:`brakelib.dynamics.collocation`) resolves them all, as log-moduli.
    """

    points: np.ndarray
    index: int
    plane: str
    value: float
    direction: int
    crossings: int
    period: float
    segment_times: np.ndarray
    multipliers: np.ndarray
    floquet: np.ndarray
    monodromy: np.ndarray = field(repr=False)
    extremes: np.ndarray = field(repr=False)
    residual: float = 0.0
    residuals: tuple = ()
    iterations: int = 0
    parameters: np.ndarray = field(default=None, repr=False)
    return_map: np.ndarray = field(default=None, repr=False)

    @property
    def stable(self) -> bool:
        """All nontrivial multipliers strictly inside the unit circle."""
        return bool(np.all(np.abs(self.multipliers) < 1.0))

    @property
    def exponents(self) -> np.ndarray:
        """Floquet exponents ln|m| / T of the nontrivial multipliers (1/time unit);
        they equal the orbit's Lyapunov exponents other than the zero one."""
        with np.errstate(divide="ignore"):
            return np.log(np.abs(self.multipliers)) / self.period

    @property
    def amplitude(self) -> np.ndarray:
        """Peak-to-peak extent of each coordinate over the orbit."""
        return self.extremes[1] - self.extremes[0]

    def unstable_dimension(self) -> int:
        """Number of multipliers outside the unit circle."""
        return int(np.sum(np.abs(self.multipliers) > 1.0))

    def as_dict(self) -> dict:
        return {"points": self.points.tolist(), "plane": self.plane, "value": self.value,
                "direction": self.direction, "crossings": self.crossings, "period": self.period,
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "stable": self.stable, "amplitude": self.amplitude.tolist(), "residual": self.residual,
                "iterations": self.iterations}


class _Shooting:
    """Residual and Newton matrix of the multiple-shooting equations (module doc)."""

    def __init__(self, system: System, index, value, direction, crossings, segments, settings):
        self.sys = system
        self.n = system.n
        self.k = int(index)
        self.value = float(value)
        self.direction = int(direction)
        self.N = int(crossings)
        self.S = int(segments)
        self.per = self.N // self.S
        self.st = settings
        self.keep = [i for i in range(self.n) if i != self.k]

    def full(self, u: np.ndarray) -> np.ndarray:
        X = np.empty((self.S, self.n))
        X[:, self.k] = self.value
        X[:, self.keep] = u.reshape(self.S, self.n - 1)
        return X

    def flows(self, u, p, monodromy=True, atol_ref=None):
        X = self.full(u)
        return [section_flow(self.sys, X[i], self.k, self.value, self.direction, self.per, monodromy=monodromy,
                             settings=self.st, p=p, atol_ref=atol_ref) for i in range(self.S)]

    def residual(self, u, p, segs=None, atol_ref=None):
        segs = segs if segs is not None else self.flows(u, p, monodromy=False, atol_ref=atol_ref)
        X = self.full(u)
        r = np.empty((self.S, self.n - 1))
        for i, s in enumerate(segs):
            r[i] = s.end[self.keep] - X[(i + 1) % self.S, self.keep]
        return r.ravel()

    def jacobian(self, segs) -> np.ndarray:
        d = self.n - 1
        A = np.zeros((self.S * d, self.S * d))
        for i, s in enumerate(segs):
            A[i * d:(i + 1) * d, i * d:(i + 1) * d] += reduced_map(s, self.k)
            j = (i + 1) % self.S
            A[i * d:(i + 1) * d, j * d:(j + 1) * d] -= np.eye(d)
        return A

    def return_map(self, segs) -> np.ndarray:
        M = np.eye(self.n - 1)
        for s in segs:
            M = reduced_map(s, self.k) @ M
        return M

    def orbit(self, u, p, segs, residual, residuals, iterations) -> PeriodicOrbit:
        M = self.return_map(segs)
        mult = np.linalg.eigvals(M)
        mult = mult[np.argsort(-np.abs(mult), kind="stable")]
        Phi = np.eye(self.n)
        for s in segs:
            Phi = s.monodromy @ Phi
        fl = np.linalg.eigvals(Phi)
        ext = np.stack([np.min([s.extremes[0] for s in segs], axis=0), np.max([s.extremes[1] for s in segs], axis=0)])
        times = np.array([s.time for s in segs])
        name = self.sys.state_names[self.k] if self.k < len(self.sys.state_names) else f"z[{self.k}]"
        return PeriodicOrbit(points=self.full(u), index=self.k, plane=name, value=self.value,
                             direction=self.direction, crossings=self.N, period=float(times.sum()),
                             segment_times=times, multipliers=mult, floquet=fl[np.argsort(-np.abs(fl))],
                             monodromy=Phi, extremes=ext, residual=float(residual), residuals=tuple(residuals),
                             iterations=int(iterations), parameters=np.array(p, dtype=float), return_map=M)

    def scale(self, ext) -> np.ndarray:
        """Per free coordinate: its extent over the orbit (floored), tiled over segments."""
        span = ext[1] - ext[0]
        span = np.maximum(span, 1e-12 * np.maximum(np.abs(ext).max(axis=0), 1e-300))
        span = np.where(span > 0, span, 1.0)
        return np.tile(span[self.keep], self.S)


def _segments(crossings: int, segments) -> int:
    if segments is None:
        return crossings
    s = int(segments)
    if s < 1 or crossings % s:
        raise ValueError(f"segments={segments!r}: must divide crossings={crossings} (1 = single shooting)")
    return s


def periodic_orbit(system, guess, plane, value: float | None = None, direction: int = 1, crossings: int = 1, *,
                   method: str = "shooting", **options):
    """Converge a periodic orbit from ``guess`` by Newton's method on a section
    (multiple shooting), or by orthogonal collocation (``method="collocation"``).

    Parameters
    ----------
    system : System or Params
        The system (any object with ``as_system()``, e.g. :class:`brakelib.Params`).
    guess : array_like
        One state near the orbit, shape (n,) (its plane coordinate is replaced by
        ``value``; the other shooting points are found by flowing it), or an (S, n)
        array of shooting points.
    plane : str or int
        The section's coordinate, by name (the brake: "y_a", "y_b", "v_a", "v_b") or index.
    value : float, optional
        The plane value, in the coordinate's unit (default: the guess's coordinate).
    direction : {1, -1}
        Crossing direction: increasing (+1) or decreasing (-1).
    crossings : int
        Crossings of the plane per period, >= 1.
    method : {"shooting", "collocation"}
        Multiple shooting on the section, or collocation of the whole period
        (:func:`brakelib.dynamics.collocation.collocation_orbit`) started from the
        integrated guess over ``crossings`` crossings; its multipliers are resolved
        far below 1e-8 of the largest (``log_moduli``), and its ``points`` are its
        crossings of the section.
    **options
        ``segments`` (shooting segments, a divisor of ``crossings``; default
        ``crossings``: multiple shooting, one segment per crossing; 1: single
        shooting), ``settings`` (an :class:`OrbitSettings`: Newton and integration
        tolerances, default :class:`OrbitSettings`; with ``method="collocation"`` a
        :class:`~brakelib.dynamics.collocation.CollocationSettings`: mesh, degree,
        adaptation; the guess is then integrated with the default OrbitSettings),
        ``p`` (a parameter vector replacing the system's).

    Returns
    -------
    PeriodicOrbit or CollocationOrbit
        The orbit's shooting points (collocation: section crossings), period (time
        unit of the system), Floquet multipliers and Newton history.

    Raises
    ------
    ValueError
        For a bad plane, direction, crossings, segments, guess, method or settings.
    TypeError
        An unknown keyword (the integrator's settings go in ``settings``).
    RuntimeError
        When Newton does not converge (the message gives the residual history).

    See Also
    --------
    orbit_from_simulation : the guess from a simulated trajectory.
    brakelib.dynamics.continuation.continue_orbits : the orbit followed in a parameter.
    """
    _, kw = take_options("periodic_orbit", options, plain={"segments": None, "settings": None, "p": None},
                         solver_fields=_NO_SOLVER)
    segments, settings, p = kw["segments"], kw["settings"], kw["p"]
    if method not in ("shooting", "collocation"):
        raise ValueError(f"method={method!r}: must be 'shooting' or 'collocation'")
    sys_ = as_system(system)
    colloc = None
    if method == "collocation":  # the guess is integrated with the default OrbitSettings
        from brakelib.dynamics.collocation import CollocationSettings

        if settings is not None and not isinstance(settings, CollocationSettings):
            raise ValueError(f"settings={settings!r}: must be a CollocationSettings with method='collocation'")
        colloc, settings = settings, None
    if settings is not None and not isinstance(settings, OrbitSettings):
        raise ValueError(f"settings={settings!r}: must be an OrbitSettings with method='shooting'")
    st = settings or OrbitSettings()
    k, _ = sys_.plane_index(plane)
    if direction not in (-1, 1):
        raise ValueError(f"direction={direction!r}: must be +1 or -1")
    if int(crossings) < 1:
        raise ValueError(f"crossings={crossings!r}: must be >= 1")
    S = _segments(int(crossings), segments)
    pvec = np.asarray(sys_.p if p is None else p, dtype=float)
    g = np.asarray(guess, dtype=float)
    if value is None:
        value = float(g.reshape(-1, sys_.n)[0, k])
    sh = _Shooting(sys_, k, value, direction, int(crossings), S, st)
    if g.ndim == 1:
        if g.size != sys_.n or not np.all(np.isfinite(g)):
            raise ValueError(f"guess: must be {sys_.n} finite numbers")
        x = g.copy()
        x[k] = value
        # land on the section first, then spread the shooting points along the orbit
        x = section_flow(sys_, x, k, value, direction, 1, monodromy=False, settings=st, p=pvec).end
        X = [x]
        for _ in range(S - 1 if method == "shooting" else 0):
            X.append(section_flow(sys_, X[-1], k, value, direction, sh.per, monodromy=False, settings=st,
                                  p=pvec).end)
        X = np.array(X)
    else:
        if g.shape != (S, sys_.n):
            raise ValueError(f"guess: an array of shape ({S}, {sys_.n}) for {S} segments")
        X = g.copy()
        X[:, k] = value
    if method == "collocation":
        return _collocation(sys_, X[0], (k, value, direction, int(crossings)), st, colloc, pvec)
    u = X[:, sh.keep].ravel()
    return newton_orbit(sh, u, pvec)


def _collocation(sys_: System, x, section, st: OrbitSettings, colloc, p):
    """:func:`periodic_orbit` by collocation: the guess ``x`` (on the section) integrated
    over ``crossings`` crossings is the starting orbit."""
    from brakelib.dynamics.collocation import collocation_orbit

    k, value, direction, crossings = section
    T = section_flow(sys_, x, k, value, direction, crossings, monodromy=False, settings=st, p=p).time
    t, Y = _trajectory(sys_, x, T, 2001, np.ascontiguousarray(p, dtype=float), float(np.max(np.abs(x))))
    return collocation_orbit(sys_, (t, Y), plane=k, value=value, direction=direction, settings=colloc, p=p)


def newton_orbit(sh: _Shooting, u: np.ndarray, p: np.ndarray) -> PeriodicOrbit:
    """Newton iterations of the shooting equations at fixed parameters."""
    residuals = []
    X0 = sh.full(u)
    for it in range(sh.st.max_iter + 1):
        segs = sh.flows(u, p, monodromy=True, atol_ref=X0[0])
        r = sh.residual(u, p, segs)
        ext = np.stack([np.min([s.extremes[0] for s in segs], axis=0),
                        np.max([s.extremes[1] for s in segs], axis=0)])
        sc = sh.scale(ext)
        res = float(np.max(np.abs(r) / sc))
        residuals.append(res)
        if res < sh.st.tol:
            return sh.orbit(u, p, segs, res, residuals, it)
        if it == sh.st.max_iter or not np.isfinite(res) or (it > 3 and res > 1e3 * residuals[0]):
            break
        A = sh.jacobian(segs)
        try:
            du = np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            du = np.linalg.lstsq(A, -r, rcond=None)[0]
        # damp steps that leave the orbit's extent (keeps the iterate near the orbit)
        lim = float(np.max(np.abs(du) / sc))
        if lim > 0.5:
            du *= 0.5 / lim
        u = u + du
    hist = ", ".join(f"{x:.2e}" for x in residuals)
    raise RuntimeError(f"periodic_orbit({sh.sys.label}): Newton did not converge in {len(residuals) - 1} "
                       f"iterations (scaled residuals {hist})")


def orbit_from_simulation(system, plane, value: float | None = None, direction: int = 1, *,
                          t_transient: float | None = None, n_points: int = 128, settings: OrbitSettings | None = None,
                          **options) -> PeriodicOrbit:
    """A periodic orbit converged from a simulation: integrate past ``t_transient``
    (default 200 system time scales), collect ``n_points`` section crossings, take the
    period in crossings N from :func:`brakelib.dynamics.bifurcation.estimate_period`
    (at most ``max_crossings``; for a record still converging onto the cycle, the period
    :func:`~brakelib.dynamics.bifurcation.section_drift` finds), and converge from the
    last N points. Works for
    attracting orbits; for unstable ones pass a guess to :func:`periodic_orbit`.

    Parameters
    ----------
    system : System or Params
        The system.
    plane : str or int
        The section's coordinate, by name or index.
    value : float, optional
        The plane value (default the system's, :func:`~brakelib.dynamics.poincare.default_plane_value`).
    direction : {1, -1}
        Crossing direction.
    t_transient : float, optional
        Discarded time, in the system's time unit (default 200 time scales).
    n_points : int
        Section crossings collected.
    settings : OrbitSettings, optional
        Newton and integration tolerances of the orbit (default :class:`OrbitSettings`).
    **options
        ``max_crossings`` (the longest period sought, in crossings; default 64),
        ``tol`` (the period estimate's clustering tolerance, default 1e-3), ``y0``
        (start state, default the system's), ``segments`` (as :func:`periodic_orbit`).

    Returns
    -------
    PeriodicOrbit
        The converged orbit, at the smallest period its shooting points repeat with.

    Raises
    ------
    TypeError
        An unknown keyword.
    RuntimeError
        The motion after the transient is not periodic with at most
        ``max_crossings`` crossings, or Newton does not converge.
    """
    _, kw = take_options("orbit_from_simulation", options,
                         plain={"max_crossings": 64, "tol": 1e-3, "y0": None, "segments": None},
                         solver_fields=_NO_SOLVER)
    max_crossings, tol, y0, segments = kw["max_crossings"], kw["tol"], kw["y0"], kw["segments"]
    from brakelib.dynamics.bifurcation import estimate_period, section_drift
    from brakelib.dynamics.poincare import default_plane_value, poincare_section

    sys_ = as_system(system)
    k, name = sys_.plane_index(plane)
    value = default_plane_value(sys_, name) if value is None else float(value)
    t_tr = 200.0 * sys_.time_scale if t_transient is None else float(t_transient)
    # tight tolerances: the period estimate clusters points to 1e-3 of their spread
    sec = poincare_section(sys_, k, value, direction, t_transient=t_tr, n_points=n_points, y0=y0, method="dopri5",
                           rtol=1e-10, atol=_system_atol(sys_, 1e-10))
    K = min(n_points, 2 * max_crossings)
    N = estimate_period(sec.points, k, K=K, tol=tol)
    if N == -2:  # still approaching a cycle: Newton starts from its latest points
        drift = section_drift(sec.points, k, K=K, tol=tol)
        N = drift.period if drift.approaching else N
    if N < 1:
        raise RuntimeError(f"orbit_from_simulation({sys_.label}): the motion after the transient is not periodic "
                           f"with at most {max_crossings} crossings (estimate_period gave {N})")
    S = N if segments is None else segments
    guess = sec.points[-N:] if S == N else sec.points[-1]
    o = periodic_orbit(sys_, guess, k, value, direction, N, segments=S, settings=settings)
    # a slowly converging record can make estimate_period count a cycle several
    # times over: keep the smallest divisor d of N whose shooting points repeat
    if S == N:
        span = np.maximum(o.amplitude, 1e-300)
        for d in range(1, N):
            if N % d == 0 and np.all(np.abs(o.points[d:] - o.points[:-d]) <= 1e-6 * span):
                return periodic_orbit(sys_, o.points[:d], k, value, direction, d, settings=settings)
    return o


def orbit_trajectory(system, orbit: PeriodicOrbit, n_out: int = 2000, p=None) -> tuple[np.ndarray, np.ndarray]:
    """(t, Y): the orbit sampled at ``n_out`` times over one period, from its first
    shooting point, by the same integrator (DOPRI5 at rtol 1e-10)."""
    sys_ = as_system(system)
    pa = np.ascontiguousarray(sys_.p if p is None else (orbit.parameters if p is None else p), dtype=float)
    if p is None and orbit.parameters is not None:
        pa = np.ascontiguousarray(orbit.parameters, dtype=float)
    return _trajectory(sys_, orbit.points[0], orbit.period, n_out, pa, float(np.max(np.abs(orbit.points))))


def _trajectory(sys_: System, y0, period: float, n_out: int, pa: np.ndarray,
                scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, Y): the flow from ``y0`` sampled at ``n_out`` times over [0, period] (DOPRI5,
    rtol 1e-10, atol 1e-10 ``scale``)."""
    n = sys_.n
    t_out = np.linspace(0.0, period, int(n_out))
    Y = np.empty((t_out.size, n))
    y = np.array(y0, dtype=float)
    ws, J = _int.new_workspace(n, 0)
    atol = 1e-10 * max(scale, 1e-300)
    kern = _kernels.kernel("sampled", _int.sampled_kernel, sys_.rhs, sys_.jac, n)
    status, _ = kern(0, y, pa, sys_.time_scale * 1e-3, _int.DOPRI5, 1e-10, atol, 1e-14 * sys_.time_scale,
                     sys_.limit, t_out, Y, ws, J)
    if status != _int.OK:
        raise RuntimeError(f"orbit_trajectory({sys_.label}): {_int.STATUS_MESSAGES[status]}")
    return t_out, Y


def resection(system, orbit: PeriodicOrbit, p=None, n_out: int = 4000,
              settings: OrbitSettings | None = None) -> PeriodicOrbit:
    """The same periodic orbit on the coordinate plane that it crosses most
    transversally: for each coordinate k and value c at 35%, 50% or 65% of its
    range over the orbit, the smallest distance of a turning point of z[k] from c
    (relative to the range) is the margin against grazing; the plane with the
    largest margin is taken and the orbit re-converged there (upward crossings).
    Used where a branch approaches a tangency with its section (a turning point
    of the plane coordinate reaching the plane), which changes the number of
    crossings and makes the section map singular."""
    sys_ = as_system(system)
    pa = np.asarray(orbit.parameters if p is None else p, dtype=float)
    t, Y = orbit_trajectory(sys_, orbit, n_out, p=pa)
    n = sys_.n
    F = np.empty_like(Y)
    for i in range(Y.shape[0]):
        sys_.rhs(np.ascontiguousarray(Y[i]), pa, F[i])
    best = (-1.0, None, None)
    for k in range(n):
        lo, hi = float(Y[:, k].min()), float(Y[:, k].max())
        span = hi - lo
        if not span > 0:
            continue
        turns = Y[1:][np.sign(F[1:, k]) != np.sign(F[:-1, k]), k]
        for frac in (0.5, 0.35, 0.65):
            c = lo + frac * span
            margin = float(np.min(np.abs(turns - c))) / span if turns.size else 1.0
            if margin > best[0]:
                best = (margin, k, c)
    _, k, c = best
    up = np.where((Y[:-1, k] < c) & (Y[1:, k] >= c))[0]
    if up.size == 0:
        raise RuntimeError("resection: the orbit crosses no coordinate plane")
    guess = Y[up + 1].copy()
    guess[:, k] = c
    return periodic_orbit(sys_, guess, k, c, 1, int(up.size), settings=settings, p=pa)
