#!/usr/bin/env python3
"""Execute the book's notebooks with papermill, in ``_toc.yml`` order.

    python tools/run_notebooks.py                       # all, in place
    python tools/run_notebooks.py --only fundamental    # one (repeatable)
    python tools/run_notebooks.py --only fundamental --output-dir _build/runs -p mu_s 0.9

Each notebook runs with the working directory ``book/`` and the ``python3``
kernel (the venv's interpreter).  By default the output overwrites the input,
so the committed notebook carries its outputs and, in its metadata, the
parameters that were in force.  ``-p NAME VALUE``, ``-r NAME VALUE`` and
``-y YAML`` are handed to papermill unchanged.  With no notebooks in the toc it
does nothing and exits 0.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import booktoc  # noqa: E402

ROOT = booktoc.ROOT
BOOK = ROOT / "book"


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", metavar="NAME", default=[],
                    help="notebook name (book/NAME.ipynb); may be repeated")
    ap.add_argument("--output-dir", metavar="DIR",
                    help="write executed copies here instead of in place")
    ap.add_argument("--kernel", default="python3")
    ap.add_argument("-p", "--parameters", nargs=2, action="append", default=[],
                    metavar=("NAME", "VALUE"))
    ap.add_argument("-r", "--parameters_raw", nargs=2, action="append", default=[],
                    metavar=("NAME", "VALUE"))
    ap.add_argument("-y", "--parameters_yaml", action="append", default=[])
    return ap.parse_args(argv)


def select(only):
    nbs = booktoc.notebooks()
    if not only:
        return nbs
    chosen = []
    for name in only:
        stem = Path(name).stem
        path = BOOK / f"{stem}.ipynb"
        if not path.is_file():
            known = ", ".join(p.stem for p in nbs) or "none"
            sys.exit(f"run_notebooks: no notebook book/{stem}.ipynb (in the toc: {known})")
        chosen.append(path)
    return chosen


def main(argv=None) -> int:
    a = parse(argv)
    nbs = select(a.only)
    if not nbs:
        print("run_notebooks: no notebooks listed in _toc.yml exist yet; nothing to run")
        return 0
    passthru = []
    for k, v in a.parameters:
        passthru += ["-p", k, v]
    for k, v in a.parameters_raw:
        passthru += ["-r", k, v]
    for y in a.parameters_yaml:
        passthru += ["-y", y]
    outdir = Path(a.output_dir).resolve() if a.output_dir else None
    if outdir:
        outdir.mkdir(parents=True, exist_ok=True)
    progress = [] if sys.stderr.isatty() else ["--no-progress-bar"]

    timings, failed = [], None
    total0 = time.perf_counter()
    for nb in nbs:
        out = (outdir / nb.name) if outdir else nb
        cmd = [sys.executable, "-m", "papermill", str(nb), str(out),
               "--cwd", str(BOOK), "-k", a.kernel, *progress, *passthru]
        print(f"run_notebooks: {nb.relative_to(ROOT)} -> {os.path.relpath(out, ROOT)}",
              flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call(cmd, cwd=ROOT)
        dt = time.perf_counter() - t0
        timings.append((nb.name, dt, rc))
        print(f"run_notebooks: {nb.name}: {'ok' if rc == 0 else f'FAILED (rc={rc})'}"
              f" in {dt:.1f} s", flush=True)
        if rc != 0:
            failed = nb
            break
    print("run_notebooks: timings")
    for name, dt, rc in timings:
        print(f"  {name:<32s} {dt:8.1f} s  {'ok' if rc == 0 else 'FAILED'}")
    print(f"  {'total':<32s} {time.perf_counter() - total0:8.1f} s")
    if failed is not None:
        print(f"run_notebooks: stopped at {failed.relative_to(ROOT)}; the output notebook "
              "shows the failing cell", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
