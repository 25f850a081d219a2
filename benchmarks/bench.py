"""Benchmarks of the Lyapunov kernels (issue 3 item 7, issue 9 item 6, issue 17 items 1 and 4). Run:
    make bench            (installs the peers of benchmarks/requirements.txt, then runs this)
    make bench ARGS=--quick
Writes benchmarks/RESULTS.md (every target side by side, met / not met). C
reference: benchmarks/lyap.c built with gcc -O3 -march=native into benchmarks/build/.
Peers run in the same process (benchmarks/peers.py): LSODA (numbalsoda), CVODE BDF
(scikit-sundae) and pynamicalsys. Takes ~10 minutes on 2 cores (--quick: ~3 minutes).
"""
from __future__ import annotations

import functools
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from brakelib import integrate as I  # noqa: E402
from brakelib import lyapunov as L  # noqa: E402
from brakelib import model, presets  # noqa: E402
from brakelib.dynamics.sweep import sweep  # noqa: E402

import peers  # noqa: E402  (benchmarks/peers.py)

# -ffp-contract=off: gcc's default fuses a*b+c into FMA instructions, LLVM (numba
# without fastmath) does not; with it off the C loop does the same arithmetic as
# numba and the final states agree bit for bit. The FMA build is timed for reference.
CFLAGS = ["-O3", "-march=native", "-ffp-contract=off"]
CFLAGS_FMA = ["-O3", "-march=native"]


@njit(cache=True)
def _loop(z, p, h, nsteps, ws, J):
    for _ in range(nsteps):
        I.advance(model.rhs, model.jac, 4, 4, z, p, h, I.RK4, 0.0, 0.0, 0.0, ws, J)


def numba_ns_per_step(p, nsteps):
    prm = model.pack(p)
    z = np.zeros(20)
    z[:4] = model.initial_state(p)
    z[4::5] = 1.0
    ws, J = I.new_workspace(4, 4)
    I.init_workspace(model.rhs, model.jac, 4, 4, z, prm, ws, J)
    _loop(z, prm, 1e-4, 10, ws, J)
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        _loop(z, prm, 1e-4, nsteps, ws, J)
        best = min(best, (time.perf_counter() - t) / nsteps * 1e9)
    return best


def c_ns_per_step(p, nsteps, flags=CFLAGS, name="lyap"):
    """Best of 3 C runs: (ns per step, final state after nsteps from the same start)."""
    build = HERE / "build"
    build.mkdir(exist_ok=True)
    exe = build / name
    subprocess.run(["gcc", *flags, "-o", str(exe), str(HERE / "lyap.c"), "-lm"], check=True)
    args = [repr(float(x)) for x in model.pack(p)] + [repr(float(x)) for x in model.initial_state(p)]
    best = math.inf
    for _ in range(3):
        out = subprocess.run([str(exe), "4", str(nsteps), "1e-4", *args], check=True, capture_output=True, text=True)
        v = out.stdout.split()
        best = min(best, float(v[0]))
    return best, np.array([float(x) for x in v[1:]])


def numba_final_state(p, nsteps):
    prm = model.pack(p)
    z = np.zeros(20)
    z[:4] = model.initial_state(p)
    z[4::5] = 1.0
    ws, J = I.new_workspace(4, 4)
    I.init_workspace(model.rhs, model.jac, 4, 4, z, prm, ws, J)
    _loop(z, prm, 1e-4, nsteps, ws, J)
    return z[:4].copy()


# ---------------------------------------------------------------- solve_ivp comparisons
# solve_ivp gets one of two right-hand sides:
#   "python": a Python closure that calls the numba-compiled model.rhs / model.jac
#             from Python and assembles dz/dt with numpy (concatenate, J @ Q);
#   "numba":  a numba-compiled f(t, z, p) returning a new array (brakelib's own
#             deriv inside), called from Python through a lambda; the best case
#             for solve_ivp, whose per-call cost is then its own Python overhead.
@njit(cache=True)
def _ivp_tangent(t, z, p):
    out = np.empty(20)
    J = np.empty((4, 4))
    I.deriv(model.rhs, model.jac, 4, 4, z, p, out, J)
    return out


@njit(cache=True)
def _ivp_state(t, y, p):
    out = np.empty(4)
    model.rhs(y, p, out)
    return out


def _ivp_tangent_python(prm):
    out = np.empty(4)
    J = np.empty((4, 4))

    def f(t, z):
        model.rhs(z[:4], prm, out)
        model.jac(z[:4], prm, J)
        return np.concatenate([out, (J @ z[4:].reshape(4, 4)).ravel()])

    return f


