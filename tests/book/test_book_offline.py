"""The built book, checked after `jupyter-book build` (``make book``).

The pages are read from ``_build/html``, or from ``$GRASPNB_BOOK_HTML`` when
set. The browser tests drive one headless Chromium (Debian's) over the DevTools
protocol (``tests/book/book_browser.py``), with every network host made
unreachable, and read the rendered DOM at a desktop width (1280 px) and a phone
width (400 px): nothing overflows its column, figure text is shown at 11 CSS px
or more, code is hidden until asked for, titles are plain text, the interactive
figure responds. Each page is loaded once per width, for every check that reads
it, and ``$GRASPNB_BROWSER_TABS`` pages (default: one per core, at most 4) load
side by side. A check waits for MathJax only where it needs the page at rest.
Set ``$GRASPNB_SCREENSHOTS`` to a folder to keep a screenshot of each page.
Locally the tests skip when the book or Chromium is missing; under
``CI=true`` they fail.
"""

import base64
import json
import os
import queue
import re
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from book_browser import DevTools, visit

from graspnb.plotting import FONT_KEY, png_text

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[2]
HTML = Path(os.environ.get("GRASPNB_BOOK_HTML") or ROOT / "_build" / "html")
CHAPTER = HTML / "book" / "02_contact_model.html"
IN_CI = os.environ.get("CI", "").lower() == "true"
MAX_BYTES = 15 * 1024 * 1024


def _need(condition: bool, why: str):
    if not condition:
        if IN_CI:
            pytest.fail(f"{why} (required under CI=true)")
        pytest.skip(why)


@pytest.fixture(scope="module")
def html_dir():
    _need(CHAPTER.is_file(), f"{CHAPTER} is missing: build the book first (make book)")
    return HTML


def test_book_size(html_dir):
    total = sum(p.stat().st_size for p in html_dir.rglob("*") if p.is_file())
    assert total < MAX_BYTES, f"_build/html is {total / 1e6:.1f} MB"


REMOTE_ASSET = re.compile(r"<(script|link|img|iframe)\b[^>]*\b(src|href)=\"(https?:)?//", re.I)


def test_no_page_loads_remote_assets(html_dir):
    pages = sorted(html_dir.rglob("*.html"))
    assert len(pages) >= 5
    offenders = [str(p.relative_to(html_dir)) for p in pages if REMOTE_ASSET.search(p.read_text())]
    assert offenders == []


PROBE = """
(async () => {
  const deadline = Date.now() + 20000;
  const ready = () => window.MathJax && MathJax.startup && MathJax.startup.promise;
  while (!ready() && Date.now() < deadline) await new Promise(r => setTimeout(r, 100));
  if (window.MathJax && MathJax.startup) await MathJax.startup.promise;
  const images = [...document.querySelectorAll('main img')];
  const loaded = i => i.complete ? null : new Promise(r => { i.onload = i.onerror = r; });
  await Promise.all(images.map(loaded));
  const containers = [...document.querySelectorAll('mjx-container')];
  return JSON.stringify({
    mathjax: !!window.MathJax && !!MathJax.version, version: window.MathJax && MathJax.version,
    typeset: containers.length,
    svg: containers.filter(c => c.querySelector('svg')).length,
    errors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
    raw: [...document.querySelectorAll('main .math')]
      .filter(e => !e.querySelector('mjx-container')).length,
    images: images.map(i => ({src: i.currentSrc, width: i.naturalWidth})),
    resources: performance.getEntriesByType('resource').map(e => e.name),
  });
})()
"""


def _in_browser(step, name=None, width=1280):
    """Marks a test that reads ``step``'s result for a page (its ``name`` and ``width``
    parameters, or these defaults): the ``rendered`` fixture loads the pages that the
    selected tests need, once each, side by side."""
    def mark(test):
        test.browser_step = (step, name, width)
        return test
    return mark


@_in_browser("offline", "02_contact_model")
def test_chapter_renders_offline_in_chromium(html_dir, rendered):
    page, load = rendered("02_contact_model", 1280, "offline")
    assert page["mathjax"], "MathJax did not load"
    assert page["version"].startswith("3.")
    assert page["typeset"] >= 10 and page["svg"] == page["typeset"], page
    assert page["errors"] == 0 and page["raw"] == 0, page
    assert len(page["images"]) >= 2, page["images"]
    assert all(i["width"] > 0 for i in page["images"]), page["images"]
    remote = [u for u in load["requested"] + page["resources"]
              if not u.startswith(("file:", "data:"))]
    assert remote == [], remote


