"""Render every page of the built book in headless Chromium, as a reader would.

Run by ``make test`` after the book is built (``make html``):

    pytest tests/test_browser.py -m browser

Uses playwright's Python driver with Debian's /usr/bin/chromium (never
``playwright install``).  Pages are served from ``_build/html`` over a loopback
HTTP server; any request that leaves 127.0.0.1 is blocked and reported, so the
book must render offline.  For each page it checks that every ``<img>`` loaded,
no text contains "Traceback", math typeset by MathJax (``mjx-container``, no
``mjx-merror``), and that ``report.html`` (when present) has a table. The reading
checks: no code, output, table, equation or figure is wider than the text column
(nothing cut off, at 1280 px), no nbval marker or bookkeeping call is visible, the
paper's equations carry the paper's numbers, every chapter figure has a caption
linking its data, and the API reference is present. Tables: every cell padded, no
two numbers touching, the claim column wide enough to read. Figures: each followed
by a caption "Figure N." (numbered in order) that links its data, and alt text that
is not a hashed file name. Full-page screenshots go to
``_build/screenshots/``.
"""
from __future__ import annotations

import functools
import http.server
import re
import subprocess
import threading
from pathlib import Path
from urllib.parse import urlparse

import pytest
from conftest import CHROMIUM, chromium_missing

ROOT = Path(__file__).resolve().parent.parent
HTML = ROOT / "_build" / "html"
SHOTS = ROOT / "_build" / "screenshots"
SKIP_PAGES = {"search.html", "genindex.html", "py-modindex.html"}

pytestmark = pytest.mark.browser


def _pages() -> list[str]:
    if not HTML.is_dir():
        return []
    return sorted(
        str(p.relative_to(HTML)) for p in HTML.rglob("*.html")
        if p.name not in SKIP_PAGES and not p.relative_to(HTML).parts[0].startswith("_")
    )


PAGES = _pages()


def _skip_reason() -> str | None:
    if not PAGES:
        return "_build/html has no pages: build the book first (`make html`)"
    return chromium_missing()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep pytest output clean
        pass


@pytest.fixture(scope="session")
def server():
    handler = functools.partial(_QuietHandler, directory=str(HTML))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="session")
def browser(chromium):
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    return chromium


@pytest.fixture()
def page(browser, server):
    ctx = browser.new_context(viewport={"width": 1280, "height": 900})
    pg = ctx.new_page()
    pg.set_default_timeout(120_000)  # `make test` runs this beside the unit tests: pages load slower
    pg.blocked = []      # requests that tried to leave the machine
    pg.failed = []       # local requests that 404'd or failed
    host = urlparse(server).netloc

    def route(r):
        if urlparse(r.request.url).netloc in (host, ""):
            r.continue_()
        else:
            pg.blocked.append(r.request.url)
            r.abort()

    pg.route("**/*", route)
    pg.on("response", lambda resp: resp.status >= 400 and pg.failed.append(
        f"{resp.status} {resp.url}"))
    pg.on("pageerror", lambda exc: pg.failed.append(f"JS error: {exc}"))
    yield pg
    ctx.close()


