"""The built book works offline: checked on _build/html after `jupyter-book build`.

The browser test drives Debian's headless Chromium over the DevTools protocol
(``--remote-debugging-pipe``, so no driver package is needed), with every
network host made unreachable, and reads the rendered DOM. Locally the tests
skip when the book or Chromium is missing; under ``CI=true`` they fail.
"""

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.book

HTML = Path(__file__).resolve().parents[1] / "_build" / "html"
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


class DevTools:
    """A minimal Chrome DevTools Protocol client over --remote-debugging-pipe."""

    def __init__(self, chromium: str, profile: Path):
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        # Chrome reads commands on fd 3 and writes replies on fd 4.
        high_r, high_w = (os.dup(fd) for fd in (to_chrome_r, from_chrome_w))

        def child_fds():
            os.dup2(high_r, 3)
            os.dup2(high_w, 4)

        self.process = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-extensions", f"--user-data-dir={profile}",
             # The network is off: no proxy answers and no host name resolves.
             "--proxy-server=http://127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND",
             "--allow-file-access-from-files", "--remote-debugging-pipe", "about:blank"],
            preexec_fn=child_fds, pass_fds=(3, 4), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        for fd in (to_chrome_r, from_chrome_w, high_r, high_w):
            os.close(fd)
        self._buffer = b""
        self._next_id = 0
        self.events = []

    def send(self, method, params=None, session=None, timeout=30.0):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            reply = self._read()
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]
            self.events.append(reply)
        raise TimeoutError(method)

    def _read(self):
        while b"\0" not in self._buffer:
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
        os.close(self._to_chrome)
        os.close(self._from_chrome)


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


def test_chapter_renders_offline_in_chromium(html_dir, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    _need(chromium is not None, "headless Chromium is not installed (Debian package chromium)")
    browser = DevTools(chromium, tmp_path / "profile")
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"]
        browser.send("Network.enable", session=session)
        browser.send("Page.enable", session=session)
        browser.send("Page.navigate", {"url": CHAPTER.as_uri()}, session=session)
        result = browser.send("Runtime.evaluate", {"expression": PROBE, "awaitPromise": True,
                                                   "returnByValue": True}, session=session,
                              timeout=60.0)
        page = json.loads(result["result"]["value"])
        requested = [e["params"]["request"]["url"] for e in browser.events
                     if e.get("method") == "Network.requestWillBeSent"]
    finally:
        browser.close()
    assert page["mathjax"], "MathJax did not load"
    assert page["version"].startswith("3.")
    assert page["typeset"] >= 10 and page["svg"] == page["typeset"], page
    assert page["errors"] == 0 and page["raw"] == 0, page
    assert len(page["images"]) >= 2, page["images"]
    assert all(i["width"] > 0 for i in page["images"]), page["images"]
    remote = [u for u in requested + page["resources"] if not u.startswith(("file:", "data:"))]
    assert remote == [], remote


NOTEBOOKS = sorted((HTML.parents[1] / "book").glob("*.ipynb"))


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_captioned_figure_is_in_the_page(html_dir, notebook):
    cells = json.loads(notebook.read_text())["cells"]
    wanted = [c["metadata"]["mystnb"]["figure"]["name"] for c in cells
              if "figure" in c.get("metadata", {}).get("mystnb", {})]
    page = (html_dir / "book" / f"{notebook.stem}.html").read_text()
    for name in wanted:
        match = re.search(rf'<figure[^>]*id="{name}"[^>]*>\s*<img[^>]*src="([^"]+)"', page)
        assert match, f"figure {name} has no image in {notebook.stem}.html"
        assert (html_dir / "book" / match.group(1)).resolve().is_file()


def test_markdown_outputs_are_rendered(html_dir):
    """Tables that chapters display as Markdown must become HTML tables, not raw pipes."""
    pages = sorted((html_dir / "book").glob("*.html"))
    outside_code = {p.name: re.sub(r"<pre\b.*?</pre>", "", p.read_text(), flags=re.S)
                    for p in pages}
    raw = [name for name, text in outside_code.items() if "|---|" in text]
    assert raw == []
    assert "<table" in (html_dir / "book" / "04_stability.html").read_text()
