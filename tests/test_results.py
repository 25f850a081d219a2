"""The registry of key results (brakelib.book.results): its formatting rules, its
records in the committed notebooks, and the rule that every page quotes a key result
from its record (the built HTML is checked in tests/test_browser.py)."""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from brakelib.book import results
from brakelib.book.paper import PAPER
from brakelib.book.report import claim_rows, claims_page, fmt
from brakelib.book.results import (REGISTRY, agrees_at_printed_precision, format_uncertain, stored_records,
                                   text)

ROOT = Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"
sys.path.insert(0, str(ROOT / "tools"))
import booktoc  # noqa: E402


@pytest.mark.parametrize("value, err, expected", [
    (0.14526, 0.0026, "0.1453 ± 0.0026"), (56.13, 4.2, "56 ± 4"), (1234.4, 15.0, "1234 ± 15"),
    (-162071.0, 1253.0, "-162100 ± 1300"), (0.82125, 0.00125, "0.8213 ± 0.0013"), (3.0, 0.0, "3 ± 0"),
])
def test_format_uncertain_cases(value, err, expected):
    assert format_uncertain(value, err) == expected


def test_format_uncertain_rounds_to_the_error_and_keeps_one_or_two_digits():
    rng = np.random.default_rng(1)
    for _ in range(500):
        v = rng.normal() * 10.0 ** rng.integers(-5, 6)
        e = abs(rng.normal()) * 10.0 ** rng.integers(-5, 6) + 1e-12
        sv, se = format_uncertain(v, e).split(" ± ")
        digits = se.replace(".", "").lstrip("0").rstrip("0") or "0"
        assert len(digits) <= 2, (v, e, se)
        assert abs(float(se) - e) <= 0.5 * e, (v, e, se)  # one significant digit is within 50%
        if "." in se:
            quantum = 10.0 ** -len(se.split(".")[1])
        else:  # an integer error: its last significant digit's place
            quantum = 10.0 ** (len(se) - len(se.rstrip("0")))
        assert abs(float(sv) - v) <= 0.5 * quantum * (1 + 1e-9), (v, e, sv, se)


@pytest.mark.parametrize("err", [-1.0, float("nan"), float("inf")])
def test_format_uncertain_refuses_a_bad_error(err):
    with pytest.raises(ValueError, match="err="):
        format_uncertain(1.0, err)


def test_text_places_the_unit_and_the_precision():
    assert text("lambda1_real", 56.13, 4.2) == "56 ± 4 1/s"
    assert text("contact_min_force_nominal", -4352.3) == "-4352 N"
    assert text("contact_tensile_nominal", 52.1) == "52%"
    assert text("mu_hb", 0.32152544) == "0.3215"
    assert text("mu_hb", None) == "—"
    with pytest.raises(KeyError, match="not a registered result; known: .*mu_hb"):
        text("mu_hopf", 0.3)


@pytest.mark.parametrize("printed, value, ok", [
    ("0.82", 0.8203, True), ("0.821", 0.8203, False), ("1.53e+03", 1534.0, True), ("1.53e+03", 1536.0, False),
    ("-4352 N", -4352.3, True), ("56 ± 4 1/s", 56.6, False), ("−0.0368", -0.03681, True),
])
def test_agreement_at_printed_precision(printed, value, ok):
    assert agrees_at_printed_precision(printed, value) is ok


def test_agreement_refuses_a_text_without_a_number():
    with pytest.raises(ValueError, match="no number"):
        agrees_at_printed_precision("none", 1.0)


@pytest.fixture()
def glued(monkeypatch):
    import myst_nb

    out = {}
    monkeypatch.setattr(myst_nb, "glue", lambda name, value, display=True: out.__setitem__(name, value))
    return out


def test_record_glues_the_text_and_a_full_precision_record(glued):
    results.record("lambda1_fundamental", np.float64(0.145263), 0.0026)
    rec = results.recorded("lambda1_fundamental")
    assert glued["lambda1_fundamental"] == "0.1453 ± 0.0026 1/s" == rec.text
    assert json.loads(glued["_result_lambda1_fundamental"]) == {"value": 0.145263, "uncertainty": 0.0026,
                                                                "text": rec.text}
    assert 'class="brakelib-result result-lambda1_fundamental"' in rec.html and rec.text in rec.html


def test_record_refuses_a_missing_or_an_undeclared_uncertainty(glued):
    with pytest.raises(ValueError, match="uncertainty required"):
        results.record("lambda1_real", 56.0)
    with pytest.raises(ValueError, match="uncertainty not declared"):
        results.record("mu_hb", 0.32, 0.01)
    results.record("lambda1_onset", None)  # not found: no value, no uncertainty
    assert results.recorded("lambda1_onset").text == "—"
    assert not any(k.startswith("_result_lambda1_real") for k in glued)


def test_recorded_names_the_home_of_a_result_not_recorded_here():
    with pytest.raises(KeyError, match="real_turns.*bifurcation_analysis.ipynb"):
        results.recorded("real_turns")


def test_every_quantity_has_a_chapter_home_and_a_real_claim():
    chapters = {Path(p).stem for p in booktoc.notebooks()}
    for q in REGISTRY.values():
        assert q.home in chapters, (q.key, q.home)
        assert q.description and q.method, q.key
        assert not q.claim or q.claim in PAPER, (q.key, q.claim)
    claims = [q.claim for q in REGISTRY.values() if q.claim]
    assert len(claims) == len(set(claims)), "one quantity per claim"