def test_chromium_available():
    """The browser the other tests drive runs and says what it is (or the reason
    they skip is visible in the summary)."""
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    out = subprocess.run([CHROMIUM, "--version"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "chromium" in out.stdout.lower(), out.stdout


def test_api_page_present():
    """The API reference is built from the docstrings of every sub-package."""
    if not PAGES:
        pytest.skip("_build/html not built")
    api = HTML / "book" / "api.html"
    assert api.is_file(), "book/api.html missing"
    text = api.read_text(encoding="utf-8")
    for mod in ("brakelib.model.criteria", "brakelib.dynamics.lyapunov", "brakelib.design.suppression",
                "brakelib.book.plotting"):
        assert f'id="module-{mod}"' in text, f"API page lacks {mod}"
    assert text.count('class="sig sig-object py"') > 40, "API page documents too few objects"


def test_mathjax_is_local():
    """The built HTML references the offline MathJax copy, not a CDN."""
    if not PAGES:
        pytest.skip("_build/html not built")
    assert (HTML / "_static" / "mathjax" / "tex-chtml.js").is_file()
    for rel in PAGES:
        text = (HTML / rel).read_text(encoding="utf-8")
        assert "cdn.jsdelivr.net" not in text and "mathjax@" not in text, rel


_IMAGES_JS = """async () => {
  const imgs = Array.from(document.images);
  for (const im of imgs) { im.loading = 'eager'; }
  await Promise.all(imgs.map(im => im.complete ? null :
      new Promise(res => { im.onload = im.onerror = res; setTimeout(res, 10000); })));
  return imgs.filter(im => !(im.complete && im.naturalWidth > 0))
             .map(im => im.getAttribute('src'));
}"""

_MATH_JS = """async () => {
  const math = document.querySelectorAll('.math, mjx-container, script[type^="math/tex"]').length;
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  return {math: math, mathjax: !!(window.MathJax && MathJax.version),
          rendered: document.querySelectorAll('mjx-container').length,
          errors: Array.from(document.querySelectorAll('mjx-merror'))
                       .map(e => e.getAttribute('data-mjx-error') || e.textContent)};
}"""


# Elements that must fit their column: visible code, outputs, tables, display math,
# images. Returns one description per offender.
_WIDTH_JS = """() => {
  const col = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
  const right = col.getBoundingClientRect().right;
  const sel = 'div.highlight pre, div.cell_output pre, div.output pre, table, div.math, ' +
              'mjx-container[display="true"], div.cell_output img, figure img';
  const bad = [];
  for (const el of col.querySelectorAll(sel)) {
    if (!el.offsetParent && el.tagName !== 'MJX-CONTAINER') continue;   // hidden (e.g. folded code)
    const r = el.getBoundingClientRect();
    if (r.width === 0) continue;
    // a table is its own horizontal scroll box (brakelib.css): wider content scrolls, it is not cut off
    const scrolls = ['auto', 'scroll'].includes(getComputedStyle(el).overflowX) && el.tagName === 'TABLE';
    const clipped = el.tagName !== 'IMG' && !scrolls && el.scrollWidth > el.clientWidth + 2;
    if (r.right > right + 2 || clipped) {
      bad.push(`${el.tagName.toLowerCase()}.${el.className}: right ${Math.round(r.right)} > column ${Math.round(right)}` +
               ` or content ${el.scrollWidth} > box ${el.clientWidth}: ` + (el.innerText || '').slice(0, 60));
    }
  }
  return bad;
}"""

_EQNO_JS = """() => Array.from(document.querySelectorAll('span.eqno')).map(e => e.textContent.replace(/[^0-9()]/g, ''))"""

#: Bookkeeping that must never show on a page (tags remove it or fold it away).
HIDDEN_WORDS = ("NBVAL_", "check_parameters(", "ClaimTable(", "claims.glue(", "glue_values(")
#: Pages whose equations carry the paper's numbers.
EQUATIONS = {"book/model.html": {"(1)", "(2)", "(3)", "(4)", "(5)"},
             "book/criteria.html": {"(8)", "(11)", "(19)", "(21)"}}
CHAPTERS = {"book/model.html", "book/criteria.html", "book/fundamental.html", "book/real_brake.html",
            "book/suppression.html"}


@pytest.mark.parametrize("rel", PAGES or ["<no pages>"])
def test_page_renders(page, server, rel):
    if rel == "<no pages>":
        pytest.skip("_build/html has no pages")
    page.goto(f"{server}/{rel}", wait_until="load")
    page.wait_for_load_state("networkidle")

    broken = page.evaluate(_IMAGES_JS)
    assert not broken, f"{rel}: images that did not load: {broken}"

    text = page.inner_text("body")
    assert "Traceback" not in text, f"{rel}: page shows a Python traceback"

    math = page.evaluate(_MATH_JS)
    if math["math"]:
        assert math["mathjax"], f"{rel}: page has math but MathJax did not load"
        assert math["rendered"] > 0, f"{rel}: MathJax produced no mjx-container"
        assert not math["errors"], f"{rel}: MathJax errors: {math['errors']}"

    if Path(rel).name == "report.html":
        assert page.locator("table").count() > 0, "report.html has no table"

    for word in HIDDEN_WORDS if rel != "book/api.html" else ():  # the API page documents them
        assert word not in text, f"{rel}: bookkeeping visible to readers: {word!r}"

    too_wide = page.evaluate(_WIDTH_JS)
    assert not too_wide, f"{rel}: blocks wider than the text column: {too_wide[:5]}"

    if rel in EQUATIONS:
        numbers = set(page.evaluate(_EQNO_JS))
        assert EQUATIONS[rel] <= numbers, f"{rel}: equation numbers {sorted(numbers)} lack {EQUATIONS[rel] - numbers}"
        assert page.locator("a.reference span.eqno, a[href*='#equation-']").count() > 0 or \
            page.locator("a[href*='equation-']").count() > 0, f"{rel}: no equation is referenced"

    if rel in CHAPTERS:
        figures = page.locator("div.cell_output img").count()
        captions = page.locator("p.brakelib-caption").count()
        assert figures and captions >= figures // 2, f"{rel}: {figures} figures but {captions} captions"
        data_links = page.locator("p.brakelib-caption a[href^='data/']").count()
        assert data_links > 0 or rel == "book/model.html" and captions, f"{rel}: no caption links its data"

    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / (rel.replace("/", "__")[:-5] + ".png")), full_page=True)

    assert not page.failed, f"{rel}: failed requests / JS errors: {page.failed}"
    assert not page.blocked, f"{rel}: tried to load off-machine resources: {page.blocked}"


