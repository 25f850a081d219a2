"""Drop duplicate <script> entries from each page's context.

sphinx-thebe 0.3.1 registers its inline config script (``const THEBE_JS_URL =
...``) with both the registry and the HTML builder under Sphinx 7.4, so every
page declares it twice and the browser logs "Identifier 'THEBE_JS_URL' has
already been declared".  Thebe is unused here; this keeps the first copy.
"""


def _dedupe(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, kept = set(), []
    for js in scripts:
        # the registry keeps filename None, the builder '' for inline scripts
        key = (str(getattr(js, "filename", js) or ""),
               repr(sorted(getattr(js, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            kept.append(js)
    context["script_files"] = kept


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
