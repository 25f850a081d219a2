"""Paper-versus-ours bookkeeping for the book's reproduction report.

A notebook collects :class:`Claim` rows in a :class:`ClaimTable`: the paper's value
(from :mod:`brakelib.book.paper`, never typed in a notebook), ours (computed in the
notebook by brakelib), the relative difference and a status. ``ClaimTable.glue()``
publishes the table (HTML) and each of our values (text) with myst-nb's glue, so the
report page and the prose paste them instead of retyping numbers.
"""
from __future__ import annotations

import html
import math
import re
from dataclasses import dataclass, field
from typing import Any

from brakelib.book.paper import PAPER

__all__ = ["Claim", "ClaimTable", "fmt"]


def fmt(value: Any, digits: int = 3) -> str:
    """A stable, human format: ``digits`` significant digits, no ``-0``; lists joined."""
    if value is None:
        return "—"
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(fmt(v, digits) for v in value) + "]"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "—"
    s = f"{v:.{digits}g}"
    if float(s) == 0.0:
        s = "0"
    return s


def _rel(paper: Any, ours: Any) -> float | None:
    try:
        p, o = float(paper), float(ours)
    except (TypeError, ValueError):
        return None
    if p == 0:
        return None
    return (o - p) / abs(p)


def _pct(r: float | None) -> str:
    """Signed percentage with one decimal, "0.0%" rather than "-0.0%"."""
    if r is None:
        return "—"
    s = f"{100 * r:+.1f}"
    return "0.0%" if float(s) == 0 else s + "%"


@dataclass(frozen=True)
class Claim:
    """One quantitative claim of the paper beside ours.

    ``status`` is "reproduced" when the relative difference is within ``tol`` (or,
    for non-numeric values, when ``match`` is true), else "differs"; ``note``
    explains a difference (or how the value was obtained).
    """

    key: str
    description: str
    paper: Any
    ours: Any
    where: str
    tol: float
    note: str = ""
    match: bool | None = None
    digits: int = 3

    @property
    def rel_diff(self) -> float | None:
        if isinstance(self.paper, (list, tuple)) or isinstance(self.ours, (list, tuple)):
            return None
        return _rel(self.paper, self.ours)

    @property
    def status(self) -> str:
        if self.match is not None:
            return "reproduced" if self.match else "differs"
        r = self.rel_diff
        return "reproduced" if (r is not None and abs(r) <= self.tol) else "differs"

    def row(self) -> dict[str, str]:
        r = self.rel_diff
        return {
            "claim": self.description, "where": self.where, "paper": fmt(self.paper, self.digits),
            "ours": fmt(self.ours, self.digits), "difference": _pct(r),
            "status": self.status, "note": self.note,
        }