# ---------------------------------------------------------------- reading checks

#: Pages whose output figures must each carry a numbered caption with a data link.
FIGURE_PAGES = sorted(CHAPTERS | {"book/bifurcation_analysis.html"})
#: Pages with claim tables or other HTML tables.
TABLE_PAGES = sorted(CHAPTERS | {"book/bifurcation_analysis.html", "book/report.html"})

_TABLES_JS = r"""() => {
  const num = /^[\[(]?\s*[-+\u2212]?(\d[\d,]*\.?\d*|\.\d+)(e[-+]?\d+)?\s*%?(\s*,\s*[-+\u2212]?(\d[\d,]*\.?\d*|\.\d+)(e[-+]?\d+)?%?)*\s*[\])]?$/i;
  const textBox = (cell) => { const r = document.createRange(); r.selectNodeContents(cell); return r.getBoundingClientRect(); };
  const out = {tables: 0, cells: 0, unpadded: [], touching: [], narrowClaim: []};
  for (const table of document.querySelectorAll('article table')) {
    if (!table.offsetParent) continue;
    out.tables++;
    for (const row of table.rows) {
      const cells = Array.from(row.cells);
      cells.forEach((c, i) => {
        out.cells++;
        const s = getComputedStyle(c);
        const pl = parseFloat(s.paddingLeft), pr = parseFloat(s.paddingRight);
        if ((pl < 4 || pr < 4) && out.unpadded.length < 5) out.unpadded.push(`${c.tagName} "${c.innerText.slice(0, 30)}" padding ${pl}/${pr} px`);
        if (i === 0) return;
        const a = cells[i - 1], at = a.innerText.trim(), bt = c.innerText.trim();
        if (!(num.test(at) && num.test(bt))) return;
        const gap = textBox(c).left - textBox(a).right;
        if (gap < 6 && out.touching.length < 5) out.touching.push(`"${at}" | "${bt}": ${gap.toFixed(1)} px`);
      });
    }
    if (table.classList.contains('reproduction-table')) {
      const first = table.querySelector('tbody tr td');
      if (first && first.getBoundingClientRect().width < 180)
        out.narrowClaim.push(`${table.dataset.section}: claim column ${Math.round(first.getBoundingClientRect().width)} px`);
    }
  }
  return out;
}"""


