"""Numerical continuation of equilibria and periodic orbits in one parameter, with
the detection, exact location and classification of their bifurcations.

Method (Keller's pseudo-arclength continuation; Kuznetsov, *Elements of Applied
Bifurcation Theory*, ch. 10; the approach of AUTO-07p and MatCont). Unknowns w = (u,
lambda), scaled per coordinate so that the displacement, velocity and parameter
scales of a model do not bias the arclength. A point is predicted along the unit
tangent t (null vector of the Jacobian [R_u, R_lambda]) and corrected by Newton's
method on R(u, lambda) = 0 plus t . (w - w_pred) = 0; the step adapts to the number
of Newton iterations.

- Equilibria: R = f(u; lambda), R_u the analytical Jacobian. Test functions: the
  Hopf bialternate product prod_(i<j) (l_i + l_j) of the eigenvalues, and det f_u
  (fold, "LP").
- Periodic orbits: R = the multiple-shooting equations of
  :mod:`brakelib.dynamics.orbits` (Poincare section, one segment per crossing),
  R_lambda by central differences. Test functions on the nontrivial multipliers m_i
  (eigenvalues of the linearised return map): prod (m_i - 1) (fold of cycles,
  "LPC"), prod (m_i + 1) (period doubling, "PD"), prod_(i<j) (m_i m_j - 1)
  (Neimark-Sacker, "NS"; kept only where the critical pair is complex).

A sign change between two points is located by the Illinois variant of regula falsi
on the arclength, each trial point corrected on the branch, until the parameter is
bracketed to ``locate_tol`` (default 1e-8 in the parameter's units); the bracket
width is reported as the point's accuracy. At a Hopf point the first Lyapunov
coefficient l1 (Kuznetsov eq. 3.20, with the multilinear forms B and C of f by
central differences of the analytical Jacobian) tells supercritical (l1 < 0) from
subcritical (l1 > 0); branch switching starts the cycle from the normal form's
radius. At a period doubling the branch switches onto the doubled orbit along the
critical eigenvector; :func:`period_doubling_cascade` repeats this and gives the
Feigenbaum ratios delta_k = (p_k - p_(k-1)) / (p_(k+1) - p_k) (-> 4.6692...).

The parameter is a name the system defines (:meth:`System.vary`; for the brake,
:mod:`brakelib.model.families`: any Params field, ``"damping"``, ``"p"``,
``"theta_deg"``), or an index into a :class:`System`'s parameter vector.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from brakelib.dynamics.bifurcation import param_setter
from brakelib.dynamics.orbits import OrbitSettings, PeriodicOrbit, _Shooting, orbit_from_simulation, \
    periodic_orbit, resection
from brakelib.dynamics.solver import take_options
from brakelib.dynamics.system import ParameterFamily, System, as_system

__all__ = ["Family", "family", "ContinuationSettings", "BranchPoint", "Branch", "SpecialPoint",
           "continue_equilibria", "continue_orbits", "hopf_orbit", "first_lyapunov_coefficient",
           "period_doubling_cascade", "feigenbaum_ratios", "analyse", "ContinuationResult", "FEIGENBAUM_DELTA", "two_parameter_curve",
           "TwoParameterCurve"]

FEIGENBAUM_DELTA = 4.669201609102990


# ---------------------------------------------------------------------------- families
@dataclass(frozen=True)
class Family:
    """A one-parameter family of systems as continuation uses it: ``system`` (rhs/jac
    and defaults, at the base value) and ``params``, the system's
    :class:`~brakelib.dynamics.system.ParameterFamily` (:meth:`System.vary`), whose
    ``name``, ``base_value`` and ``p_at`` it exposes."""

    system: System
    params: ParameterFamily

    @property
    def name(self) -> str:
        return self.params.name

    @property
    def base_value(self) -> float:
        return float(self.params.base_value)

    def p_at(self, value: float) -> np.ndarray:
        """The parameter vector at ``value`` (cheap: called inside Newton loops)."""
        return self.params.p_at(value)

    def at(self, value: float) -> System:
        """The family member at ``value`` (same rhs/jac and defaults, new parameter vector)."""
        from dataclasses import replace

        return replace(self.system, p=self.p_at(value), label=f"{self.system.label}, {self.name}={value:.8g}")

    def whole(self, value: float) -> System:
        """The member at ``value`` with its own defaults (equilibrium, step, time scale)
        where the model knows them (:attr:`ParameterFamily.system_at`)."""
        return self.params.system_at(float(value))


def family(base, param) -> Family:
    """The family of ``base`` (a :class:`System` or a model with ``as_system()``, e.g.
    :class:`brakelib.Params`) over ``param``: an index into the system's parameter
    vector, or a name the system defines (:meth:`System.vary`; the brake's: any
    Params field, ``"theta_deg"``, ``"damping"`` (scale of both dampings, base value 1)
    or ``"p"`` (psi)).

    Raises
    ------
    ValueError
        For an index out of range or a name the system does not define.
    """
    sys_ = as_system(base)
    return Family(system=sys_, params=sys_.vary(param))


# ---------------------------------------------------------------------------- records
@dataclass(frozen=True)
class ContinuationSettings:
    """Step control and location tolerances (parameter units for ``ds``, scaled
    arclength otherwise). ``ds``: first step as a fraction of the parameter range;
    ``ds_min``/``ds_max`` likewise; ``max_points`` per branch; ``tol`` Newton tolerance
    on the scaled residual; ``locate_tol`` bracket width in the parameter at which a
    special point counts as located; ``orbit``: :class:`OrbitSettings`."""

    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.04
    max_points: int = 400
    max_newton: int = 12
    tol: float = 1e-9
    locate_tol: float = 1e-8
    fd_step: float = 1e-6
    orbit: OrbitSettings = field(default_factory=OrbitSettings)
    # the normal-form coefficient of each located LPC, PD and NS point
    # (brakelib.dynamics.normal_forms.orbit_normal_form: ~15-100 flows of one period,
    # ~10-50% of what locating the point costs, ~1-2% of a branch): opt-in
    normal_forms: bool = False

    def __post_init__(self):
        for k in ("ds", "ds_min", "ds_max", "tol", "locate_tol", "fd_step"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{k}={v!r}: must be > 0")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise ValueError(f"ds={self.ds!r}: must lie in [ds_min, ds_max] = [{self.ds_min}, {self.ds_max}]")
        if int(self.max_points) < 2:
            raise ValueError(f"max_points={self.max_points!r}: must be >= 2")


@dataclass(frozen=True)
class BranchPoint:
    """One converged point of a :class:`Branch`.

    Attributes
    ----------
    value : float
        The parameter value.
    state : ndarray, shape (n,)
        The equilibrium, or the periodic orbit's first section point.
    period : float
        The orbit's period in time (NaN for equilibria).
    amplitude : ndarray, shape (n,)
        Peak-to-peak extent of each coordinate over the orbit (0 for equilibria).
    multipliers : ndarray of complex
        Equilibria: the eigenvalues of the Jacobian, sorted by decreasing real part;
        orbits: the n - 1 nontrivial Floquet multipliers
        (:attr:`PeriodicOrbit.multipliers <brakelib.dynamics.orbits.PeriodicOrbit>`).
    stable : bool
        Equilibria: every eigenvalue's real part < 0; orbits: every multiplier
        inside the unit circle.
    orbit : PeriodicOrbit or None
        The periodic orbit (with its section), None for equilibria.
    """

    value: float
    state: np.ndarray
    period: float
    amplitude: np.ndarray
    multipliers: np.ndarray
    stable: bool
    orbit: PeriodicOrbit | None = field(default=None, repr=False)

    def as_dict(self) -> dict:
        return {"value": self.value, "period": None if not math.isfinite(self.period) else self.period,
                "amplitude": [float(a) for a in self.amplitude],
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers], "stable": self.stable}


@dataclass(frozen=True)
class SpecialPoint:
    """A located bifurcation: ``type`` "HB", "LP", "LPC", "PD" or "NS", parameter
    ``value`` with ``accuracy`` (final bracket width), ``branch`` index, ``period``
    (time; for HB 2 pi / omega), ``crossings`` (periodic), ``state`` (equilibrium, or
    the orbit's first section point), ``lyapunov_coefficient`` (HB only),
    ``omega`` (HB), ``orbit`` and ``eigenvector`` (critical, for branch switching)."""

    type: str
    value: float
    accuracy: float
    branch: int
    period: float
    crossings: int = 0
    state: np.ndarray | None = field(default=None, repr=False)
    lyapunov_coefficient: float | None = None
    omega: float | None = None
    orbit: PeriodicOrbit | None = field(default=None, repr=False)
    eigenvector: np.ndarray | None = field(default=None, repr=False)
    tangent: np.ndarray | None = field(default=None, repr=False)
    # LPC/PD/NS: brakelib.dynamics.normal_forms.NormalForm (coefficient, criticality, resonance)
    normal_form: object | None = field(default=None, repr=False)

    def as_dict(self) -> dict:
        d = {"type": self.type, "value": self.value, "accuracy": self.accuracy, "branch": self.branch,
             "period": self.period if math.isfinite(self.period) else None}
        if self.type == "HB":
            d["lyapunov_coefficient"] = self.lyapunov_coefficient
            d["criticality"] = None if self.lyapunov_coefficient is None else (
                "supercritical" if self.lyapunov_coefficient < 0 else "subcritical")
        else:
            d.update(_normal_form_fields(self))
        if self.crossings:
            d["crossings"] = self.crossings
        return d


def _normal_form_fields(sp: SpecialPoint) -> dict:
    """``criticality`` (None for folds and where no normal form was computed), the
    normal form and, for NS, the strong ``resonance`` ("1:1".."1:4" or None)."""
    nf = sp.normal_form
    d = {"criticality": None if nf is None else nf.criticality}
    if nf is not None:
        d["normal_form"] = nf.as_dict()
    if sp.type == "NS":
        d["resonance"] = None if nf is None else nf.resonance
    return d


@dataclass
class Branch:
    """A continued branch: ``kind`` "equilibrium" or "periodic", ``param`` (name),
    ``points`` (:class:`BranchPoint`, in arclength order), ``special`` points on it,
    ``stop`` why it ended, and for periodic branches ``crossings`` (per period) and
    ``plane`` (the starting orbit's section); ``values`` and ``stable`` as arrays."""

    kind: str
    param: str
    points: list[BranchPoint]
    special: list[SpecialPoint]
    stop: str
    crossings: int = 0
    plane: str | None = None

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points])

    def as_dict(self) -> dict:
        return {"kind": self.kind, "crossings": self.crossings or None, "stop": self.stop,
                "points": [p.as_dict() for p in self.points]}


