"""The registry of the book's key results: each quantity the book or the report states
more than once is defined here once, computed in one chapter (its *home*), and quoted
everywhere else from that chapter's record.

A :class:`Quantity` names what is measured, its unit, the method and settings it is
computed with (the basis of every comparison that quotes it) and what its ``±`` means.
Its home notebook computes the value and calls :func:`record`, which glues the text a
reader sees (``value ± uncertainty unit``, at the quantity's printed precision) and a
full-precision record beside it. Every page, the home included, quotes the quantity
with the ``{result}`` role of the book's ``results`` Sphinx extension
(``tools/sphinx_ext/results.py``): it pastes the recorded text, marks it
``class="brakelib-result result-<key>"`` and puts the description and the method in
its tooltip, so one value appears everywhere, and a test of the built HTML
(``tests/test_results_html.py``) checks every occurrence against the record.

Examples
--------
>>> from brakelib.book.results import REGISTRY, text
>>> REGISTRY["mu_hb"].home
'bifurcation_analysis'
>>> text("lambda1_fundamental", 0.14526, 0.0026)
'0.1453 ± 0.0026 1/s'
"""
from __future__ import annotations

import ast
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brakelib.book.report import fmt, glued_outputs

__all__ = ["Quantity", "REGISTRY", "Record", "record", "text", "format_uncertain", "stored_records",
           "tooltip", "agrees_at_printed_precision", "printed_occurrences", "Printed",
           "recorded"]

#: what a quantity's ``±`` stands for
STDERR = "standard error of the block means"
BRACKET = "half-width of the bracket the bisection ends with"


@dataclass(frozen=True)
class Quantity:
    """One key result of the book.

    Parameters
    ----------
    key : str
        Registry key; also the glue name in its home notebook.
    home : str
        Stem of the notebook that computes it (``book/<home>.ipynb``).
    description : str
        What it is, in words (the tooltip and the report's key-results table).
    unit : str
        Unit of the value ("" for a dimensionless number or a text).
    method : str
        How it is computed: method, tolerance, horizon, normalisation.
    digits : int
        Significant digits printed when no uncertainty is recorded.
    uncertainty : str
        What ``±`` means (:data:`STDERR`, :data:`BRACKET`), or "" when none is recorded.
    claim : str
        Key of the paper's claim (:data:`brakelib.book.paper.PAPER`) whose "ours" column is
        this quantity, or "".
    printed : tuple of str or (str, float)
        Where code cells print the quantity: regular expressions in which ``{number}``
        stands for the printed number, matched line by line against every code cell's
        printed output (:func:`printed_occurrences`); ``(pattern, factor)`` where the
        number times ``factor`` is the value (a share printed as a fraction of a value
        in %). The HTML test checks every match against the record and that every
        pattern still matches somewhere.
    """

    key: str
    home: str
    description: str
    unit: str
    method: str
    digits: int = 3
    uncertainty: str = ""
    claim: str = ""
    printed: tuple = ()


_CONT = "pseudo-arclength continuation of the exact system (shooting for cycles), located to 1e-9"
_SPEC = ("Benettin/QR spectrum, adaptive DOPRI5 tangent integrator at the chapter's rtol (printed beside "
         "it), with its own rtol/100 convergence check")

