"""``brakelib explore``: the brake in a local web page, with sliders.

A Bokeh server, embedded (:class:`bokeh.server.server.Server` with a
:class:`~bokeh.application.handlers.function.FunctionHandler`), listens on
127.0.0.1 only and serves its own JavaScript (nothing is fetched from the internet).
Each browser tab is a session with its own brake. Everything the page shows is
computed by :mod:`brakelib.cli.explore_state` (no Bokeh there); this module only lays
out the widgets and plots and moves values between them:

- sliders for mu_s, the damping scale, theta (deg), p (psi), k_H and every other
  Table 1 symbol, and a text box for an exact ``NAME=VALUE`` (the ``--set`` syntax);
  a refused value shows the command line's message and changes nothing;
- as a slider moves: the eigenvalues of the linearisation (complex plane), the growth
  rate, both mu_crit (eqs. 19 and 21), the verdict of ``brakelib criteria`` and the
  squeal frequency;
- "simulate" runs a short simulation in a background thread (one at a time for the
  whole server) and shows the time history, the phase portrait, the Poincare
  section, lambda_1 and a player of the squeal's sound, with its progress;
- the settings are kept in the page's URL query (``?preset=real&damping=0.1&mu_s=0.5``),
  so the address bar always holds a link to the current view.

SIGTERM or Ctrl-C stops the server cleanly (exit status 0).
"""
from __future__ import annotations

import argparse
import html
import logging
import signal
import sys
import textwrap
import threading
from functools import partial

from brakelib.model.presets import PRESETS

from . import UsageError, params_from_args
from .validate import integer, parse_set

#: Default port (Bokeh's own default).
DEFAULT_PORT = 5006
#: One simulation at a time in this server (two cores; and warnings are caught per run).
_SIM_LOCK = threading.Lock()
#: How a value is written into the state from a slider: 6 significant digits.
_SLIDER_DIGITS = ".6g"


def _fmt(v, unit: str = "", spec: str = ".5g") -> str:
    from . import fmt

    return fmt(v, spec, unit)


def _esc(text) -> str:
    return html.escape(str(text))