@pytest.mark.parametrize("rel", TABLE_PAGES)
def test_tables_are_readable(page, server, rel):
    """Claim tables, Table 1, Table 2: every cell padded (>= 4 px a side), no two
    adjacent numbers' text closer than 6 px ("-0.000323-474.8%"), and a claim column
    of at least 180 px (it wrapped to five lines at 90 px)."""
    if rel not in PAGES:
        pytest.skip(f"{rel} not built")
    page.goto(f"{server}/{rel}", wait_until="load")
    res = page.evaluate(_TABLES_JS)
    assert res["tables"] > 0, f"{rel}: no table"
    assert not res["unpadded"], f"{rel}: cells without padding: {res['unpadded']}"
    assert not res["touching"], f"{rel}: numbers running together: {res['touching']}"
    assert not res["narrowClaim"], f"{rel}: {res['narrowClaim']}"


_FIGURES_JS = r"""() => {
  const out = [];
  const imgs = Array.from(document.querySelectorAll('article div.cell_output img'));
  imgs.forEach((img, k) => {
    // the caption savefig writes is the first one after the image, before the next image
    let cap = null;
    const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_ELEMENT);
    walker.currentNode = img;
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
      if (n.tagName === 'IMG') break;
      if (n.matches('p.brakelib-caption')) { cap = n; break; }
    }
    out.push({alt: img.getAttribute('alt') || '', src: img.getAttribute('src'),
              caption: cap ? cap.innerText.trim() : null,
              version: cap ? cap.getAttribute('data-brakelib-caption') : null,
              data: cap ? Array.from(cap.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))
                             .filter(h => /\.(csv|npz|json)$/.test(h)) : []});
  });
  return out;
}"""
HEX_NAME = re.compile(r"[0-9a-f]{16,}")


def _stored_by_current_savefig(rel: str) -> bool:
    """Whether the committed notebook's figure captions were written by this edition
    of :func:`brakelib.book.plotting.savefig` (it marks them with its CAPTION_VERSION)."""
    from brakelib.book.plotting import CAPTION_VERSION

    nb = ROOT / "book" / (Path(rel).stem + ".ipynb")
    return nb.is_file() and f'data-brakelib-caption=\\"{CAPTION_VERSION}\\"' in nb.read_text(encoding="utf-8")


@pytest.mark.parametrize("rel", FIGURE_PAGES)
def test_every_figure_has_a_numbered_caption_with_data(page, server, rel):
    """Each output image is followed by a caption "Figure N." (N = 1, 2, ... in order)
    with a link to its data (.csv, .npz or .json), and its alt text is not a hashed
    file name. The numbers and alt texts come from tools/sphinx_ext/reading.py and
    are checked on every page; a caption or data link missing from notebook outputs
    stored before savefig wrote them is an expected failure until the notebook is
    re-executed (``make refresh-notebooks NB=...``)."""
    if rel not in PAGES:
        pytest.skip(f"{rel} not built")
    page.goto(f"{server}/{rel}", wait_until="load")
    figs = page.evaluate(_FIGURES_JS)
    assert figs, f"{rel}: no figure"
    hashed = [f["alt"] for f in figs if not f["alt"].strip() or HEX_NAME.search(f["alt"])]
    assert not hashed, f"{rel}: alt texts that are hashed file names or empty: {hashed[:3]}"
    captioned = [f for f in figs if f["caption"] is not None]
    numbers = [re.match(r"Figure (\d+)\.\s", f["caption"]) for f in captioned]
    assert all(numbers), f"{rel}: captions without 'Figure N.': {[f['caption'][:40] for f in captioned]}"
    assert [int(m.group(1)) for m in numbers] == list(range(1, len(numbers) + 1)), f"{rel}: figures numbered out of order"
    for f in captioned:  # the alt text is the caption's own words
        assert f["alt"].startswith(f["caption"].split(" Made by ")[0][:40]), (rel, f["alt"][:60], f["caption"][:60])
    missing = [f"{f['src'].rsplit('/', 1)[-1][:12]}: " + ("no caption" if f["caption"] is None else "no data link")
               for f in figs if f["caption"] is None or not f["data"]]
    if missing and not _stored_by_current_savefig(rel):
        pytest.xfail(f"{rel}: stored outputs predate savefig's captions and data links ({len(missing)} of "
                     f"{len(figs)} figures: {missing[:3]}); re-execute the notebook")
    assert not missing, f"{rel}: figures without a caption or a data link: {missing}"


