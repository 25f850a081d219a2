#!/usr/bin/env python3
"""Read the book's ``_toc.yml`` and resolve its entries to files.

Used by ``tools/run_notebooks.py`` (execution order) and by ``make book`` /
``make test``, which build from a *filtered* copy of the toc that leaves out
chapters whose file does not exist yet (each is reported on stderr), so the
book builds while chapters are still being written.

    python tools/booktoc.py --list               # resolved files, in order
    python tools/booktoc.py --notebooks          # only the .ipynb ones
    python tools/booktoc.py --write-present OUT  # filtered toc -> OUT
    python tools/booktoc.py --heaviest-first     # notebooks, longest recorded run first
"""
from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
TOC = ROOT / "_toc.yml"
SUFFIXES = (".ipynb", ".md", ".rst")


def load_toc(toc: Path = TOC) -> dict:
    with open(toc, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def resolve(docname: str, root: Path = ROOT) -> Path | None:
    """File for a toc docname (``book/model`` -> ``book/model.ipynb``), or None."""
    p = root / docname
    if p.suffix in SUFFIXES and p.is_file():
        return p
    for suf in SUFFIXES:
        q = p.with_name(p.name + suf)
        if q.is_file():
            return q
    return None


def _children(node: dict) -> list:
    out = []
    for key in ("parts", "chapters", "sections"):
        out.extend(node.get(key) or [])
    return out


def docnames(toc: dict) -> list[str]:
    """All ``file`` entries (root first) in document order."""
    names = [toc["root"]]

    def walk(node):
        for child in _children(node):
            if "file" in child:
                names.append(child["file"])
            walk(child)

    walk(toc)
    return names


def files(toc: dict | None = None, root: Path = ROOT) -> tuple[list[Path], list[str]]:
    """(existing files in toc order, docnames with no file)."""
    toc = load_toc() if toc is None else toc
    found, missing = [], []
    for name in docnames(toc):
        f = resolve(name, root)
        (found.append(f) if f else missing.append(name))
    return found, missing


def notebooks(toc: dict | None = None, root: Path = ROOT) -> list[Path]:
    return [f for f in files(toc, root)[0] if f.suffix == ".ipynb"]


def recorded_seconds(nb: Path) -> float:
    """The seconds the committed notebook took when it was last executed (the sum of
    papermill's per-cell durations in its metadata; 0 when it has none)."""
    try:
        cells = json.loads(nb.read_text(encoding="utf-8")).get("cells", [])
    except (OSError, ValueError):
        return 0.0
    return float(sum((c.get("metadata", {}).get("papermill", {}).get("duration") or 0.0) for c in cells))


def heaviest_first(nbs: list[Path], seconds: dict[str, float] | None = None) -> list[Path]:
    """``nbs`` ordered longest first, so that N workers finish together (the longest
    processing time rule): by ``seconds`` (stem -> s) where given, else by
    :func:`recorded_seconds`; ties in reversed book order."""
    seconds = seconds or {}
    return sorted(nbs, key=lambda nb: (-seconds.get(nb.stem, recorded_seconds(nb)), -nbs.index(nb)))


def present_toc(toc: dict, root: Path = ROOT) -> tuple[dict, list[str]]:
    """Copy of ``toc`` without entries whose file is missing."""
    toc = copy.deepcopy(toc)
    if resolve(toc["root"], root) is None:
        raise SystemExit(f"booktoc: the toc root {toc['root']!r} does not exist")
    dropped: list[str] = []

    def prune(node):
        for key in ("parts", "chapters", "sections"):
            if key not in node:
                continue
            kept = []
            for child in node[key] or []:
                prune(child)
                if "file" in child and resolve(child["file"], root) is None:
                    dropped.append(child["file"])
                    # keep any existing sub-sections, promoted one level
                    kept.extend(_children(child))
                    continue
                if "file" not in child and not _children(child) and "url" not in child \
                        and "glob" not in child:
                    continue  # a part left empty
                kept.append(child)
            if kept:
                node[key] = kept
            else:
                del node[key]

    prune(toc)
    return toc, dropped


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--list", action="store_true")
    g.add_argument("--notebooks", action="store_true")
    g.add_argument("--write-present", metavar="OUT")
    g.add_argument("--heaviest-first", action="store_true")
    ap.add_argument("--toc", default=str(TOC))
    a = ap.parse_args(argv)
    toc = load_toc(Path(a.toc))
    if a.list:
        print("\n".join(str(f.relative_to(ROOT)) for f in files(toc)[0]))
    elif a.notebooks:
        print("\n".join(str(f.relative_to(ROOT)) for f in notebooks(toc)))
    elif a.heaviest_first:
        print("\n".join(str(f.relative_to(ROOT)) for f in heaviest_first(notebooks(toc))))
    else:
        filtered, dropped = present_toc(toc)
        for name in dropped:
            print(f"booktoc: WARNING: toc entry {name!r} has no file yet; "
                  "left out of this build", file=sys.stderr)
        out = Path(a.write_present)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("# generated by tools/booktoc.py from _toc.yml; do not edit\n"
                       + yaml.safe_dump(filtered, sort_keys=False), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