class _Session:
    """One browser tab: its state, widgets and plots."""

    def __init__(self, doc, initial, params_file: str | None):
        from brakelib.cli import explore_state as ex

        self.ex, self.doc, self.params_file = ex, doc, params_file
        self.syncing = False
        self.running = False
        self.state, errors = self._initial_state(initial, self._query(doc))
        self.brake = ex.brake(self.state, params_file)
        self._build_controls(ex.slider_specs(self.brake, self._base()))
        self._build_analysis()
        self._build_simulation()
        self._layout(doc)
        self.message.text = "\n".join(errors)
        self._show_analysis()

    def _build_controls(self, specs) -> None:
        """The sliders, the preset menu, the exact-value box and the refusal message."""
        from bokeh.models import Div, PrintfTickFormatter, Select, Slider, TextInput

        self.sliders = {}
        for name, s in specs.items():
            w = Slider(title=s.title, start=s.start, end=s.end, step=s.step, value=s.value, name=f"slider-{name}",
                       format=PrintfTickFormatter(format="%.5g"), width=300)
            w.on_change("value", partial(self._on_slider, name))
            self.sliders[name] = w
        self.preset = Select(title="preset (Table 1 column)", value=self.brake.undamped.name.rstrip("*")
                             if self.brake.undamped.name.rstrip("*") in PRESETS else "fundamental",
                             options=sorted(PRESETS), name="preset", width=300)
        self.preset.on_change("value", self._on_preset)
        self.exact = TextInput(title="exact value NAME=VALUE (as --set, or damping=S)",
                               placeholder="e.g. mu_s=0.55 or damping=0.1", name="exact", width=300)
        self.exact.on_change("value", self._on_exact)
        self.message = Div(text="", name="message", width=300, render_as_text=True,
                           styles={"color": "#b00020", "white-space": "pre-wrap"})

    def _build_analysis(self) -> None:
        """What updates as a slider moves: the brake, the verdict, the numbers, the eigenvalues."""
        from bokeh.models import ColumnDataSource, Div, Span
        from bokeh.plotting import figure

        self.label = Div(text="", name="brake", width=860)
        self.verdict = Div(text="", name="verdict", width=560, render_as_text=True, styles={"font-weight": "bold"})
        self.summary = Div(text="", name="summary", width=560)
        self.eig_source = ColumnDataSource({"re": [], "im": [], "color": []}, name="eigen-source")
        fig = figure(title="eigenvalues of the linearisation (1/s)", width=560, height=330, name="eigen-plot",
                     x_axis_label="Re λ (1/s)", y_axis_label="Im λ (rad/s)", tools="pan,wheel_zoom,reset,save")
        fig.scatter("re", "im", color="color", size=11, source=self.eig_source)
        fig.add_layout(Span(location=0, dimension="height", line_color="#888", line_dash="dashed"))
        self.eig_plot = fig

    def _build_simulation(self) -> None:
        """The simulate button, its status, lambda_1, the sound and the three plots."""
        from bokeh.models import Button, ColumnDataSource, Div
        from bokeh.plotting import figure

        self.button = Button(label="simulate", button_type="primary", name="simulate", width=140)
        self.button.on_click(self._on_simulate)
        self.status = Div(text="press simulate for a short run of the nonlinear model", name="status", width=700)
        self.lyap = Div(text="", name="lyapunov", width=860)
        self.audio = Div(text="", name="audio", width=860)
        self.hist_source = ColumnDataSource({"t": [], "v_a": [], "y_a": []}, name="history-source")
        self.sec_source = ColumnDataSource({"y_a": [], "v_a": []}, name="section-source")
        tools = "pan,wheel_zoom,box_zoom,reset,save"
        self.hist_plot = figure(title="time history", width=560, height=280, name="history-plot",
                                x_axis_label="t (s)", y_axis_label="v_a (m/s)", tools=tools)
        self.hist_plot.line("t", "v_a", source=self.hist_source)
        self.phase_plot = figure(title="phase portrait", width=420, height=280, name="phase-plot",
                                 x_axis_label="y_a (m)", y_axis_label="v_a (m/s)", tools=tools)
        self.phase_plot.line("y_a", "v_a", source=self.hist_source, line_alpha=0.7)
        self.sec_plot = figure(title="Poincaré section", width=420, height=280, name="section-plot",
                               x_axis_label="y_a (m)", y_axis_label="v_a (m/s)", tools=tools)
        self.sec_plot.scatter("y_a", "v_a", source=self.sec_source, size=4, color="#c0392b")

    def _layout(self, doc) -> None:
        """The page: controls left, analysis and simulation right; the state into the URL."""
        from bokeh.events import DocumentReady
        from bokeh.layouts import column, row
        from bokeh.models import CustomJS, Div

        ex = self.ex
        # the settings into the address bar: the server writes the query here, the page moves it to the URL
        self.url_state = Div(text="", name="url-state", visible=False)
        self.url_state.js_on_change("text", CustomJS(code=(
            "const q = cb_obj.text; window.history.replaceState(null, '', q ? '?' + q : window.location.pathname);")))
        doc.on_event(DocumentReady, lambda event: self._write_url())
        main = [self.sliders[n] for n in ex.MAIN_SLIDERS]
        more = [self.sliders[n] for n in ex.OTHER_SLIDERS]
        controls = column(self.preset, *main, self.exact, self.message,
                          Div(text="<b>every other Table 1 symbol</b>", width=300), *more, name="controls")
        results = column(self.label, self.verdict, self.summary, self.eig_plot, name="results")
        sim = column(row(self.button, self.status), self.lyap, self.audio, self.hist_plot,
                     row(self.phase_plot, self.sec_plot), self.url_state, name="simulation")
        doc.add_root(row(controls, column(results, sim), name="layout"))
        doc.title = "brakelib explore"

    # -- state -------------------------------------------------------------
    @staticmethod
    def _query(doc) -> dict:
        ctx = getattr(doc, "session_context", None)
        req = getattr(ctx, "request", None) if ctx is not None else None
        return dict(getattr(req, "arguments", None) or {})

    def _initial_state(self, initial, query: dict):
        """The command line's settings, then the URL's one entry at a time (a preset
        other than the command line's starts from that preset alone); a bad entry is
        left out and its refusal shown."""
        ex = self.ex
        state, errors = initial, []
        q = ex.State.from_query(query)
        if q.preset is not None and q.preset != initial.preset:
            try:
                state = ex.change(ex.State(), "preset", q.preset, self.params_file)
            except UsageError as e:
                errors.append(f"URL preset={q.preset}: {e}")
        entries = ([(ex.DAMPING, q.damping)] if ex.DAMPING in query else []) + list(q.sets)
        for name, value in entries:
            try:
                state = ex.change(state, name, value, self.params_file)
            except UsageError as e:
                errors.append(f"URL {name}={value}: {e}")
        return state, errors

    def _base(self):
        """The brake the slider ranges are built around: the preset (and file) alone."""
        return self.ex.brake(self.ex.State(preset=self.state.preset), self.params_file)

    def _apply(self, new_state, source: str | None = None) -> None:
        self.state = new_state
        self.brake = self.ex.brake(new_state, self.params_file)
        self.message.text = ""
        self._sync_sliders(skip=source)
        self._show_analysis()
        self._write_url()

    def _refuse(self, e: Exception) -> None:
        self.message.text = str(e)
        self._sync_sliders()  # back to the brake in force

    def _sync_sliders(self, skip: str | None = None, rebuild: bool = False) -> None:
        specs = self.ex.slider_specs(self.brake, self._base())
        self.syncing = True
        try:
            for name, s in specs.items():
                w = self.sliders[name]
                if rebuild:
                    w.update(start=s.start, end=s.end, step=s.step)
                else:  # only widen a range (never move the ends under a dragging hand)
                    w.update(start=min(w.start, s.value), end=max(w.end, s.value))
                if name != skip and w.value != s.value:
                    w.value = s.value
        finally:
            self.syncing = False

    def _write_url(self) -> None:
        self.url_state.text = self.state.query()

    # -- callbacks -----------------------------------------------------------
    def _on_slider(self, name, attr, old, new) -> None:
        if self.syncing:
            return
        try:
            new_state = self.ex.change(self.state, name, format(float(new), _SLIDER_DIGITS), self.params_file)
        except UsageError as e:
            self._refuse(e)
            return
        self._apply(new_state, source=name)

    def _on_preset(self, attr, old, new) -> None:
        if self.syncing:
            return
        try:
            new_state = self.ex.change(self.ex.State(), "preset", new, self.params_file)
        except UsageError as e:
            self._refuse(e)
            return
        self.state = new_state
        self.brake = self.ex.brake(new_state, self.params_file)
        self.message.text = ""
        self._sync_sliders(rebuild=True)
        self._show_analysis()
        self._write_url()

    def _on_exact(self, attr, old, new) -> None:
        text = (new or "").strip()
        if not text:
            return
        try:
            name, value = self.ex.parse_entry(text)
            if name == "preset":
                raise UsageError("preset: choose it in the preset menu")
            new_state = self.ex.change(self.state, name, value, self.params_file)
        except UsageError as e:
            self._refuse(e)  # the text stays in the box, to be corrected
            return
        self._apply(new_state)
        self.exact.value = ""

    # -- display -------------------------------------------------------------
    def _show_analysis(self) -> None:
        a = self.ex.analyse(self.brake.params)
        self.label.text = f"<b>brake:</b> {_esc(self.brake.label)}"
        color = "#b00020" if a.chaos_possible else "#1e7d32"
        self.verdict.styles = {"font-weight": "bold", "color": color}
        self.verdict.text = f"verdict: {a.verdict}"

        def line(what, value, reason):
            shown = _esc(value) if reason is None or value != "undefined" else f"undefined ({_esc(reason)})"
            return f"<tr><td>{what}</td><td>{shown}</td></tr>"

        rows = [
            line("growth rate max Re λ", _fmt(a.growth_rate, "1/s"), a.eigenvalues_reason),
            line("squeal frequency |Im λ| / 2π", _fmt(a.squeal_frequency, "Hz"), a.squeal_frequency_reason),
            line("μ_crit, eq. (19) stiffness coupling", _fmt(a.mu_crit_stiffness), a.mu_crit_stiffness_reason),
            line("μ_crit, eq. (21) negative sliding", _fmt(a.mu_crit_negative_sliding),
                 a.mu_crit_negative_sliding_reason),
            line("coupling", _fmt(a.summary.get("coupling")), a.summary.get("coupling_reason")),
        ]
        self.summary.text = f"<table>{''.join(rows)}</table>"
        ev = a.eigenvalues
        self.eig_source.data = {"re": ev.real.tolist(), "im": ev.imag.tolist(),
                                "color": ["#c0392b" if x > 0 else "#2c7fb8" for x in ev.real]}

    # -- simulation ----------------------------------------------------------
    def _on_simulate(self) -> None:
        if self.running:
            return
        self.running = True
        self.button.disabled = True
        prm, label = self.brake.params, self.brake.label
        self.status.text = f"simulating {_esc(label)}: waiting for the server's simulation slot..."
        threading.Thread(target=self._simulate, args=(prm, label), daemon=True, name="brakelib-simulate").start()

    def _later(self, fn, *a) -> None:
        try:
            self.doc.add_next_tick_callback(partial(fn, *a))
        except Exception:  # noqa: BLE001 -- the session was closed meanwhile
            pass

    def _simulate(self, prm, label) -> None:
        try:
            with _SIM_LOCK:
                res = self.ex.simulate(prm, progress=lambda text: self._later(self._progress, label, text))
        except Exception as e:  # noqa: BLE001 -- shown in the page, the server goes on
            self._later(self._failed, label, f"{type(e).__name__}: {e}")
            return
        self._later(self._show_simulation, label, res)

    def _progress(self, label, text) -> None:
        self.status.text = f"simulating {_esc(label)}: {_esc(text)}"

    def _failed(self, label, why) -> None:
        self.running = False
        self.button.disabled = False
        self.status.text = f"simulation of {_esc(label)} failed: {_esc(why)}"

    def _show_simulation(self, label, res) -> None:
        self.running = False
        self.button.disabled = False
        r = res.reasons
        self.hist_plot.title.text = f"time history: {label}"
        if res.t is not None:
            self.hist_source.data = {"t": res.t.tolist(), "v_a": res.y[:, 2].tolist(), "y_a": res.y[:, 0].tolist()}
        if res.section is not None:
            pts = res.section.points
            self.sec_source.data = {"y_a": pts[:, 0].tolist(), "v_a": pts[:, 2].tolist()}
            self.sec_plot.title.text = (f"Poincaré section {res.section.plane} = {res.section.value:.4g} m "
                                        f"({len(res.section)} points)")
        if res.lambda1 is not None:
            verdict = "chaotic" if res.chaotic else "not chaotic"
            self.lyap.text = (f"λ<sub>1</sub> = {_fmt(res.lambda1)} ± {_fmt(res.lambda1_stderr, spec='.2g')} 1/s "
                              f"({verdict} by the chaos test of <code>brakelib lyapunov</code>, over a short record)")
        else:
            self.lyap.text = f"λ<sub>1</sub>: undefined ({_esc(r.get('lyapunov'))})"
        # autoplay: the press of "simulate" was the user's gesture that browsers ask for before sound
        self.audio.text = (res.audio_html.replace("<audio controls", "<audio controls autoplay", 1) if res.audio_html
                           else f"no sound: {_esc(r.get('sound'))}")
        failed = [f"{k}: {v}" for k, v in r.items()]
        notes = "; ".join(_esc(n) for n in res.notes)
        self.status.text = (f"simulated {_esc(label)} in {res.seconds:.1f} s (squeal period {res.period:.4g} s)"
                            + (f"; {_esc(res.section_note)}" if res.section_note else "")
                            + (f"; failed: {_esc('; '.join(failed))}" if failed else "")
                            + (f"; warnings: {notes}" if notes else ""))