def solve_ivp_spectrum(p, y0, window, seg, kind, method="DOP853", rtol=1e-8, atol=1e-10):
    """Finite-time spectrum over ``window`` s from y0 (Q = I) with solve_ivp: QR every
    ``seg`` s (seg must resolve the fastest contraction, |lambda_4| ~ 830 1/s: e^(-830
    seg) must stay well above rounding, so seg ~ 0.01 s; a 1 s segment loses lambda_3,4).
    Returns (exponents, wall s, accepted steps, nfev)."""
    from scipy.integrate import solve_ivp

    prm = model.pack(p)
    f = _ivp_tangent_python(prm) if kind == "python" else (lambda t, z: _ivp_tangent(t, z, prm))
    f(0.0, np.concatenate([y0, np.eye(4).ravel()]))
    z = np.concatenate([y0, np.eye(4).ravel()])
    nseg = int(round(window / seg))
    logs = np.zeros(4)
    steps = nfev = 0
    t0 = time.perf_counter()
    for _ in range(nseg):
        sol = solve_ivp(f, (0.0, seg), z, method=method, rtol=rtol, atol=atol)
        steps += sol.t.size - 1
        nfev += sol.nfev
        z = sol.y[:, -1].copy()
        q, r = np.linalg.qr(z[4:].reshape(4, 4))
        logs += np.log(np.abs(np.diag(r)))
        z[4:] = (q * np.sign(np.diag(r))).ravel()
    return logs / (nseg * seg), time.perf_counter() - t0, steps, nfev


@njit(cache=True)
def _dopri_tangent(z, p, t_end, h0, rtol, atol, ws, J, logs):
    """Tangent system with brakelib's adaptive DOPRI5 (error on state and tangents),
    modified Gram-Schmidt after every accepted step. Returns accepted steps."""
    I.init_workspace(model.rhs, model.jac, 4, 4, z, p, ws, J)
    t = 0.0
    h = h0
    steps = 0
    while t < t_end:
        if t + h > t_end:
            h = t_end - t
        ht, hn = I.advance(model.rhs, model.jac, 4, 4, z, p, h, I.DOPRI5, rtol, atol, 1e-14, ws, J)
        if ht < 0:
            return -1
        t += ht
        h = hn
        steps += 1
        L.gram_schmidt(z, 4, 4, logs)
        I.init_workspace(model.rhs, model.jac, 4, 4, z, p, ws, J)  # tangent part changed
    return steps


def dopri_spectrum(p, y0, window, rtol=1e-8, atol=1e-10):
    prm = model.pack(p)
    ws, J = I.new_workspace(4, 4)

    def run():
        z = np.concatenate([y0, np.eye(4).ravel()])
        logs = np.zeros(4)
        steps = _dopri_tangent(z, prm, window, 1e-4, rtol, atol, ws, J, logs)
        return logs / window, steps

    run()
    t = time.perf_counter()
    lam, steps = run()
    return lam, time.perf_counter() - t, steps


def rk4_spectrum(p, y0, window, dt):
    L.lyapunov_spectrum(p, t_transient=0.0, t_total=window, dt=dt, y0=y0, n_blocks=4)
    t = time.perf_counter()
    r = L.lyapunov_spectrum(p, t_transient=0.0, t_total=window, dt=dt, y0=y0, n_blocks=4)
    return r.exponents, time.perf_counter() - t, r.steps


def spectrum_accuracy(p, y0, window):
    """Finite-time spectrum over one window from the same state by every method,
    against RK4 at dt/8 (checked against dt/4: RK4 error ~ dt^4)."""
    n = int(round(window / model.default_dt(p)))
    dt = window / n
    rows = {}
    ref8, _, _ = rk4_spectrum(p, y0, window, dt / 8)
    ref4, _, _ = rk4_spectrum(p, y0, window, dt / 4)
    rows["ref"] = ref8
    rows["ref_check"] = float(np.max(np.abs(ref4 - ref8)))
    rows["rk4"] = rk4_spectrum(p, y0, window, dt)
    rows["dopri5"] = dopri_spectrum(p, y0, window)
    L.lyapunov_spectrum(p, t_transient=0.0, t_total=window, y0=y0, n_blocks=4)
    t = time.perf_counter()
    ad = L.lyapunov_spectrum(p, t_transient=0.0, t_total=window, y0=y0, n_blocks=4)
    rows["adaptive"] = (ad.exponents, time.perf_counter() - t, ad.steps)
    rows["ivp_python"] = solve_ivp_spectrum(p, y0, window, 0.01, "python")
    rows["ivp_numba"] = solve_ivp_spectrum(p, y0, window, 0.01, "numba")
    return rows


