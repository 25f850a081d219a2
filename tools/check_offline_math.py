#!/usr/bin/env python3
"""Check that a built book loads MathJax from its own _static/, not a CDN.

    python tools/check_offline_math.py _build/html

Fails (exit 1) if any page has a <script src> that points off-site, or if a
page that loads MathJax does not get it from _static/mathjax/ (file present).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

SRC = re.compile(r"""<script[^>]*\bsrc=["']([^"']+)["']""", re.I)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    html = Path(argv[0] if argv else "_build/html")
    if not html.is_dir():
        print(f"check_offline_math: {html} does not exist", file=sys.stderr)
        return 1
    problems, with_mathjax = [], 0
    for page in sorted(html.rglob("*.html")):
        rel = page.relative_to(html)
        srcs = SRC.findall(page.read_text(encoding="utf-8", errors="replace"))
        for s in srcs:
            if re.match(r"^(https?:)?//", s):
                problems.append(f"{rel}: remote script {s}")
        mj = [s for s in srcs if "mathjax" in s.lower()]
        if mj:
            with_mathjax += 1
            for s in mj:
                local = (page.parent / s.split("?")[0]).resolve()
                if "_static/mathjax/" not in s or not local.is_file():
                    problems.append(f"{rel}: MathJax not from local _static/mathjax: {s}")
    if not (html / "_static" / "mathjax" / "tex-chtml.js").is_file():
        problems.append("_static/mathjax/tex-chtml.js missing (sphinx-mathjax-offline not active?)")
    for p in problems:
        print(f"check_offline_math: {p}", file=sys.stderr)
    if problems:
        return 1
    print(f"check_offline_math: ok ({with_mathjax} page(s) load MathJax from _static/mathjax)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