NOTEBOOKS = sorted((ROOT / "book").glob("*.ipynb"))


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_captioned_figure_is_in_the_page(html_dir, notebook):
    cells = json.loads(notebook.read_text())["cells"]
    wanted = [c["metadata"]["mystnb"]["figure"]["name"] for c in cells
              if "figure" in c.get("metadata", {}).get("mystnb", {})]
    page = (html_dir / "book" / f"{notebook.stem}.html").read_text()
    for name in wanted:
        # An image, or a player (the HTML output of its cell) that opens with its image.
        match = re.search(rf'<figure[^>]*id="{name}"[^>]*>\s*(?:<div class="output text_html">'
                          rf'(?:(?!</figure>).)*?<div class="graspnb-player"(?:(?!</figure>).)*?)?'
                          rf'<img[^>]*src="([^"]+)"', page, re.S)
        assert match, f"figure {name} has no image in {notebook.stem}.html"
        src = match.group(1)
        assert src.startswith("data:image/png;base64,") or (
            html_dir / "book" / src).resolve().is_file()


PLAYERS = {"01_introduction": "fig-explorer", "05_dynamic_check": "fig-diverging"}


@pytest.mark.parametrize("name", PLAYERS)
def test_each_player_is_shown_once_in_its_numbered_figure(html_dir, name):
    page = _page(html_dir, name).read_text()
    assert page.count('<div class="graspnb-player"') == 1
    figure = re.search(rf'<figure[^>]*id="{PLAYERS[name]}"[^>]*>(.*?)</figure>', page, re.S)
    assert figure and '<div class="graspnb-player"' in figure.group(1)
    assert re.search(r'<span class="caption-number">Figure \d+\.\d+ </span>', figure.group(1))


def test_markdown_outputs_are_rendered(html_dir):
    """Tables that chapters display as Markdown must become HTML tables, not raw pipes."""
    pages = sorted((html_dir / "book").glob("*.html"))
    outside_code = {p.name: re.sub(r"<pre\b.*?</pre>", "", p.read_text(), flags=re.S)
                    for p in pages}
    raw = [name for name, text in outside_code.items() if "|---|" in text]
    assert raw == []
    # A directive that MyST did not parse shows up as its own fence in the text.
    fences = [name for name, text in outside_code.items()
              if re.search(r"\{(table|figure|glue:figure|math|eq|numref)\}",
                           re.sub(r"<code\b.*?</code>", "", text, flags=re.S))]
    assert fences == []
    assert "<table" in (html_dir / "book" / "04_stability.html").read_text()


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_figures_have_their_caption_as_alt_text(html_dir, notebook):
    """A screen reader reads a figure's caption, not its image's file name (_ext/figure_alt)."""
    page = (html_dir / "book" / f"{notebook.stem}.html").read_text()
    figures = re.findall(r'<figure[^>]*>(.*?)</figure>', page, flags=re.S)
    captioned = [c for c in json.loads(notebook.read_text())["cells"]
                 if "figure" in c.get("metadata", {}).get("mystnb", {})]
    assert len(figures) >= len(captioned), notebook.stem
    for figure in figures:
        for alt in re.findall(r'<img[^>]*\balt="([^"]*)"', figure):
            assert len(alt) > 20 and not alt.endswith((".png", ".gif", ".svg")), alt[:80]
        assert "<img" not in figure or 'alt="' in figure


# --- Freshness, numbering, references -------------------------------------------------

CHAPTERS = [p.stem for p in NOTEBOOKS]
API_PAGES = ["api", "api_model", "api_model_objects", "api_dynamics", "api_studies",
             "api_studies_space", "api_studies_design", "api_grasp_file", "api_plotting"]
PAGES = ["index", *CHAPTERS, "conclusions", "notation", *API_PAGES, "bibliography"]
# Pages Sphinx writes itself, at the root of the build: the same layout rules hold there.
GENERATED = ["genindex", "search", "py-modindex"]


def _page(html_dir, name):
    path = html_dir / ("" if name in GENERATED else "book") / f"{name}.html"
    _need(path.is_file(), f"{path} is missing")
    return path


def _html_files(html_dir):
    return sorted(p for p in html_dir.rglob("*.html") if "_static" not in p.parts
                  and "_sources" not in p.parts)


LATEX = re.compile(r"\\[(\[a-zA-Z]|\$")