# ---------------------------------------------------------------------------- problems
class _EquilibriumProblem:
    rate_residual = True

    def __init__(self, fam: Family):
        self.fam = fam
        self.n = fam.system.n

    def evaluate(self, u, lam, need_jac=True):
        p = self.fam.p_at(lam)
        sys_ = self.fam.system
        R = np.empty(self.n)
        sys_.rhs(u, p, R)
        J = np.empty((self.n, self.n))
        sys_.jac(u, p, J)
        h = self.fl * max(abs(lam), 1.0)
        Rp, Rm = np.empty(self.n), np.empty(self.n)
        sys_.rhs(u, self.fam.p_at(lam + h), Rp)
        sys_.rhs(u, self.fam.p_at(lam - h), Rm)
        return R, J, (Rp - Rm) / (2 * h), J

    def point(self, u, lam, info) -> BranchPoint:
        ev = np.linalg.eigvals(info)
        ev = ev[np.argsort(-ev.real)]
        return BranchPoint(value=float(lam), state=u.copy(), period=math.nan, amplitude=np.zeros(self.n),
                           multipliers=ev, stable=bool(np.all(ev.real < 0)))

    def tests(self, bp: BranchPoint) -> dict[str, float]:
        ev = bp.multipliers
        n = ev.size
        hb = 1.0 + 0j
        for i in range(n):
            for j in range(i + 1, n):
                hb *= ev[i] + ev[j]
        return {"HB": float(hb.real), "LP": float(np.prod(ev).real)}


class _OrbitProblem:
    def __init__(self, fam: Family, sh: _Shooting, fd_step: float, atol_ref):
        self.fam = fam
        self.sh = sh
        self.fl = fd_step
        self.atol_ref = atol_ref

    def residual(self, u, lam):
        """The shooting residual alone, from flows without the monodromy (a third of
        the cost of :meth:`evaluate`): the engine's chord iterations."""
        return self.sh.residual(u, self.fam.p_at(lam), atol_ref=self.atol_ref)

    def evaluate(self, u, lam, need_jac=True):
        p = self.fam.p_at(lam)
        segs = self.sh.flows(u, p, monodromy=True, atol_ref=self.atol_ref)
        R = self.sh.residual(u, p, segs)
        A = self.sh.jacobian(segs)
        # R_lambda one-sided against R itself: the flow with the monodromy takes other
        # steps than the one without (error control on the tangent too), but their ends
        # differ by ~1e-12 of the orbit's extent, 1e-6 of the difference at h = 1e-6,
        # below the O(h) truncation error (~1e-5 relative). R_lambda enters only the
        # Newton direction and the tangent, never the points, which solve R = 0
        h = self.fl * max(abs(lam), 1.0)
        Rp = self.sh.residual(u, self.fam.p_at(lam + h), atol_ref=self.atol_ref)
        return R, A, (Rp - R) / h, (u, p, segs, R)

    def point(self, u, lam, info) -> BranchPoint:
        _, p, segs, R = info
        o = self.sh.orbit(u, p, segs, float(np.max(np.abs(R))), (), 0)
        return BranchPoint(value=float(lam), state=o.points[0].copy(), period=o.period, amplitude=o.amplitude,
                           multipliers=o.multipliers, stable=o.stable, orbit=o)

    def rescale(self, bp: BranchPoint, su: np.ndarray) -> np.ndarray:
        return np.maximum(su, self.sh.scale(bp.orbit.extremes))

    def tests(self, bp: BranchPoint) -> dict[str, float]:
        m = bp.multipliers
        ns = 1.0 + 0j
        for i in range(m.size):
            for j in range(i + 1, m.size):
                ns *= m[i] * m[j] - 1.0
        return {"LPC": float(np.prod(m - 1.0).real), "PD": float(np.prod(m + 1.0).real), "NS": float(ns.real)}


