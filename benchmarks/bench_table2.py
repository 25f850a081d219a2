"""Benchmark of Table 2 (paper section 3.4) at the book's settings: the real brake at
10% damping, negative-sliding criterion (eq. 21), k_mu2 held, target mu_crit >= 1.

    NUMBA_CACHE_DIR=/tmp/nbcache python benchmarks/bench_table2.py [--repeat N]

Prints the time of the first table in a fresh process (numba kernels loaded from the
disk cache, compiled if the cache is empty) and the median of ``--repeat`` further
tables, the number of eq. (21) evaluations, and the time per evaluation. The
reference is the pure-Python implementation this replaced (commit 09f5e80), which
took 40-53 s on the 2-core machine of issue 9 and 27.8 s when re-measured on it
alone (2012 evaluations of eq. 21, about 70 modal analyses each).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

PYTHON_REFERENCE_S = 27.8  # commit 09f5e80, same machine, measured alone


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="warm tables to time after the first (default 5)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    import brakelib
    from brakelib.design import suppression
    from brakelib.model import criteria

    t_import = time.perf_counter() - t0
    real10 = brakelib.real().with_damping(0.1)
    calls = {"n": 0}
    inner = criteria.mu_crit_negative_sliding

    def counted(*a, **k):
        calls["n"] += 1
        return inner(*a, **k)

    t0 = time.perf_counter()
    first = suppression.suppression_table(real10)
    t_first = time.perf_counter() - t0
    suppression._criteria.mu_crit_negative_sliding = counted
    try:
        times = []
        for _ in range(max(args.repeat, 1)):
            calls["n"] = 0
            t0 = time.perf_counter()
            tab = suppression.suppression_table(real10)
            times.append(time.perf_counter() - t0)
    finally:
        suppression._criteria.mu_crit_negative_sliding = inner
    assert tab.text() == first.text()
    warm = statistics.median(times)
    print(f"import brakelib + suppression: {t_import:.2f} s")
    print(f"Table 2, first in process: {t_first:.3f} s; warm median of {len(times)}: {warm:.3f} s "
          f"(target < 0.5 s)")
    print(f"eq. (21) evaluations per table: {calls['n']}, {1e6 * warm / calls['n']:.0f} us each including the "
          f"Python layer")
    print(f"speed-up over the Python implementation ({PYTHON_REFERENCE_S} s): {PYTHON_REFERENCE_S / warm:.0f}x warm, "
          f"{PYTHON_REFERENCE_S / t_first:.0f}x first")
    return 0


if __name__ == "__main__":
    sys.exit(main())
