"""One headless Chromium for the browser checks of the built book, its pages in parallel.

``DevTools`` drives Debian's Chromium over the DevTools protocol (``--remote-debugging-pipe``,
so no driver package is needed), with every network host made unreachable. Its replies are
read by one thread and matched to their commands, so several pages can be driven at once
from several threads, each in a browser context of its own (a renderer process of its own:
on two cores two pages typeset their math side by side).

``visit`` opens one page at one width in a fresh tab (cache off, the network recorded) and
runs the steps asked of it in a fixed order, on one load: ``READY`` first, only when a step
needs the page at rest (its math typeset, its images loaded); then each step's script.
"""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time
from concurrent.futures import Future

#: Waits until the page is at rest: MathJax has typeset it, where the page loads MathJax at
#: all (a page without its script has nothing to wait for, and the layout probe then checks
#: that it has no math to typeset), and its images have loaded.
READY = """
(async () => {
  const script = document.querySelector('script[src*="mathjax"]');
  const ready = () => window.MathJax && MathJax.startup && MathJax.startup.promise;
  if (script) {
    const deadline = Date.now() + 30000;
    while (!ready() && Date.now() < deadline) await new Promise(r => setTimeout(r, 50));
    if (ready()) await MathJax.startup.promise;
  }
  const images = [...document.querySelectorAll('main img')];
  await Promise.all(images.map(i => i.complete ? null
                                   : new Promise(r => { i.onload = i.onerror = r; })));
  return JSON.stringify({script: !!script, typeset: !!ready()});
})()
"""


class DevTools:
    """A minimal Chrome DevTools Protocol client over --remote-debugging-pipe, thread-safe."""

    def __init__(self, chromium: str, profile):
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
             "--allow-file-access-from-files", "--remote-debugging-pipe",
             # Pages driven side by side are all in front: no timer of theirs is throttled.
             "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
             "--disable-backgrounding-occluded-windows", "about:blank"],
            preexec_fn=child_fds, pass_fds=(3, 4), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        for fd in (to_chrome_r, from_chrome_w, high_r, high_w):
            os.close(fd)
        self._lock = threading.Lock()
        self._next_id = 0
        self._pending: dict[int, Future] = {}
        self._events: dict[str | None, list] = {}
        self._gone: str | None = None
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def send(self, method, params=None, session=None, timeout=30.0):
        future: Future = Future()
        with self._lock:
            if self._gone:
                raise RuntimeError(self._gone)
            self._next_id += 1
            message = {"id": self._next_id, "method": method, "params": params or {}}
            if session:
                message["sessionId"] = session
            self._pending[self._next_id] = future
            os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        try:
            reply = future.result(timeout)
        except TimeoutError:
            raise TimeoutError(method) from None
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply["result"]

    def events(self, session=None):
        """The events Chromium sent for ``session`` (or for the browser), in order."""
        with self._lock:
            return list(self._events.get(session, ()))

    def _read(self):
        buffer = bytearray()
        try:
            while True:
                chunk = os.read(self._from_chrome, 1 << 20)
                if not chunk:
                    break
                start = len(buffer)
                buffer += chunk
                end = buffer.find(b"\0", start)
                while end >= 0:
                    message = json.loads(bytes(buffer[:end]))
                    del buffer[:end + 1]
                    self._dispatch(message)
                    end = buffer.find(b"\0")
        except OSError:
            pass
        with self._lock:
            self._gone = "Chromium closed the DevTools pipe"
            pending, self._pending = self._pending, {}
        for future in pending.values():
            future.set_exception(RuntimeError(self._gone))

    def _dispatch(self, message):
        with self._lock:
            if "id" in message:
                future = self._pending.pop(message["id"], None)
            else:
                future = None
                self._events.setdefault(message.get("sessionId"), []).append(message)
        if future is not None:
            future.set_result(message)

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_chrome)
        self._reader.join(timeout=5)
        os.close(self._from_chrome)


def evaluate(browser, session, expression, timeout=60.0):
    result = browser.send("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                               "returnByValue": True},
                          session=session, timeout=timeout)
    if "exceptionDetails" in result:
        raise RuntimeError(result["exceptionDetails"])
    return result["result"]["value"]


def _console_error(event):
    """What a DevTools event reports as an error in the page's console, or None."""
    method, params = event.get("method"), event.get("params", {})
    if method == "Runtime.exceptionThrown":
        details = params["exceptionDetails"]
        return details.get("exception", {}).get("description") or details.get("text")
    if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
        return " ".join(str(a.get("value", a.get("description", ""))) for a in params["args"])
    if method == "Log.entryAdded" and params["entry"].get("level") == "error":
        return f"{params['entry'].get('text')} ({params['entry'].get('url', '')})"
    return None


def visit(browser, context, url, width, steps, *, ready_for, after=None):
    """Open ``url`` at ``width`` in a fresh tab of ``context`` and run ``steps`` on that load.

    ``steps`` maps a step's name to its script, in the order to run them; ``ready_for`` names
    the steps that need the page at rest (``READY`` runs once, before the first of them).
    ``after(step, session)`` runs after each step (a screenshot, say). Returns the parsed
    result (or the exception) of each step, ``"ready"`` (``READY``'s result, or None),
    ``"requested"``: every URL the page asked for, and ``"console"``: every error the page
    logged or threw.
    """
    target = browser.send("Target.createTarget", {"url": "about:blank",
                                                  "browserContextId": context})["targetId"]
    try:
        session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"]
        browser.send("Page.enable", session=session)
        browser.send("Network.enable", session=session)
        # Console messages and uncaught exceptions, from the first script on.
        browser.send("Runtime.enable", session=session)
        browser.send("Log.enable", session=session)
        # As in a fresh profile: nothing comes from another page's cache.
        browser.send("Network.setCacheDisabled", {"cacheDisabled": True}, session=session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": width, "height": 900, "deviceScaleFactor": 1,
                      "mobile": width < 600}, session=session)
        browser.send("Page.navigate", {"url": url}, session=session)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:  # until the new document has loaded
            state = evaluate(browser, session, "document.readyState + location.href")
            if state == "complete" + url:
                break
            time.sleep(0.05)
        else:
            raise TimeoutError(f"{url} did not load")
        results = {"ready": None}
        for name, script in steps.items():
            if name in ready_for and results["ready"] is None:
                results["ready"] = json.loads(evaluate(browser, session, READY))
            try:
                results[name] = json.loads(evaluate(browser, session, script))
            except Exception as error:  # reported by the test of this step
                results[name] = error
            if after is not None:
                after(name, session)
        events = browser.events(session)
        results["requested"] = [e["params"]["request"]["url"] for e in events
                                if e.get("method") == "Network.requestWillBeSent"]
        results["console"] = [_console_error(e) for e in events if _console_error(e)]
        return results
    finally:
        try:
            browser.send("Target.closeTarget", {"targetId": target})
        except RuntimeError:
            pass
