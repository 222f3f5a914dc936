"""Headless Chromium driven over the DevTools protocol, for the ``browser`` report tests.

The system ``chromium`` (Debian package) is started with ``--remote-debugging-port=0`` in
a new empty profile; the page target is driven over its websocket with tornado's client
(tornado comes with dask.distributed, so no extra dependency). A report folder is served
by a loopback HTTP server (media over ``file://`` is unreliable). Nothing leaves 127.0.0.1.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import functools
import http.server
import io
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from PIL import Image
from tornado.websocket import websocket_connect

CANDIDATES = ("chromium", "chromium-browser", "google-chrome")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--mute-audio", "--hide-scrollbars", "--remote-debugging-address=127.0.0.1",
         "--remote-debugging-port=0"]
START_TIMEOUT_S = 60.0
PAGE_TIMEOUT_S = 60.0


def find_chromium() -> str | None:
    """Path of a Chromium binary, or None."""
    return next((p for p in map(shutil.which, CANDIDATES) if p), None)


@contextlib.contextmanager
def serve(folder: Path) -> Iterator[str]:
    """``http://127.0.0.1:PORT/`` serving ``folder`` until the context ends."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args: object) -> None:
            pass

    class Server(http.server.ThreadingHTTPServer):
        def handle_error(self, request: object, client_address: object) -> None:
            pass  # a media request the browser aborted: not the report's fault

    server = Server(("127.0.0.1", 0), functools.partial(Quiet, directory=str(folder)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@dataclass
class PageCheck:
    """What the browser saw of one page at one viewport width."""

    width: int
    errors: list[str] = field(default_factory=list)
    """Console errors, uncaught exceptions and failed loads (Log.entryAdded errors)."""
    facts: dict = field(default_factory=dict)
    """Measured in the page: images, audio, results table position, overflow."""
    screenshot: Path | None = None
    colours: int = 0
    """Distinct colours in the screenshot."""


CHECK_SCRIPT = """
(async () => {
  const audios = [...document.querySelectorAll('audio')];
  const audio = await Promise.all(audios.map(a => new Promise(resolve => {
    const done = () => resolve({src: a.getAttribute('src'), duration: a.duration,
                                error: a.error ? a.error.code : null});
    if (a.readyState >= 1) { done(); return; }
    a.addEventListener('loadedmetadata', done, {once: true});
    a.addEventListener('error', done, {once: true});
    setTimeout(done, 15000);
    a.preload = 'metadata'; a.load();
  })));
  const images = [...document.images].map(i => ({src: i.getAttribute('src'),
      complete: i.complete, naturalWidth: i.naturalWidth,
      right: i.getBoundingClientRect().right}));
  const table = document.querySelector('table.results');
  const box = table ? table.getBoundingClientRect() : null;
  const order = [...document.querySelectorAll('h2[id]')].map(h => h.id);
  return {audio, images, order,
          resultsTop: box ? box.top + window.scrollY : null,
          innerWidth: window.innerWidth, innerHeight: window.innerHeight,
          scrollWidth: document.documentElement.scrollWidth};
})()
"""


class Chromium:
    """A headless Chromium process with a debugging port; :meth:`close` ends it."""

    def __init__(self, binary: str) -> None:
        self.profile = Path(tempfile.mkdtemp(prefix="hipstudy-chromium-"))
        self._log = open(self.profile / "stderr.log", "w")  # noqa: SIM115 - closed in close()
        self.proc = subprocess.Popen(
            [binary, *FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=self._log, stdin=subprocess.DEVNULL,
            start_new_session=True)
        port_file = self.profile / "DevToolsActivePort"
        deadline = time.monotonic() + START_TIMEOUT_S
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                log = (self.profile / "stderr.log").read_text(errors="replace")[-2000:]
                self.close()
                raise RuntimeError(f"chromium did not start:\n{log}")
            time.sleep(0.1)
        self.port = int(port_file.read_text().split()[0])

    def close(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGTERM)
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(timeout=10)
        self._log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def check(self, url: str, width: int, screenshot: Path, height: int = 900) -> PageCheck:
        """Load ``url`` in a new tab at ``width`` x ``height`` CSS px and measure it."""
        request = urllib.request.Request(
            f"http://127.0.0.1:{self.port}/json/new?about:blank", method="PUT")
        with urllib.request.urlopen(request, timeout=10) as answer:
            target = json.load(answer)
        try:
            return asyncio.run(asyncio.wait_for(
                _check(target["webSocketDebuggerUrl"], url, width, height, screenshot),
                PAGE_TIMEOUT_S))
        finally:
            with contextlib.suppress(OSError), urllib.request.urlopen(
                    f"http://127.0.0.1:{self.port}/json/close/{target['id']}", timeout=10):
                pass


class _Session:
    def __init__(self, ws: object) -> None:
        self.ws = ws
        self.next_id = 0
        self.events: list[dict] = []

    async def call(self, method: str, **params: object) -> dict:
        self.next_id += 1
        ident = self.next_id
        await self.ws.write_message(json.dumps({"id": ident, "method": method,
                                                "params": params}))
        while True:
            message = await self.ws.read_message()
            if message is None:
                raise RuntimeError(f"DevTools connection closed during {method}")
            data = json.loads(message)
            if data.get("id") == ident:
                if "error" in data:
                    raise RuntimeError(f"{method}: {data['error']}")
                return data.get("result", {})
            self.events.append(data)

    async def until(self, method: str) -> dict:
        for event in self.events:
            if event.get("method") == method:
                return event
        while True:
            message = await self.ws.read_message()
            if message is None:
                raise RuntimeError(f"DevTools connection closed waiting for {method}")
            data = json.loads(message)
            self.events.append(data)
            if data.get("method") == method:
                return data


def _errors(events: list[dict]) -> list[str]:
    out = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            out.append("console: " + " ".join(str(a.get("value", a.get("description", "")))
                                              for a in params.get("args", [])))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            out.append("exception: " + str(details.get("exception", {}).get(
                "description", details.get("text"))))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            out.append(f"log: {entry.get('text')} {entry.get('url', '')}".strip())
    return out


async def _check(ws_url: str, url: str, width: int, height: int,
                 screenshot: Path) -> PageCheck:
    ws = await websocket_connect(ws_url, max_message_size=256 * 1024 * 1024)
    try:
        page = _Session(ws)
        for domain in ("Page", "Runtime", "Log"):
            await page.call(f"{domain}.enable")
        await page.call("Emulation.setDeviceMetricsOverride", width=width, height=height,
                        deviceScaleFactor=1, mobile=width < 600)
        await page.call("Page.navigate", url=url)
        await page.until("Page.loadEventFired")
        result = await page.call("Runtime.evaluate", expression=CHECK_SCRIPT,
                                 awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"check script: {result['exceptionDetails']}")
        facts = result["result"]["value"]
        await page.call("Runtime.evaluate", expression="window.scrollTo(0, 0)")
        shot = await page.call("Page.captureScreenshot", format="png")
        png = base64.b64decode(shot["data"])
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        screenshot.write_bytes(png)
        with Image.open(io.BytesIO(png)) as image:
            colours = image.convert("RGB").getcolors(maxcolors=1 << 24) or []
        return PageCheck(width, _errors(page.events), facts, screenshot, len(colours))
    finally:
        ws.close()