# ---------------------------------------------------------------------------- the engine
class _Engine:
    def __init__(self, problem, su: np.ndarray, sl: float, settings: ContinuationSettings, lam_range):
        self.pb = problem
        self.su = su
        self.sl = sl
        self.st = settings
        self.lo, self.hi = min(lam_range), max(lam_range)

    def wvec(self, u, lam):
        return np.concatenate([u / self.su, [lam / self.sl]])

    def unw(self, w):
        return w[:-1] * self.su, w[-1] * self.sl

    def row_scale(self, J, Jl):
        """Residual scale per row: the state scale for orbits (residuals are states),
        |J| su for equilibria (residuals are rates: what a change of size su makes),
        |J| su + |J_lambda| sl where the problem asks for it (``parameter_scaled``: a
        row that the parameter alone moves, as the Hopf condition of a curve can)."""
        if getattr(self.pb, "rate_residual", False):
            rs = np.abs(J) @ self.su
            if getattr(self.pb, "parameter_scaled", False):
                rs = rs + np.abs(Jl) * self.sl
            return np.where(rs > 0, rs, 1.0)
        return self.su

    def scaled_jac(self, J, Jl, rs):
        # rows scaled by the residual scale, columns by su (states) and sl (parameter)
        return np.hstack([J * self.su[None, :], (Jl * self.sl)[:, None]]) / rs[:, None]

    def convert(self, w, t, su_new):
        """Re-express (w, t) in a new state scale (periodic orbits grow along a branch)."""
        r = self.su / su_new
        w = w.copy()
        t = t.copy()
        w[:-1] *= r
        t[:-1] *= r
        self.su = su_new
        return w, t / np.linalg.norm(t)

    def tangent(self, Js, prev=None):
        _, _, Vt = np.linalg.svd(Js)
        t = Vt[-1]
        if prev is not None and t @ prev < 0:
            t = -t
        return t / np.linalg.norm(t)

    def correct(self, w_pred, t, w_ref=None, sigma=0.0, chord=None, give_up=False):
        """Newton on R = 0 and t . (w - w_ref) = sigma (w_ref defaults to w_pred).

        ``chord``: the scaled Jacobian of a nearby point (the branch's last one); for a
        problem that evaluates its residual alone, chord iterations with it come first
        (:meth:`chord`) and Newton on the full evaluation finishes, so a point is
        accepted by the same test as without. ``give_up``: None as soon as three
        Newton iterations have not reduced the residual tenfold (a step along a
        branch, which the caller then shortens, rather than the remaining iterations:
        Newton converges quadratically where the branch is smooth, linearly at a
        nonsmooth point such as a grazing of the orbit). Returns (w,
        Js, info, iterations: chord and Newton steps) or None."""
        w = w_pred.copy()
        w_ref = w_pred if w_ref is None else w_ref
        its = 0
        if chord is not None:
            w, its = self.chord(w, t, w_ref, sigma, chord)
        hist = []
        for it in range(its, its + self.st.max_newton):
            u, lam = self.unw(w)
            try:
                R, J, Jl, info = self.pb.evaluate(u, lam)
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                return None  # left the family's domain or the orbit was lost: the caller shortens the step
            rs = self.row_scale(J, Jl)
            Js = self.scaled_jac(J, Jl, rs)
            Rs = R / rs
            g = t @ (w - w_ref) - sigma
            res = float(np.max(np.abs(Rs)))
            if not np.isfinite(res):
                return None
            if res < self.st.tol and abs(g) < self.st.tol:
                return w, Js, info, it
            hist.append(res)
            if give_up and len(hist) > 3 and res > 0.1 * hist[-4]:
                return None
            dw = self.newton_step(Js, t, -np.concatenate([Rs, [g]]))
            if dw is None:
                return None
            step = float(np.max(np.abs(dw)))
            if step > 0.2:
                dw *= 0.2 / step
            w = w + dw
        return None

    def newton_step(self, Js, t, rhs):
        """The Newton correction dw of the bordered system [Js; t] dw = rhs (dense), or
        None where it is singular."""
        try:
            return np.linalg.solve(np.vstack([Js, t]), rhs)
        except np.linalg.LinAlgError:
            return None

    def chord(self, w, t, w_ref, sigma, Js):
        """Quasi-Newton iterations on the residual alone, for problems that provide
        ``residual`` and whose residuals are states (row scale su): an orbit's flows
        without the monodromy. The matrix [Js; t] starts from ``Js`` and takes
        Broyden's rank-one update after each step (Dennis & Schnabel 1983, sec. 8.1;
        the row t is exact). They stop below half the tolerance, when an iteration
        contracts the residual less than twofold, or at a failed flow; returns (the
        iterate of smallest residual, steps taken), unchanged for other problems."""
        if not hasattr(self.pb, "residual") or getattr(self.pb, "rate_residual", False):
            return w, 0
        Aug = np.vstack([Js, t])
        best, prev, steps, F_old, dw = w, math.inf, 0, None, None
        for steps in range(self.st.max_newton):
            u, lam = self.unw(w)
            try:
                F = np.append(self.pb.residual(u, lam) / self.su, t @ (w - w_ref) - sigma)
            except (RuntimeError, ValueError):
                break
            res = float(np.max(np.abs(F)))
            if not res < 0.5 * prev:  # slow, diverging or not finite: Newton takes over
                break
            best, prev = w, res
            if res < 0.5 * self.st.tol:
                break
            if F_old is not None:
                Aug[:-1] += np.outer((F - F_old - Aug @ dw)[:-1], dw) / (dw @ dw)
            try:
                dw = np.linalg.solve(Aug, -F)
            except np.linalg.LinAlgError:
                break
            step = float(np.max(np.abs(dw)))
            if step > 0.2:
                dw *= 0.2 / step
            w, F_old = w + dw, F
        return best, steps

    def run(self, w0, t0, kind, index, max_points=None, stop_test=None):
        st = self.st
        ds = st.ds
        first = self.correct(w0, t0)
        if first is None:
            raise RuntimeError(f"continuation: the start point did not converge ({self.pb.__class__.__name__})")
        w, Js, info, _ = first
        t = self.tangent(Js, t0)
        u, lam = self.unw(w)
        pts = [self.pb.point(u, lam, info)]
        ws, ts = [w], [t]
        special: list[SpecialPoint] = []
        stop = "max_points"
        mp = max_points or st.max_points
        # second-order predictor where correcting costs flows: the curvature from the last
        # two tangents (None at the start and after a change of scale)
        curved, kap = hasattr(self.pb, "residual"), None
        while len(pts) < mp:
            out = None
            while out is None:
                pred = w + ds * t if kap is None else w + ds * t + (0.5 * ds * ds) * kap
                out = self.correct(pred, t, chord=Js, give_up=True)
                if out is not None and (self.tangent(out[1], t) @ t < 0.9 or
                                        np.linalg.norm(out[0] - pred) > 0.5 * ds):
                    out = None  # jumped along the branch or turned sharply: shorten the step
                if out is None:
                    ds *= 0.5
                    if ds < st.ds_min:
                        break
            if out is None:
                stop = "no convergence"
                break
            w_new, Js_new, info_new, its = out
            t_new = self.tangent(Js_new, t)
            u_new, lam_new = self.unw(w_new)
            bp = self.pb.point(u_new, lam_new, info_new)
            self.crossed(pts[-1], bp, ws[-1], ts[-1], w_new, kind, index, special)
            pts.append(bp)
            kap = (t_new - t) / ds if curved else None
            if hasattr(self.pb, "rescale"):
                su_new = self.pb.rescale(bp, self.su)
                if np.any(su_new > 1.5 * self.su):
                    w_new, t_new = self.convert(w_new, t_new, su_new)
                    Js_new = kap = None  # in the old scale: no chord, first order for the next step
            ws.append(w_new)
            ts.append(t_new)
            w, t, Js = w_new, t_new, Js_new
            if not self.lo <= lam_new <= self.hi:
                stop = "end of range"
                break
            if len(pts) > 40 and abs(pts[-1].value - pts[-40].value) < 1e-5 * (self.hi - self.lo) and \
                    float(np.linalg.norm(ws[-1] - ws[-40])) < 1e-3:
                stop = "stalled"
                break
            if stop_test is not None and stop_test(bp, special):
                stop = "stop test"
                break
            ds = min(ds * (1.6 if its <= 3 else 1.0), st.ds_max) if its <= 6 else max(ds * 0.7, st.ds_min)
        return pts, special, stop, ws, ts

    def crossed(self, pa, pb, wa, ta, wb, kind, index, special):
        """Locate each test function whose sign differs between the points pa (at wa,
        tangent ta) and pb (at wb), and append it to ``special`` unless already there
        (a test that is undefined, NaN, at either end is not crossed)."""
        fa, fb = self.pb.tests(pa), self.pb.tests(pb)
        for name in fa:
            if np.isfinite(fa[name]) and np.isfinite(fb[name]) and fa[name] != 0.0 and \
                    np.sign(fa[name]) != np.sign(fb[name]):
                sp = self.locate(name, wa, ta, wb, kind, index)
                dup = sp is not None and any(o.type == sp.type and self.gap(o, sp) <= max(
                    10 * self.st.locate_tol, 2 * o.accuracy) for o in special)
                if sp is not None and not dup:
                    special.append(sp)

    def gap(self, a, b) -> float:
        """Distance of two points (BranchPoint or SpecialPoint: ``value`` and ``state``),
        the width of a location bracket: in the parameter, or as the problem measures it
        (a curve in two parameters: in both)."""
        if hasattr(self.pb, "gap"):
            return self.pb.gap(a, b)
        return abs(a.value - b.value)

    def locate(self, name, wa, ta, wb, kind, index):
        """Illinois regula falsi on the arclength between wa and wb (module doc)."""
        sb = float(ta @ (wb - wa))
        if sb <= 0:
            return None

        def at(sig, chord=None):
            out = self.correct(wa + sig * ta, ta, w_ref=wa, sigma=sig, chord=chord)
            if out is None:
                return None
            w, Js, info, _ = out
            u, lam = self.unw(w)
            bp = self.pb.point(u, lam, info)
            return self.pb.tests(bp)[name], bp, w, Js

        A = at(0.0)
        B = None if A is None else at(sb, A[3])
        if A is None or B is None:
            return None
        sa, fa, fb = 0.0, A[0], B[0]
        side = 0
        best = A
        for _ in range(60):
            if self.gap(A[1], B[1]) < self.st.locate_tol or abs(sb - sa) < 1e-14:
                break
            sm = (sa * fb - sb * fa) / (fb - fa) if fb != fa else 0.5 * (sa + sb)
            if not sa < sm < sb:
                sm = 0.5 * (sa + sb)
            M = at(sm, A[3])
            if M is None:
                return None
            if np.sign(M[0]) == np.sign(fa):
                sa, fa, A = sm, M[0], M
                if side == -1:
                    fb *= 0.5
                side = -1
            else:
                sb, fb, B = sm, M[0], M
                if side == 1:
                    fa *= 0.5
                side = 1
        best = A if abs(A[0]) < abs(B[0]) else B
        acc = self.gap(A[1], B[1])
        bp, w, Js = best[1], best[2], best[3]
        return self.classify(name, bp, w, Js, acc, index)

    def classify(self, name, bp, w, Js, acc, index):
        t = self.tangent(Js)
        if name in ("HB", "LP"):
            ev = bp.multipliers
            if name == "HB":
                k = int(np.argmin(np.abs(ev.real) + 1e-300 * 0))
                crit = ev[np.argsort(np.abs(ev.real))[:2]]
                if np.all(np.abs(crit.imag) < 1e-12 * max(1.0, np.abs(ev).max())):
                    return None  # neutral saddle, not a Hopf point
                omega = float(np.max(np.abs(crit.imag)))
                l1 = first_lyapunov_coefficient(self.pb.fam.at(bp.value), bp.state)
                return SpecialPoint("HB", bp.value, acc, index, 2 * math.pi / omega, 0, bp.state.copy(), l1,
                                    omega, tangent=t)
            return SpecialPoint("LP", bp.value, acc, index, math.nan, 0, bp.state.copy(), tangent=t)
        m = bp.multipliers
        o = bp.orbit
        if name == "NS":
            k = int(np.argmin(np.abs(np.abs(m) - 1.0)))
            if abs(m[k].imag) < 1e-8 or abs(abs(m[k]) - 1.0) > 1e-3:
                return None  # neutral saddle of the map
        target = {"LPC": 1.0, "PD": -1.0}.get(name)
        vec = None
        if target is not None:
            evals, evecs = np.linalg.eig(o.return_map)
            k = int(np.argmin(np.abs(evals - target)))
            vec = np.real(evecs[:, k])
        nf = None
        if self.st.normal_forms:
            from brakelib.dynamics.normal_forms import orbit_normal_form

            sp = SpecialPoint(name, bp.value, acc, index, o.period, o.crossings, orbit=o)
            try:
                nf = orbit_normal_form(self.pb.fam.system, sp)
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                nf = None  # a perturbed orbit did not return to the section: no coefficient
        return SpecialPoint(name, bp.value, acc, index, o.period, o.crossings, o.points[0].copy(), orbit=o,
                            eigenvector=vec, tangent=t, normal_form=nf)