_AUDIO_JS = r"""() => Array.from(document.querySelectorAll('audio')).map(a => {
  const fig = a.closest('figure');
  const cap = fig ? fig.innerText : '';
  return {src: a.getAttribute('src') || (a.querySelector('source') || {}).src || '', caption: cap,
          playable: a.canPlayType('audio/wav')};
})"""


@pytest.mark.parametrize("rel", ["book/real_brake.html", "book/fundamental.html"])
def test_squeal_players_play_what_they_say(page, server, rel):
    """Each chapter's players: a data-URI WAV (plays offline) that Chromium can play,
    decoding to the caption's sample rate and length, whose dominant frequency is the
    caption's within 2%."""
    import base64
    import io

    from scipy.io import wavfile

    from brakelib.dynamics.audio import dominant_frequency

    if rel not in PAGES:
        pytest.skip(f"{rel} not built")
    page.goto(f"{server}/{rel}", wait_until="load")
    players = page.evaluate(_AUDIO_JS)
    assert players, f"{rel}: no audio element"
    for p in players:
        assert p["src"].startswith("data:audio/wav;base64,"), f"{rel}: not a data URI: {p['src'][:40]}"
        assert p["playable"], f"{rel}: Chromium cannot play audio/wav"
        rate, x = wavfile.read(io.BytesIO(base64.b64decode(p["src"].split(",", 1)[1])))
        m = re.search(r"([\d.]+) s of sound at (\d+) Hz.*?dominant ([\d.]+) Hz", p["caption"], re.S)
        assert m, f"{rel}: caption without length, rate and dominant frequency: {p['caption'][:200]}"
        assert rate == int(m.group(2)) and x.size == pytest.approx(float(m.group(1)) * rate, abs=1)
        assert dominant_frequency(x.astype(float), rate) == pytest.approx(float(m.group(3)), rel=0.02)


_PARAMS_JS = """(oid) => {
  const dt = document.getElementById(oid);
  if (!dt) return null;
  const dd = dt.nextElementSibling;
  const heads = Array.from(dd.querySelectorAll(':scope > dl.field-list > dt'));
  const head = heads.find(h => h.textContent.trim().startsWith('Parameters'));
  if (!head) return [];
  const box = head.nextElementSibling.getBoundingClientRect();
  if (box.width === 0 || box.height === 0) return [];
  return Array.from(head.nextElementSibling.querySelectorAll('li > p > strong')).map(s => s.textContent.trim());
}"""

API_TABLES = {
    "brakelib.dynamics.lyapunov.lyapunov_spectrum": ("system", "t_transient", "check", "solver", "**options"),
    "brakelib.dynamics.solver.SolverOptions": ("method", "dt", "rtol", "atol", "min_step", "max_steps"),
    "brakelib.dynamics.orbits.periodic_orbit": ("system", "guess", "plane", "crossings"),
    "brakelib.dynamics.continuation.continue_equilibria": ("base", "param", "lam_range"),
    "brakelib.studies.maps.lyapunov_map": ("base", "x_name", "t_transient", "**options"),
    "brakelib.dynamics.sweep.sweep": ("func", "grid", "backend", "**options"),
    "brakelib.model.params.Params": ("m_a", "k_H", "mu_s", "unilateral"),
}


@pytest.mark.parametrize("oid", list(API_TABLES))
def test_api_page_shows_a_parameter_table(page, server, oid):
    """The API reference, opened in Chromium, lists the entry point's parameters (its
    numpydoc Parameters section rendered as a visible field list)."""
    if not PAGES:
        pytest.skip("_build/html not built")
    page.goto(f"{server}/book/api.html", wait_until="load")
    names = page.evaluate(_PARAMS_JS, oid)
    assert names is not None, f"{oid} is not on the API page"
    missing = [n for n in API_TABLES[oid] if n not in names]
    assert not missing, f"{oid}: the parameter table lacks {missing} (shows {names})"


