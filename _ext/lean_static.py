"""Leave the themes' source maps out of the built book.

pydata-sphinx-theme, sphinx-book-theme and their bundles ship ``*.map`` files (3.5 MB,
a fifth of the book) that only a browser's developer tools read. They are removed from
``_static`` after the build, with the ``sourceMappingURL`` comments that point to them,
so that developer tools do not report maps that cannot be loaded. This leaves room in
the book's size budget (tests/book/test_book_offline.py) for figures drawn at twice the
density they are shown at.
"""

import re

MAP_COMMENT = re.compile(rb"\n?/[/*][#@] sourceMappingURL=[^\n*]*(\*/)?[ \t]*(?=\n|$)")


def _strip_maps(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    static = app.outdir / "_static"
    for source_map in static.rglob("*.map"):
        source_map.unlink()
    for asset in [*static.rglob("*.js"), *static.rglob("*.css")]:
        data = asset.read_bytes()
        stripped = MAP_COMMENT.sub(b"", data)
        if stripped != data:
            asset.write_bytes(stripped)


def setup(app):
    app.connect("build-finished", _strip_maps)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