# ---------------------------------------------------------------------------- equilibria
def _state_scale(x: np.ndarray, floor: float) -> np.ndarray:
    s = np.abs(np.asarray(x, dtype=float))
    return np.maximum(s, floor)


def continue_equilibria(base, param, lam_range, *, x0=None, settings: ContinuationSettings | None = None) -> Branch:
    """Continue an equilibrium of ``base`` in ``param`` over ``lam_range`` = (A, B).

    Pseudo-arclength continuation from A towards B; Hopf ("HB", with the first
    Lyapunov coefficient) and fold ("LP") points are located to ``settings.locate_tol``.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param : str or int
        The continued parameter: a name the system defines (:meth:`System.vary`; the
        brake's: any Params field, "damping", "p", "theta_deg") or an index into ``p``.
    lam_range : (float, float)
        (A, B), in the parameter's unit: start and end.
    x0 : array_like, optional
        The equilibrium at A (default: the system's known equilibrium there, else its
        start state).
    settings : ContinuationSettings, optional
        Step control and location tolerances.

    Returns
    -------
    Branch
        The points (parameter value, state, stability) and the special points found.

    Raises
    ------
    ValueError
        For a range that is not two different finite values, or an unknown parameter.

    See Also
    --------
    analyse : equilibria, cycles and their special points in one call.
    continue_orbits : the periodic orbits born at a Hopf point.
    """
    st = settings or ContinuationSettings()
    fam = family(base, param)
    A, B = (float(v) for v in lam_range)
    if not (math.isfinite(A) and math.isfinite(B)) or A == B:
        raise ValueError(f"range={lam_range!r}: two different finite values")
    sys_a = fam.whole(A)
    x = np.array(x0 if x0 is not None else (sys_a.equilibrium if sys_a.equilibrium is not None else sys_a.y0),
                 dtype=float)
    pb = _EquilibriumProblem(fam)
    pb.fl = st.fd_step
    scale = max(float(np.max(np.abs(x))), 1e-300) if np.any(x) else 1.0
    su = _state_scale(x, 1e-3 * scale)
    sl = abs(B - A)
    eng = _Engine(pb, su, sl, ContinuationSettings(**{**st.__dict__}), (A, B))
    d = 1.0 if B > A else -1.0
    w0 = eng.wvec(x, A)
    t0 = np.zeros(w0.size)
    t0[-1] = d
    pts, special, stop, _, _ = eng.run(w0, t0, "equilibrium", 0)
    return Branch("equilibrium", fam.name, pts, special, stop)