def test_every_quantity_is_recorded_by_its_home_notebook():
    recs = stored_records(BOOK)
    assert sorted(set(REGISTRY) - set(recs)) == []
    for key, rec in recs.items():
        assert rec.text == text(key, rec.value, rec.uncertainty), key


def _claim_ours(notebook: Path) -> dict[str, str]:
    """Claim description -> the "ours" cell of the claim table a notebook glued."""
    return {r["claim"]: r["ours"] for r in claim_rows(claims_page(notebook))}


def test_a_claims_ours_column_is_its_registered_quantity():
    """The claim table's "ours" and the registry's record are one value: a chapter that
    passed the claim another number than it recorded fails here."""
    recs = stored_records(BOOK)
    checked = 0
    for q in REGISTRY.values():
        if not q.claim:
            continue
        ours = _claim_ours(BOOK / f"{q.home}.ipynb")
        desc = PAPER[q.claim][1]
        assert desc in ours, (q.key, q.claim, sorted(ours))
        assert agrees_at_printed_precision(ours[desc], recs[q.key].value), (q.key, ours[desc], recs[q.key].value)
        checked += 1
    assert checked >= 5


def _markdown_sources() -> dict[str, str]:
    out = {p.name: p.read_text(encoding="utf-8") for p in BOOK.glob("*.md")}
    for p in BOOK.glob("*.ipynb"):
        cells = json.loads(p.read_text(encoding="utf-8"))["cells"]
        out[p.name] = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    return out


GLUE_REF = re.compile(r"\{glue(?::\w+)?\}`(?:[\w.]+::)?(\w+)(?::[^`]*)?`")
RESULT_REF = re.compile(r"\{result\}`(\w+)`")


def test_pages_quote_key_results_with_the_result_role_only():
    for name, text_ in _markdown_sources().items():
        glued = set(GLUE_REF.findall(text_)) & set(REGISTRY)
        assert not glued, f"{name} quotes {sorted(glued)} with glue: use {{result}}`key`"
        unknown = set(RESULT_REF.findall(text_)) - set(REGISTRY)
        assert not unknown, f"{name}: {sorted(unknown)} are not registered"


def retyped(sources: dict[str, str], recs: dict) -> list[tuple[str, str, str]]:
    """(page, key, number) for each registered number written into prose by hand, at 3
    or 4 significant digits (the paper's own two-digit values do not count)."""
    found = []
    for name, text_ in sources.items():
        prose = RESULT_REF.sub("", GLUE_REF.sub("", text_))
        for key, rec in recs.items():
            if not isinstance(rec.value, float) or rec.value == 0:
                continue
            for digits in (3, 4):
                s = fmt(abs(rec.value), digits)
                if len(s.replace(".", "").lstrip("0")) >= 3 and re.search(rf"(?<![\d.]){re.escape(s)}(?![\d])", prose):
                    found.append((name, key, s))
    return found


def test_no_page_retypes_a_key_result():
    assert retyped(_markdown_sources(), stored_records(BOOK)) == []


def test_the_retyping_check_catches_a_number():
    rec = {"mu_hb": results.Record("mu_hb", 0.32152544, None, "0.3215")}
    assert retyped({"x.md": "the Hopf point is at 0.322, see above"}, rec) == [("x.md", "mu_hb", "0.322")]
    assert retyped({"x.md": "the Hopf point is at {result}`mu_hb`, not 0.47 or 10.3225"}, rec) == []


def _outputs_text(notebook: Path) -> str:
    out = []
    for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]:
        for o in cell.get("outputs", []):
            t = o.get("text") or o.get("data", {}).get("text/markdown") or []
            out.append("".join(t))
    return "\n".join(out)


def test_the_chapters_that_recompute_the_real_brakes_spectrum_get_its_record():
    """The suppression chapter's as-built check and the contact chapter's bilateral case run
    the real brake at 10% damping themselves (they need the spectrum object): with the
    library's horizons and tolerance, as the real-brake chapter, so every chaotic verdict
    they print quotes the registered lambda_1 at its printed digits."""
    rec = stored_records(BOOK)["lambda1_real"]
    for name in ("suppression", "contact"):
        found = re.findall(r"chaotic squeal at [\d.]+ Hz, lambda_1 = (-?[\d.]+) \+- ([\d.]+) 1/s",
                           _outputs_text(BOOK / f"{name}.ipynb"))
        assert found, name
        for value, err in found:
            assert agrees_at_printed_precision(value, rec.value), (name, value, rec.value)
            assert agrees_at_printed_precision(err, rec.uncertainty), (name, err, rec.uncertainty)


def test_printed_occurrences_find_a_key_result_in_printed_output():
    """A code cell's printed line is found by its quantity's pattern, checked at the digits
    it prints, and a share printed as a fraction is scaled to the record's unit."""
    from brakelib.book.results import printed_occurrences

    (p,) = printed_occurrences("x\naccumulation of the cascade ~ 0.8203   paper onset of chaos 0.82\n")
    assert (p.key, p.number) == ("mu_inf", "0.8203") and p.agrees(0.82029) and not p.agrees(0.8213)
    (ns,) = printed_occurrences("Neimark-Sacker point at damping scale 0.51516: critical multipliers at angle 0.6")
    assert ns.key == "real_ns" and ns.agrees(51.5162) and not ns.agrees(0.51516)
    assert printed_occurrences("nominal mu_crit (eq. 19) = 0.3312, mu_s = 0.8") == []
