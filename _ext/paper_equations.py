"""Number the paper's equations as the paper does, across the book's pages.

Sphinx numbers labelled display equations by chapter ("(2.1)", with
``math_numfig`` and a numbered table of contents). The paper's Eqs. 1-9 are
derived in different chapters, and a reader comparing with the paper needs
its numbers. A display equation labelled ``paper-eq-N`` (N a positive
integer) is numbered ``(N)``, and so is every ``{eq}`` reference to it; the
book's other labelled equations keep chapter numbers, counted without the
paper's, so the two never clash. A paper number used twice is an error.
"""

import re
from pathlib import Path

from sphinx.errors import ExtensionError
from sphinx.util import logging

logger = logging.getLogger(__name__)
PAPER_LABEL = re.compile(r"paper-eq-(\d+)$")
STATIC = Path(__file__).with_name("static")


def _renumber(app, env):
    equations = env.domains["math"].equations  # label -> (docname, serial number)
    seen = {}
    for label, (docname, _) in equations.items():
        match = PAPER_LABEL.match(label)
        if match:
            number = int(match.group(1))
            if number in seen:
                raise ExtensionError(f"paper equation {number} is labelled twice: "
                                     f"{seen[number]} and {label} ({docname})")
            seen[number] = label
    changed = set()
    for docname, numbers in env.toc_fignumbers.items():
        maths = numbers.get("displaymath")
        if not maths:
            continue
        # Book equations in document order, counted without the paper's.
        ordered = sorted(maths.items(), key=lambda item: item[1])
        prefix, count = None, 0
        for node_id, old in ordered:
            match = PAPER_LABEL.match(node_id.removeprefix("equation-"))
            if match:
                new = (int(match.group(1)),)
            else:
                if prefix != old[:-1]:
                    prefix, count = old[:-1], 0
                count += 1
                new = (*prefix, count)
            if new != old:
                maths[node_id] = new
                changed.add(docname)
    # {eq} references read the same table, so they follow automatically.
    return sorted(changed)


def _static_files(app, config):
    config.html_static_path.append(str(STATIC))


def setup(app):
    app.connect("config-inited", _static_files)
    # After the toctree collector has assigned the figure numbers (priority 500).
    app.connect("env-get-updated", _renumber, priority=900)
    app.add_css_file("graspnb.css")
    return {"parallel_read_safe": True, "parallel_write_safe": True}
