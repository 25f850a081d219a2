"""Periodic orbits by orthogonal collocation (the method of AUTO and MatCont), with
Floquet multipliers resolved down to any fraction of the largest.

The boundary-value problem. With time rescaled to s = t / T in [0, 1], a periodic
orbit of dy/dt = f(y) is a solution of

    u'(s) = T f(u(s)),   u(0) = u(1),   int_0^1 <u(s) - u_ref(s), u_ref'(s)> ds = 0,

the last (the integral phase condition of AUTO, Doedel 1981) fixing the phase against
a reference orbit u_ref (the starting guess, then each previous solution). On a mesh
0 = s_0 < ... < s_N = 1 of N intervals, u is a continuous piecewise polynomial of
degree m: on interval j it is the Lagrange interpolant of its values at m + 1 nodes
(equally spaced, or Gauss-Lobatto), the last node shared with the next interval and
u(s_N) = u(s_0) built in. The equations are collocated at the m Gauss-Legendre
points of each interval (Ascher, Mattheij & Russell, *Numerical Solution of BVPs for
ODEs*, 1995, ch. 5; Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.,
sec. 10.3.2): N m n equations and the phase condition for N m n + 1 unknowns (the
node values and T), solved by Newton's method on the sparse system (scipy's SuperLU)
with the analytic Jacobian ``system.jac``. The error is O(h^m) uniformly and
O(h^(2m)) at the mesh points and in the period (superconvergence of Gauss
collocation; de Boor & Swartz 1973).

Mesh adaptation (AUTO's ``ADAPT``, Russell & Christiansen 1978): the m-th derivative
of u is constant on each interval; its jumps between neighbouring intervals estimate
the (m+1)-th derivative, and the mesh is redistributed so that each interval carries
the same share of int |u^(m+1)|^(1/(m+1)) ds (each coordinate relative to its extent
over the orbit), then the problem is solved again on the new mesh. That monitor
follows the solution, not its linearisation: a stiff stretch where the solution is
smooth (the brake's stick zone, where the friction slope gives decay rates of
~1000/s) gets few intervals, and there Gauss collocation's transfer over an interval
is the (m, m) Pade approximant of exp(h T J), which damps a decay z = h T lambda by
far too little once |z| >> 1 (|R(z)| -> 1). So by default half the intervals
equidistribute AUTO's monitor and half the stiffness T max|eig J| (the density is
the sum of the two, each normalised; ``stiff_share``): the contraction of the stick
zone (e.g. exp(-211) at the fundamental model's first period doubling) then comes
out to ~1e-5 with 200 intervals, where AUTO's monitor alone misses it by orders of
magnitude.

Floquet multipliers by block elimination. Linearised about the solution, the
collocation equations of interval j determine its interior and end node values from
its first: v(s_(j+1)) = Phi_j v(s_j), Phi_j (n x n) the discrete transfer matrix (the
collocation approximation of the state-transition matrix over the interval; Doedel,
Keller & Kernevez 1991, Fairgrieve & Jepson 1991). The monodromy is M = Phi_(N-1) ...
Phi_0, which is never formed: the periodic QR iteration (orthogonal iteration on the
cyclic product; Bojanczyk, Golub & Van Dooren 1992, Kressner 2006) factors
Q_j R_j = Phi_j Q_(j-1) interval by interval, sweep after sweep, with Q_(-1) the last
sweep's Q_(N-1), so that Q_(-1)^T M Q_(-1) = W R, W = Q_(-1)^T Q_(N-1), R = R_(N-1)
... R_0 upper triangular (an exact similarity). Once W is block upper triangular
(blocks of 1 for real multipliers of distinct moduli; complex pairs and moduli
within a factor :data:`SPREAD` share a block), each block's multipliers are the
eigenvalues of W_bb times the product of the R_j blocks, that product kept as a
normalised matrix and the logarithm of its scale: the log-moduli of multipliers far
below the largest (exp(-1000) and beyond) are those of the discretised problem to
relative round-off, where the eigenvalues of one formed monodromy (shooting) resolve
nothing below ~1e-8 of the largest. What remains is the discretisation error: for a
decay rate lambda, ~(h T lambda)^(2m+1) / 2.6e7 per interval in the log (m = 4).

Continuation (:func:`brakelib.dynamics.continuation.continue_orbits` with
``method="collocation"``): the same equations as a problem of the pseudo-arclength
engine, on sparse matrices, each point phased against the previous one and the mesh
redistributed every :data:`ADAPT_EVERY` steps (AUTO's IAD); folds, period doublings
and Neimark-Sacker points from the multipliers.

Units: the period in the system's time unit; multipliers dimensionless; log-moduli
natural logarithms; Floquet exponents log|m| / T in 1/time unit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from brakelib.dynamics.continuation import Branch, BranchPoint, ContinuationSettings, SpecialPoint, _Engine, \
    _OrbitProblem, family
from brakelib.dynamics.system import System, as_system

__all__ = ["CollocationSettings", "CollocationOrbit", "collocation_orbit", "periodic_schur_multipliers",
           "BRANCH_SETTINGS", "ADAPT_EVERY", "VANISHED"]

MAX_DEGREE = 7
#: the largest ratio of moduli within one block of the periodic QR iteration
SPREAD = 1e4


# ---------------------------------------------------------------------------- settings and result
@dataclass(frozen=True)
class CollocationSettings:
    """The discretisation and the Newton iterations of :func:`collocation_orbit`.

    ``intervals`` N >= 2 mesh intervals; ``degree`` m in 1..7 (Gauss points per
    interval, the polynomial degree); ``nodes`` "uniform" (equally spaced, as AUTO)
    or "lobatto" (Gauss-Lobatto) interpolation nodes; ``adapt``: mesh
    redistributions, each followed by a new solve (0: keep the starting mesh);
    ``tol``: Newton tolerance on the step (each coordinate relative to its extent
    over the orbit, the period relative to itself); ``max_iter``: Newton iterations
    per solve; ``sweeps``: at most this many periodic-QR sweeps for the multipliers;
    ``block_tol``: relative size of the entries of W below a block treated as zero
    (:func:`periodic_schur_multipliers`); ``stiff_share``: the
    share of the intervals that a redistribution places by the stiffness (T times
    the largest |eigenvalue| of the Jacobian) rather than by AUTO's monitor, so that
    fast decays (the multipliers far below the largest) are resolved (0: AUTO's
    monitor alone).
    """

    intervals: int = 200
    degree: int = 4
    nodes: str = "uniform"
    adapt: int = 1
    tol: float = 1e-11
    max_iter: int = 25
    sweeps: int = 3000
    block_tol: float = 1e-13
    stiff_share: float = 0.5

    def __post_init__(self):
        if isinstance(self.intervals, bool) or int(self.intervals) != self.intervals or self.intervals < 2:
            raise ValueError(f"intervals={self.intervals!r}: must be an integer >= 2")
        if isinstance(self.degree, bool) or int(self.degree) != self.degree or not 1 <= self.degree <= MAX_DEGREE:
            raise ValueError(f"degree={self.degree!r}: must be an integer in 1..{MAX_DEGREE}")
        if self.nodes not in ("uniform", "lobatto"):
            raise ValueError(f"nodes={self.nodes!r}: must be 'uniform' or 'lobatto'")
        if int(self.adapt) != self.adapt or self.adapt < 0:
            raise ValueError(f"adapt={self.adapt!r}: must be an integer >= 0")
        if not (0 < self.tol < 1e-2):
            raise ValueError(f"tol={self.tol!r}: must be in (0, 1e-2)")
        if int(self.max_iter) < 1 or int(self.sweeps) < 1:
            raise ValueError(f"max_iter={self.max_iter!r}, sweeps={self.sweeps!r}: must be >= 1")
        if not (0 < self.block_tol < 1e-2):
            raise ValueError(f"block_tol={self.block_tol!r}: must be in (0, 1e-2)")
        if not (0 <= self.stiff_share < 1):
            raise ValueError(f"stiff_share={self.stiff_share!r}: must be in [0, 1)")


@dataclass(frozen=True)
class CollocationOrbit:
    """A periodic orbit computed by collocation (:func:`collocation_orbit`).

    Shares with :class:`~brakelib.dynamics.orbits.PeriodicOrbit` ``period``,
    ``multipliers`` (the n - 1 nontrivial Floquet multipliers, sorted by decreasing
    modulus), ``floquet`` (all n, the trivial one included), ``extremes``,
    ``residual``, ``residuals``, ``iterations``, ``parameters``, and where a section
    was asked for ``points`` (the crossings of z[``index``] = ``value`` in
    ``direction``, in time order), ``plane`` and ``crossings``; and the properties
    ``stable``, ``exponents``, ``amplitude``, ``unstable_dimension``.

    Further: ``log_moduli`` (natural logs of |multipliers|, same order: finite where
    the multiplier itself underflows to 0), ``floquet_log_moduli``, ``trivial`` (the
    multiplier of the flow direction, 1 up to the discretisation error), ``mesh``
    (N + 1 points in [0, 1], scaled time), ``degree``, ``nodes`` (the interpolation
    nodes in [0, 1]), ``states`` (N, m, n: u at the nodes of each interval, the last
    node being the next interval's first), ``sweeps`` (periodic-QR sweeps used) and
    ``blocks`` (sizes of the diagonal blocks the multipliers came from) and
    ``settings`` (the discretisation: intervals, degree, nodes).
    """

    period: float
    multipliers: np.ndarray
    log_moduli: np.ndarray
    floquet: np.ndarray
    floquet_log_moduli: np.ndarray
    trivial: complex
    mesh: np.ndarray = field(repr=False)
    degree: int = 4
    nodes: np.ndarray = field(default=None, repr=False)
    states: np.ndarray = field(default=None, repr=False)
    extremes: np.ndarray = field(default=None, repr=False)
    residual: float = 0.0
    residuals: tuple = ()
    iterations: int = 0
    parameters: np.ndarray = field(default=None, repr=False)
    points: np.ndarray | None = field(default=None, repr=False)
    index: int | None = None
    plane: str | None = None
    value: float | None = None
    direction: int | None = None
    crossings: int = 0
    sweeps: int = 0
    blocks: tuple = ()
    settings: CollocationSettings | None = field(default=None, repr=False)

    @property
    def stable(self) -> bool:
        """All nontrivial multipliers strictly inside the unit circle."""
        return bool(np.all(self.log_moduli < 0.0))

    @property
    def exponents(self) -> np.ndarray:
        """Floquet exponents ln|m| / T of the nontrivial multipliers (1/time unit),
        from the log-moduli (finite below underflow)."""
        return self.log_moduli / self.period

    @property
    def amplitude(self) -> np.ndarray:
        """Peak-to-peak extent of each coordinate over the orbit (at the nodes)."""
        return self.extremes[1] - self.extremes[0]

    def unstable_dimension(self) -> int:
        """Number of multipliers outside the unit circle."""
        return int(np.sum(self.log_moduli > 0.0))

    def __call__(self, t) -> np.ndarray:
        """The collocation solution at times ``t`` (time unit of the system, taken
        modulo the period): shape t.shape + (n,)."""
        return _evaluate(self.mesh, self.nodes, self.states, np.asarray(t, dtype=float) / self.period)

    def as_dict(self) -> dict:
        return {"method": "collocation", "period": self.period,
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "log_moduli": [float(x) for x in self.log_moduli], "trivial": [self.trivial.real, self.trivial.imag],
                "stable": self.stable, "amplitude": self.amplitude.tolist(), "intervals": int(self.mesh.size - 1),
                "degree": self.degree, "residual": self.residual, "iterations": self.iterations,
                "plane": self.plane, "value": self.value, "direction": self.direction, "crossings": self.crossings,
                "points": None if self.points is None else self.points.tolist()}


# ---------------------------------------------------------------------------- the basis
@dataclass(frozen=True)
class _Basis:
    m: int
    nodes: np.ndarray  # (m + 1,) in [0, 1]
    weights: np.ndarray  # (m,), summing to 1
    L: np.ndarray  # (m, m + 1): l_l(z_k)
    D: np.ndarray  # (m, m + 1): l_l'(z_k)
    Dm: np.ndarray  # (m + 1,): l_l^(m), constant


def _basis(degree: int, nodes: str = "uniform") -> _Basis:
    """The Lagrange basis of degree ``degree`` on [0, 1] (``nodes`` "uniform" or
    "lobatto"), the Gauss-Legendre weights on [0, 1], and the basis values and
    derivatives at the Gauss points."""
    m = int(degree)
    if nodes == "lobatto" and m >= 2:
        inner = np.polynomial.legendre.Legendre.basis(m).deriv().roots().real
        x = 0.5 * (np.concatenate([[-1.0], np.sort(inner), [1.0]]) + 1.0)
    else:
        x = np.linspace(0.0, 1.0, m + 1)
    g, w = np.polynomial.legendre.leggauss(m)
    z, w = 0.5 * (g + 1.0), 0.5 * w
    V = np.vander(x, m + 1, increasing=True)
    coef = np.linalg.inv(V).T  # row l: coefficients c_i of l_l(s) = sum c_i s^i
    Vz = np.vander(z, m + 1, increasing=True)
    dVz = np.zeros_like(Vz)
    dVz[:, 1:] = Vz[:, :-1] * np.arange(1, m + 1)
    Dm = coef[:, m] * math.factorial(m)
    return _Basis(m, x, w, Vz @ coef.T, dVz @ coef.T, Dm)


def _evaluate(mesh, nodes, states, s) -> np.ndarray:
    """The piecewise polynomial (node values ``states`` (N, m, n) at ``nodes`` of each
    interval of ``mesh``) at scaled times s (modulo 1): shape s.shape + (n,)."""
    N, m, n = states.shape
    s = np.mod(np.asarray(s, dtype=float), 1.0)
    j = np.clip(np.searchsorted(mesh, s.ravel(), side="right") - 1, 0, N - 1)
    x = (s.ravel() - mesh[j]) / (mesh[j + 1] - mesh[j])
    coef = np.linalg.inv(np.vander(nodes, m + 1, increasing=True)).T
    Lx = np.vander(x, m + 1, increasing=True) @ coef.T  # (P, m + 1)
    out = np.einsum("pl,pln->pn", Lx, _extended(states)[j])
    return out.reshape(s.shape + (n,))


def _extended(U) -> np.ndarray:
    """(N, m + 1, n): each interval's node values with the next interval's first node appended."""
    return np.concatenate([U, np.roll(U, -1, axis=0)[:, :1]], axis=1)


# ---------------------------------------------------------------------------- the equations
class _Problem:
    """Residual and sparse Jacobian of the collocation equations on one mesh."""

    def __init__(self, system: System, p, mesh, basis: _Basis):
        self.sys = system
        self.p = np.ascontiguousarray(p, dtype=float)
        self.mesh = np.asarray(mesh, dtype=float)
        self.h = np.diff(self.mesh)
        self.B = basis
        self.N, self.m, self.n = self.h.size, basis.m, system.n
        N, m, n = self.N, self.m, self.n
        node = np.arange(N)[:, None] * m + np.arange(m + 1)[None, :]
        node[:, m] = (np.arange(N) * m + m) % (N * m)
        self.node = node  # (N, m + 1): global node index of each local node
        r = np.arange(N * m * n).reshape(N, m, n)
        c = node[:, :, None] * n + np.arange(n)[None, None, :]  # (N, m + 1, n)
        self.rows = np.broadcast_to(r[:, :, :, None, None], (N, m, n, m + 1, n)).ravel()
        self.cols = np.broadcast_to(c[:, None, None, :, :], (N, m, n, m + 1, n)).ravel()
        self.size = N * m * n + 1

    def at_gauss(self, U):
        """u and du/ds at the Gauss points, (N, m, n) each."""
        E = _extended(U)
        return (np.einsum("kl,jln->jkn", self.B.L, E),
                np.einsum("kl,jln->jkn", self.B.D, E) / self.h[:, None, None])

    def fields(self, uz, jac=True):
        n = self.n
        P = np.ascontiguousarray(uz.reshape(-1, n))
        F = np.empty_like(P)
        Jz = np.empty((P.shape[0], n, n)) if jac else None
        for i in range(P.shape[0]):
            self.sys.rhs(P[i], self.p, F[i])
            if jac:
                self.sys.jac(P[i], self.p, Jz[i])
        return F.reshape(uz.shape), (None if Jz is None else Jz.reshape(uz.shape + (n,)))

    def blocks(self, T, Jz) -> np.ndarray:
        """(N, m, n, m + 1, n): d(collocation residual)/d(node values) per interval."""
        n = self.n
        Dh = self.B.D[None, :, :] / self.h[:, None, None]  # (N, m, m + 1)
        A = -T * np.einsum("kl,jkab->jkalb", self.B.L, Jz)
        A += np.einsum("jkl,ab->jkalb", Dh, np.eye(n))
        return A

    def phase_row(self, duref):
        """Coefficients of the phase condition on the node values, (N m n,)."""
        c = np.einsum("j,k,kl,jkn->jln", self.h, self.B.weights, self.B.L, duref)
        row = np.zeros((self.N * self.m, self.n))
        np.add.at(row, self.node.ravel(), c.reshape(-1, self.n))
        return row.ravel()

    def system(self, U, T, uref_z, duref_z):
        """Residual (N m n + 1,) and Jacobian (sparse CSC) at (U, T)."""
        import scipy.sparse as sp

        uz, duz = self.at_gauss(U)
        F, Jz = self.fields(uz)
        R = np.concatenate([(duz - T * F).ravel(),
                            [np.einsum("j,k,jkn->", self.h, self.B.weights, (uz - uref_z) * duref_z)]])
        M = self.N * self.m * self.n
        prow = self.phase_row(duref_z)
        rows = np.concatenate([self.rows, np.arange(M), np.full(M, M)])
        cols = np.concatenate([self.cols, np.full(M, M), np.arange(M)])
        vals = np.concatenate([self.blocks(T, Jz).ravel(), -F.ravel(), prow])
        A = sp.csc_matrix((vals, (rows, cols)), shape=(self.size, self.size))
        return R, A, F, Jz

    def transfers(self, T, Jz) -> np.ndarray:
        """The transfer matrices Phi_j (N, n, n) of the linearised collocation equations."""
        N, m, n = self.N, self.m, self.n
        A = self.blocks(T, Jz).reshape(N, m * n, (m + 1) * n)
        X = np.linalg.solve(A[:, :, n:], -A[:, :, :n])
        return X[:, -n:, :]


# ---------------------------------------------------------------------------- Floquet multipliers
@njit(cache=True)
def _pqr_sweep(Phi, Q):
    """One sweep of the periodic QR iteration: Q_j R_j = Phi_j Q_(j-1), diag(R_j) >= 0.
    Returns (Q_(N-1), R (N, n, n))."""
    N, n = Phi.shape[0], Phi.shape[1]
    R = np.empty((N, n, n))
    for j in range(N):
        q, r = np.linalg.qr(Phi[j] @ np.ascontiguousarray(Q))
        for k in range(n):
            if r[k, k] < 0.0:
                r[k, :] = -r[k, :]
                q[:, k] = -q[:, k]
        Q = q
        R[j] = r
    return Q, R


def _partition(W: np.ndarray, tol: float) -> list[int]:
    """Sizes of the finest diagonal blocks of W with every entry below them under ``tol``."""
    n = W.shape[0]
    cuts = [0] + [b for b in range(1, n) if np.max(np.abs(W[b:, :b])) < tol] + [n]
    return [b - a for a, b in zip(cuts[:-1], cuts[1:])]


def periodic_schur_multipliers(Phi, *, sweeps: int = 3000, tol: float = 1e-13):
    """Eigenvalues of the cyclic product M = Phi_(N-1) ... Phi_0, without forming it.

    Periodic QR (orthogonal) iteration on the cyclic product (module docstring;
    Bojanczyk, Golub & Van Dooren 1992): sweeps until W = Q_(-1)^T Q_(N-1) is block
    upper triangular (the entries below each block under ``tol``; they converge like
    the modulus ratio across the block per sweep, down to round-off, which is a
    backward error of the factors, not of their product) with blocks whose diagonal
    moduli lie within a factor :data:`SPREAD`,
    then per block the eigenvalues of W_bb times the normalised product of the R_j
    blocks, with the log of its scale kept apart: a block's eigenvalues are resolved
    to ~1e-16 SPREAD of its largest, and the blocks' scales exactly.

    Parameters
    ----------
    Phi : array_like, shape (N, n, n)
        The factors, in the order they act (Phi_0 first).
    sweeps : int
        At most this many sweeps (then the blocks found are accepted).
    tol : float
        Entries of W below a block counted as zero.

    Returns
    -------
    values : ndarray of complex, shape (n,)
        The eigenvalues (0 where they underflow), sorted by decreasing modulus.
    log_moduli : ndarray, shape (n,)
        Their natural log-moduli (finite below underflow), same order.
    used : int
        Sweeps used.
    blocks : tuple of int
        The block sizes.

    Examples
    --------
    >>> import numpy as np
    >>> Phi = np.array([np.diag([2.0, 1e-200]), np.diag([0.5, 1e-200])])
    >>> v, lm, _, _ = periodic_schur_multipliers(Phi)
    >>> round(float(v[0].real), 12), round(float(lm[1] / np.log(10)), 9)
    (1.0, -400.0)
    """
    Phi = np.ascontiguousarray(Phi, dtype=float)
    N, n = Phi.shape[0], Phi.shape[1]
    Q = np.eye(n)
    for used in range(1, int(sweeps) + 1):
        Qn, R = _pqr_sweep(Phi, Q)
        W = Q.T @ Qn
        L = np.sum(np.log(np.einsum("jkk->jk", R)), axis=0)
        sizes = _partition(W, tol)
        ends = np.cumsum(sizes)
        if max(float(np.ptp(L[e - b:e])) for b, e in zip(sizes, ends)) <= math.log(SPREAD):
            break
        Q = Qn
    vals, logs = [], []
    a = 0
    for b in sizes:
        idx = slice(a, a + b)
        if b == 1:
            lm = float(np.sum(np.log(R[:, a, a])))
            vals.append(np.sign(W[a, a]) * math.exp(lm) + 0j if lm < 709 else complex(np.sign(W[a, a]) * math.inf))
            logs.append(lm)
        else:
            P, scale = np.eye(b), 0.0
            for j in range(N):
                P = R[j, idx, idx] @ P
                s = float(np.max(np.abs(P)))
                P /= s
                scale += math.log(s)
            ev = np.linalg.eigvals(W[idx, idx] @ P)
            with np.errstate(divide="ignore"):
                lev = np.log(np.abs(ev)) + scale
            vals.extend(ev * np.exp(min(scale, 709.0)))
            logs.extend(lev)
        a += b
    vals, logs = np.array(vals, dtype=complex), np.array(logs)
    order = np.argsort(-logs, kind="stable")
    return vals[order], logs[order], used, tuple(sizes)


# ---------------------------------------------------------------------------- Newton and the mesh
def _span(U) -> np.ndarray:
    P = U.reshape(-1, U.shape[-1])
    span = P.max(axis=0) - P.min(axis=0)
    floor = 1e-12 * max(float(np.max(np.abs(P))), 1e-300)
    return np.where(span > floor, span, max(floor, 1e-300))


def _newton(pb: _Problem, U, T, Uref, st: CollocationSettings, label: str):
    """Newton on the collocation system; returns (U, T, residual, history, iterations, Jz)."""
    from scipy.sparse.linalg import splu

    uref_z, duref_z = pb.at_gauss(Uref)
    span = _span(Uref)
    hist, step, prev = [], math.inf, math.inf
    for it in range(st.max_iter + 1):
        R, A, _, Jz = pb.system(U, T, uref_z, duref_z)
        res = float(np.max(np.abs(R[:-1].reshape(U.shape[0], -1, U.shape[2])) / span))
        hist.append(res)
        # converged; or at the round-off floor (a small cycle far from the origin:
        # relative steps that no longer halve, below 1e3 tol)
        if step < st.tol or (step < 1e3 * st.tol and step > 0.5 * prev):
            return U, T, res, tuple(hist), it, Jz
        if it == st.max_iter or not np.isfinite(res) or (it > 3 and res > 1e3 * hist[0]):
            break
        try:
            dx = splu(A).solve(-R)
        except RuntimeError:  # singular: the phase condition or the guess is degenerate
            break
        dU, dT = dx[:-1].reshape(U.shape), float(dx[-1])
        prev, step = step, max(float(np.max(np.abs(dU) / span)), abs(dT) / abs(T))
        if not np.isfinite(step):
            break
        lim = 0.5 / step if step > 0.5 else 1.0  # damp steps beyond half the orbit's extent
        U, T = U + lim * dU, T + lim * dT
        step *= lim
    h = ", ".join(f"{x:.2e}" for x in hist)
    raise RuntimeError(f"collocation_orbit({label}): Newton did not converge in {len(hist) - 1} iterations "
                       f"(scaled residuals {h})")


def _redistribute(mesh, U, basis: _Basis, rates, share: float) -> np.ndarray:
    """A new mesh equidistributing |u^(m+1)|^(1/(m+1)) (AUTO's monitor) for a share
    1 - ``share`` of the intervals, and the stiffness ``rates`` (per interval, T x the
    largest |eigenvalue| of J: the decay per unit scaled time) for ``share`` (module doc)."""
    m = basis.m
    h = np.diff(mesh)
    dm = np.einsum("l,jln->jn", basis.Dm, _extended(U)) / h[:, None] ** m / _span(U)
    jump = np.abs(dm - np.roll(dm, 1, axis=0)) / (0.5 * (h + np.roll(h, 1)))[:, None]  # at mesh point j
    e = np.max(0.5 * (jump + np.roll(jump, -1, axis=0)), axis=1) ** (1.0 / (m + 1))
    e = np.maximum(e, 1e-2 * max(float(np.mean(e)), 1e-300))  # no interval empties entirely
    d = (1.0 - share) * e / float(np.sum(e * h))
    if share > 0:
        d = d + share * rates / max(float(np.sum(rates * h)), 1e-300)
    cum = np.concatenate([[0.0], np.cumsum(d * h)])
    new = np.interp(np.linspace(0.0, cum[-1], h.size + 1), cum, mesh)
    new[0], new[-1] = 0.0, 1.0
    return new


def _rates(T, Jz) -> np.ndarray:
    """Per interval: T x the largest |eigenvalue| of J over its Gauss points."""
    return abs(T) * np.max(np.abs(np.linalg.eigvals(Jz)), axis=(1, 2))


def _on_mesh(mesh, nodes, fn) -> np.ndarray:
    """(N, m, n): ``fn`` (scaled times -> states) at the first m nodes of each interval."""
    h = np.diff(mesh)
    s = mesh[:-1, None] + nodes[None, :-1] * h[:, None]
    return fn(s)


def _sample_guess(guess, period, system, p):
    """(T, fn): the period and a function of scaled times -> states, from ``guess``."""
    from scipy.interpolate import CubicSpline

    if hasattr(guess, "states") and hasattr(guess, "mesh"):  # a CollocationOrbit
        T = float(guess.period if period is None else period)
        return T, lambda s: _evaluate(guess.mesh, guess.nodes, guess.states, s)
    if hasattr(guess, "points") and hasattr(guess, "segment_times"):  # a shooting PeriodicOrbit
        from brakelib.dynamics.orbits import orbit_trajectory

        t, Y = orbit_trajectory(system, guess, 4001, p=p)
    else:
        try:
            t, Y = (np.asarray(a, dtype=float) for a in guess)
        except (TypeError, ValueError):
            raise ValueError("guess: a PeriodicOrbit, a CollocationOrbit or a pair (t, Y) of samples over one "
                             "period") from None
        if t.ndim != 1 or Y.shape != (t.size, system.n) or t.size < 4 or not np.all(np.diff(t) > 0) or \
                not np.all(np.isfinite(Y)):
            raise ValueError(f"guess (t, Y): t increasing, shape (P,) with P >= 4, and Y finite of shape "
                             f"(P, {system.n})")
    T = float(t[-1] - t[0]) if period is None else float(period)
    if not (math.isfinite(T) and T > 0):
        raise ValueError(f"period={period!r}: must be finite and > 0")
    x = (t - t[0]) / (t[-1] - t[0])
    Yc = Y - x[:, None] * (Y[-1] - Y[0])[None, :]  # close the guess: remove its drift over the period
    Yc[-1] = Yc[0]
    spl = CubicSpline(x, Yc, axis=0, bc_type="periodic")
    return T, lambda s: spl(np.mod(s, 1.0))


def _section_points(orbit_fn, mesh, m, k, value, direction) -> np.ndarray:
    """The crossings of z[k] = value in ``direction`` of the solution over one period
    (scaled time from 0), located by bisection on the polynomial to 1e-15."""
    s = np.unique(np.concatenate([mesh[:-1, None] + np.linspace(0, 1, 4 * m, endpoint=False)[None, :]
                                  * np.diff(mesh)[:, None]]).ravel())
    s = np.append(s, 1.0)
    g = orbit_fn(s)[:, k] - value
    up = (g[:-1] < 0) & (g[1:] >= 0)
    down = (g[:-1] > 0) & (g[1:] <= 0)
    hits = np.where(up if direction > 0 else down)[0]
    out = []
    for i in hits:
        lo, hi, glo = s[i], s[i + 1], g[i]
        while hi - lo > 1e-15:
            mid = 0.5 * (lo + hi)
            gm = orbit_fn(np.array([mid]))[0, k] - value
            if (gm < 0) == (glo < 0) and gm != 0:
                lo = mid
            else:
                hi = mid
        y = orbit_fn(np.array([0.5 * (lo + hi)]))[0]
        y[k] = value
        out.append(y)
    return np.array(out).reshape(len(out), -1) if out else None


def collocation_orbit(system, guess, period: float | None = None, *, plane=None, value: float | None = None,
                      direction: int = 1, settings: CollocationSettings | None = None, p=None) -> CollocationOrbit:
    """A periodic orbit by orthogonal collocation, with its Floquet multipliers.

    Solves the periodic boundary-value problem with an integral phase condition on
    a mesh of ``settings.intervals`` intervals with ``settings.degree`` Gauss points
    each, redistributes the mesh ``settings.adapt`` times and solves again, and
    computes the multipliers from the interval transfer matrices by the periodic QR
    iteration (module docstring).

    Parameters
    ----------
    system : System or Params
        The system (any object with ``as_system()``).
    guess : PeriodicOrbit, CollocationOrbit or (t, Y)
        The starting orbit: a shooting orbit (:func:`brakelib.dynamics.orbits.periodic_orbit`),
        a collocation orbit, or samples ``t`` (P,) and ``Y`` (P, n) over one period
        (e.g. from :func:`brakelib.dynamics.orbits.orbit_trajectory` or a simulation;
        a mismatch between Y[0] and Y[-1] is spread linearly over the period).
    period : float, optional
        The starting period, time unit of the system (default the guess's, or t[-1] - t[0]).
    plane : str or int, optional
        A section coordinate: the result then carries the orbit's crossings of
        z[plane] = ``value`` in ``direction`` as ``points`` (as a shooting orbit's).
    value : float, optional
        The plane value (default: the mean of the coordinate over the orbit's nodes).
    direction : {1, -1}
        Crossing direction on the section.
    settings : CollocationSettings, optional
        Mesh, degree, adaptation and Newton settings.
    p : array_like, optional
        A parameter vector replacing the system's.

    Returns
    -------
    CollocationOrbit
        Period, multipliers (with log-moduli), mesh, solution and Newton history.

    Raises
    ------
    ValueError
        For bad settings, a bad guess, plane or direction.
    RuntimeError
        When Newton does not converge (the message gives the residual history).

    See Also
    --------
    brakelib.dynamics.orbits.periodic_orbit : the same orbit by shooting (``method="shooting"``).
    periodic_schur_multipliers : the multipliers of a cyclic product.

    Examples
    --------
    >>> import numpy as np
    >>> from brakelib.dynamics.systems import stuart_landau_system
    >>> s = stuart_landau_system(mu=1.0, omega=2.0, a=-1.0, b=0.5)
    >>> t = np.linspace(0, 2.4, 50)
    >>> o = collocation_orbit(s, (t, np.c_[1.2 * np.cos(2.5 * t), 1.2 * np.sin(2.5 * t)]),
    ...                       settings=CollocationSettings(intervals=20))
    >>> round(o.period, 10), round(float(o.log_moduli[0] / o.period), 8)
    (2.5132741229, -2.0)
    """
    sys_ = as_system(system)
    st = settings or CollocationSettings()
    if direction not in (-1, 1):
        raise ValueError(f"direction={direction!r}: must be +1 or -1")
    k = sys_.plane_index(plane)[0] if plane is not None else None
    pvec = np.ascontiguousarray(sys_.p if p is None else p, dtype=float)
    T, fn = _sample_guess(guess, period, sys_, pvec)
    basis = _basis(st.degree, st.nodes)
    mesh = np.linspace(0.0, 1.0, int(st.intervals) + 1)
    U = _on_mesh(mesh, basis.nodes, fn)
    for rnd in range(int(st.adapt) + 1):
        pb = _Problem(sys_, pvec, mesh, basis)
        U, T, res, hist, its, Jz = _newton(pb, U, T, U.copy(), st, sys_.label)
        if rnd < st.adapt:
            new = _redistribute(mesh, U, basis, _rates(T, Jz), st.stiff_share)
            U = _on_mesh(new, basis.nodes, lambda s, _m=mesh, _U=U: _evaluate(_m, basis.nodes, _U, s))
            mesh = new
    return _result(sys_, pb, U, T, Jz, (res, hist, its), (k, value, direction), st)


def _result(sys_, pb: _Problem, U, T, Jz, newton, section, st) -> CollocationOrbit:
    """The CollocationOrbit of a converged solution: multipliers, extremes, section points."""
    res, hist, its = newton
    k, value, direction = section
    vals, logs, used, blocks = periodic_schur_multipliers(pb.transfers(T, Jz), sweeps=st.sweeps, tol=st.block_tol)
    # the trivial multiplier: the one nearest 1 (in log-modulus and argument)
    i = int(np.argmin(np.abs(logs) + np.abs(np.angle(vals))))
    keep = np.arange(vals.size) != i
    P = U.reshape(-1, U.shape[-1])
    ext = np.stack([P.min(axis=0), P.max(axis=0)])
    points, name = None, None
    if k is not None:
        value = float(np.mean(P[:, k])) if value is None else float(value)
        points = _section_points(lambda s: _evaluate(pb.mesh, pb.B.nodes, U, s), pb.mesh, pb.m, k, value, direction)
        name = sys_.state_names[k] if k < len(sys_.state_names) else f"z[{k}]"
    return CollocationOrbit(period=float(T), multipliers=vals[keep], log_moduli=logs[keep], floquet=vals,
                            floquet_log_moduli=logs, trivial=complex(vals[i]), mesh=pb.mesh.copy(), degree=pb.m,
                            nodes=pb.B.nodes, states=U, extremes=ext, residual=float(res), residuals=hist,
                            iterations=int(its), parameters=pb.p.copy(), points=points, index=k, plane=name,
                            value=value, direction=direction if k is not None else None,
                            crossings=0 if points is None else int(points.shape[0]), sweeps=int(used),
                            blocks=blocks, settings=st)


# ---------------------------------------------------------------------------- continuation
#: the discretisation a shooting orbit gets when it starts a collocation branch
BRANCH_SETTINGS = CollocationSettings(intervals=100)
#: steps between mesh redistributions along a branch (AUTO's IAD)
ADAPT_EVERY = 5
#: a branch stops ("zero amplitude") where the cycle's extent falls below this fraction
#: of its largest on the branch: it has shrunk onto a Hopf point
VANISHED = 1e-3


class _BranchProblem:
    """The collocation equations as a problem of the continuation engine
    (:mod:`brakelib.dynamics.continuation`): unknowns (node values, T), residual
    (collocation equations, phase condition against the last point), on the fixed
    mesh of the starting orbit; R_lambda by central differences of the vector field."""

    # LPC, PD and NS test functions on the nontrivial multipliers, as the shooting problem's
    tests = _OrbitProblem.tests
    test_functions = staticmethod(lambda m: _OrbitProblem.test_functions(m))

    def __init__(self, fam, orbit: CollocationOrbit, fd_step: float):
        self.fam, self.fl = fam, fd_step
        self.st = orbit.settings
        self.pb = _Problem(fam.system, orbit.parameters, orbit.mesh, _basis(self.st.degree, self.st.nodes))
        self.shape = orbit.states.shape
        self.section = (orbit.index, orbit.value, orbit.direction or 1)
        self.ref = self.pb.at_gauss(orbit.states)

    def unknowns(self, orbit: CollocationOrbit) -> np.ndarray:
        return np.concatenate([orbit.states.ravel(), [orbit.period]])

    def evaluate(self, u, lam, need_jac=True):
        U, T = u[:-1].reshape(self.shape), float(u[-1])
        self.pb.p = np.ascontiguousarray(self.fam.p_at(lam), dtype=float)
        R, A, _, Jz = self.pb.system(U, T, *self.ref)
        uz = self.pb.at_gauss(U)[0]
        h = self.fl * max(abs(lam), 1.0)
        Fpm = []
        for v in (lam + h, lam - h):
            self.pb.p = np.ascontiguousarray(self.fam.p_at(v), dtype=float)
            Fpm.append(self.pb.fields(uz, jac=False)[0])
        p = np.ascontiguousarray(self.fam.p_at(lam), dtype=float)
        self.pb.p = p
        Rl = np.concatenate([(-T * (Fpm[0] - Fpm[1]) / (2 * h)).ravel(), [0.0]])
        return R, A, Rl, (U, T, p, Jz, R)

    def point(self, u, lam, info) -> BranchPoint:
        U, T, p, Jz, R = info
        self.pb.p = p
        o = _result(self.fam.system, self.pb, U, T, Jz, (float(np.max(np.abs(R))), (), 0), self.section, self.st)
        self.ref = self.pb.at_gauss(U)  # the next points are phased against this one (as AUTO)
        state = o.points[0] if o.points is not None else U[0, 0]
        return BranchPoint(value=float(lam), state=state.copy(), period=o.period, amplitude=o.amplitude,
                           multipliers=o.multipliers, stable=o.stable, orbit=o)

    def rescale(self, bp: BranchPoint, su: np.ndarray) -> np.ndarray:
        return np.maximum(su, _scale(bp.orbit))


def _scale(o: CollocationOrbit) -> np.ndarray:
    """The unknowns' scale: each coordinate's extent times sqrt(nodes) at every node (the
    arclength then measures the state by its mean square over the orbit, as AUTO's
    integral norm, not by its sum over N m nodes), and the period."""
    nodes = o.states.shape[0] * o.states.shape[1]
    return np.concatenate([np.tile(_span(o.states) * math.sqrt(nodes), nodes), [o.period]])


class _BranchEngine(_Engine):
    """The engine on sparse matrices: Newton and the tangent with SuperLU on the
    bordered system [Js; t] (the tangent from [Js; t_prev] t = e, as AUTO and
    MatCont), where the parent's dense solves and SVD cost O((N m n)^3); and special
    points of cycles without the shooting return map (no branch switching)."""

    _last = None

    def scaled_jac(self, J, Jl, rs):
        import scipy.sparse as sp

        return sp.diags(1.0 / rs) @ sp.hstack([J @ sp.diags(self.su), (Jl * self.sl)[:, None]])

    def _bordered(self, Js, c, rhs):
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        return splu(sp.vstack([Js, c[None, :]]).tocsc()).solve(rhs)

    def correct(self, w_pred, t, w_ref=None, sigma=0.0, give_up=False, **_):
        """Newton on R = 0 and t . (w - w_ref) = sigma, as the parent's, without its
        chord iterations (they need a residual cheaper than the Jacobian)."""
        return super().correct(w_pred, t, w_ref, sigma, chord=None, give_up=give_up)

    def newton_step(self, Js, t, rhs):
        """The Newton correction by SuperLU on the sparse bordered system, or None
        where it is singular."""
        try:
            return self._bordered(Js, t, rhs)
        except RuntimeError:
            return None

    def tangent(self, Js, prev=None):
        c = prev if prev is not None else self._last
        if c is None:
            c = np.zeros(Js.shape[1])
            c[-1] = 1.0
        e = np.zeros(Js.shape[1])
        e[-1] = 1.0
        t = self._bordered(Js, c, e)
        t /= np.linalg.norm(t)
        if t @ c < 0:
            t = -t
        self._last = t
        return t

    def classify(self, name, bp, w, Js, acc, index):
        m, o = bp.multipliers, bp.orbit
        if name == "NS":
            k = int(np.argmin(np.abs(np.abs(m) - 1.0)))
            if abs(m[k].imag) < 1e-8 or abs(abs(m[k]) - 1.0) > 1e-3:
                return None  # neutral saddle of the map
        return SpecialPoint(name, bp.value, acc, index, o.period, o.crossings, bp.state.copy(), orbit=o,
                            tangent=self.tangent(Js))


def _continue_branch(base, param, lam_range, orbit, value: float, direction: int,
                    settings: ContinuationSettings | None, max_points: int | None, stop_test=None) -> Branch:
    """:func:`brakelib.dynamics.continuation.continue_orbits` with ``method="collocation"``.

    Pseudo-arclength continuation (the engine of ``continue_orbits``) of the
    collocation equations on the mesh of the starting orbit, each point phased
    against the previous one (as AUTO); folds of cycles (LPC), period doublings (PD)
    and Neimark-Sacker points (NS) from the multipliers, located to
    ``settings.locate_tol``. Every :data:`ADAPT_EVERY` steps the mesh is
    redistributed (the last orbit solved again on an adapted mesh, the tangent
    carried over; AUTO's IAD); the branch ends ("zero amplitude") where the cycle
    shrinks onto a Hopf point (:data:`VANISHED`). No re-sectioning (the orbit needs no section), no
    branch switching and no normal forms (those need shooting's return map). A
    shooting :class:`~brakelib.dynamics.orbits.PeriodicOrbit` is first converged
    by collocation with :data:`BRANCH_SETTINGS`; pass a :class:`CollocationOrbit`
    to choose the discretisation. The arguments are those of ``continue_orbits``;
    returns a :class:`~brakelib.dynamics.continuation.Branch` whose points'
    ``orbit`` are :class:`CollocationOrbit`.
    """
    if direction not in (-1, 1):
        raise ValueError(f"direction={direction!r}: must be +1 or -1")
    st = settings or ContinuationSettings()
    fam = family(base, param)
    if not isinstance(orbit, CollocationOrbit):
        orbit = collocation_orbit(fam.at(value), orbit, plane=orbit.index, value=orbit.value,
                                  direction=orbit.direction, settings=BRANCH_SETTINGS)
    lo, hi = min(lam_range), max(lam_range)
    total = int(max_points or st.max_points)
    pts, special, t0, stop = [], [], None, "max_points"
    peak, vanished = [float(np.linalg.norm(orbit.amplitude))], [False]

    def run_stop(bp, sp):  # the user's test, and the cycle shrinking onto its Hopf point
        a = float(np.linalg.norm(bp.amplitude))
        peak[0] = max(peak[0], a)
        vanished[0] = a < VANISHED * peak[0]
        return vanished[0] or (stop_test is not None and stop_test(bp, special + sp))

    while len(pts) < total:
        # a run of ADAPT_EVERY steps on the mesh of its first orbit (AUTO's IAD), then a new mesh
        pb = _BranchProblem(fam, orbit, st.fd_step)
        eng = _BranchEngine(pb, _scale(orbit), hi - lo, st, (lo, hi))
        w0 = eng.wvec(pb.unknowns(orbit), float(value))
        if t0 is None:
            t0 = np.zeros(w0.size)
            t0[-1] = float(direction)
        n_run = min(ADAPT_EVERY, total - len(pts)) + 1
        p_, sp_, stop, _, ts = eng.run(w0, t0, "periodic", 0, max_points=n_run, stop_test=run_stop)
        pts.extend(p_ if not pts else p_[1:])
        special.extend(x for x in sp_ if not any(o.type == x.type and abs(o.value - x.value) <= max(
            10 * st.locate_tol, 2 * o.accuracy) for o in special))
        if vanished[0]:
            stop = "zero amplitude"
        if stop != "max_points" or len(pts) >= total:
            break
        last = p_[-1]
        try:
            new = collocation_orbit(fam.at(last.value), last.orbit, plane=orbit.index, value=orbit.value,
                                    direction=orbit.direction or 1, settings=replace(orbit.settings, adapt=1))
        except RuntimeError:
            stop = "no convergence"
            break
        t0 = _remesh_tangent(ts[-1], last.orbit, new)
        orbit, value = new, last.value
    return Branch("periodic", fam.name, pts, special, stop, crossings=orbit.crossings, plane=orbit.plane)


def _remesh_tangent(t, old: CollocationOrbit, new: CollocationOrbit) -> np.ndarray:
    """The branch tangent (scaled unknowns of ``old``) on the mesh of ``new``: its state
    part, a piecewise polynomial in scaled time, evaluated at the new nodes."""
    v = t[:-1] * _scale(old)
    dU = v[:-1].reshape(old.states.shape)
    h = np.diff(new.mesh)
    s = new.mesh[:-1, None] + new.nodes[None, :-1] * h[:, None]
    dU_new = _evaluate(old.mesh, old.nodes, dU, s)
    out = np.concatenate([np.concatenate([dU_new.ravel(), [v[-1]]]) / _scale(new), [t[-1]]])
    return out / np.linalg.norm(out)