def _initial(args) -> "object":
    """The State of the command line's --preset, --set and --damping-scale (validated)."""
    from brakelib.cli import explore_state as ex

    sets = []
    for item in args.sets:
        name, _ = parse_set(item)  # the command line's check
        sets = [(k, v) for k, v in sets if k != name] + [(name, item.split("=", 1)[1].strip())]
    state = ex.State(preset=args.preset, sets=tuple(sets),
                     damping="1" if args.damping_scale is None else format(args.damping_scale, "r"))
    ex.brake(state, args.params)
    return state


def _explore(args) -> None:
    try:
        import bokeh  # noqa: F401
        from bokeh.application import Application
        from bokeh.application.handlers.function import FunctionHandler
        from bokeh.server.server import Server
    except ImportError as e:
        raise UsageError(f"brakelib explore needs Bokeh ({e}); install requirements.txt's pin, e.g. "
                         "pip install bokeh==3.9.2") from None
    from brakelib.cli import explore_state as ex

    params_from_args(args)  # the command line's checks and messages, before any server starts
    initial = _initial(args)
    print(f"brakelib explore: preparing {args.brake} (compiling the model's kernels on the first run)...",
          file=sys.stderr, flush=True)
    ex.analyse(ex.brake(initial, args.params).params)  # compile/load the kernels before the first page
    for name in ("bokeh", "tornado"):
        logging.getLogger(name).setLevel(logging.WARNING)

    def make_doc(doc):
        _Session(doc, initial, args.params)

    host = "127.0.0.1"
    try:
        server = Server({"/": Application(FunctionHandler(make_doc))}, address=host, port=args.port,
                        allow_websocket_origin=[f"{host}:{args.port}", f"localhost:{args.port}"], num_procs=1)
    except OSError as e:
        raise UsageError(f"--port {args.port}: cannot listen on {host}:{args.port} ({e.strerror or e}); "
                         "choose another --port") from None
    server.start()
    url = f"http://{host}:{args.port}/"
    loop = server.io_loop
    stopping = []

    def stop(*_):
        if stopping:
            return
        stopping.append(True)
        print("brakelib explore: stopping", file=sys.stderr, flush=True)
        server.stop()
        loop.stop()

    aio = loop.asyncio_loop
    for sig in (signal.SIGTERM, signal.SIGINT):
        aio.add_signal_handler(sig, stop)
    print(f"brakelib explore: serving {url} (Ctrl-C or SIGTERM stops it)", flush=True)
    if not args.no_browser:
        loop.add_callback(server.show, "/")
    try:
        loop.start()
    finally:
        for sig in (signal.SIGTERM, signal.SIGINT):
            aio.remove_signal_handler(sig)
        if not stopping:
            server.stop()
    print("brakelib explore: stopped", file=sys.stderr, flush=True)