def first_lyapunov_coefficient(system, x, h: float | None = None) -> float:
    """First Lyapunov coefficient l1 of the Hopf point of ``system`` at the
    equilibrium ``x`` (Kuznetsov 2004, eq. 3.20): l1 < 0 supercritical (a stable
    cycle is born), l1 > 0 subcritical. Normalisation <q, q> = 1, <p, q> = 1, so
    l1 is in the units of 1 / (time x state^2) of that eigenvector; its sign is
    invariant. B and C by central differences of the analytical Jacobian with step
    ``h`` (default 1e-4 of the system's :attr:`~brakelib.dynamics.system.System.scale`,
    else of max(1, |x|))."""
    sys_ = as_system(system)
    n = sys_.n
    x = np.asarray(x, dtype=float)
    p = sys_.p

    def J(y):
        M = np.empty((n, n))
        sys_.jac(np.ascontiguousarray(y, dtype=float), p, M)
        return M

    A = J(x)
    ev, V = np.linalg.eig(A)
    k = int(np.argmin(np.abs(ev.real) - 1e-300 + np.where(ev.imag > 0, 0.0, np.inf)))
    omega = ev[k].imag
    if not omega > 0:
        raise ValueError("no complex pair of eigenvalues at this point: not a Hopf point")
    q = V[:, k] / np.linalg.norm(V[:, k])
    evT, W = np.linalg.eig(A.T)
    j = int(np.argmin(np.abs(evT - np.conj(ev[k]))))
    pv = W[:, j]
    pv = pv / np.conj(np.vdot(pv, q))
    if h is None:
        scale = sys_.scale if sys_.scale is not None else max(1.0, float(np.max(np.abs(x))))
        h = 1e-4 * scale

    def dJ(v):  # directional derivative of J along real v
        return (J(x + h * v) - J(x - h * v)) / (2 * h)

    def d2J(v, w):  # mixed second derivative of J along real v, w
        return (J(x + h * v + h * w) - J(x + h * v - h * w) - J(x - h * v + h * w) + J(x - h * v - h * w)) / (4 * h * h)

    def B(a, b):
        return (dJ(b.real) + 1j * dJ(b.imag)) @ a

    def C(a, b, c):
        M = (d2J(b.real, c.real) - d2J(b.imag, c.imag)) + 1j * (d2J(b.real, c.imag) + d2J(b.imag, c.real))
        return M @ a

    qb = np.conj(q)
    t1 = np.vdot(pv, C(q, q, qb))
    t2 = np.vdot(pv, B(q, np.linalg.solve(A, B(q, qb))))
    t3 = np.vdot(pv, B(qb, np.linalg.solve(2j * omega * np.eye(n) - A, B(q, q))))
    return float((t1 - 2 * t2 + t3).real / (2 * omega))


# ---------------------------------------------------------------------------- periodic orbits
def _orbit_problem(fam, orbit: PeriodicOrbit, st: ContinuationSettings, S=None):
    sh = _Shooting(fam.system, orbit.index, orbit.value, orbit.direction, orbit.crossings,
                   orbit.points.shape[0] if S is None else S, st.orbit)
    return _OrbitProblem(fam, sh, st.fd_step, orbit.points[0]), sh


def _orbit_engine(fam, orbit, st, lam_range, S=None):
    pb, sh = _orbit_problem(fam, orbit, st, S)
    su = sh.scale(orbit.extremes)
    lo, hi = min(lam_range), max(lam_range)
    return _Engine(pb, su, hi - lo, st, (lo, hi)), sh


#: :func:`continue_orbits`' keyword shortcuts and their defaults
_BRANCH_PLAIN = {"direction": 1, "max_points": None, "stop_test": None, "resections": 3}


def continue_orbits(base, param, lam_range, orbit: PeriodicOrbit, value: float, *,
                    settings: ContinuationSettings | None = None, method: str = "shooting", **options) -> Branch:
    """Continue a periodic orbit in one parameter, locating its bifurcations.

    Continues ``orbit`` (computed at ``param`` = ``value``) within ``lam_range``,
    towards increasing (``direction`` +1) or decreasing parameter, by
    pseudo-arclength continuation of the multiple-shooting equations. Locates folds
    of cycles (LPC), period doublings (PD) and Neimark-Sacker points (NS) to
    ``settings.locate_tol`` in the parameter. Where the branch stalls or is lost at
    a tangency with its section, the orbit is moved to a transversal section
    (:func:`brakelib.dynamics.orbits.resection`, at most ``resections`` times) and
    the branch goes on; its crossings then count on the new plane
    (``BranchPoint.orbit`` holds each point's section).

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param : str or int
        The continued parameter: a name the system defines or an index into ``p``
        (see :func:`family`).
    lam_range : (float, float)
        The parameter range the branch stays in, in the parameter's unit.
    orbit : PeriodicOrbit
        The starting orbit (:func:`brakelib.dynamics.orbits.periodic_orbit`,
        :func:`hopf_orbit`).
    value : float
        The parameter value at which ``orbit`` was computed.
    settings : ContinuationSettings, optional
        Step control and location tolerances.
    method : {"shooting", "collocation"}
        Multiple shooting on the section, or orthogonal collocation
        (:mod:`brakelib.dynamics.collocation`; ``orbit`` may then be a
        :class:`~brakelib.dynamics.collocation.CollocationOrbit`, whose mesh the
        branch keeps, redistributed every ``ADAPT_EVERY`` steps; a shooting orbit is
        converged with ``BRANCH_SETTINGS`` first): every multiplier resolved, the
        points' ``orbit`` collocation orbits, no re-sectioning, ``resections``
        unused, no normal forms.
    **options
        ``direction`` ({1, -1}: start towards increasing or decreasing parameter;
        default 1), ``max_points`` (points on the branch, default
        ``settings.max_points``), ``stop_test`` (a callable (point, special points so
        far) -> bool: stop the branch when True), ``resections`` (how many times the
        orbit may be moved to a new section; default 3).

    Returns
    -------
    Branch
        ``kind`` "periodic": the points (parameter value, period, amplitude,
        multipliers, stability, orbit), the special points and why it stopped.

    Raises
    ------
    ValueError
        An unknown parameter (:func:`family`) or method.
    TypeError
        An unknown keyword.

    See Also
    --------
    continue_equilibria, hopf_orbit, period_doubling_cascade, analyse
    """
    _, kw = take_options("continue_orbits", options, plain=_BRANCH_PLAIN, solver_fields=())
    direction, max_points, stop_test = kw["direction"], kw["max_points"], kw["stop_test"]
    if method not in ("shooting", "collocation"):
        raise ValueError(f"method={method!r}: must be 'shooting' or 'collocation'")
    if method == "collocation":
        from brakelib.dynamics.collocation import _continue_branch

        return _continue_branch(base, param, lam_range, orbit, value, direction, settings, max_points, stop_test)
    return _continue_orbits(base, param, lam_range, orbit, value, direction, settings, max_points, stop_test,
                            kw["resections"])