QUOTED = re.compile(r'<abbr\b[^>]*\bclass=["\']brakelib-result result-(\w+)["\'][^>]*>(.*?)</abbr>', re.S)


def test_every_quoted_key_result_is_its_record():
    """The registry of key results (``brakelib.book.results``): every value a page
    quotes is the text its home notebook recorded (the notebooks the HTML was built
    from, staged in ``_build/src/book``); the report lists every key result; and a claim
    table's "ours" cell, wherever it is pasted, agrees with its quantity's record at the
    digits it prints."""
    import html as html_

    from brakelib.book.paper import PAPER
    from brakelib.book.report import claim_rows
    from brakelib.book.results import REGISTRY, agrees_at_printed_precision, stored_records

    if not PAGES:
        pytest.skip("_build/html has no pages: build the book first (`make html`)")
    src = ROOT / "_build" / "src" / "book"
    recs = stored_records(src if src.is_dir() else ROOT / "book")
    by_claim = {PAPER[q.claim][1]: q.key for q in REGISTRY.values() if q.claim}
    seen, wrong, claims_checked = {}, [], 0
    for rel in PAGES:
        page = (HTML / rel).read_text(encoding="utf-8")
        for key, shown in QUOTED.findall(page):
            shown = html_.unescape(re.sub(r"<[^>]+>", "", shown)).strip()
            seen.setdefault(key, set()).add(rel)
            if key not in recs or shown != recs[key].text:
                wrong.append((rel, key, shown, recs[key].text if key in recs else None))
        for cells in claim_rows(page):
            key = by_claim.get(cells.get("claim"))
            if key is not None:
                claims_checked += 1
                if not agrees_at_printed_precision(cells["ours"], recs[key].value):
                    wrong.append((rel, key, cells["ours"], recs[key].value))
    assert not wrong, wrong
    missing = sorted(k for k in REGISTRY if "book/report.html" not in seen.get(k, ()))
    assert not missing, f"the report does not list {missing}"
    assert claims_checked >= 2 * sum(1 for q in REGISTRY.values() if q.claim)  # chapter and report


_CODE_OUTPUT = re.compile(r'<div class="output (?:stream|text_plain)\b[^"]*"><div class="highlight"><pre>(.*?)</pre>', re.S)


def test_every_printed_key_result_is_its_record():
    """The registry of key results in the code cells' printed output: every line of
    every page that prints a key result (its quantity's ``printed`` patterns,
    ``brakelib.book.results.printed_occurrences``) shows the record at the digits it
    prints, and every pattern is found on some page, so that a printout whose wording
    changed fails instead of going unchecked."""
    import html as html_

    from brakelib.book.results import REGISTRY, printed_occurrences, stored_records

    if not PAGES:
        pytest.skip("_build/html has no pages: build the book first (`make html`)")
    src = ROOT / "_build" / "src" / "book"
    recs = stored_records(src if src.is_dir() else ROOT / "book")
    found, wrong = set(), []
    for rel in PAGES:
        for block in _CODE_OUTPUT.findall((HTML / rel).read_text(encoding="utf-8")):
            for p in printed_occurrences(html_.unescape(re.sub(r"<[^>]+>", "", block))):
                found.add((p.key, p.pattern))
                if not p.agrees(recs[p.key].value):
                    wrong.append((rel, p.key, p.number, recs[p.key].value, p.line.strip()))
    assert not wrong, wrong
    patterns = {(q.key, e if isinstance(e, str) else e[0]) for q in REGISTRY.values() for e in q.printed}
    assert patterns <= found, f"patterns no page prints: {sorted(patterns - found)}"


#: Pages with interactive twins of their figures (brakelib.book.interactive).
INTERACTIVE = ["book/bifurcation_analysis.html", "book/fundamental.html", "book/real_brake.html",
               "book/suppression.html"]