REGISTRY: dict[str, Quantity] = {q.key: q for q in (
    Quantity("mu_hb", "bifurcation_analysis", "Hopf point of the fundamental model with the friction slope",
             "", "exact linearisation at each mu_s (falling branch of eq. (5) included); " + _CONT, digits=4,
             printed=(r"Hopf point mu_s = {number}", r"Hopf \(HB\) +mu_s = {number}",
                      r"with the friction slope \(.*\): {number}")),
    Quantity("l1", "bifurcation_analysis", "first Lyapunov coefficient at that Hopf point (negative: supercritical)",
             "", "Kuznetsov's formula with finite-difference second and third derivatives",
             printed=(r"l1 = {number}: ",)),
    Quantity("mu_pd_small", "bifurcation_analysis", "subcritical period doubling of the small cycle", "",
             _CONT, digits=4,
             printed=(r"small cycle's period doubling at mu_s = {number}",
                      r"to its period doubling at mu_s = {number}",
                      r"small cycle at its period doubling, mu_s = {number}",
                      r"small cycle PD \(subcritical\) +mu_s = {number}")),
    Quantity("pd_small_coefficient", "bifurcation_analysis", "flip coefficient c of the small cycle's period "
             "doubling (normal form u -> -u + c u^3: c < 0 subcritical)", "",
             "Kuznetsov's critical normal form of the Poincare return map (section v_a = 0, |q| = 1 in SI state "
             "units), finite differences of the map at rtol 1e-11 (dynamics.normal_forms.orbit_normal_form)",
             uncertainty="error estimate of those finite differences (steps h, 2h, 4h)",
             printed=(r"flip coefficient c = {number}",)),
    Quantity("pd_small_criticality", "bifurcation_analysis", "criticality of the small cycle's period doubling", "",
             "the sign of its flip coefficient"),
    Quantity("mu_lpc", "bifurcation_analysis", "fold of cycles where the large cycle is born", "", _CONT, digits=4,
             printed=(r"fold of cycles at mu_s = {number}", r"fold of cycles \(LPC\) +mu_s = {number}")),
    Quantity("mu_pd1", "bifurcation_analysis", "first period doubling of the large cycle", "", _CONT, digits=4,
             printed=(r"PD 1: +1 -> +2 crossings at mu_s = {number}", r"PD 1 \(1 -> 2\) +mu_s = {number}")),
    Quantity("mu_pd2", "bifurcation_analysis", "second period doubling of the large cycle", "", _CONT, digits=4,
             printed=(r"PD 2: +2 -> +4 crossings at mu_s = {number}", r"PD 2 \(2 -> 4\) +mu_s = {number}")),
    Quantity("mu_inf", "bifurcation_analysis", "onset of chaos by the period-doubling cascade (its accumulation point)",
             "", "geometric extrapolation of the located doublings with their Feigenbaum ratios; " + _CONT,
             digits=4, claim="chaos_onset_fundamental",
             printed=(r"accumulation of the cascade ~ {number}", r"{number} the cascade's last located doubling")),
    Quantity("real_ns", "bifurcation_analysis", "Neimark-Sacker point of the real brake's cycle, as a share of "
             "nominal damping", "%", _CONT,
             printed=((r"Neimark-Sacker point at damping scale {number}", 100.0),)),
    Quantity("real_turns", "bifurcation_analysis", "squeal periods per turn of the torus born at that "
             "Neimark-Sacker point", "squeal periods", "2 pi / the angle of the critical Floquet multipliers",
             printed=(r"one turn of the torus in {number} squeal periods",)),
    Quantity("real_chenciner", "bifurcation_analysis", "Chenciner point on the real brake's Neimark-Sacker curve "
             "(10% damping), where the torus born on the curve changes between super- and subcritical", "psi",
             "NS curve of the cycle continued in (mu_s, p) (dynamics.cycle_curves), located where the NS coefficient "
             "d of dynamics.normal_forms changes sign, to the finite-difference error of d", digits=4,
             printed=(r"NS of the real brake's cycle: .*CH at p = {number}",)),
    Quantity("real_cusp_of_cycles", "bifurcation_analysis", "cusp of cycles on the real brake's fold-of-cycles "
             "curve (10% damping): the least pressure at which the cycle born at the Hopf point folds back and "
             "forward again (two folds, hysteresis)", "psi",
             "LPC curve of the cycle continued in (mu_s, p) (dynamics.cycle_curves), located where the fold "
             "coefficient a (its eigenvector oriented along the curve) changes sign", digits=4,
             printed=(r"LPC of the real brake's cycle: .*CPC at p = {number}",)),
    Quantity("mu_coupling", "criteria", "onset of stiffness mode coupling, fundamental model (eq. (19))", "",
             "closed form of eq. (19), equal to the root of its discriminant", digits=4,
             claim="mu_coupling_fundamental",
             printed=(r"stiffness coupling at mu = {number} \(eq\. 19\)",
                      r"^fundamental +mu_crit stiffness \(eq\. 19\) = {number}",
                      r"^fundamental +delta_a = -1: eq\. \(19\) mu_crit = +{number}")),
    Quantity("mu_hopf_structural", "criteria", "Hopf point with structural damping only (c_si = 0, the paper's basis)",
             "", "root of the growth rate of the eigenvalues with the friction slope left out", digits=4,
             claim="mu_hopf_fundamental",
             printed=(r"Hopf \(structural damping only, the paper's basis\) at mu = {number}",)),
    Quantity("lambda1_onset", "fundamental", "onset of chaos by the largest Lyapunov exponent", "",
             "smallest mu_s at which lambda_1 passes lyapunov.chaos_test, by bisection over the chapter's onset "
             "range (lambda_1 alone, lyapunov.INDICATOR_RTOL)", uncertainty=BRACKET,
             printed=(r"lambda_1 onset \([^)]*\): mu_s = {number}",)),
    Quantity("lambda1_fundamental", "fundamental", "largest Lyapunov exponent of the fundamental model at "
             "mu_s = 0.85", "1/s", _SPEC, uncertainty=STDERR,
             printed=(r"mu_s = 0\.85: K = \S+ from \d+ section points; lambda_1 = {number}",)),
    Quantity("dimension_fundamental", "fundamental", "Kaplan-Yorke dimension at mu_s = 0.85", "", _SPEC,
             claim="dimension_fundamental"),
    Quantity("lambda1_real", "real_brake", "largest Lyapunov exponent of the real brake at 10% damping", "1/s",
             _SPEC, uncertainty=STDERR,
             printed=(r"0\.1 x damping, bilateral : lambda = \[ *{number}", r"^as built +lambda = \[ *{number}",
                      r"^as built .*lambda_1 = {number} \+-")),
    Quantity("dimension_real", "real_brake", "Kaplan-Yorke dimension of the real brake at 10% damping", "", _SPEC,
             claim="dimension_real",
             printed=(r"^rtol = 1e-07 +\[.*\] 1/s +dimension {number}",)),
    Quantity("nb_sub_chaotic", "real_brake", "chaotic points of the 5 x 5 sub-grid of the 10%-damping "
             "neighbourhood", "", "the full spectrum's chaos test at each point (library default rtol)"),
    Quantity("contact_min_force_nominal", "contact", "smallest bilateral contact force of the real brake at "
             "nominal damping", "N", "simulated over the chapter's record (contact.contact_loads), adaptive DOPRI5",
             digits=4,
             printed=(r"real brake, 1 x nominal damping +N = +\S+ N: min contact force +{number} N",)),
    Quantity("contact_tensile_nominal", "contact", "share of the time the bilateral contact force is tensile "
             "(real brake, nominal damping)", "%", "the same record", digits=2,
             printed=(r"real brake, 1 x nominal damping .*tensile {number}% of the time",)),
    Quantity("contact_kept", "contact", "real-brake motions that keep their kind with a contact that can open",
             "", "spectrum and section of each motion, bilateral against unilateral contact"),
    Quantity("table2_hits", "suppression", "Table 2 entries within 10% of the paper's", "",
             "eq. (21) with the library's default c_si normalisation, one parameter at a time",
             printed=(r"^real +within 10%: {number} of",)),
    Quantity("mu_crit_nominal", "suppression", "mu_crit of the real brake at 10% damping (eq. (21)), Table 2's "
             "starting point", "", "eq. (21) with k_mu2 held at the brake's value as mu varies, as Table 2 does "
             "(the criteria chapter's table lets it follow eq. (22) instead), and the library's default c_si "
             "normalisation", digits=4,
             printed=(r"nominal mu_crit \(eq\. 21\) = {number}",
                      r"^real +within 10%: .*mu_crit = {number} +<- default")),
)}


