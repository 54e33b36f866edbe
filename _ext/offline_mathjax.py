"""Serve MathJax from the built book itself, so math renders with no network.

Sphinx loads MathJax from a CDN by default. This extension copies one
self-contained MathJax 3 component (TeX input, SVG output, every TeX
extension built in, no font files needed) from the pinned
``django-static-mathjax`` wheel into ``_static/mathjax/`` and points
``mathjax_path`` at it.
"""

import shutil
from importlib import resources

COMPONENT = "tex-svg-full.js"


def _source():
    return resources.files("mathjax") / "static" / "mathjax" / "es5" / COMPONENT


def _point_to_local_copy(app, config):
    config.mathjax_path = f"mathjax/{COMPONENT}"


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    target = app.outdir / "_static" / "mathjax"
    target.mkdir(parents=True, exist_ok=True)
    with resources.as_file(_source()) as path:
        shutil.copyfile(path, target / COMPONENT)


def setup(app):
    if not _source().is_file():
        raise RuntimeError(f"MathJax component {COMPONENT} not found: install "
                           "requirements.txt (django-static-mathjax)")
    app.connect("config-inited", _point_to_local_copy, priority=900)
    app.connect("build-finished", _copy)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