def _continue_orbits(base, param, lam_range, orbit, value, direction, settings, max_points, stop_test, resections,
                     tangent=None, index: int = 0) -> Branch:
    """:func:`continue_orbits`, started along ``tangent`` (scaled unknowns, instead of
    ``direction``: :func:`period_doubling_cascade` leaves a doubling along the
    doubled branch) and recording ``index`` as the branch index of its special points."""
    st = settings or ContinuationSettings()
    fam = family(base, param)
    eng, sh = _orbit_engine(fam, orbit, st, lam_range)
    u0 = orbit.points[:, sh.keep].ravel()
    w0 = eng.wvec(u0, float(value))
    if tangent is None:
        t0 = np.zeros(w0.size)
        t0[-1] = 1.0 if direction > 0 else -1.0
    else:
        t0 = tangent
    pts, special, stop, _, ts = eng.run(w0, t0, "periodic", index, max_points=max_points, stop_test=stop_test)
    name = orbit.plane
    br = Branch("periodic", fam.name, pts, special, stop, crossings=orbit.crossings, plane=name)
    budget = (max_points or st.max_points) - len(pts)
    if resections > 0 and stop in ("stalled", "no convergence") and budget > 2:
        # a section tangency (or the lost orbit) stopped the branch: re-section the last
        # orbit and go on in the same direction, as one branch
        last = pts[-1]
        try:
            o2 = resection(fam.at(last.value), last.orbit, settings=st.orbit)
        except RuntimeError:
            return br
        d = 1 if ts[-1][-1] >= 0 else -1
        rest = _continue_orbits(base, param, lam_range, o2, last.value, d, st, budget, stop_test, resections - 1,
                                index=index)
        br = Branch("periodic", fam.name, pts + rest.points[1:], special + rest.special, rest.stop,
                    crossings=orbit.crossings, plane=name)
    return br


def hopf_orbit(base, param, hb: SpecialPoint, plane, *, settings: ContinuationSettings | None = None,
               lam_range=None) -> tuple[PeriodicOrbit, float]:
    """Branch switching at a Hopf point: the small cycle born there.

    The cycle near ``hb`` from the normal form (radius sqrt(-mu / (omega l1)) along
    the critical eigenvector, on the side where it exists), converged by Newton on
    the section ``plane`` through the equilibrium. Parameter offsets of 1e-3 down to
    1e-7 (then 1e-2) of the span are tried on both sides.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param : str or int
        The continued parameter (see :func:`family`).
    hb : SpecialPoint
        A located Hopf point (``type`` "HB", with ``state`` and
        ``lyapunov_coefficient``), e.g. from :func:`continue_equilibria`.
    plane : str or int
        The section coordinate (name or index); the plane passes through the
        equilibrium.
    settings : ContinuationSettings, optional
        Its ``orbit`` settings drive the Newton iterations.
    lam_range : (float, float), optional
        The continuation range; its width sets the parameter offsets (default
        max(|hb.value|, 1)).

    Returns
    -------
    orbit : PeriodicOrbit
        The small cycle.
    value : float
        The parameter value it was computed at.

    Raises
    ------
    ValueError
        ``hb`` without a (nonzero) first Lyapunov coefficient, or an unknown
        parameter or plane.
    RuntimeError
        No cycle converged next to the Hopf point.

    See Also
    --------
    continue_orbits : continue the cycle from there.
    first_lyapunov_coefficient
    """
    st = settings or ContinuationSettings()
    fam = family(base, param)
    k, _ = fam.system.plane_index(plane)
    x = hb.state
    if hb.lyapunov_coefficient is None or hb.lyapunov_coefficient == 0:
        raise ValueError("the Hopf point has no first Lyapunov coefficient: degenerate")
    span = (abs(lam_range[1] - lam_range[0]) if lam_range is not None else max(abs(hb.value), 1.0))
    last = None
    for frac in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-2):
        dl = frac * span
        for sgn in (1.0, -1.0):
            lam = hb.value + sgn * dl
            sys_l = fam.at(lam)
            n = sys_l.n
            Jm = np.empty((n, n))
            sys_l.jac(x, sys_l.p, Jm)
            ev, V = np.linalg.eig(Jm)
            i = int(np.argmin(np.abs(ev.real) + np.where(ev.imag > 0, 0.0, np.inf)))
            mu, om = ev[i].real, ev[i].imag
            if mu / hb.lyapunov_coefficient >= 0:
                continue  # no cycle on this side
            q = V[:, i] / np.linalg.norm(V[:, i])
            r = math.sqrt(-mu / (om * hb.lyapunov_coefficient))
            phi = -math.pi / 2 - np.angle(q[k])
            guess = x + 2 * r * np.real(q * np.exp(1j * phi))
            try:
                o = periodic_orbit(sys_l, guess, k, float(x[k]), 1, 1, settings=st.orbit)
            except RuntimeError as e:
                last = e
                continue
            if np.max(o.amplitude) > 1e-6 * max(np.max(np.abs(x)), 1e-300):
                return o, lam
    raise RuntimeError(f"hopf_orbit: no cycle converged next to the Hopf point at {hb.value:.8g} ({last})")


def _switch_pd(fam, sp: SpecialPoint, st: ContinuationSettings, lam_range, eps=(0.03, 0.1, 0.01, 0.3)):
    """Branch switching at a period doubling: points [x_i + e v_i, x_i - e v_i] on
    the doubled orbit's 2S segments, corrected orthogonally to the switching
    direction. Returns (orbit, value, tangent) on the doubled branch."""
    o = sp.orbit
    fam_sys = fam.at(sp.value)
    sh1 = _Shooting(fam.system, o.index, o.value, o.direction, o.crossings, o.points.shape[0], st.orbit)
    segs = sh1.flows(o.points[:, sh1.keep].ravel(), fam_sys.p, monodromy=True, atol_ref=o.points[0])
    from brakelib.dynamics.orbits import reduced_map

    v = [sp.eigenvector]
    for s_ in segs[:-1]:
        v.append(reduced_map(s_, o.index) @ v[-1])
    V = np.array(v)
    S = o.points.shape[0]
    dbl = PeriodicOrbit(points=np.vstack([o.points, o.points]), index=o.index, plane=o.plane, value=o.value,
                        direction=o.direction, crossings=2 * o.crossings, period=2 * o.period,
                        segment_times=np.concatenate([o.segment_times] * 2), multipliers=o.multipliers ** 2,
                        floquet=o.floquet, monodromy=o.monodromy, extremes=o.extremes)
    eng, sh2 = _orbit_engine(fam, dbl, st, lam_range, S=2 * S)
    u_star = dbl.points[:, sh2.keep].ravel()
    dv = np.concatenate([V, -V]).ravel()
    w_star = eng.wvec(u_star, sp.value)
    dvs = np.concatenate([dv / eng.su, [0.0]])
    dvs /= np.linalg.norm(dvs)
    for e in eps:
        out = eng.correct(w_star + e * dvs, dvs)
        if out is None:
            continue
        w, Js, info, _ = out
        u, lam = eng.unw(w)
        X = sh2.full(u)
        sep = np.max(np.abs(X[:S] - X[S:])[:, sh2.keep] / eng.su[:3 if False else len(sh2.keep)][None, :])
        if sep < 1e-4:
            continue  # fell back onto the single orbit
        t = eng.tangent(Js)
        # orient away from the period-doubling point
        if t @ (w - w_star) < 0:
            t = -t
        bp = eng.pb.point(u, lam, info)
        return bp.orbit, float(lam), t
    raise RuntimeError(f"period-doubling branch switching failed at {sp.value:.8g}")


#: :func:`period_doubling_cascade`'s keyword shortcuts and their defaults
_CASCADE_PLAIN = {"max_doublings": 6, "max_points": 800, "max_crossings": 128, "direction": 1}