def trajectory_accuracy(p, t_end, n_out=1001):
    """A plain trajectory (state only) over t_end from the default initial state;
    errors of the sampled y_a against our DOPRI5 at rtol 1e-13 (checked against RK4
    at dt/4). All adaptive runs at rtol 1e-8, atol 1e-10."""
    from scipy.integrate import solve_ivp

    t_out = np.linspace(0.0, t_end, n_out)
    prm = model.pack(p)
    y0 = model.initial_state(p)
    model.simulate(p, 1.0, method="dopri5")
    model.simulate(p, 1.0)

    def timed(fn):
        t = time.perf_counter()
        r = fn()
        return r, time.perf_counter() - t

    ref = model.simulate(p, t_end, method="dopri5", rtol=1e-13, atol=1e-16, t_out=t_out)
    chk = model.simulate(p, t_end, dt=model.default_dt(p) / 4, t_out=t_out)
    scale = np.abs(ref.y[:, 0] - ref.y[:, 0].mean()).max()

    def err(Y):
        return float(np.abs(Y[:, 0] - ref.y[:, 0]).max() / scale)

    rows = {"ref_check": err(chk.y), "ref_steps": ref.steps}
    r, w = timed(lambda: model.simulate(p, t_end, t_out=t_out))
    rows["ours RK4 (default dt)"] = (w, r.steps, 4 * r.steps, err(r.y))
    r, w = timed(lambda: model.simulate(p, t_end, method="dopri5", rtol=1e-8, atol=1e-10, t_out=t_out))
    rows["ours DOPRI5"] = (w, r.steps, 6 * r.steps, err(r.y))  # FSAL: 6 new evaluations per try
    r, w = timed(lambda: model.simulate(p, t_end, method="dopri5", rtol=1e-11, atol=1e-13, t_out=t_out))
    rows["ours DOPRI5 rtol 1e-11"] = (w, r.steps, 6 * r.steps, err(r.y))
    f = lambda t, y: _ivp_state(t, y, prm)  # noqa: E731
    f(0.0, y0)
    for meth, rt, at in (("RK45", 1e-8, 1e-10), ("DOP853", 1e-8, 1e-10), ("DOP853", 1e-11, 1e-13)):
        (s, w) = timed(lambda: solve_ivp(f, (0.0, t_end), y0, method=meth, rtol=rt, atol=at, dense_output=True))
        rows[f"solve_ivp {meth}" + (f" rtol {rt:g}" if rt != 1e-8 else "")] = (w, s.t.size - 1, s.nfev,
                                                                                  err(s.sol(t_out).T))
    return rows


def one_spectrum(mu_s, t_total):
    p = presets.fundamental("text").replace(mu_s=mu_s)
    return L.lyapunov_spectrum(p, t_transient=10.0, t_total=t_total).exponents


def issue9_rows(quick=False):
    """Issue 9's targets: adaptive vs RK4 spectrum, lambda_1 per map point, Lorenz."""
    from brakelib.dynamics.system import Periods

    out = {}
    p = presets.fundamental("text").replace(mu_s=0.85)
    ttr, tto = (Periods(50), Periods(200)) if quick else (Periods(200), Periods(1000))
    out["horizon"] = (ttr.n, tto.n, p.as_system().time_scale)
    L.lyapunov_spectrum(p, 0.0, 1.0)
    L.lyapunov_spectrum(p, 0.0, 1.0, method="rk4")
    t = time.perf_counter()
    rk = L.lyapunov_spectrum(p, ttr, tto, method="rk4")
    out["rk4"] = (time.perf_counter() - t, rk)
    t = time.perf_counter()
    ad = L.lyapunov_spectrum(p, ttr, tto)
    out["adaptive"] = (time.perf_counter() - t, ad)
    t = time.perf_counter()
    ref = L.lyapunov_spectrum(p, ttr, tto, rtol=1e-9)
    out["ref"] = (time.perf_counter() - t, ref)
    # lambda_1 per map point: the suppression chapter's fundamental horizons (200 s + 300 s)
    pts = [p.replace(mu_s=m) for m in np.linspace(0.75, 0.9, 4 if quick else 8)]
    L.lyapunov_batch(pts[:1], 1.0, 1.0)
    t = time.perf_counter()
    L.lyapunov_batch(pts, 200.0, 300.0)
    out["map_point_s"] = (time.perf_counter() - t) / len(pts)
    t = time.perf_counter()
    L.lyapunov_spectrum(pts[0], 200.0, 300.0, n_vectors=1)
    out["map_point_serial_s"] = time.perf_counter() - t
    # Lorenz, 2100 time units, full spectrum, beside pynamicalsys
    out["lorenz"] = peers.lorenz_peers(repeats=3 if quick else 5)
    # the real brake at 10% damping: 200 + 1000 squeal periods at the library's defaults, with its own check
    real10 = presets.real().with_damping(0.1)
    L.lyapunov_spectrum(real10, 0.0, 1e-3)
    t = time.perf_counter()
    rs = L.lyapunov_spectrum(real10, Periods(200), Periods(1000), check=True)
    out["real"] = (time.perf_counter() - t, rs)
    # stiff peers on the extended system (state + one tangent vector)
    fund = presets.fundamental("text")
    span = 0.2 if quick else 1.0
    cases = [(f"fundamental mu_s = {m:g}{' (periodic: lambda_1 = 0)' if m == 0.75 else ''}", fund.replace(mu_s=m),
              200.0, 300.0 * span, rt) for m in (0.85, 0.75) for rt in (L.INDICATOR_RTOL, 1e-6)]
    cases += [("real brake, 10% damping", real10, 0.05, 0.3 * span, rt) for rt in (L.INDICATOR_RTOL, 1e-7)]
    out["stiff"] = peers.stiff_peers(cases, repeats=1 if quick else 2)
    return out