def test_titles_are_plain_text(html_dir):
    """Tab titles, the sidebar and the search index show no LaTeX: MathJax does not run there."""
    from html import unescape

    pages = _html_files(html_dir)
    assert len(pages) >= len(PAGES) + len(GENERATED)
    for page in pages:
        text = page.read_text()
        if "<title>" not in text:  # the root index.html, a redirect to book/index.html
            assert 'http-equiv="Refresh"' in text or 'http-equiv="refresh"' in text, page
            continue
        title = unescape(re.search(r"<title>(.*?)</title>", text, flags=re.S).group(1))
        assert not LATEX.search(title), f"{page.name}: {title}"
        nav = re.search(r'<nav class="[^"]*\bbd-docs-nav\b.*?</nav>', text, flags=re.S)
        assert nav, page.name
        links = [unescape(re.sub(r"<[^>]+>", "", a)) for a in
                 re.findall(r"<a [^>]*>(.*?)</a>", nav.group(0), flags=re.S)]
        assert len(links) >= 10, page.name
        raw = [t for t in links if LATEX.search(t)]
        assert raw == [], f"{page.name}: {raw}"
    index = (html_dir / "searchindex.js").read_text()
    index = json.loads(index[index.index("(") + 1:index.rindex(")")])
    # Pages, then every section (table captions, also indexed, are captions, not titles).
    sections = [t for t, where in index["alltitles"].items()
                if not all((anchor or "").startswith(("tab-", "fig-")) for _, anchor in where)]
    titles = index["titles"] + sections
    assert len(titles) > len(PAGES)
    raw = [t for t in titles if LATEX.search(t)]
    assert raw == [], raw


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_chapter_was_built_after_the_package_and_its_notebook(html_dir, notebook):
    """A stale page (built before the last change of graspnb/ or of its notebook) fails."""
    page = _page(html_dir, notebook.stem)
    sources = [notebook, *sorted((ROOT / "graspnb").rglob("*.py"))]
    newer = [str(p.relative_to(ROOT)) for p in sources if p.stat().st_mtime > page.stat().st_mtime]
    assert newer == [], f"{page.name} is older than {newer}: rebuild the book (make book)"


def _all_pages(html_dir):
    return {p.stem: p.read_text() for p in (html_dir / "book").glob("*.html")}


def test_paper_equations_are_numbered_as_in_the_paper(html_dir):
    """Eqs. 1-9 each appear once in the book, numbered (N), where they are derived."""
    homes = {}
    for name, text in _all_pages(html_dir).items():
        for number, eqno in re.findall(
                r'id="equation-paper-eq-(\d+)">.*?<span class="eqno">\((\d+)\)', text, re.S):
            assert number == eqno, (name, number, eqno)
            assert number not in homes, f"Eq. {number} in {homes.get(number)} and {name}"
            homes[number] = name
    expected = {str(n): "02_contact_model" for n in range(1, 6)}
    expected |= {str(n): "03_grasp_stiffness" for n in range(6, 10)}
    assert homes == expected


def test_equation_references_resolve_to_the_paper_numbers(html_dir):
    pages = _all_pages(html_dir)
    links = [(name, target, number, text) for name, page in pages.items()
             for target, number, text in re.findall(
                 r'href="(?:([\w.]+)\.html)?#equation-paper-eq-(\d+)"[^>]*>'
                 r'(?:<span[^>]*>)?\(([^)<]*)\)', page)]
    assert len(links) >= 20, links
    for name, target, number, text in links:
        assert text == number, (name, number, text)
        assert f'id="equation-paper-eq-{number}"' in pages[target or name], (name, number)
    for page in pages.values():  # an unresolved {eq} leaves its label as literal text
        prose = re.sub(r"<(pre|code)\b.*?</\1>", "", page, flags=re.S)  # code may name labels
        assert "paper-eq-" not in re.sub(r'(id|href)="[^"]*"', "", prose)


def _chapter_numbers():
    """Each numbered page's chapter number, in the order of _toc.yml (the Reference part,
    at its end, is not numbered); the Appendix part's pages are lettered A, B, ..."""
    toc = (ROOT / "_toc.yml").read_text().split("caption: Reference")[0]
    chapters, appendices = toc.split("caption: Appendix")
    files = re.findall(r"- file: book/(\S+)", chapters)  # the root page is not among them
    letters = re.findall(r"- file: book/(\S+)", appendices)
    return ({name: str(k) for k, name in enumerate(files, start=1)}
            | {name: chr(ord("A") + k) for k, name in enumerate(letters)})


CHAPTER_NUMBERS = _chapter_numbers()


def test_figures_and_tables_are_numbered_by_chapter_and_referenced(html_dir):
    pages = _all_pages(html_dir)
    for name in [c for c in CHAPTERS if c in CHAPTER_NUMBERS]:  # the manual is not numbered
        chapter = CHAPTER_NUMBERS[name]
        numbers = re.findall(r'<span class="caption-number">(Figure|Table) ([\w.]+)', pages[name])
        assert numbers, name
        assert all(n.startswith(f"{chapter}.") for _, n in numbers), (name, numbers)
        # Every caption of a redrawn figure names the paper's figure, not a bare "Fig. N".
        captions = re.findall(r"<figcaption>(.*?)</figcaption>", pages[name], re.S)
        assert not any(re.search(r"(?<!paper&#8217;s )(?<!paper’s )\bFig\. \d", c)
                       for c in captions), captions
        refs = re.findall(r'class="std std-numref">(Figure|Table) ([\d.]+)', pages[name])
        assert refs, f"{name} references none of its figures"


