"""Give every captioned figure's image its caption as alternative text.

myst-nb names a notebook figure's image after its file (``../_images/5daab….png``),
which is what a screen reader reads out. A figure's caption says what it shows, so
where an image has no alt text of its own, or only its file name, the caption is used.
"""

from docutils import nodes


def _caption_alt(app, doctree):
    for figure in doctree.findall(nodes.figure):
        captions = [c for c in figure.findall(nodes.caption)]
        if not captions:
            continue
        text = " ".join(captions[0].astext().split())
        for image in figure.findall(nodes.image):
            alt = image.get("alt", "")
            if not alt or alt == image.get("uri", "") or alt.endswith((".png", ".svg", ".gif")):
                image["alt"] = text


def setup(app):
    app.connect("doctree-read", _caption_alt)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
