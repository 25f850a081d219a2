"""Benchmarks of the Lyapunov kernel (issue 3, item 7). Run:
    NUMBA_CACHE_DIR=/tmp/nbcache python benchmarks/bench.py [--quick]
Writes benchmarks/RESULTS.md. C reference: benchmarks/lyap.c built with
gcc -O3 -march=native into benchmarks/build/.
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
from brakelib.sweep import sweep  # noqa: E402

CFLAGS = ["-O3", "-march=native"]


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


def c_ns_per_step(p, nsteps):
    build = HERE / "build"
    build.mkdir(exist_ok=True)
    exe = build / "lyap"
    subprocess.run(["gcc", *CFLAGS, "-o", str(exe), str(HERE / "lyap.c"), "-lm"], check=True)
    args = [repr(float(x)) for x in model.pack(p)] + [repr(float(x)) for x in model.initial_state(p)]
    best = math.inf
    for _ in range(3):
        out = subprocess.run([str(exe), "4", str(nsteps), "1e-4", *args], check=True, capture_output=True, text=True)
        best = min(best, float(out.stdout.split()[0]))
    return best


def solve_ivp_spectrum_time(p, t_span, y0):
    """Wall time of the same tangent system (state + 4x4 Q, Gram-Schmidt every
    0.01 s) with solve_ivp DOP853 rtol 1e-8 atol 1e-10 over t_span seconds."""
    from scipy.integrate import solve_ivp

    prm = model.pack(p)
    out = np.empty(4)
    J = np.empty((4, 4))

    def f(t, z):
        model.rhs(z[:4], prm, out)
        model.jac(z[:4], prm, J)
        return np.concatenate([out, (J @ z[4:].reshape(4, 4)).ravel()])

    z = np.concatenate([y0, np.eye(4).ravel()])  # on the attractor (after the transient)
    t0 = time.perf_counter()
    seg = 0.01 * round(1 / 0.01)  # 1 s segments, QR between
    t = 0.0
    while t < t_span:
        sol = solve_ivp(f, (0, seg), z, method="DOP853", rtol=1e-8, atol=1e-10)
        z = sol.y[:, -1]
        q, _ = np.linalg.qr(z[4:].reshape(4, 4))
        z[4:] = q.ravel()
        t += seg
    return time.perf_counter() - t0


def one_spectrum(mu_s, t_total):
    p = presets.fundamental("text").replace(mu_s=mu_s)
    return L.lyapunov_spectrum(p, t_transient=10.0, t_total=t_total).exponents


def main(quick=False):
    p = presets.fundamental("text").replace(mu_s=0.85)
    period = model.natural_period(p)
    rows = {}
    nsteps = 200_000 if quick else 2_000_000
    rows["numba_ns_step"] = numba_ns_per_step(p, nsteps)
    rows["c_ns_step"] = c_ns_per_step(p, nsteps)
    # (a) one spectrum, 1000 squeal periods after a 300 s transient
    L.lyapunov_spectrum(p, t_transient=0.0, t_total=1.0)
    t = time.perf_counter()
    r = L.lyapunov_spectrum(p, t_transient=300.0, t_total=1000 * period)
    rows["spectrum_s"] = time.perf_counter() - t
    rows["spectrum"] = r.exponents
    # (b) solve_ivp, short horizon, linearly extrapolated to 300 s + 1000 periods
    span = 5.0 if quick else 20.0
    tv = solve_ivp_spectrum_time(p, span, r.final_state)
    rows["ivp_s_extrap"] = tv / span * (300.0 + 1000 * period)
    rows["ivp_span"] = span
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
    write(rows, quick)
    return rows


def write(r, quick):
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines() if l.startswith("Model name"))
    except Exception:  # noqa: BLE001
        cpu = platform.processor()
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    lines = [
        "# Lyapunov kernel benchmarks", "",
        f"Machine: {cpu}, {os.cpu_count()} logical CPUs (shared; other jobs may run), Python {platform.python_version()}, "
        f"numba {__import__('numba').__version__}, {gcc}, C flags `{' '.join(CFLAGS)}`."
        + (" Quick mode (shorter loops)." if quick else ""), "",
        "Fundamental model, theta_A = 'text' candidate, mu_s = 0.85, 20-dim tangent system (4 states + 4x4 Q), RK4.", "",
        "| quantity | value | target |", "|---|---|---|",
        f"| numba ns / RK4 tangent step | {r['numba_ns_step']:.0f} | |",
        f"| C ns / step | {r['c_ns_step']:.0f} | |",
        f"| numba / C | {r['numba_ns_step'] / r['c_ns_step']:.2f} | <= 1.3 |",
        f"| one spectrum, 300 s transient + 1000 periods (1482 s), s | {r['spectrum_s']:.1f} | |",
        f"| solve_ivp DOP853 (rtol 1e-8, atol 1e-10), same span, s (extrapolated linearly from {r['ivp_span']:g} s) | {r['ivp_s_extrap']:.0f} | |",
        f"| speed-up vs solve_ivp | {r['ivp_s_extrap'] / r['spectrum_s']:.0f}x | >= 100x |",
        f"| 64 short spectra serial, s | {r['serial_s']:.1f} | |",
        f"| 64 short spectra, 2 workers, s | {r['parallel_s']:.1f} | |",
        f"| parallel speed-up | {r['serial_s'] / r['parallel_s']:.2f}x (identical: {r['identical']}) | >= 1.8x |",
        f"| fresh process, warm cache: import + first spectrum, s | {r['start_s']:.2f} (inside: {r['start_inner_s']:.2f}) | < 1.5 |",
        "", f"Spectrum (1/s): {np.array2string(np.asarray(r['spectrum']), precision=4)}", "",
    ]
    (HERE / "RESULTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