def test_the_appendix_is_lettered(html_dir):
    """Appendix A, its sections A.1, its tables Table A.1, on its page, in every sidebar and
    in the references from the chapters: never a 12th chapter."""
    pages = _all_pages(html_dir)
    appendix = pages["appendix_numerics"]
    assert CHAPTER_NUMBERS["appendix_numerics"] == "A"
    assert re.search(r'<h1><span class="section-number">Appendix A\. </span>Numerical', appendix)
    sections = re.findall(r'<h2><span class="section-number">([^<]*)</span>', appendix)
    assert sections and all(re.fullmatch(r"A\.\d+\. ", n) for n in sections), sections
    captions = re.findall(r'<span class="caption-number">(?:Figure|Table) ([^ <]+)', appendix)
    assert captions and all(re.fullmatch(r"A\.\d+", n) for n in captions), captions
    chapters = len([n for n in CHAPTER_NUMBERS.values() if n.isdigit()])
    for name, page in pages.items():
        nav = re.search(r'<nav class="[^"]*\bbd-docs-nav\b.*?</nav>', page, flags=re.S).group(0)
        here = "#" if name == "appendix_numerics" else "appendix_numerics\\.html"
        assert re.search(rf'href="{here}">A\. Numerical', nav), name
        assert f">{chapters + 1}. " not in nav, name
        refs = re.findall(r'href="appendix_numerics\.html#[^"]*"><span class="std std-numref">'
                          r'(?:Figure|Table) ([^<]+)</span>', page)
        assert all(re.fullmatch(r"A\.\d+", n) for n in refs), (name, refs)
    assert re.search(r'href="appendix_numerics\.html#tab-[^"]*"><span class="std std-numref">'
                     r'Table A\.\d+</span>', pages["05_dynamic_check"])


def test_bibliography_and_citations(html_dir):
    pages = _all_pages(html_dir)
    bibliography = pages["bibliography"]
    entries = re.findall(r'<div class="citation" id="[^"]+" role="doc-biblioentry">', bibliography)
    assert len(entries) >= 10, len(entries)  # the paper's 8, Kao-Cutkosky, the paper
    for needle in ("On the stability of grasped objects", "Friction, stability and the design",
                   "Dextrous manipulation with compliance and sliding",
                   "On the influence of contact geometry on grasp stability"):
        assert needle in bibliography, needle
    for name in ("index", "01_introduction", "02_contact_model", "04_stability",
                 "05_dynamic_check", "07_general_claims", "conclusions"):
        assert 'href="bibliography.html#' in pages[name], f"{name} cites nothing"


def _api_pages(pages):
    return {name: page for name, page in pages.items() if name in API_PAGES}


def test_api_pages_document_the_package_and_chapters_link_to_them(html_dir):
    pages = _all_pages(html_dir)
    api = "".join(_api_pages(pages).values())
    for obj in ("graspnb.model.grasp.Contact", "graspnb.model.grasp.Grasp",
                "graspnb.model.stability.assess_stability", "graspnb.model.contact.local_stiffness",
                "graspnb.plotting.stability_explorer", "graspnb.plotting.grasp_animation",
                "graspnb.dynamics.threshold.simulated_threshold",
                "graspnb.dynamics.base.Model.poses",
                "graspnb.formatting.table"):
        assert f'id="{obj}"' in api, obj
    for name in ("01_introduction", "02_contact_model", "03_grasp_stiffness", "04_stability",
                 "05_dynamic_check", "09_collision_check"):
        assert re.search(r'href="api\w*\.html#graspnb\.', pages[name]), \
            f"{name} links nowhere into the API"


def test_every_public_module_and_object_is_documented_once(html_dir):
    """One page per subpackage: each public module of graspnb has its section on one API
    page, and no object is described on two."""
    import pkgutil

    import graspnb

    modules = {"graspnb"} | {m.name for m in pkgutil.walk_packages(graspnb.__path__, "graspnb.")
                             if not any(part.startswith("_") for part in m.name.split("."))}
    modules -= {"graspnb.cli"}  # the command line, documented by its --help and the README
    homes = {}
    for name, page in _api_pages(_all_pages(html_dir)).items():
        for anchor in re.findall(r'id="((?:module-)?graspnb[\w.]*)"', page):
            homes.setdefault(anchor, []).append(name)
    twice = {anchor: names for anchor, names in homes.items() if len(names) > 1}
    assert twice == {}
    missing = sorted(m for m in modules if f"module-{m}" not in homes)
    assert missing == []