@dataclass(repr=False)
class ClaimTable:
    """The claims of one book section. Add rows with :meth:`add`; :meth:`glue` them.
    Its plain-text form (what nbval compares) is :meth:`text`, rounded to each
    claim's digits, so that a last-bit difference between CPUs does not show."""

    section: str
    claims: list[Claim] = field(default_factory=list)

    def add(self, key: str, ours: Any, tol: float = 0.05, note: str = "", match: bool | None = None,
            paper: Any = None, description: str | None = None, digits: int = 3) -> None:
        """Add the claim ``key`` of :data:`brakelib.book.paper.PAPER` with our value ``ours``
        (replacing an earlier claim with that key).

        ``tol`` is the relative tolerance for "reproduced"; ``match`` overrides the
        comparison for qualitative claims.
        """
        pv, desc, where = PAPER[key]
        c = Claim(key=key, description=description or desc, paper=pv if paper is None else paper, ours=ours,
                  where=where, tol=tol, note=note, match=match, digits=digits)
        self.claims = [x for x in self.claims if x.key != key] + [c]

    def counts(self) -> dict[str, int]:
        out = {"reproduced": 0, "differs": 0}
        for c in self.claims:
            out[c.status] += 1
        return out

    #: The columns of :meth:`to_html`; those in ``NUMERIC`` are right-aligned in tabular
    #: figures (``_static/brakelib.css``), so that adjacent numbers never run together.
    COLUMNS = ("claim", "where", "paper", "ours", "difference", "status", "note")
    NUMERIC = ("paper", "ours", "difference")

    def to_html(self) -> str:
        cols = self.COLUMNS

        def cls(k: str) -> str:
            return f"col-{k} num" if k in self.NUMERIC else f"col-{k}"

        head = "".join(f'<th class="{cls(c)}">{c}</th>' for c in cols)
        body = []
        for c in self.claims:
            r = c.row()
            cells = "".join(f'<td class="{cls(k)}">{html.escape(r[k])}</td>' for k in cols)
            body.append(f'<tr class="claim-{r["status"]}">{cells}</tr>')
        return (f'<table class="reproduction-table" data-section="{html.escape(self.section)}">'
                f"<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")

    def _repr_html_(self) -> str:
        return self.to_html()

    def text(self) -> str:
        """Plain-text table (stable, for nbval)."""
        lines = []
        for c in self.claims:
            r = c.row()
            lines.append(f"{c.key:<32} paper={r['paper']:<28} ours={r['ours']:<28} {r['status']}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"ClaimTable({self.section!r})\n{self.text()}"

    def glue(self, display: bool = False) -> None:
        """Glue the HTML table as ``claims``, counts as ``claims_reproduced`` and
        ``claims_differs``, and each of our values as ``ours_<key>``."""
        from IPython.display import HTML
        from myst_nb import glue

        glue("claims", HTML(self.to_html()), display=display)
        n = self.counts()
        glue("claims_reproduced", n["reproduced"], display=False)
        glue("claims_differs", n["differs"], display=False)
        for c in self.claims:
            glue(f"ours_{c.key}", fmt(c.ours, c.digits), display=False)


def glue_values(values: dict[str, Any], digits: int = 3) -> None:
    """Glue each value (formatted by :func:`fmt`) under its key, for prose."""
    from myst_nb import glue

    for k, v in values.items():
        glue(k, fmt(v, digits), display=False)


def glue_paper() -> None:
    """Glue every paper value of :data:`brakelib.book.paper.PAPER` as ``paper_<key>``
    (formatted by :func:`fmt`), for a chapter's prose."""
    glue_values({f"paper_{k}": v[0] for k, v in PAPER.items()})


def glued_outputs(path) -> dict[str, dict]:
    """Every output a notebook glued (myst-nb ``glue``), by name: its ``data`` mapping,
    read from the stored notebook in one pass."""
    import json
    from pathlib import Path

    out = {}
    for cell in json.loads(Path(path).read_text(encoding="utf-8")).get("cells", []):
        for o in cell.get("outputs", []):
            name = o.get("metadata", {}).get("scrapbook", {}).get("name")
            if name is not None:
                out[name] = o.get("data", {})
    return out


def claim_rows(page: str) -> list[dict[str, str]]:
    """The rows of the claim tables (:meth:`ClaimTable.to_html`) in an HTML text: per row,
    its ``status`` and each column's unescaped text by column name."""
    rows = []
    for status, row in re.findall(r'<tr class="claim-(\w+)">(.*?)</tr>', page, re.S):
        cells = {k: html.unescape(re.sub(r"<[^>]+>", "", v)).strip()
                 for k, v in re.findall(r'<td class="col-(\w+)[^"]*">(.*?)</td>', row, re.S)}
        rows.append({"status": status, **cells})
    return rows


def claims_page(path) -> str:
    """The HTML of the claim table a notebook glued (``claims``), read from its stored
    outputs; "" when it glued none."""
    page = glued_outputs(path).get("claims", {}).get("application/papermill.record/text/html", "")
    return "".join(page) if isinstance(page, list) else page


def notebook_claims(path) -> list[tuple[str, str]]:
    """(claim, status) of each row of the claim table a notebook glued (``claims``), read
    from its stored outputs; [] when it glued none."""
    return [(r["claim"], r["status"]) for r in claim_rows(claims_page(path))]


def claims_summary(notebooks) -> str:
    """The report's opening table: per chapter (notebook stem) and in all, how many of
    the paper's claims it compares, reproduced and differing (markdown). Raises
    ValueError when one claim has rows in two chapters (one row per claim)."""
    from pathlib import Path

    rows, seen = [], {}
    for p in notebooks:
        name = Path(p).stem
        claims = notebook_claims(p)
        for c, _ in claims:
            if c in seen and seen[c] != name:
                raise ValueError(f"claim {c!r} has rows in {seen[c]} and {name}: one row per claim")
            seen[c] = name
        if claims:
            n = {"reproduced": 0, "differs": 0}
            for _, s in claims:
                n[s] = n.get(s, 0) + 1
            rows.append((name, len(claims), n["reproduced"], n["differs"]))
    total = [sum(r[i] for r in rows) for i in (1, 2, 3)]
    lines = ["| chapter | claims | reproduced | differ |", "| --- | ---: | ---: | ---: |"]
    lines += [f"| {n.replace('_', ' ')} | {c} | {r} | {d} |" for n, c, r, d in rows]
    lines.append(f"| **all** | **{total[0]}** | **{total[1]}** | **{total[2]}** |")
    return "\n".join(lines)