_BOKEH_JS = r"""() => {
  const figs = window.Bokeh ? Object.values(Bokeh.index).filter(v => v.model.type === 'Figure') : [];
  return {
    bokeh: window.Bokeh ? Bokeh.version : null,
    divs: document.querySelectorAll('div.brakelib-interactive').length,
    views: figs.map(v => {
      const m = v.model;
      const legends = m.below.concat(m.center, m.right).filter(x => x.type === 'Legend');
      return {
        width: v.el.getBoundingClientRect().width,
        renderers: m.renderers.length,
        hover: m.toolbar.tools.some(t => t.type === 'HoverTool'),
        hide: legends.length > 0 && legends.every(l => l.click_policy === 'hide'),
        items: legends.reduce((s, l) => s + l.items.length, 0),
      };
    }),
  };
}"""

# the data point nearest the middle of the first figure, and where it is on the screen
_HOVER_TARGET_JS = r"""() => {
  const v = Object.values(Bokeh.index).filter(v => v.model.type === 'Figure')[0];
  v.el.scrollIntoView();
  const xr = v.model.x_range, yr = v.model.y_range;
  let best = {d: Infinity};
  for (const r of v.model.renderers) {
    const d = r.data_source && r.data_source.data;
    if (!d || !d.x || !d.y) continue;
    for (let i = 0; i < d.x.length; i++) {
      const e = Math.abs((d.x[i] - xr.start) / (xr.end - xr.start) - 0.5) + Math.abs((d.y[i] - yr.start) / (yr.end - yr.start) - 0.5);
      if (isFinite(e) && e < best.d) best = {d: e, x: d.x[i], y: d.y[i]};
    }
  }
  const rect = v.canvas_view.el.getBoundingClientRect();
  return {x: best.x, y: best.y, px: rect.left + v.frame.x_scale.compute(best.x),
          py: rect.top + v.frame.y_scale.compute(best.y), left: rect.left, top: rect.top};
}"""

_TOOLTIPS_JS = r"""() => {
  const out = [];
  const walk = root => root.querySelectorAll('*').forEach(e => {
    if (e.shadowRoot) walk(e.shadowRoot);
    if (typeof e.className === 'string' && e.className.includes('bk-Tooltip') && e.shadowRoot)
      out.push(Array.from(e.shadowRoot.children).filter(c => c.tagName !== 'STYLE').map(c => c.innerText).join(' '));
  });
  walk(document);
  return out;
}"""


@pytest.mark.parametrize("rel", INTERACTIVE)
def test_interactive_figures_work_from_files_offline(page, rel):
    """Each interactive twin on the page, opened from ``_build/html`` as a file, is
    drawn by the BokehJS the book ships (no request leaves the machine, no JS error),
    fills the text column and has a legend whose entries hide their layer; hovering
    the data point nearest the middle of the first one shows a tooltip with that
    point's values under the axis names."""
    if rel not in PAGES:
        pytest.skip(f"{rel} not built")
    page.goto((HTML / rel).as_uri(), wait_until="load")
    n = page.locator("div.brakelib-interactive").count()
    assert n > 0, f"{rel}: no interactive figure"
    page.wait_for_function(
        f"() => window.Bokeh && Object.values(Bokeh.index).filter(v => v.model.type === 'Figure').length >= {n}",
        timeout=30000)
    info = page.evaluate(_BOKEH_JS)
    import bokeh

    assert info["bokeh"] == bokeh.__version__, info["bokeh"]
    assert len(info["views"]) == n, info
    for v in info["views"]:
        assert v["renderers"] > 0 and v["hover"] and v["hide"] and v["items"] > 0, v
        assert v["width"] > 500, f"{rel}: an interactive figure is only {v['width']:.0f} px wide"
    t = page.evaluate(_HOVER_TARGET_JS)
    page.mouse.move(t["left"] + 5, t["top"] + 5)
    page.mouse.move(t["px"], t["py"], steps=8)
    page.wait_for_function(f"() => ({_TOOLTIPS_JS})().some(s => s.trim().length > 0)", timeout=30000)
    shown = " ".join(page.evaluate(_TOOLTIPS_JS))
    assert f"{t['x']:.5f}" in shown, (rel, t, shown[:300])
    assert not page.failed, f"{rel}: failed requests / JS errors: {page.failed}"
    assert not page.blocked, f"{rel}: tried to load off-machine resources: {page.blocked}"
