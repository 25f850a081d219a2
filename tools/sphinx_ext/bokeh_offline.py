"""BokehJS shipped with the book, for the interactive figures of
:mod:`brakelib.book.interactive` (the static site needs no CDN and no server).

The installed bokeh package's ``bokeh.min.js`` is copied into ``_static/bokeh/`` when
the build finishes, and the pages whose body holds an interactive figure (a
``brakelib-interactive`` div) load it, before the figures' own scripts run. The file
name carries bokeh's version, which must equal the version that wrote the figures
(the notebooks and the book are built in one environment).
"""
from pathlib import Path
import shutil

MARK = 'class="brakelib-interactive"'  # the figures' div (escaped where a docstring names it)


def _js_name() -> str:
    import bokeh

    return f"bokeh/bokeh-{bokeh.__version__}.min.js"


def _source() -> Path:
    import bokeh

    return Path(bokeh.__file__).parent / "server" / "static" / "js" / "bokeh.min.js"


def _page(app, pagename, templatename, context, doctree):
    if MARK in (context.get("body") or ""):
        app.add_js_file(_js_name(), priority=400)


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    dest = Path(app.outdir) / "_static" / _js_name()
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(_source(), dest)


def setup(app):
    app.connect("html-page-context", _page)
    app.connect("build-finished", _copy)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
