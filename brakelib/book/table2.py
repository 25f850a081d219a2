"""Table 2 against the paper: our suppression table beside the paper's printed values.

:func:`brakelib.design.suppression.suppression_table` computes, for any brake, the
change of each parameter that lifts mu_crit to a target (paper section 3.4); it knows
nothing of the paper's numbers. This module puts the paper's Table 2
(:data:`brakelib.book.paper.PAPER_TABLE2`) beside it: :func:`table2_normalisations`
computes the table under each modal-mass normalisation of eq. (13)
(:data:`brakelib.model.stability.NORMALISATIONS`) and compares all 28 cells with the
paper's, and :data:`PAPER_NOTES` says where the paper's own rows disagree with each other
or with its model.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from brakelib.book.paper import PAPER_TABLE2
from brakelib.design.suppression import SuppressionTable, suppression_table
from brakelib.model.presets import Params
from brakelib.model.stability import NORMALISATIONS, normalisation_code

__all__ = ["PAPER_TABLE2", "PAPER_NOTES", "Table2Cell", "Table2Comparison", "table2_normalisations"]

#: Where the paper's Table 2 needs a note: its own rows disagree, or its model differs from ours.
PAPER_NOTES: dict[str, str] = {
    "zeta_c": "paper: 'Not Possible' (falling friction secondary to stiffness coupling)",
    "k_mu2": "paper: -789700% = sign change with |k_mu2| x 7896 (text: '>7898x')",
    "theta_A": "paper: -95%; in our model the negative-sliding criterion ceases to exist at "
               "sin(theta_A) = zeta_c (-92.5%), the same condition as zeta_c x 13.3",
    "p": "paper's pressure law also changes m_b, k_b ([18], not given); ours: eq. (29) only",
}


@dataclass(frozen=True)
class Table2Cell:
    """One of Table 2's 28 cells: ``parameter``, ``direction``, the paper's value
    (``paper``, % or None for "not possible"/blank), ours under each normalisation
    (``ours``: name -> % or None) and the relative difference |ours - paper| / |paper|
    (``rel_diff``: name -> float, None where either value is None)."""

    parameter: str
    direction: str
    paper: float | None
    ours: dict[str, float | None]
    rel_diff: dict[str, float | None]

    def within(self, normalisation: str, tol: float = 0.1) -> bool:
        d = self.rel_diff[normalisation]
        return d is not None and d <= tol

    def same_verdict(self, normalisation: str) -> bool:
        """Possible / not possible as in the paper."""
        return (self.ours[normalisation] is None) == (self.paper is None)


@dataclass(frozen=True)
class Table2Comparison:
    """:func:`table2_normalisations`' result: the 28 ``cells``, the ``tables`` per
    normalisation, and per normalisation ``within_10pct`` (cells within 10% of the
    paper's printed values), ``compared`` (cells where ours or the paper has a value,
    the book's denominator), ``same_verdict`` (of 28: possible/not possible as in the
    paper), ``closest`` (cells where it is nearest the paper) and ``mu_crit_nominal``."""

    normalisations: tuple[str, ...]
    cells: tuple[Table2Cell, ...]
    tables: dict[str, SuppressionTable]

    def within_10pct(self, normalisation: str) -> int:
        return sum(c.within(normalisation) for c in self.cells)

    def compared(self, normalisation: str) -> int:
        return sum(not (c.paper is None and c.ours[normalisation] is None) for c in self.cells)

    def same_verdict(self, normalisation: str) -> int:
        return sum(c.same_verdict(normalisation) for c in self.cells)

    def closest(self, normalisation: str) -> int:
        """Cells where ``normalisation`` is (one of) the closest to the paper, among the
        cells where the normalisations do not all give the same difference."""
        n_best = 0
        for c in self.cells:
            d = {n: c.rel_diff[n] for n in self.normalisations if c.rel_diff[n] is not None}
            if normalisation not in d or len(d) < 2:
                continue
            best = min(d.values())
            winners = [n for n, v in d.items() if v <= best + 1e-4]
            n_best += normalisation in winners and len(winners) < len(self.normalisations)
        return n_best

    def differing_rows(self) -> list[str]:
        """Parameters whose cells are not the same (to 0.1%) under every normalisation."""
        out = []
        for c in self.cells:
            vals = [c.ours[n] for n in self.normalisations]
            same = all((v is None) == (vals[0] is None) for v in vals) and (
                vals[0] is None or all(abs(v - vals[0]) <= 1e-3 * max(abs(vals[0]), 1e-12) for v in vals))
            if not same and c.parameter not in out:
                out.append(c.parameter)
        return out

    def summary(self) -> dict[str, dict[str, Any]]:
        return {n: {"within_10pct": self.within_10pct(n), "compared": self.compared(n),
                    "closest": self.closest(n), "same_verdict": self.same_verdict(n), "of": len(self.cells),
                    "mu_crit_nominal": self.tables[n].mu_crit_nominal} for n in self.normalisations}

    def text(self) -> str:
        def pct(v):
            return "n.p." if v is None else f"{v:+.1f}%"

        def rel(v):
            return "" if v is None else f"({100 * v:.0f}%)"

        head = f"{'parameter':<9} {'dir':<4} {'paper':>9} " + " ".join(f"{n:>20}" for n in self.normalisations)
        lines = [head, "-" * len(head)]
        for c in self.cells:
            lines.append(f"{c.parameter:<9} {c.direction[:3]:<4} {pct(c.paper):>9} "
                         + " ".join(f"{pct(c.ours[n]) + ' ' + rel(c.rel_diff[n]):>20}" for n in self.normalisations))
        for n, s in self.summary().items():
            lines.append(f"{n}: {s['within_10pct']} of {s['compared']} within 10%, closest in {s['closest']}, "
                         f"same verdict in "
                         f"{s['same_verdict']} of {s['of']}, nominal mu_crit = {s['mu_crit_nominal']}")
        return "\n".join(lines)


def table2_normalisations(params: Params, normalisations: Sequence[str] = NORMALISATIONS,
                          **table_options) -> Table2Comparison:
    """Table 2 under each modal-mass normalisation, beside the paper's values.

    Table 2 (:func:`~brakelib.design.suppression.suppression_table`, negative-sliding
    criterion unless ``table_options`` say otherwise) under each normalisation of
    :data:`brakelib.model.stability.NORMALISATIONS`, side by side on all 28 cells with
    the paper's values (:data:`PAPER_TABLE2`) and each cell's relative difference. No
    parameter is tuned: the same brake and search for each.

    Parameters
    ----------
    params : Params
        The brake (the paper's real brake for a meaningful comparison).
    normalisations : sequence of str, optional
        Names from :data:`brakelib.model.stability.NORMALISATIONS`.
    **table_options
        Passed to :func:`~brakelib.design.suppression.suppression_table`.

    Returns
    -------
    Table2Comparison
        The 28 cells and the table under each normalisation.

    Raises
    ------
    ValueError
        An unknown normalisation, or a bad table option.
    """
    normalisations = tuple(normalisations)
    for n in normalisations:
        normalisation_code(n)
    tables = {n: suppression_table(params, normalisation=n, **table_options) for n in normalisations}
    cells = []
    for i, name in enumerate(tables[normalisations[0]].rows):
        for j, direction in enumerate(("decrease", "increase")):
            paper = PAPER_TABLE2[name.parameter][j]
            ours = {n: (tables[n].rows[i].decrease_pct, tables[n].rows[i].increase_pct)[j] for n in normalisations}
            rel = {n: None if v is None or paper is None else abs(v - paper) / abs(paper) for n, v in ours.items()}
            cells.append(Table2Cell(name.parameter, direction, paper, ours, rel))
    return Table2Comparison(normalisations, tuple(cells), tables)
