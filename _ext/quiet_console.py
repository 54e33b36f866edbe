"""Keep the browser's console free of errors on every page.

Two come with the stack as pinned. sphinx-thebe adds its inline configuration
(``const THEBE_JS_URL = …``) each time ``env-before-read-docs`` fires, which is
twice in a Jupyter Book build, and a second ``const`` of the same name is a
SyntaxError. Each script (by file name and attributes, its body among them) is kept once, in its
first place.
The other, pydata-sphinx-theme's "Got invalid theme mode: .", comes from its
template's ``default_mode``, empty unless set: it is set to what the theme falls back
to, "auto" (the reader's light or dark preference).
"""


def _page_context(app, pagename, templatename, context, doctree):
    if not context.get("default_mode"):
        context["default_mode"] = "auto"
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, unique = set(), []
    for script in scripts:
        # An inline script is added with no file name (None) by one path, "" by another.
        key = (getattr(script, "filename", str(script)) or "",
               tuple(sorted(getattr(script, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            unique.append(script)
    scripts[:] = unique


def setup(app):
    # Last, after the theme and the other extensions have added their scripts to the page.
    app.connect("html-page-context", _page_context, priority=1000)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