def test_no_page_points_outside_the_book(html_dir):
    offenders = [name for name, page in _all_pages(html_dir).items()
                 if "GEOMETRY.md" in page or "../shared" in page]
    assert offenders == []


# --- Layout in the browser ----------------------------------------------------------------

# Run on a page at rest (book_browser.READY: its math typeset, where it loads MathJax).
LAYOUT_PROBE = """
(() => {
  const images = [...document.querySelectorAll('main img')];
  const column = document.querySelector('main article') || document.querySelector('main');
  const right = column.getBoundingClientRect().right;
  const wide = (e) => {
    const box = e.getBoundingClientRect();
    return box.right > right + 1 || e.scrollWidth > e.clientWidth + 1;
  };
  const describe = (e) => (e.id || e.className || e.tagName) + ': ' +
    (e.textContent || '').trim().slice(0, 60);
  // MathJax's display container scrolls on its own, inside div.math.
  const equations = [...document.querySelectorAll(
    'main div.math, main mjx-container[display=true]')];
  // An inline formula is never broken across lines: wider than its paragraph, it is cut off.
  const inline = [...document.querySelectorAll('main mjx-container:not([display=true])')];
  const blockOf = m => m.parentElement.closest('p, li, td, th, dd, dt, figcaption, div');
  const wideInline = inline.filter(m => {
    const block = blockOf(m);
    const box = m.getBoundingClientRect();
    return box.width > block.getBoundingClientRect().width + 1 || box.right > right + 1;
  });
  const tables = [...document.querySelectorAll('main table')];
  const tableBoxes = tables.map(t => t.closest('.pst-scrollable-table-container') || t);
  return JSON.stringify({
    equations: equations.length,
    wideEquations: equations.filter(wide).map(describe),
    inlineMath: inline.length,
    wideInlineMath: wideInline.map(m => describe(blockOf(m))),
    tables: tables.length,
    wideTables: tables.filter((t, k) => wide(t) || wide(tableBoxes[k])).map(describe),
    pageWidth: document.scrollingElement.scrollWidth, viewport: window.innerWidth,
    pageHeight: document.scrollingElement.scrollHeight,
    images: images.filter(i => i.offsetParent !== null).map(i => ({
      src: i.currentSrc, natural: i.naturalWidth, shown: i.getBoundingClientRect().width})),
    mathErrors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
    // Math that MathJax left as TeX (or a page with math that does not load MathJax).
    rawMath: [...document.querySelectorAll('main .math')]
      .filter(e => !e.querySelector('mjx-container')).length,
  });
})()
"""


def _tabs():
    """How many pages load side by side: $GRASPNB_BROWSER_TABS, or one per core (at most 4)."""
    wanted = os.environ.get("GRASPNB_BROWSER_TABS")
    return max(1, int(wanted)) if wanted else max(1, min(4, os.cpu_count() or 1))


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """The one Chromium of the browser checks."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    _need(chromium is not None, "headless Chromium is not installed (Debian package chromium)")
    client = DevTools(chromium, tmp_path_factory.mktemp("profile"))
    yield client
    client.close()


def _screenshot(browser, session, name):
    folder = os.environ.get("GRASPNB_SCREENSHOTS")
    if not folder:
        return
    try:
        shot = browser.send("Page.captureScreenshot", {"format": "png",
                                                       "captureBeyondViewport": True},
                            session=session, timeout=60.0)
    except RuntimeError:  # "Page is too large" (the API page at 400 px): the first screen
        shot = browser.send("Page.captureScreenshot", {"format": "png"},
                            session=session, timeout=60.0)
    Path(folder).mkdir(parents=True, exist_ok=True)
    (Path(folder) / f"{name}.png").write_bytes(base64.b64decode(shot["data"]))


def _image_bytes(html_dir, src):
    if src.startswith("data:image/png;base64,"):
        return base64.b64decode(src.split(",", 1)[1])
    path = Path(unquote(urlparse(src).path))
    assert path.is_file() and html_dir.resolve() in path.resolve().parents, src
    return path.read_bytes()


def _rendered_font_px(html_dir, image):
    """Smallest text of a figure as shown [CSS px], from its PNG's font record."""
    data = _image_bytes(html_dir, image["src"])
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    chunks = png_text(data)
    if FONT_KEY not in chunks:
        return None
    natural_px = float(chunks[FONT_KEY]) * float(chunks["graspnb:dpi"]) / 72.0
    return natural_px * image["shown"] / image["natural"]


WIDTHS = (1280, 400)