@dataclass(frozen=True)
class Record:
    """A quantity's value as its home notebook recorded it.

    Parameters
    ----------
    key : str
        Registry key.
    value : float, int or str
        Full-precision value (a text for qualitative results).
    uncertainty : float or None
        The ``±`` (see :attr:`Quantity.uncertainty`), or None.
    text : str
        What a reader sees: :func:`text` of the value.
    """

    key: str
    value: Any
    uncertainty: float | None
    text: str

    @property
    def html(self) -> str:
        """The text marked as the ``{result}`` role marks it, for generated prose
        (a notebook's Markdown output)."""
        import html

        q = REGISTRY[self.key]
        return (f'<abbr class="brakelib-result result-{self.key}" title="{html.escape(tooltip(q), quote=True)}">'
                f"{html.escape(self.text)}</abbr>")


def format_uncertain(value: float, err: float) -> str:
    """``value ± err`` with the error to two significant digits and the value to the
    same decimal place (a leading digit of 3 or more keeps one digit).

    Parameters
    ----------
    value, err : float
        The value and its (positive, finite) uncertainty.

    Returns
    -------
    str
        E.g. ``"0.1453 ± 0.0026"``, ``"56 ± 4"``.

    Raises
    ------
    ValueError
        If ``err`` is negative or not finite.
    """
    if not (math.isfinite(err) and err >= 0):
        raise ValueError(f"err={err!r}: must be a finite number >= 0")
    if err == 0:
        return f"{value:.6g} ± 0"
    exp = math.floor(math.log10(err))
    lead = int(err / 10 ** exp)
    decimals = -(exp - (1 if lead < 3 else 0))
    if decimals > 0:
        return f"{value:.{decimals}f} ± {err:.{decimals}f}"
    q = 10 ** (-decimals)
    return f"{round(value / q) * q:.0f} ± {round(err / q) * q:.0f}"


