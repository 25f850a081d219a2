"""``brakelib explore`` in headless Chromium, as a user drives it.

Starts ``brakelib explore --preset fundamental --port <free> --no-browser`` as a real
process, opens its page in Debian's /usr/bin/chromium through playwright (never
``playwright install``; skipped with the reason where either is missing) with every
request that leaves 127.0.0.1 blocked and reported, and checks: the widgets render;
moving the mu_s slider (through its Bokeh model, by name) past eq. (19)'s mu_crit flips
the verdict and writes the state into the URL; the URL opens the same view in a new
tab; "simulate" fills the time history and gives an ``<audio>`` player with a
``data:`` URI; a bad exact value shows the command line's message and changes
nothing; SIGTERM stops the server with exit status 0 and frees its port.

    pytest tests/test_explore_browser.py -m browser
"""
from __future__ import annotations

import contextlib
import io
from pathlib import Path
from urllib.parse import urlparse

import pytest

import _explore
from conftest import chromium_missing

#: The most a simulation may take (a cold numba cache compiles the integrators first).
SIM_WAIT_MS = 480_000
SHOTS = Path(__file__).resolve().parents[1] / "_build" / "screenshots"

pytestmark = pytest.mark.browser


def _skip_reason() -> str | None:
    reason = chromium_missing()
    if reason:
        return reason
    try:
        import bokeh  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        return f"bokeh not importable: {exc}"
    return None


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    port = _explore.free_port()
    log = tmp_path_factory.mktemp("explore") / "server.log"
    proc, url = _explore.start(["--preset", "fundamental", "--port", str(port), "--no-browser"], log)
    proc.port = port
    yield proc, url
    _explore.stop(proc)
    proc.log.close()


@pytest.fixture(scope="module")
def browser(server, chromium):
    """The session's one Chromium (tests/conftest.py), once the server is up."""
    return chromium


def _open(browser, url):
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
    pg = ctx.new_page()
    pg.set_default_timeout(120_000)  # `make test` runs this beside the unit tests: pages load slower
    pg.blocked, pg.errors = [], []
    host = urlparse(url).netloc

    def route(r):
        if urlparse(r.request.url).netloc in (host, "") or r.request.url.startswith("data:"):
            r.continue_()
        else:
            pg.blocked.append(r.request.url)
            r.abort()

    pg.route("**/*", route)
    pg.on("pageerror", lambda exc: pg.errors.append(str(exc)))
    pg.goto(url)
    pg.wait_for_function("() => window.Bokeh && Bokeh.documents && Bokeh.documents.length > 0 && "
                         "Bokeh.documents[0].get_model_by_name('verdict') && "
                         "Bokeh.documents[0].get_model_by_name('verdict').text.length > 0", timeout=120_000)
    return ctx, pg


def _model(pg, name: str, attr: str):
    return pg.evaluate(f"() => Bokeh.documents[0].get_model_by_name({name!r}).{attr}")


def _cli_error(argv) -> str:
    """The one line ``brakelib ARGV`` prints for a refused input, without its prefix."""
    from brakelib.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 2
    return err.getvalue().strip().split(": error: ", 1)[1]


def test_explorer_in_chromium(server, browser):
    from brakelib.model.criteria import mu_crit_stiffness
    from brakelib.model.presets import fundamental

    proc, url = server
    mu_crit = mu_crit_stiffness(fundamental()).value
    ctx, pg = _open(browser, url)
    try:
        # the widgets render: every slider, the plots' canvases, the verdict below mu_crit
        sliders = pg.locator(".noUi-target")
        assert sliders.count() >= 18, sliders.count()
        assert pg.locator("canvas").count() >= 4
        assert "no chaotic squeal predicted" in _model(pg, "verdict", "text")
        assert pg.get_by_text("verdict:").first.is_visible()

        # mu_s past eq. (19)'s mu_crit: the verdict flips, the URL holds the state
        above = round(1.02 * mu_crit, 4)
        pg.evaluate(f"() => {{ Bokeh.documents[0].get_model_by_name('slider-mu_s').value = {above}; }}")
        pg.wait_for_function("() => Bokeh.documents[0].get_model_by_name('verdict').text"
                             ".includes('chaotic squeal possible')", timeout=60_000)
        assert f"mu_s = {above:.4g} above mu_crit = {mu_crit:.4g}" in _model(pg, "verdict", "text")
        pg.wait_for_function(f"() => window.location.search.includes('mu_s={above}')", timeout=30_000)
        assert "preset=fundamental" in pg.evaluate("() => window.location.search")

        # the same URL in a new tab opens the same view
        ctx2, pg2 = _open(browser, pg.url)
        try:
            assert _model(pg2, "slider-mu_s", "value") == pytest.approx(above)
            assert "chaotic squeal possible" in _model(pg2, "verdict", "text")
        finally:
            ctx2.close()

        # simulate: the time history fills, an <audio> player with a data: URI appears
        pg.get_by_role("button", name="simulate").click()
        pg.wait_for_function("() => Bokeh.documents[0].get_model_by_name('history-source').data.t.length > 0 && "
                             "Bokeh.documents[0].get_model_by_name('status').text.startsWith('simulated')",
                             timeout=SIM_WAIT_MS)
        audio = pg.locator("audio")
        audio.first.wait_for(state="attached", timeout=30_000)
        assert audio.first.get_attribute("src").startswith("data:audio/wav;base64,")
        assert "λ" in _model(pg, "lyapunov", "text")
        assert _model(pg, "section-source", "data.y_a.length") > 0

        # a bad exact value: the command line's message, and nothing changes
        want = _cli_error(["criteria", "--preset", "fundamental", "--set", "mu_s=-1"])
        box = pg.locator("input[placeholder*='mu_s=0.55']")
        box.fill("mu_s=-1")
        box.press("Enter")
        pg.wait_for_function(f"() => Bokeh.documents[0].get_model_by_name('message').text.includes({want!r})",
                             timeout=30_000)
        assert "chaotic squeal possible" in _model(pg, "verdict", "text")
        assert _model(pg, "slider-mu_s", "value") == pytest.approx(above)
        want = _cli_error(["suppress", "--damping-scale", "0"]).removesuffix(" (see brakelib suppress --help)")
        box.fill("damping=0")
        box.press("Enter")
        pg.wait_for_function(f"() => Bokeh.documents[0].get_model_by_name('message').text.includes({want!r})",
                             timeout=30_000)

        assert not pg.blocked, f"requests left 127.0.0.1: {pg.blocked}"
        assert not pg.errors, f"JavaScript errors: {pg.errors}"
        SHOTS.mkdir(parents=True, exist_ok=True)
        pg.screenshot(path=str(SHOTS / "explore.png"), full_page=True)
    finally:
        ctx.close()


def test_sigterm_stops_the_server_and_frees_its_port(server):
    proc, _ = server
    assert proc.poll() is None, _explore.read_log(proc)
    rc = _explore.stop(proc, timeout=60)
    assert rc == 0, f"exit status {rc}:\n{_explore.read_log(proc)}"
    assert _explore.port_free(proc.port)
    assert "brakelib explore: stopped" in _explore.read_log(proc)