def main(quick=False):
    p = presets.fundamental("text").replace(mu_s=0.85)
    period = model.natural_period(p)
    rows = {"quick": quick, "load": os.getloadavg()[0]}
    nsteps = 200_000 if quick else 2_000_000
    # per-step timings, interleaved and repeated (shared machine: min over repeats)
    nb, cc, cf = [], [], []
    for _ in range(3):
        nb.append(numba_ns_per_step(p, nsteps))
        c, zc = c_ns_per_step(p, nsteps)
        cc.append(c)
        cf.append(c_ns_per_step(p, nsteps, CFLAGS_FMA, "lyap_fma")[0])
    rows["numba_ns_step"], rows["c_ns_step"], rows["c_fma_ns_step"] = min(nb), min(cc), min(cf)
    rows["c_identical"] = bool(np.array_equal(zc, numba_final_state(p, nsteps)))
    # (a) one spectrum, 1000 squeal periods after a 300 s transient
    L.lyapunov_spectrum(p, t_transient=0.0, t_total=1.0)
    t = time.perf_counter()
    r = L.lyapunov_spectrum(p, t_transient=300.0, t_total=1000 * period, method="rk4")
    rows["spectrum_s"] = time.perf_counter() - t
    rows["spectrum"] = r.exponents
    rows["spectrum_steps"] = r.steps
    rows["spectrum_ns_step"] = rows["spectrum_s"] / r.steps * 1e9
    # (b) solve_ivp on the same tangent system: finite-time spectrum over one window
    window = 2.0 if quick else 10.0
    acc = spectrum_accuracy(p, r.final_state, window)
    rows["acc"] = acc
    rows["window"] = window
    span = 300.0 + 1000 * period
    rows["span"] = span
    rows["ivp_s_extrap"] = acc["ivp_python"][1] / window * span
    rows["ivp_numba_s_extrap"] = acc["ivp_numba"][1] / window * span
    # (c) plain trajectory, 1000 periods, periodic regime (mu_s = 0.75: lambda_1 ~ 0;
    # in the chaotic regime any error grows by e^(lambda_1 t) ~ e^200 over 1000 periods)
    pt = presets.fundamental("text").replace(mu_s=0.75)
    rows["traj"] = trajectory_accuracy(pt, (100 if quick else 1000) * model.natural_period(pt))
    rows["traj_periods"] = 100 if quick else 1000
    # (d) 64 short spectra serial vs 2 workers
    grid = list(np.linspace(0.75, 0.88, 64))
    fn = functools.partial(one_spectrum, t_total=20.0 if quick else 60.0)
    t = time.perf_counter()
    s1 = sweep(fn, grid, n_workers=1)
    rows["serial_s"] = time.perf_counter() - t
    t = time.perf_counter()
    s2 = sweep(fn, grid, n_workers=2)
    rows["parallel_s"] = time.perf_counter() - t
    rows["identical"] = all(np.array_equal(a, b) for a, b in zip(s1.results, s2.results))
    # fresh process start with a warm cache
    code = ("import time; t=time.time(); from brakelib import presets, lyapunov as L; "
            "L.lyapunov_spectrum(presets.fundamental(), t_transient=0, t_total=0.01); print(time.time()-t)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, cwd=HERE.parent)
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=HERE.parent)
    rows["start_s"] = time.perf_counter() - t
    rows["start_inner_s"] = float(out.stdout.strip())
    rows["issue9"] = issue9_rows(quick)
    write(rows, quick)
    return rows