def text(key: str, value: Any, uncertainty: float | None = None) -> str:
    """The text a reader sees for ``key``: the value at the quantity's precision (or
    to its uncertainty), then its unit.

    Parameters
    ----------
    key : str
        A key of :data:`REGISTRY`.
    value : float, int, str or None
        The value (None: "—").
    uncertainty : float, optional
        Its ``±``.

    Returns
    -------
    str
        E.g. ``"0.3215"``, ``"56 ± 4 1/s"``, ``"52%"``; "—" for None.

    Raises
    ------
    KeyError
        If ``key`` is not registered.
    """
    q = _quantity(key)
    if uncertainty is not None and isinstance(value, (int, float)) and math.isfinite(float(value)):
        s = format_uncertain(float(value), float(uncertainty))
    else:
        s = fmt(value, q.digits)
    if not q.unit or s == "—":
        return s
    return s + q.unit if q.unit == "%" else f"{s} {q.unit}"


def _quantity(key: str) -> Quantity:
    try:
        return REGISTRY[key]
    except KeyError:
        raise KeyError(f"{key!r} is not a registered result; known: {', '.join(sorted(REGISTRY))}") from None


#: the records made in this process (a notebook's kernel), by key: :func:`recorded`
_RECORDED: dict[str, Record] = {}


def record(key: str, value: Any, uncertainty: float | None = None) -> None:
    """Record a key result in its home notebook: glue its text under ``key`` and its
    full-precision :class:`Record` under ``_result_<key>``; :func:`recorded` gives it back
    for the notebook's own prose.

    Parameters
    ----------
    key : str
        A key of :data:`REGISTRY`.
    value : float, int, str or None
        The value the notebook computed.
    uncertainty : float, optional
        Its ``±`` (required when the quantity declares one and the value is not None,
        refused when it declares none).

    Raises
    ------
    KeyError
        If ``key`` is not registered.
    ValueError
        If the uncertainty is missing where the quantity declares one, or given where it
        declares none.
    """
    from myst_nb import glue

    q = _quantity(key)
    if value is not None and bool(q.uncertainty) != (uncertainty is not None):
        raise ValueError(f"{key}: uncertainty {'required' if q.uncertainty else 'not declared'}"
                         + (f" ({q.uncertainty})" if q.uncertainty else ""))
    if hasattr(value, "item"):
        value = value.item()
    rec = Record(key, value, None if uncertainty is None else float(uncertainty), text(key, value, uncertainty))
    glue(key, rec.text, display=False)
    glue(f"_result_{key}", json.dumps({"value": rec.value, "uncertainty": rec.uncertainty, "text": rec.text}),
         display=False)
    _RECORDED[key] = rec


def recorded(key: str) -> Record:
    """The :class:`Record` that :func:`record` made of ``key`` in this process.

    Parameters
    ----------
    key : str
        A key of :data:`REGISTRY`.

    Returns
    -------
    Record
        Its ``text`` and ``html`` are what the notebook's own prose quotes.

    Raises
    ------
    KeyError
        If ``key`` has not been recorded here (a notebook quotes a result before
        computing it, or another chapter's).
    """
    try:
        return _RECORDED[key]
    except KeyError:
        raise KeyError(f"{key!r} has not been recorded in this kernel: its home is "
                       f"{_quantity(key).home}.ipynb") from None