def _steps():
    """What each browser check runs on a page, in the order they run on one load of it: the
    probes that read it unchanged first, the hidden-code check (which opens every toggle)
    last. All but that one need the page at rest: its math typeset, its images loaded (the
    slider and animation checks too, so that no typesetting moves or delays them)."""
    return {"layout": LAYOUT_PROBE, "offline": PROBE, "output": OUTPUT_PROBE, "slide": SLIDE,
            "play": PLAY, "hidden": HIDDEN}


AT_REST = {"layout", "offline", "output", "slide", "play"}


def _load_pages(html_dir, browser, plan):
    """Load every (page, width) of ``plan`` once, ``_tabs()`` at a time, each in a browser
    context of its own; the largest pages first, so that the last to finish is a small one."""
    order = sorted(plan, key=lambda key: -_page(html_dir, key[0]).stat().st_size)
    steps = _steps()

    def run(key, context):
        name, width = key
        wanted = {step: steps[step] for step in steps if step in plan[key]}

        def after(step, session):
            if step == "layout":
                _screenshot(browser, session, f"{name}-{width}px")

        try:
            return visit(browser, context, _page(html_dir, name).as_uri(), width, wanted,
                         ready_for=AT_REST, after=after)
        except Exception as error:  # every check of this page reports it
            return {step: error for step in wanted}

    tabs = max(1, min(_tabs(), len(order)))
    contexts = [browser.send("Target.createBrowserContext")["browserContextId"]
                for _ in range(tabs)]
    free = queue.SimpleQueue()
    for context in contexts:
        free.put(context)

    def task(key):
        context = free.get()
        try:
            return key, run(key, context)
        finally:
            free.put(context)

    try:
        with ThreadPoolExecutor(tabs) as pool:
            results = dict(pool.map(task, order))
    finally:
        for context in contexts:
            try:
                browser.send("Target.disposeBrowserContext", {"browserContextId": context})
            except RuntimeError:
                pass
    return results


@pytest.fixture(scope="module")
def rendered(request, html_dir, browser):
    """``rendered(name, width, step)``: ``step``'s result for the page at ``width``, and the
    whole load's results. Every page that the selected tests read is loaded up front, once
    per width for all its checks, several at a time."""
    plan = {}
    for item in request.session.items:
        spec = getattr(getattr(item, "function", None), "browser_step", None)
        if spec is None:
            continue
        step, name, width = spec
        params = getattr(item, "callspec", None)
        params = params.params if params else {}
        key = (params.get("name", name), params.get("width", width))
        page = html_dir / ("" if key[0] in GENERATED else "book") / f"{key[0]}.html"
        if page.is_file():
            plan.setdefault(key, set()).add(step)
    results = _load_pages(html_dir, browser, plan)

    def lookup(name, width, step):
        _page(html_dir, name)
        if step not in results.get((name, width), {}):  # a load the plan did not foresee
            results[name, width] = _load_pages(html_dir, browser, {(name, width): {step}})[
                name, width]
        value = results[name, width][step]
        if isinstance(value, BaseException):
            raise value
        return value, results[name, width]

    return lookup


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", PAGES + GENERATED)
@_in_browser("layout")
def test_layout_fits_the_column(html_dir, rendered, name, width):
    page, load = rendered(name, width, "layout")
    assert page["mathErrors"] == 0
    assert page["rawMath"] == 0, "math left as TeX: MathJax did not typeset this page"
    remote = [u for u in load["requested"] if not u.startswith(("file:", "data:"))]
    assert remote == [], remote
    # A mobile viewport widens to the content (innerWidth follows it), so compare with the width.
    assert page["pageWidth"] <= width, f"the page is {page['pageWidth']} px wide: it scrolls"
    assert page["wideEquations"] == [], page["wideEquations"]
    assert page["wideInlineMath"] == [], page["wideInlineMath"]
    assert page["wideTables"] == [], page["wideTables"]


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", PAGES + GENERATED)
@_in_browser("layout")
def test_no_console_errors(html_dir, rendered, name, width):
    """No page throws or logs an error while it loads, typesets and is probed (the theme's
    scripts, MathJax, the players): a reader's console stays clean (_ext/quiet_console)."""
    _, load = rendered(name, width, "layout")
    assert load["console"] == [], load["console"]