def issue9_lines(r, met, ratio):
    q = r["issue9"]
    n_tr, n_to, T = q["horizon"]
    (t_rk, rk), (t_ad, ad), (t_ref, ref) = q["rk4"], q["adaptive"], q["ref"]
    sp = t_rk / t_ad
    d = np.abs(ad.exponents - ref.exponents)
    ok13 = bool(np.all(d[:3] <= ad.stderr[:3]))
    ok4 = bool(d[3] <= 0.01 * abs(ref.exponents[3]))
    a = r["acc"]
    ivp_err = np.abs(np.sort(a["ivp_python"][0])[::-1] - a["ref"])
    ad_err = np.abs(a["adaptive"][0] - a["ref"])
    ivp_full = a["ivp_python"][1] / r["window"] * (n_tr + n_to) * T
    sp_ivp = ivp_full / t_ad
    t_lz, lz_exp, lz_err, lz_steps, kw = q["lorenz"]["ours"]
    t_pd, pd_exp, pd_err = q["lorenz"]["pynamicalsys"]
    lz_ok = peers.within(lz_exp, peers.SPROTT_LORENZ, lz_err)
    pd_ok = peers.within(pd_exp, peers.SPROTT_LORENZ, pd_err)
    t_rs, rs = q["real"]
    rs_ok = bool(rs.converged) and t_rs <= 5.0
    return [
        "## Targets (issue 9)", "",
        f"Fundamental model at mu_s = 0.85, default horizons {n_tr:g} + {n_to:g} squeal periods "
        f"(T = {T:.4g} s). Timings on this 2-core machine, load average {r['load']:.1f} when the run began: "
        "single runs, noisy to +-30% on a shared machine.", "",
        "| target | value | status |", "|---|---|---|",
        f"| adaptive spectrum >= 5x faster than RK4 at the default step | {sp:.2f}x ({t_ad:.2f} s, {ad.steps} steps "
        f"vs {t_rk:.2f} s, {rk.steps} steps) | {met(sp >= 5)} |",
        f"| lambda_1..3 within their stderr of the tight reference (adaptive rtol 1e-9, {t_ref:.1f} s) | "
        f"diff {_fmt(d[:3])} vs stderr {_fmt(ad.stderr[:3])} (in combined stderr of the two runs: "
        f"{_fmt(d[:3] / np.hypot(ad.stderr[:3], ref.stderr[:3]))}) | {met(ok13)} |",
        f"| lambda_4 within 1% | {ad.exponents[3]:.5g} vs {ref.exponents[3]:.5g} ({d[3] / abs(ref.exponents[3]):.2%}) "
        f"| {met(ok4)} |",
        f"| >= 100x vs solve_ivp DOP853 (extrapolated from the {r['window']:g} s window, 0.01 s QR segments) | "
        f"{sp_ivp:.1f}x ({ivp_full:.0f} s vs {t_ad:.2f} s); window errors lambda_1 / lambda_4: ours "
        f"{ad_err[0]:.1e} / {ad_err[-1]:.1e}, DOP853 rtol 1e-8 {ivp_err[0]:.1e} / {ivp_err[-1]:.1e} 1/s | "
        f"{met(sp_ivp >= 100)} |",
        f"| lambda_1 per map point <= 0.03 s (fundamental, 200 s + 300 s, batch call) | "
        f"{q['map_point_s']:.3f} s per point (serial single point {q['map_point_serial_s']:.3f} s) | "
        f"{met(q['map_point_s'] <= 0.03)} |",
        f"| real-brake spectrum (10% damping) over 1000 periods, converged, <= 5 s | {t_rs:.2f} s "
        f"(200 + 1000 periods, rtol {rs.rtol:g}, {rs.steps} steps; its check: converged = {rs.converged}, "
        f"lambda = {_fmt(rs.exponents)} +- {_fmt(rs.stderr)}) | {met(rs_ok)} |",
        f"| Lorenz full spectrum over 2100 time units at rtol {kw['rtol']:g} <= 25 ms | {t_lz * 1e3:.1f} ms "
        f"({lz_steps} steps, QR every {kw['renorm_interval']:g}) | {met(t_lz <= 0.025)} |",
        f"| ... and faster than pynamicalsys 1.7.0 at the same tolerance (RK45, atol {kw['atol']:g}), measured here "
        f"| {t_pd * 1e3:.0f} ms: brakelib {t_pd / t_lz:.1f}x faster | {met(t_lz < t_pd)} |",
        f"| both within 2 stderr of Sprott's 0.9056, 0, -14.5723 | brakelib {_fmt(lz_exp)} +- {_fmt(lz_err)}; "
        f"pynamicalsys {_fmt(pd_exp)} +- {_fmt(pd_err)} (batch means of its running estimate) | "
        f"{met(lz_ok and pd_ok)} |",
        f"| kernel per RK4 tangent step vs the C loop <= 1.0x | {ratio:.2f} | {met(ratio <= 1.0)} |",
        "",
        f"Spectra (1/s): RK4 {_fmt(rk.exponents)} +- {_fmt(rk.stderr)}; adaptive (rtol {ad.rtol:g}) "
        f"{_fmt(ad.exponents)} +- {_fmt(ad.stderr)}; reference {_fmt(ref.exponents)} +- {_fmt(ref.stderr)}.",
        "",
        "Why the full-spectrum speed-up stays below 5x: the adaptive run takes "
        f"{rk.steps / ad.steps:.1f}x fewer steps than RK4, but each step costs "
        f"{(t_ad / ad.steps) / (t_rk / rk.steps):.1f}x an RK4 step (6 evaluations of f and J instead of 4, the "
        "tangent error norm, Gram-Schmidt about every step). In the stick band (rate ~8.5e3 1/s) the tangent "
        "vectors feel the stiff contraction, so the explicit pair stays at its stability limit there, as RK4 must; "
        "it gains in the slip phases and in the state-only transient. lambda_1 alone (one tangent vector, the path "
        "of maps and onsets) needs about 4x fewer steps than the full spectrum. The stiff alternatives (LSODA, CVODE "
        "BDF, a Rosenbrock-W method) are measured below.",
        "",
        "The kernel against C: tanh and sech written through exp (tanh x = (1 - e^-2|x|) / (1 + e^-2|x|), "
        "sech y = 2 e^-|y| / (1 + e^-2|y|), with expm1, with exp, with and without a clamp against denormals, with "
        "mu and mu' sharing one evaluation) were tried in brakelib.model.friction on 2026-12-17 and made the numba "
        "kernel slower here, 569-698 ns per RK4 tangent step against 489 ns with libm's tanh and cosh (C loop 463 "
        "ns), although the bare exp pair is faster than tanh + cosh in a scalar loop (16-25 vs 35 ns): LLVM merges "
        "the repeated tanh and cosh of rhs and jac, and not the rewritten forms. The libm forms stay.",
        "", *stiff_lines(q["stiff"], r["quick"]),
    ]


