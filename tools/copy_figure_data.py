#!/usr/bin/env python3
"""Copy the figures' data files (CSV, NPZ) and PNGs beside the built chapters.

    python tools/copy_figure_data.py _build/html [EXECUTED_DIR]

Each figure caption links ``data/<figure>.csv`` (or ``.npz``) relative to its
page, i.e. ``_build/html/book/data/``. The files come from ``EXECUTED_DIR/figures``
(``make book``), the last nbval run (``_build/nbval/figures``) and ``make
refresh-notebooks`` (``_build/figures``), the newest last so it wins; with none,
nothing is copied and the links wait for a run.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    html = Path(argv[0])
    candidates = ([Path(argv[1]) / "figures"] if len(argv) > 1 and argv[1] else []) + \
        [ROOT / "_build" / "nbval" / "figures", ROOT / "_build" / "figures"]
    found = [c for c in candidates if c.is_dir()]
    if not found:
        print("copy_figure_data: no executed figures yet; the captions' data links wait for a run")
        return 0
    dest = html / "book" / "data"
    dest.mkdir(parents=True, exist_ok=True)
    n = 0
    for src in sorted(found, key=lambda c: c.stat().st_mtime):  # the newest run wins
        for f in src.iterdir():
            if f.suffix in (".csv", ".npz", ".png"):
                shutil.copy2(f, dest / f.name)
                n += 1
    src = ", ".join(map(str, found))
    print(f"copy_figure_data: {n} file(s) from {src} -> {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