# Every printed output block shown: its lines as rendered (line boxes of its text, counted by
# their tops) against its lines of text, and whether it scrolls on its own.
OUTPUT_PROBE = """
(() => {
  const blocks = [...document.querySelectorAll(
    'main div.cell_output div.output.stream pre, main div.cell_output div.output.text_plain pre')]
    .filter(p => p.getBoundingClientRect().height > 0);
  const rendered = (pre) => {
    const range = document.createRange();
    range.selectNodeContents(pre);
    const tops = new Set([...range.getClientRects()].filter(r => r.width > 0)
                         .map(r => Math.round(r.top)));
    return tops.size;
  };
  return JSON.stringify(blocks.map(pre => ({
    text: pre.textContent.slice(0, 60),
    lines: pre.textContent.replace(/\\n$/, '').split('\\n').filter(l => l.length).length,
    rendered: rendered(pre),
    whiteSpace: getComputedStyle(pre).whiteSpace,
    overflowX: getComputedStyle(pre).overflowX,
    scrolls: pre.scrollWidth > pre.clientWidth + 1,
    right: pre.getBoundingClientRect().right,
    column: (document.querySelector('main article') || document.querySelector('main'))
      .getBoundingClientRect().right,
  })));
})()
"""


@pytest.mark.parametrize("name", CHAPTERS)
@_in_browser("output", width=400)
def test_printed_output_keeps_its_lines_and_scrolls_at_400_px(html_dir, rendered, name):
    """A printed line is one line on a phone too (chapter 6's `analyze` report keeps its
    columns): a block wider than the column scrolls inside itself, within the column."""
    blocks, _ = rendered(name, 400, "output")
    for block in blocks:
        assert block["whiteSpace"] == "pre", block
        assert block["rendered"] == block["lines"], block  # no line wraps
        assert block["overflowX"] in ("auto", "scroll"), block
        assert block["right"] <= block["column"] + 1, block
    if name == "06_tip_radius":  # the report's widest lines are wider than a phone's column
        report = [b for b in blocks if b["text"].startswith("../examples/")]
        assert report and all(b["scrolls"] for b in report), report


# The one API page of old was 217,000 px long at 1280 px; split by subpackage, none is a
# quarter of that.
MAX_API_PAGE_PX = 60_000


@pytest.mark.parametrize("name", API_PAGES)
@_in_browser("layout")
def test_no_api_page_is_absurdly_long(html_dir, rendered, name):
    page, _ = rendered(name, 1280, "layout")
    assert page["pageHeight"] <= MAX_API_PAGE_PX, f"{name} is {page['pageHeight']} px long"


MIN_FONT_PX = 11.0


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", PAGES)
@_in_browser("layout")
def test_figure_text_is_at_least_11_css_px(html_dir, rendered, name, width):
    page, _ = rendered(name, width, "layout")
    sizes = {image["src"][-40:]: _rendered_font_px(html_dir, image) for image in page["images"]}
    unrecorded = [src for src, px in sizes.items() if px is None]
    assert unrecorded == [], f"figures without a font record (use plotting.png): {unrecorded}"
    small = {src: round(px, 2) for src, px in sizes.items() if px < MIN_FONT_PX}
    assert small == {}, f"figure text below {MIN_FONT_PX} px at {width} px: {small}"
    print(f"{name} at {width} px: smallest figure text "
          f"{min(sizes.values(), default=float('nan')):.1f} px over {len(sizes)} figures")


HIDDEN = """
(() => {
  const inputs = [...document.querySelectorAll('main div.cell_input')];
  // A closed <details> keeps its content's layout boxes (content-visibility: hidden), so
  // ask the browser whether the code is rendered, not how large its box is.
  const shown = inputs.filter(i => i.checkVisibility());
  const closed = [...document.querySelectorAll('main details.above-input')].filter(t => !t.open);
  const loose = inputs.filter(i => !i.closest('details'));
  const toggles = [...document.querySelectorAll('main details.above-input')];
  const outputs = [...document.querySelectorAll('main div.cell_output')]
    .filter(o => o.getBoundingClientRect().height > 0);
  toggles.forEach(t => { t.open = true; });
  const opened = inputs.filter(i => i.checkVisibility()).length;
  return JSON.stringify({inputs: inputs.length, shown: shown.length, loose: loose.length,
                         toggles: toggles.length, closed: closed.length,
                         outputs: outputs.length, opened});
})()
"""


@pytest.mark.parametrize("name", CHAPTERS)
@_in_browser("hidden")
def test_code_is_hidden_until_asked_for(html_dir, rendered, name):
    """Every code cell sits closed in a toggle; its output shows, and the toggle opens it."""
    page, _ = rendered(name, 1280, "hidden")
    assert page["inputs"] >= 3 and page["outputs"] >= 1, page
    assert page["shown"] == 0 and page["loose"] == 0, page
    assert page["toggles"] == page["closed"] == page["inputs"] == page["opened"], page
    text = re.sub(r"\s+", " ", _page(html_dir, name).read_text())
    # ... and one visible sentence says what the hidden checks assert.
    assert "Its checks run whenever the book is built or tested, and assert" in text


