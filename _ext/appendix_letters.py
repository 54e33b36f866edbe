"""Letter the appendix: "Appendix A", "Table A.1", "A.2" in the sidebar, not chapter 12.

The appendix is a numbered part of ``_toc.yml`` so that its sections, tables and
figures are numbered at all; Sphinx (with sphinx-multitoc-numbering) then counts it on
from the chapters. Once the numbers are assigned, each page named in ``appendices``
(in order: A, B, ...) has its chapter number replaced by its letter everywhere Sphinx
keeps it: the section numbers of the page and of every table of contents
(``env.toc_secnumbers``, ``env.tocs``, ``env.titles``) and its figure, table and
equation numbers (``env.toc_fignumbers``), which references from other pages read too.
Its title reads "Appendix A." on its own page.
"""

import string

from sphinx.errors import ExtensionError
from sphinx.util import logging

logger = logging.getLogger(__name__)


def _relettered(number, chapter, letter):
    return (letter, *number[1:]) if number and number[0] == chapter else number


def _letter(app, env):
    changed = []
    for index, docname in enumerate(app.config.appendices):
        letter = string.ascii_uppercase[index]
        numbers = env.toc_secnumbers.get(docname)
        if not numbers or "" not in numbers:
            raise ExtensionError(f"appendix {docname} is not in a numbered part of _toc.yml")
        chapter = numbers[""][0]
        if chapter == letter:  # already lettered (an environment read back)
            continue
        for anchor, number in numbers.items():
            numbers[anchor] = _relettered(number, chapter, letter)
        for node in env.tocs[docname].findall(lambda n: "secnumber" in n):
            node["secnumber"] = _relettered(node["secnumber"], chapter, letter)
        title = env.titles.get(docname)
        if title is not None and "secnumber" in title:
            title["secnumber"] = _relettered(title["secnumber"], chapter, letter)
        # The page's own title: "Appendix A. Numerical methods and checks".
        numbers[""] = (f"Appendix {letter}",)
        for kinds in env.toc_fignumbers.get(docname, {}).values():
            for node_id, number in kinds.items():
                kinds[node_id] = _relettered(number, chapter, letter)
        changed.append(docname)
    # Every page shows the sidebar, and some refer to the appendix's tables.
    return list(env.all_docs) if changed else []


def setup(app):
    app.add_config_value("appendices", [], "env")
    # After the toctree collector (500) and _ext/paper_equations (900) have numbered.
    app.connect("env-get-updated", _letter, priority=950)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