def register(sub: argparse._SubParsersAction) -> None:
    from brakelib.cli.explore_state import MAIN_SLIDERS, OTHER_SLIDERS

    from .validate import number

    p = sub.add_parser(
        "explore", help="the brake in a local web page: sliders, eigenvalues, mu_crit, verdict, simulation, sound",
        description=textwrap.fill(
            "Serve a page on http://127.0.0.1:PORT/ (Bokeh, local only, no internet) with a slider for each of "
            f"{', '.join(MAIN_SLIDERS)} and every other Table 1 symbol ({', '.join(OTHER_SLIDERS)}), and a box "
            "for an exact NAME=VALUE (the --set syntax; damping=S for the scale). As a slider moves the page shows "
            "the eigenvalues of the linearisation (complex plane), the growth rate max Re(lambda), the squeal "
            "frequency |Im(lambda)|/2pi of the unstable eigenvalue, mu_crit of eq. (19) (stiffness coupling) and "
            "eq. (21) (negative sliding) and the verdict of 'brakelib criteria'. A refused value shows the "
            "message the command line gives for it. 'simulate' runs, in the background, 100 squeal periods of "
            "transient and then a time history (30 periods), a Poincare section (200 points), lambda_1 "
            "(300 periods, one tangent vector) and 1 s of the squeal as sound, with its progress. The settings "
            "are kept in the page's URL query (e.g. ?preset=real&damping=0.1&mu_s=0.5), so the address is a link "
            "to the view. Ctrl-C or SIGTERM stops the server (exit status 0).", 88))
    p.add_argument("--preset", choices=sorted(PRESETS), default=None,
                   help="base parameter set (Table 1 column); default fundamental, or the file's 'preset'")
    p.add_argument("--params", metavar="FILE.toml", help="TOML file of NAME = VALUE overrides (optional 'preset') "
                   "the page starts from; default: none")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                   help="start with one parameter changed (repeatable), e.g. --set mu_s=0.6; default: none")
    p.add_argument("--damping-scale", type=number("--damping-scale", lo=0, lo_open=True), default=None,
                   metavar="S", help="start with c_a and c_b multiplied by S (default: 1)")
    p.add_argument("--port", type=integer("--port", lo=1, hi=65535), default=DEFAULT_PORT,
                   help="port on 127.0.0.1 to serve the page on")
    p.add_argument("--no-browser", action="store_true",
                   help="do not open a browser tab (print the address only)")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="show the traceback of an unexpected error")
    p.set_defaults(func=_explore)