SLIDE = """
(() => {
  const player = document.querySelector('.graspnb-player');
  const img = player.querySelector('img');
  const layer = player.querySelector('[data-role=layer]');
  const picture = () => img.src + (layer ? layer.innerHTML : '');
  const caption = () => player.querySelector('.graspnb-caption').textContent;
  const inputs = [...player.querySelectorAll('input[type=range]')];
  const readout = input => player.querySelector(
    'output[data-axis="' + input.dataset.axis + '"]').textContent;
  const set = (input, value) => {
    input.value = String(value);
    input.dispatchEvent(new Event('input', {bubbles: true}));
  };
  const before = [picture(), caption()];
  // Every stop of every slider (the others at 0), with its readout and caption.
  const starts = inputs.map(input => input.value);
  inputs.forEach(input => set(input, 0));
  const stops = inputs.map(input => {
    const seen = [];
    for (let v = 0; v <= Number(input.max); v++) {
      set(input, v);
      seen.push([readout(input), caption()]);
    }
    set(input, 0);
    return seen;
  });
  inputs.forEach((input, k) => set(input, starts[k]));
  const moved = [];
  for (const input of inputs) {
    set(input, Number(input.max));
    moved.push([picture(), caption(), readout(input)]);
  }
  const svg = layer && layer.ownerSVGElement;
  return JSON.stringify({before, moved, stops, sliders: moved.length,
                         shown: img.getBoundingClientRect().width, natural: img.naturalWidth,
                         layer: svg ? svg.getBoundingClientRect().width : null});
})()
"""


@pytest.mark.parametrize("width", WIDTHS)
@_in_browser("slide", "01_introduction")
def test_interactive_figure_responds_to_its_sliders(html_dir, rendered, width):
    result, _ = rendered("01_introduction", width, "slide")
    assert result["sliders"] == 2  # the tip radius, then r
    seen = [result["before"][0]] + [m[0] for m in result["moved"]]
    assert len(set(seen)) == len(seen), "moving a slider did not change the picture"
    captions = [result["before"][1]] + [m[1] for m in result["moved"]]
    assert len(set(captions)) == len(captions)
    assert result["moved"][-1][2] == "100"  # the r slider's readout at its end [mm]
    radii, r_stops = result["stops"]
    assert len(radii) >= 7
    r = [float(value) for value, _ in r_stops]
    steps = [b - a for a, b in zip(r[:-1], r[1:], strict=True)]
    assert r[0] == 0 and max(steps) <= 1 + 1e-9 and min(steps) >= 0.1 - 1e-9
    # With the pointed tip, r* = 60.07 mm falls between two stops 0.1 mm apart.
    verdicts = dict(r_stops)
    assert ": unstable," in verdicts["60"] and ": stable," in verdicts["60.1"]
    assert len({caption for _, caption in r_stops}) == len(r_stops)
    assert 0 < result["shown"] <= result["natural"]
    assert abs(result["layer"] - result["shown"]) < 1  # the layer lies over the picture


PLAY = """
(async () => {
  const player = [...document.querySelectorAll('.graspnb-player')]
    .find(p => p.querySelector('[data-role=play]'));
  const img = player.querySelector('img');
  const button = player.querySelector('[data-role=play]');
  const input = player.querySelector('input[type=range]');
  const caption = () => player.querySelector('.graspnb-caption').textContent;
  const start = [img.src, player.dataset.frame, caption()];
  button.click();
  await new Promise(r => setTimeout(r, 600));
  const playing = [img.src, player.dataset.frame, caption()];
  button.click();
  const paused = player.dataset.frame;
  await new Promise(r => setTimeout(r, 400));
  const still = player.dataset.frame;
  input.value = input.max;
  input.dispatchEvent(new Event('input', {bubbles: true}));
  const last = [img.src, player.dataset.frame, caption()];
  return JSON.stringify({start, playing, paused, still, last, max: input.max,
                         shown: img.getBoundingClientRect().width, natural: img.naturalWidth});
})()
"""


@pytest.mark.parametrize("width", WIDTHS)
@_in_browser("play", "05_dynamic_check")
def test_animation_plays_and_follows_its_slider(html_dir, rendered, width):
    """Chapter 5's animation: play advances the frame, pause stops it, the slider moves it."""
    result, _ = rendered("05_dynamic_check", width, "play")
    assert result["start"][1] == "0"
    assert result["playing"][1] != "0" and result["playing"][0] != result["start"][0], result
    assert result["playing"][2] != result["start"][2]  # the caption follows the frame
    assert result["still"] == result["paused"], "pause did not stop the animation"
    assert result["last"][1] == result["max"] and result["last"][0] != result["start"][0]
    assert 0 < result["shown"] <= result["natural"]