# Measured with the Rosenbrock-W prototype wired into the kernels, then reverted (stop 23,
# 2026-12-17); benchmarks/stiff_prototype.py reruns its state-only comparison.
ROSENBROCK_NOTE = [
    "### A Rosenbrock-W tangent integrator (measured, not adopted)", "",
    "ROS34PW2 (order 3, embedded order 2, L-stable; one 4 x 4 LU of W = I - h gamma J per step serving the state "
    "and every tangent column) was wired into the Lyapunov kernels beside DOPRI5 with the same frame error norm and "
    "a PI controller, and run on the book's points (200 + 1000 squeal periods; steps, wall s), then reverted:", "",
    "| point | rtol | DOPRI5 | ROS34PW2 |", "|---|---|---|---|",
    "| fundamental mu_s = 0.85, lambda_1 | 3e-5 | 483391 steps, 1.4-3.1 s | 241692 steps, 0.9 s |",
    "| fundamental mu_s = 0.85, lambda_1 | 1e-6 | 535174, 1.91 s | 746022, 2.59 s |",
    "| real brake, 10% damping, lambda_1 | 3e-5 | 67986, 0.29 s | 281418, 1.19 s |",
    "| real brake, 10% damping, lambda_1 | 1e-6 | 108007, 0.47 s | 850300, 3.16 s |",
    "| fundamental mu_s = 0.85, full spectrum | 1e-7 | 5872871, 23.6 s | 59330530, 333 s |", "",
    "It won only at the fundamental model's loose indicator tolerance (1.4-3x), lost wherever the book needs "
    "accuracy and on the real brake at any tolerance, and tripled the cold compile time of every adaptive kernel "
    "(first spectrum 50 -> 155 s).",
]


def stiff_lines(rows, quick):
    """The stiff peers' table (issue 17 item 1) and the verdict it supports."""
    lines = [
        "## Stiff solvers on the extended system (issue 17, item 1)", "",
        "State + one tangent vector (8-dim: the system behind every lambda_1 map point and onset), from the same point "
        "on the attractor (after the transient), over the same span and at the same rtol, with brakelib's atol; "
        "brakelib's tangent alignment (t_a) is discarded by every solver. brakelib: its DOPRI5 kernel (frame error "
        "norm, Gram-Schmidt every 10 steps), lambda_1 +- its standard error. LSODA (ODEPACK through numbalsoda 0.3.4; "
        "Adams/BDF switching by its own stiffness test; right-hand side a numba cfunc calling brakelib's compiled "
        "model) and CVODE BDF (SUNDIALS through scikit-sundae 1.2.0; numba-compiled right-hand side called from its "
        "Python callback, its own finite-difference Jacobian): the finite-time exponent ln(|v(T)| / |v(t_a)|) / "
        "(T - t_a) of the unrenormalised vector. On a chaotic attractor the solvers follow different trajectories "
        "after a few Lyapunov times, so their exponents can agree only within brakelib's standard error; on the "
        "periodic point the exact lambda_1 is 0 and the deviation is the integration error."
        + (" **Quick mode: spans 5x shorter.**" if quick else ""), "",
        "| case | rtol | span s | brakelib DOPRI5 | LSODA | CVODE BDF | LSODA / brakelib time | "
        "|LSODA - brakelib| in brakelib stderr |",
        "|---|---|---|---|---|---|---|---|",
    ]
    ratios = []
    for r in rows:
        t_o, l_o, e_o, steps = r["ours"]
        t_l, l_l = r["lsoda"]
        t_c, l_c = r["cvode"]
        ratios.append(t_l / t_o)
        lines.append(
            f"| {r['label']} | {r['rtol']:g} | {r['t_total']:g} | {t_o:.3f} s, {l_o:.4g} +- {e_o:.2g} ({steps} steps) "
            f"| {t_l:.3f} s, {l_l:.4g} | {t_c:.2f} s, {l_c:.4g} | {t_l / t_o:.2f} | {abs(l_l - l_o) / e_o:.1f} |")
    faster = [f"{r['label']} at {r['rtol']:g} ({1 / x:.1f}x)" for r, x in zip(rows, ratios) if x < 1]
    slower = [f"{r['label']} at {r['rtol']:g} ({x:.1f}x)" for r, x in zip(rows, ratios) if x >= 1]
    lines += [
        "", f"LSODA is faster than brakelib's DOPRI5 on {len(faster)} of {len(rows)} rows"
        + (": " + "; ".join(faster) if faster else "") + ". brakelib is faster on "
        + ("; ".join(slower) if slower else "none") + ". "
        "CVODE pays a Python call per evaluation (its callback interface), so it is no contender for a system this "
        "small; LSODA, whose cfunc right-hand side runs no Python, is the fair peer. Where LSODA wins it is the "
        "fundamental model, whose stick band (8.5e3 1/s against a 1.43 s period) holds an explicit pair at its "
        "stability limit for most of each period and lets BDF take the band in large steps; on the real brake "
        "(stick rate 1.6e5 1/s against a 0.35 ms period, ~50 limited steps a period) the explicit pair wins. "
        "The engine's choice, and why, is in the docstring of brakelib.dynamics.lyapunov.", "",
        *ROSENBROCK_NOTE,
    ]
    return lines


