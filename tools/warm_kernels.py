#!/usr/bin/env python3
"""Compile the brake's disk-cached numba kernels once, ``--jobs`` at a time, before
the notebooks or the tests start.

    python tools/warm_kernels.py --jobs 2

On a fresh clone every process that needs a kernel before it is in numba's cache
compiles it itself: ``make book`` runs two chapters at once and each lambda_1 map
forks two workers, so the Lyapunov kernel (about a minute to compile) was compiled
two to four times at once, on two cores (measured: 125 and 130 s in two map workers
side by side, the Poincare kernel three times). Here each kernel is compiled by one
process, the kernels spread over ``--jobs`` processes, and everything after loads
them from the cache. With a warm cache every task together took 8 s (in one process,
imports included).

Each task calls a public entry point on a few squeal periods, so the kernels are
compiled for exactly the argument types the library passes. The cache directory is
numba's (``NUMBA_CACHE_DIR``, set by the Makefile).
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def _lyapunov():
    """The transient and tangent kernels (full spectrum and lambda_1: one kernel)."""
    import brakelib
    from brakelib.dynamics import lyapunov
    from brakelib.dynamics.system import Periods

    lyapunov.lyapunov_spectrum(brakelib.fundamental(), Periods(2), Periods(4))


def _poincare():
    """The Poincare kernel (sections, bifurcation diagrams, maps), called as a map point calls it."""
    import brakelib
    from brakelib.dynamics.poincare import poincare_section
    from brakelib.dynamics.system import Periods
    from brakelib.model.equations import equilibrium

    fund = brakelib.fundamental()
    poincare_section(fund, "y_b", float(equilibrium(fund).y[1]), 0, t_transient=Periods(2), n_points=4)


def _section_flow():
    """The section-to-section flow with its monodromy matrix (periodic orbits, continuation)."""
    import brakelib
    from brakelib.dynamics import orbits

    sys_ = brakelib.fundamental().as_system()
    k, _ = sys_.plane_index("v_a")
    orbits.section_flow(sys_, sys_.y0, k, 0.0, 1)


def _sampled():
    """The sampled trajectory (simulate, orbit_trajectory)."""
    import brakelib
    from brakelib import model

    model.simulate(brakelib.fundamental(), 1.0, n_out=3)


def _criteria():
    """The closed forms' compiled kernels: eqs. (19) and (21) over a curve."""
    import brakelib
    from brakelib.model import criteria

    criteria.critical_curve(brakelib.fundamental(), "theta_deg", [20.0, 21.0])


# longest compile first, so that --jobs 2 finishes both halves at about the same time
# (measured on a fresh clone: lyapunov 25 s, sampled 18 s, section flow 14 s, poincare 12 s, criteria 5 s)
TASKS = {"lyapunov": _lyapunov, "sampled": _sampled, "section flow": _section_flow, "poincare": _poincare,
         "criteria": _criteria}


def _run(name: str) -> tuple[str, float, str]:
    t0 = time.perf_counter()
    try:
        TASKS[name]()
        err = ""
    except Exception as e:  # a failure here only means the kernel compiles later, where it is used
        err = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
    return name, time.perf_counter() - t0, err


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="processes compiling at once (default 2)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error(f"--jobs={args.jobs}: must be >= 1")
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(min(args.jobs, len(TASKS))) as pool:
        for name, sec, err in pool.imap_unordered(_run, list(TASKS)):
            print(f"warm-kernels: {name:<13} {sec:6.1f} s" + (f"  (failed: {err})" if err else ""), flush=True)
    print(f"warm-kernels: done in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