def period_doubling_cascade(base, param, lam_range, orbit: PeriodicOrbit, value: float, *,
                            settings: ContinuationSettings | None = None, **options):
    """Follow a cycle through its cascade of period doublings by branch switching.

    Follows ``orbit`` (towards increasing ``param`` for ``direction`` +1) to its first
    period doubling, switches onto the doubled orbit, and repeats (each doubled
    branch is followed through its folds, in whichever direction it leaves the
    point) as far as the Newton iterations converge. Each doubling continues with
    half the previous step (the cascade compresses by ~4.67 in the parameter, less
    in the scaled arclength, where the doubled orbit's extent counts too).

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param : str or int
        The continued parameter (see :func:`family`).
    lam_range : (float, float)
        The parameter range, in the parameter's unit.
    orbit : PeriodicOrbit
        The starting cycle, computed at ``value``.
    value : float
        Its parameter value.
    settings : ContinuationSettings, optional
        Step control and location tolerances (of the first branch).
    **options
        ``max_doublings`` (doublings to switch onto at most, default 6),
        ``max_points`` (points per branch, default 800), ``max_crossings`` (no
        switch onto an orbit of more section crossings per period than this,
        default 128), ``direction`` ({1, -1}: start towards increasing or
        decreasing parameter, default 1).

    Returns
    -------
    branches : list of Branch
        The periodic branch of each period (1, 2, 4, ... crossings).
    pds : list of SpecialPoint
        The period-doubling points, in order (for :func:`feigenbaum_ratios`).

    Raises
    ------
    ValueError
        An unknown parameter (:func:`family`).
    TypeError
        An unknown keyword.

    See Also
    --------
    feigenbaum_ratios, continue_orbits, analyse
    """
    _, kw = take_options("period_doubling_cascade", options, plain=_CASCADE_PLAIN, solver_fields=())
    max_doublings, max_points, max_crossings, direction = (kw["max_doublings"], kw["max_points"],
                                                           kw["max_crossings"], kw["direction"])
    st = settings or ContinuationSettings()
    fam = family(base, param)
    branches, pds = [], []
    cur, lam0, tang = orbit, float(value), None
    for k in range(max_doublings + 1):
        def new_pd(s):
            return s.type == "PD" and (not pds or abs(s.value - pds[-1].value) > 1e-6)

        def stop_test(bp, special):
            return any(new_pd(s) for s in special)

        br = _continue_orbits(base, param, lam_range, cur, lam0, direction, st, max_points, stop_test, 3,
                              tangent=tang, index=k)
        branches.append(br)
        pd = [s for s in br.special if new_pd(s)]
        if not pd:
            break
        pds.append(pd[0])
        if cur.crossings * 2 > max_crossings or k == max_doublings:
            break
        try:
            cur, lam0, tang = _switch_pd(fam, pd[0], st, lam_range)
        except RuntimeError:
            break
        # a shorter step for each doubling: the cascade compresses by ~4.67
        st = ContinuationSettings(**{**st.__dict__, "ds": max(st.ds / 2, st.ds_min),
                                     "ds_max": max(st.ds_max / 2, st.ds_min)})
    return branches, pds


def feigenbaum_ratios(values) -> list[float]:
    """Feigenbaum ratios delta_k = (p_k - p_(k-1)) / (p_(k+1) - p_k) of successive period doublings.

    They tend to :data:`FEIGENBAUM_DELTA` = 4.6692... along a cascade.

    Parameters
    ----------
    values : array_like
        The parameter values p_1, p_2, ... of successive period doublings.

    Returns
    -------
    list of float
        delta_1 .. delta_(N-2) (empty for fewer than three values).

    See Also
    --------
    period_doubling_cascade

    Examples
    --------
    The logistic map's first doublings, r = 3, 3.449490, 3.544090, 3.564407:

    >>> [round(d, 3) for d in feigenbaum_ratios([3.0, 3.449490, 3.544090, 3.564407])]
    [4.751, 4.656]
    """
    v = np.asarray(values, dtype=float)
    return [float((v[i] - v[i - 1]) / (v[i + 1] - v[i])) for i in range(1, v.size - 1)]


# ---------------------------------------------------------------------------- two parameters
@dataclass(frozen=True)
class TwoParameterCurve:
    """A curve of codimension-one points in (``outer`` = ``outer_values``, ``param``
    = ``values``): the ``type`` ("HB" or "PD") located at each outer value, NaN where
    none was found in the range."""

    type: str
    outer: str
    param: str
    outer_values: np.ndarray
    values: np.ndarray
    accuracy: np.ndarray


def two_parameter_curve(base, outer: str, outer_values, param: str, lam_range, kind: str = "HB", *,
                        settings: ContinuationSettings | None = None, **options) -> TwoParameterCurve:
    """A curve of codimension-one points in two parameters (outer, param).

    The Hopf curve (``kind`` "HB") or the first period-doubling curve ("PD"; also
    "NS", "LPC": the first point of that type on the cycles) of ``base`` in the
    plane (``outer``, ``param``): for each outer value the first such point of
    ``param`` in ``lam_range``, each located to ``locate_tol`` (HB: by
    :func:`continue_equilibria`; the others by :func:`analyse` with
    ``max_doublings=0``). NaN where there is none in the range or the branch is
    lost (a RuntimeError or ValueError at that outer value). A simulated cycle
    (``start`` "orbit") is followed upwards from ``at`` for "PD" and "NS", the way
    its cascade runs, and downwards too only for "LPC" (its fold lies below): the
    first doubling of the large cycle is where the cycle that the simulation
    settles on loses stability as ``param`` grows, not a doubling of the unstable
    branch beyond its fold.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    outer : str
        The outer parameter (e.g. "theta_deg", deg, or "p", psi), set through
        :func:`brakelib.dynamics.bifurcation.param_setter`.
    outer_values : array_like
        Its values.
    param : str
        The continued parameter (see :func:`family`).
    lam_range : (float, float)
        Its range, in its unit.
    kind : {"HB", "PD", "NS", "LPC"}
        The type of point.
    settings : ContinuationSettings, optional
        Step control and location tolerances.
    **options
        ``plane`` (the section of the cycles, not HB; default "v_a"), ``start``,
        ``at``, ``approach_from`` (which cycle is followed, see :func:`analyse`:
        the Hopf cycle, or a simulated one; not HB), ``progress`` (a callable
        given a message per outer value).

    Returns
    -------
    TwoParameterCurve
        ``type``, ``outer``, ``param``, ``outer_values``, and per outer value the
        located ``values`` and their ``accuracy`` (NaN where none).

    Raises
    ------
    ValueError
        An unknown ``kind``.
    TypeError
        An unknown keyword.

    See Also
    --------
    continue_equilibria, analyse
    """
    _, kw = take_options("two_parameter_curve", options, solver_fields=(),
                         plain={k: _ANALYSE_PLAIN[k] for k in ("plane", "start", "at", "approach_from", "progress")})
    progress = kw.pop("progress")
    if kind not in ("HB", "PD", "NS", "LPC"):
        raise ValueError(f"kind={kind!r}: must be 'HB', 'PD', 'NS' or 'LPC'")
    setter = param_setter(outer)
    out_v = np.asarray(outer_values, dtype=float)
    vals, accs = np.full(out_v.size, np.nan), np.full(out_v.size, np.nan)
    for i, ov in enumerate(out_v):
        b = setter(base, float(ov))
        if progress:
            progress(f"{outer} = {ov:g}")
        try:
            if kind == "HB":
                eq = continue_equilibria(b, param, lam_range, settings=settings)
                sp = [s for s in eq.special if s.type == "HB"]
            else:
                res = analyse(b, param, lam_range, max_doublings=0, downwards=kind == "LPC", settings=settings, **kw)
                sp = [s for s in res.special if s.type == kind]
        except (RuntimeError, ValueError):
            continue
        if sp:
            vals[i], accs[i] = sp[0].value, sp[0].accuracy
    return TwoParameterCurve(kind, outer, param, out_v, vals, accs)