def stored_records(book_dir: str | Path) -> dict[str, Record]:
    """Every :class:`Record` the notebooks under ``book_dir`` hold in their stored outputs.

    Parameters
    ----------
    book_dir : str or Path
        Folder of the notebooks (``book/``, or a staged or executed copy).

    Returns
    -------
    dict of str to Record
        By key; a registered quantity whose home holds no record is absent.
    """
    out: dict[str, Record] = {}
    for home in dict.fromkeys(q.home for q in REGISTRY.values()):
        path = Path(book_dir) / f"{home}.ipynb"
        if not path.exists():
            continue
        glued = glued_outputs(path)
        for q in REGISTRY.values():
            data = glued.get(f"_result_{q.key}") if q.home == home else None
            if data is None:
                continue
            raw = data["application/papermill.record/text/plain"]
            d = json.loads(ast.literal_eval("".join(raw) if isinstance(raw, list) else raw))
            out[q.key] = Record(q.key, d["value"], d["uncertainty"], d["text"])
    return out


def tooltip(q: Quantity) -> str:
    """What a quoted value's tooltip says: the description, the method and what ``±`` means.

    Parameters
    ----------
    q : Quantity

    Returns
    -------
    str
        The ``title`` of the quoted value.
    """
    return f"{q.description}; {q.method}" + (f"; ± is the {q.uncertainty}" if q.uncertainty else "")


_NUMBER = re.compile(r"^\s*([-+−]?)(\d+)(?:\.(\d*))?(?:e([-+]?\d+))?")


def agrees_at_printed_precision(printed: str, value: float) -> bool:
    """Whether a printed number is ``value`` rounded to the digits it shows.

    ``"0.82"`` agrees with 0.8203 (half a unit of its last place is 0.005), ``"1.53e+03"``
    with 1534 (half of 10), ``"0.821"`` does not agree with 0.8203.

    Parameters
    ----------
    printed : str
        The number as a page shows it (a leading sign, decimals and an exponent are
        read; anything after the number, a unit or ``±``, is ignored).
    value : float
        The recorded value.

    Returns
    -------
    bool
        True when ``|value - printed| <= half a unit of the printed last place``.

    Raises
    ------
    ValueError
        If ``printed`` does not start with a number.
    """
    m = _NUMBER.match(printed)
    if m is None:
        raise ValueError(f"printed={printed!r}: no number at its start")
    sign, whole, frac, exp = m.groups()
    frac = frac or ""
    x = float(f"{'-' if sign in '-−' and sign else ''}{whole}.{frac or '0'}e{exp or 0}")
    half = 0.5 * 10.0 ** (int(exp or 0) - len(frac))
    return abs(float(value) - x) <= half * (1 + 1e-9) + 1e-300


#: What ``{number}`` in a :attr:`Quantity.printed` pattern matches.
_PRINTED_NUMBER = r"([-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?)"


@dataclass(frozen=True)
class Printed:
    """One place a code cell prints a key result (:func:`printed_occurrences`): the
    quantity's ``key``, the ``pattern`` that found it, the ``number`` as printed, the
    ``factor`` to its unit and the whole ``line``."""

    key: str
    pattern: str
    number: str
    factor: float
    line: str

    def agrees(self, value: float) -> bool:
        """Whether the printed number is ``value`` at its printed digits."""
        return agrees_at_printed_precision(self.number, float(value) / self.factor)


def printed_occurrences(text: str) -> list[Printed]:
    """Every line of ``text`` (a code cell's printed output) that prints a key result,
    by the quantities' :attr:`Quantity.printed` patterns.

    Parameters
    ----------
    text : str
        Printed output, one or more lines.

    Returns
    -------
    list of Printed
        One per pattern match, in line order.

    Examples
    --------
    >>> [(p.key, p.number) for p in printed_occurrences("accumulation of the cascade ~ 0.8203   paper 0.82")]
    [('mu_inf', '0.8203')]
    """
    out = []
    for line in text.splitlines():
        for q in REGISTRY.values():
            for entry in q.printed:
                pattern, factor = (entry, 1.0) if isinstance(entry, str) else entry
                m = re.search(pattern.replace("{number}", _PRINTED_NUMBER), line)
                if m:
                    out.append(Printed(q.key, pattern, m.group(1), float(factor), line))
    return out