def _fmt(v):
    return np.array2string(np.asarray(v), precision=4, max_line_width=200)


def write(r, quick):
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines() if l.startswith("Model name"))
    except Exception:  # noqa: BLE001
        cpu = platform.processor()
    import scipy

    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    ratio = r["numba_ns_step"] / r["c_ns_step"]
    speed = r["ivp_s_extrap"] / r["spectrum_s"]
    par = r["serial_s"] / r["parallel_s"]
    met = lambda ok: "met" if ok else "**not met**"  # noqa: E731
    a = r["acc"]
    ref = a["ref"]

    def err(lam):
        d = np.abs(np.sort(lam)[::-1] - ref)
        return f"{d[0]:.1e} / {d[-1]:.1e}"

    lines = [
        "# Lyapunov kernel benchmarks", "",
        f"Machine: {cpu}, {os.cpu_count()} logical CPUs (KVM guest, shared: other jobs may run, so every timing is "
        f"the minimum over repeats), Python {platform.python_version()}, numba {__import__('numba').__version__}, "
        f"scipy {scipy.__version__}, {gcc}, C flags `{' '.join(CFLAGS)}`; numba compiles for the host CPU "
        "(the equivalent of -march=native), no fastmath."
        + (" **Quick mode (shorter loops and windows).**" if quick else ""), "",
        "Fundamental model, theta_A = 'text' candidate, mu_s = 0.85, 20-dim tangent system (4 states + 4x4 Q), "
        f"RK4 at the default step dt = {model.default_dt(presets.fundamental('text').replace(mu_s=0.85)):.4g} s "
        "(the stick-zone stability limit).", "",
        *issue9_lines(r, met, ratio), "",
        "## Targets (issue 3)", "",
        "| target | value | status |", "|---|---|---|",
        f"| numba / C per RK4 tangent step <= 1.3 | {ratio:.2f} ({r['numba_ns_step']:.0f} / {r['c_ns_step']:.0f} ns) "
        f"| {met(ratio <= 1.3)} |",
        f"| speed-up vs solve_ivp >= 100x (RK4 spectrum, 300 s + 1000 periods) | {speed:.1f}x | {met(speed >= 100)} |",
        f"| parallel speed-up (64 spectra, 2 workers) >= 1.8x | {par:.2f}x (identical: {r['identical']}) "
        f"| {met(par >= 1.8 and r['identical'])} |",
        f"| fresh process, warm cache: import + first spectrum < 1.5 s | {r['start_s']:.2f} s (inside: "
        f"{r['start_inner_s']:.2f} s) | {met(r['start_s'] < 1.5)} |", "",
        "## Kernel", "",
        "| quantity | value |", "|---|---|",
        f"| numba ns / RK4 tangent step (integrate.advance loop) | {r['numba_ns_step']:.0f} |",
        f"| C ns / step, `{' '.join(CFLAGS)}` | {r['c_ns_step']:.0f} |",
        f"| C ns / step, `{' '.join(CFLAGS_FMA)}` (gcc fuses FMAs: different rounding) | {r['c_fma_ns_step']:.0f} |",
        f"| numba and C final states bit-identical | {r['c_identical']} |",
        f"| one spectrum, 300 s transient + 1000 periods ({1000 * model.natural_period(presets.fundamental('text')):.0f} s), s "
        f"| {r['spectrum_s']:.2f} ({r['spectrum_steps']} steps, {r['spectrum_ns_step']:.0f} ns/step incl. Gram-Schmidt) |",
        f"| 64 short spectra serial, s | {r['serial_s']:.1f} |",
        f"| 64 short spectra, 2 workers, s | {r['parallel_s']:.1f} |", "",
        f"Spectrum (1/s): {_fmt(r['spectrum'])}", "",
        f"## solve_ivp, tangent system (finite-time spectrum over {r['window']:g} s from the attractor)", "",
        "Same start state and Q = I for every method; error = |lambda_1 - ref| / |lambda_4 - ref| (1/s) against RK4 at "
        f"dt/8 (RK4 dt/4 differs from it by {a['ref_check']:.1e}). solve_ivp renormalises (QR) every 0.01 s "
        "(a restart per segment; it has no step callback); the previous benchmark used 1 s segments, over which "
        "e^(-830 s^-1 x 1 s) underflows and lambda_3, lambda_4 are lost. Reference: " + _fmt(ref), "",
        "| method | rhs given | wall s | accepted steps | f evals | error lambda_1 / lambda_4, 1/s | extrapolated to "
        f"{r['span']:.0f} s |", "|---|---|---|---|---|---|---|",
    ]
    w = r["window"]
    lam, t_, st = a["rk4"]
    lines.append(f"| brakelib RK4, default dt | compiled, inlined | {t_:.3f} | {st} | {4 * st} | {err(lam)} | "
                 f"{t_ / w * r['span']:.1f} s |")
    lam, t_, st = a["dopri5"]
    lines.append(f"| brakelib DOPRI5 rtol 1e-8 atol 1e-10 (error on state and tangent columns), GS every step | compiled, inlined | "
                 f"{t_:.4f} | {st} | ~{7 * st} | {err(lam)} | {t_ / w * r['span']:.2f} s |")
    for k, label in (("ivp_python", "Python closure: numba rhs/jac called from Python + numpy concatenate, J @ Q"),
                     ("ivp_numba", "numba-compiled f(t, z) (brakelib deriv) called from Python")):
        lam, t_, st, nf = a[k]
        lines.append(f"| solve_ivp DOP853 rtol 1e-8 atol 1e-10 (error on all 20 components) | {label} | {t_:.2f} | "
                     f"{st} | {nf} | {err(lam)} | {t_ / w * r['span']:.0f} s |")
    tr = r["traj"]
    lines += [
        "",
        f"## solve_ivp, plain trajectory ({r['traj_periods']} periods, mu_s = 0.75, periodic: lambda_1 ~ 0)", "",
        "State only, 1001 samples, from the default initial state. Error = max over samples of |y_a - y_a,ref| / "
        "amplitude, reference = brakelib DOPRI5 at rtol 1e-13, atol 1e-16 "
        f"({tr['ref_steps']} steps; RK4 at dt/4 agrees with it to {tr['ref_check']:.1e}). solve_ivp gets the "
        "numba-compiled rhs called from Python; adaptive runs at rtol 1e-8, atol 1e-10 unless marked (1e-11: atol 1e-13).", "",
        "| method | wall s | accepted steps | f evals | error | wall s x error |", "|---|---|---|---|---|---|",
    ]
    for k, v in tr.items():
        if not isinstance(v, tuple):
            continue
        wall, st, nf, e = v
        lines.append(f"| {k} | {wall:.3f} | {st} | {nf} | {e:.1e} | {wall * e:.1e} |")
    rk = a["rk4"]
    ivp = a["ivp_python"]
    dp = a["dopri5"]
    t_rk, t_dp = tr["ours RK4 (default dt)"], tr["ours DOPRI5"]
    t45, t853 = tr["solve_ivp RK45"], tr["solve_ivp DOP853"]
    lines += [
        "", "## Notes", "",
        f"- The numba kernel costs {r['numba_ns_step'] / 4:.0f} ns per tangent-system evaluation (4 per RK4 step); "
        f"solve_ivp costs {ivp[1] / ivp[3] * 1e9:.0f} ns per evaluation with the Python closure and "
        f"{a['ivp_numba'][1] / a['ivp_numba'][3] * 1e9:.0f} ns with the compiled rhs (its own per-step Python "
        "overhead dominates), a factor ~50 per evaluation.",
        f"- The >= 100x spectrum target is not reachable with the fixed-step RK4 kernel: DOP853 takes "
        f"{rk[2] / max(ivp[2], 1):.0f}x fewer steps ({ivp[2]} vs {rk[2]} over {w:g} s; {ivp[3]} vs {4 * rk[2]} "
        "evaluations) because the RK4 step is fixed at the stick-zone stability limit for the whole run while an "
        "adaptive method shrinks the step only inside the stick band. Speed per unit accuracy: RK4 "
        f"errors (lambda_1 / lambda_4) {err(rk[0])} 1/s in {rk[1]:.3f} s, DOP853 {err(ivp[0])} 1/s in "
        f"{ivp[1]:.2f} s.",
        f"- Like for like (same algorithm, same tolerance): brakelib's DOPRI5 on the tangent system takes "
        f"{dp[2]} steps and {dp[1]:.4f} s against solve_ivp DOP853's {ivp[1]:.2f} s "
        f"({ivp[1] / dp[1]:.0f}x), with errors {err(dp[0])} vs {err(ivp[0])} 1/s: the error norm now covers "
        "the tangent columns (issue 9), so the step resolves the stiff contraction and lambda_4 with it (before, "
        "with the norm on the state only, lambda_4 was off by 6e+02 1/s). On the plain trajectory brakelib "
        "DOPRI5 (PI step control since issue 9) vs solve_ivp "
        f"RK45 (the same Dormand-Prince pair): {t_dp[1]} vs {t45[1]} steps, "
        f"{t45[0] / t_dp[0]:.0f}x faster; vs DOP853 {t853[0] / t_dp[0]:.0f}x; vs our own RK4 at the default step "
        f"{t_rk[0] / t_dp[0]:.1f}x faster at {t_rk[3] / max(t_dp[3], 1e-300):.2g}x the error.",
        "",
    ]
    (HERE / "RESULTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="shorter horizons and fewer repeats (~1.5 min)")
    main(quick=ap.parse_args().quick)