# ---------------------------------------------------------------------------- one call
@dataclass(frozen=True)
class ContinuationResult:
    """Every branch computed by :func:`analyse`, their special points (``branch``
    indexes ``branches``) and the Feigenbaum ratios of the longest cascade."""

    param: str
    branches: list[Branch]
    special: list[SpecialPoint]
    feigenbaum: list[float]
    cascade: list[SpecialPoint]

    def as_dict(self) -> dict:
        """The JSON schema of ``brakelib continue``."""
        return {"param": self.param, "branches": [b.as_dict() for b in self.branches],
                "special": [s.as_dict() for s in self.special], "feigenbaum": self.feigenbaum,
                "cascade": [s.value for s in self.cascade], "feigenbaum_limit": FEIGENBAUM_DELTA}


def _reindex(sp: SpecialPoint, i: int) -> SpecialPoint:
    from dataclasses import replace

    return replace(sp, branch=i)


def _simulated_orbit(fam, v: float, plane, y0, approach_from, approach_steps: int, st, say):
    """The cycle a simulation settles on at parameter ``v`` (swept there from
    ``approach_from`` in ``approach_steps`` steps, each 100 time scales, where given),
    converged by shooting on ``plane`` through the equilibrium."""
    sys_v = fam.whole(v)
    k, _ = sys_v.plane_index(plane)
    pv = float(sys_v.equilibrium[k]) if sys_v.equilibrium is not None else None
    if approach_from is not None:
        from brakelib.dynamics.poincare import poincare_section

        for a in np.linspace(float(approach_from), v, int(approach_steps) + 1)[:-1]:
            say(f"  approaching: {fam.name} = {a:.6g}")
            sys_a = fam.whole(float(a))
            y0 = poincare_section(sys_a, k, pv, 1, t_transient=100.0 * sys_a.time_scale, n_points=1,
                                  y0=y0).final_state
    return orbit_from_simulation(sys_v, plane, pv, 1, y0=y0, settings=st.orbit)


def _cascade_proper(cascade: list) -> list:
    """The longest run of doublings at the end of ``cascade`` that advance in one
    direction (a subcritical doubling whose doubled branch turns back at a fold
    precedes it)."""
    vals = [s.value for s in cascade]
    i0 = 0
    if len(vals) >= 2:
        sgn = np.sign(vals[-1] - vals[-2])
        i0 = len(vals) - 2
        while i0 > 0 and np.sign(vals[i0] - vals[i0 - 1]) == sgn:
            i0 -= 1
    return cascade[i0:]


#: :func:`analyse`'s keyword shortcuts and their defaults
_ANALYSE_PLAIN = {"start": "hopf", "at": None, "plane": "v_a", "max_doublings": 6, "y0": None, "approach_from": None,
                  "approach_steps": 4, "downwards": True, "progress": None}


def analyse(base, param, lam_range, *, settings: ContinuationSettings | None = None, method: str = "shooting",
            **options) -> ContinuationResult:
    """Equilibria over ``lam_range`` with their Hopf points, then periodic orbits
    started at each Hopf point (``start`` "hopf") or from a simulated orbit at
    ``at`` (``start`` "orbit", from ``y0``, default the system's start state; with
    ``approach_from`` the simulation first visits ``approach_steps`` values from
    there to ``at``, 100 time scales each, as a brute-force sweep does, which carries
    it onto the attractor that the sweep follows, e.g. the large cycle),
    continued both ways with their folds and period doublings (a simulated orbit
    downwards only with ``downwards``: its folds below ``at``), and the cascade of
    period doublings followed by branch switching (at most ``max_doublings``). With
    ``method`` "collocation" the cycles are continued by collocation
    (:func:`continue_orbits`), each start cycle as one branch with its special
    points, without branch switching (``max_doublings`` is not used).

    ``settings`` is the :class:`ContinuationSettings`; ``**options`` are ``start``
    (default "hopf"), ``at``, ``plane`` (the cycles' section, default "v_a"),
    ``max_doublings`` (default 6), ``y0``, ``approach_from``, ``approach_steps``
    (default 4), ``downwards`` (default True) and ``progress`` (a callable given a
    message per stage); an unknown keyword is a TypeError."""
    _, kw = take_options("analyse", options, plain=_ANALYSE_PLAIN, solver_fields=())
    start, at, plane, y0, say = kw["start"], kw["at"], kw["plane"], kw["y0"], kw["progress"] or (lambda msg: None)
    if start not in ("hopf", "orbit"):
        raise ValueError(f"start={start!r}: must be 'hopf' or 'orbit'")
    if method not in ("shooting", "collocation"):
        raise ValueError(f"method={method!r}: must be 'shooting' or 'collocation'")
    st = settings or ContinuationSettings()
    lo, hi = (float(v) for v in lam_range)
    if not lo < hi:
        raise ValueError(f"range=({lo}, {hi}): must satisfy A < B")
    fam = family(base, param)
    branches: list[Branch] = []
    special: list[SpecialPoint] = []
    cascade: list[SpecialPoint] = []

    def add(br: Branch):
        i = len(branches)
        branches.append(br)
        special.extend(_reindex(s, i) for s in br.special)

    say(f"equilibria over {param} in [{lo:g}, {hi:g}]")
    eq = continue_equilibria(base, param, (lo, hi), settings=st)
    add(eq)
    starts = []
    if start == "hopf":
        for hb in [s for s in eq.special if s.type == "HB"]:
            say(f"Hopf point at {param} = {hb.value:.8g}: switching onto the cycle")
            o, lam = hopf_orbit(base, param, hb, plane, settings=st, lam_range=(lo, hi))
            starts.append((o, lam, 1 if lam > hb.value else -1))
    else:
        v = lo if at is None else float(at)
        say(f"simulating at {param} = {v:.8g}")
        o = _simulated_orbit(fam, v, plane, y0, kw["approach_from"], kw["approach_steps"], st, say)
        starts.append((o, v, 1))
        if kw["downwards"]:
            say(f"continuing the simulated orbit ({o.crossings} crossing(s)) downwards")
            add(continue_orbits(base, param, (lo, hi), o, v, direction=-1, settings=st, method=method))
    for o, lam, d in starts:
        if method == "collocation":
            say(f"following the cycle from {param} = {lam:.8g} by collocation")
            add(continue_orbits(base, param, (lo, hi), o, lam, direction=d, settings=st, method=method))
            continue
        say(f"following the cycle from {param} = {lam:.8g} and its period doublings")
        brs, pds = period_doubling_cascade(base, param, (lo, hi), o, lam, max_doublings=kw["max_doublings"],
                                           settings=st, direction=d)
        for br in brs:
            add(br)
        if len(pds) > len(cascade):
            cascade = pds
        say(f"  {len(pds)} period doubling(s)")
    cascade = _cascade_proper(cascade)
    return ContinuationResult(param=fam.name, branches=branches, special=special,
                              feigenbaum=feigenbaum_ratios([s.value for s in cascade]), cascade=cascade)
