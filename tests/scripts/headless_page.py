"""A local HTML page opened in headless Chromium (Debian's chromium), driven over the DevTools
protocol on a pipe (--remote-debugging-pipe: the browser reads commands on fd 3 and writes replies
and events on fd 4, each a JSON message ended by a NUL byte). No network, a new empty profile.

  result = open_page(Path("report/index.html"), screenshot=Path("shot.png"))
  result.images     # [{"src", "complete", "naturalWidth", "naturalHeight"}] of every <img>
  result.errors     # console errors, uncaught exceptions and failed loads, as text
"""
import base64
import fcntl
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--disable-quic", "--no-first-run", "--disable-extensions", "--disable-dev-shm-usage",
         "--hide-scrollbars", "--mute-audio"]

IMAGES_JS = ("JSON.stringify(Array.from(document.images).map(i => ({src: i.getAttribute('src'), complete: i.complete, "
             "naturalWidth: i.naturalWidth, naturalHeight: i.naturalHeight})))")


@dataclass
class PageResult:
    images: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    title: str = ""


class Browser:
    def __init__(self, timeout_s):
        self.timeout_s = timeout_s
        self.profile = tempfile.mkdtemp(prefix="metroloc-chromium-")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()
        # The browser reads on fd 3 (our to_browser pipe) and writes on fd 4 (from_browser): bash
        # puts the two ends there and execs chromium.
        # (Both first moved to fds >= 10, so that neither is 3 or 4 already.)
        r, w = (fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10) for fd in (to_browser_r, from_browser_w))
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.log = open(Path(self.profile) / "chromium.log", "w+")
        self.proc = subprocess.Popen(["/bin/bash", "-c", f'exec "$@" 3<&{r} 4>&{w} {r}<&- {w}>&-', "bash", CHROMIUM, *FLAGS,
                                      f"--user-data-dir={self.profile}", "--remote-debugging-pipe", "about:blank"],
                                     stdin=subprocess.DEVNULL, stdout=self.log, stderr=subprocess.STDOUT, pass_fds=(r, w))
        os.close(r)
        os.close(w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def close(self):
        try:
            if self.proc.poll() is None:
                try:
                    self.send("Browser.close")
                except (OSError, RuntimeError, TimeoutError):
                    pass
                try:
                    self.proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait()
        finally:
            for fd in (self.to_browser, self.from_browser):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self.log.close()
            shutil.rmtree(self.profile, True)

    def browser_log(self):
        return (Path(self.profile) / "chromium.log").read_text(errors="replace")[-2000:]

    def _read_message(self, deadline):
        import select
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no reply from chromium within the time limit")
            ready, _, _ = select.select([self.from_browser], [], [], min(left, 1.0))
            if not ready:
                if self.proc.poll() is not None:
                    raise RuntimeError(f"chromium exited ({self.proc.returncode}): {self.browser_log()}")
                continue
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError(f"chromium closed the pipe: {self.browser_log()}")
            self.buffer += chunk
        msg, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None):
        """Sends a command and returns its result; events received meanwhile are kept in self.events."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout_s
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method, session, timeout_s):
        deadline = time.monotonic() + timeout_s
        while True:
            for e in self.events:
                if e.get("method") == method and e.get("sessionId") == session:
                    return e
            self.events.append(self._read_message(deadline))


def open_page(path, screenshot=None, timeout_s=60, width=1200, height=900):
    """Loads the file in a new tab, waits for its load event and returns its images and errors;
    writes a full-page PNG screenshot to `screenshot` if given."""
    b = Browser(timeout_s)
    try:
        target = b.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        s = b.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            b.send(f"{domain}.enable", session=s)
        b.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                      "mobile": False}, session=s)
        b.events.clear()
        nav = b.send("Page.navigate", {"url": Path(path).resolve().as_uri()}, session=s)
        if nav.get("errorText"):
            raise RuntimeError(f"{path}: {nav['errorText']}")
        b.wait_event("Page.loadEventFired", s, timeout_s)
        r = PageResult()
        r.images = json.loads(b.send("Runtime.evaluate", {"expression": IMAGES_JS, "returnByValue": True}, session=s)["result"]["value"])
        r.title = b.send("Runtime.evaluate", {"expression": "document.title", "returnByValue": True}, session=s)["result"]["value"]
        if screenshot:
            shot = b.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True}, session=s)
            Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
        for e in b.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                r.errors.append("console: " + " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
            elif m == "Runtime.exceptionThrown":
                r.errors.append("exception: " + p.get("exceptionDetails", {}).get("text", ""))
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                entry = p["entry"]
                r.errors.append(f"log: {entry.get('text', '')} {entry.get('url', '')}".strip())
        return r
    finally:
        b.close()
