"""A recording seen as a person sees it: the rerun web viewer served on localhost,
opened in Debian's headless Chromium (SwiftShader for WebGL), a screenshot and the
page's console through the DevTools protocol."""
from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import websocket
from PIL import Image, ImageOps

from conftest import bin_path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_http(url: str, timeout: float) -> bytes:
    end = time.time() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                return r.read()
        except OSError:
            if time.time() > end:
                raise
            time.sleep(0.2)


def _stop(p: subprocess.Popen) -> None:
    """Stop a process started in a session of its own, and everything it started."""
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 5)):
        try:
            os.killpg(p.pid, sig)
        except ProcessLookupError:
            return
        try:
            p.wait(wait)
            return
        except subprocess.TimeoutExpired:
            continue


@contextmanager
def served(rrd: Path):
    """``rerun --serve-web`` of ``rrd`` on free localhost ports; yields the viewer's URL."""
    web, grpc = free_port(), free_port()
    log = tempfile.TemporaryFile()
    # (the rerun script runs the viewer binary as a child: the whole process group is stopped)
    p = subprocess.Popen([bin_path("rerun"), "--serve-web", "--web-viewer-port", str(web), "--port", str(grpc),
                          str(rrd)], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        _wait_http(f"http://127.0.0.1:{web}/", 30)
        yield f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
    finally:
        _stop(p)


class Page:
    """One Chromium tab driven over the DevTools protocol."""

    def __init__(self, ws_url: str):
        self.ws = websocket.create_connection(ws_url, timeout=60, suppress_origin=True)
        self.next_id = 0
        self.console: list[tuple[str, str]] = []     # (level, text) of every console message and log entry

    def call(self, method: str, **params) -> dict:
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self._event(msg)

    def _event(self, msg: dict) -> None:
        p = msg.get("params", {})
        if msg.get("method") == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            self.console.append((p.get("type", ""), text))
        elif msg.get("method") == "Log.entryAdded":
            e = p.get("entry", {})
            self.console.append((e.get("level", ""), e.get("text", "")))

    def pump(self, seconds: float) -> None:
        """Read events for this long (the console fills while the viewer loads)."""
        end = time.time() + seconds
        self.ws.settimeout(0.5)
        while time.time() < end:
            try:
                self._event(json.loads(self.ws.recv()))
            except websocket.WebSocketTimeoutException:
                pass
        self.ws.settimeout(60)

    def screenshot(self) -> np.ndarray:
        data = self.call("Page.captureScreenshot", format="png")["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))


@contextmanager
def browser(width: int = 1600, height: int = 1000):
    """Headless Chromium with its DevTools port open; yields a Page on about:blank."""
    if CHROMIUM is None:
        raise FileNotFoundError("chromium is not installed (scripts/setup.sh installs Debian's package as root)")
    port = free_port()
    profile = tempfile.mkdtemp(prefix="paper_ros_chromium_")
    p = subprocess.Popen([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu-sandbox",
                          "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                          "--autoplay-policy=no-user-gesture-required", f"--window-size={width},{height}",
                          f"--remote-debugging-port={port}", "--remote-allow-origins=*",
                          f"--user-data-dir={profile}", "about:blank"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        tabs = json.loads(_wait_http(f"http://127.0.0.1:{port}/json", 30))
        page = Page(next(t["webSocketDebuggerUrl"] for t in tabs if t.get("type") == "page"))
        page.call("Runtime.enable")
        page.call("Log.enable")
        page.call("Page.enable")
        page.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                  mobile=False)
        yield page
    finally:
        _stop(p)
        shutil.rmtree(profile, ignore_errors=True)


TESSERACT = shutil.which("tesseract")


def read_text(img: np.ndarray, band: int = 60) -> str:
    """The words on a screenshot, as a person reads them (Tesseract OCR, Debian's
    tesseract-ocr). The viewer's captions are small grey type: the screen is cut into
    bands of ``band`` px, half a screen wide, twice over (the second set shifted by
    half a band, so no line is cut in both), each enlarged 4× with its contrast
    stretched, and the bands read in one call, stacked."""
    if TESSERACT is None:
        raise FileNotFoundError("tesseract is not installed (scripts/setup.sh installs Debian's tesseract-ocr as root)")
    grey = Image.fromarray(img).convert("L")
    w, h = grey.size
    tiles = []
    for shift in (0, band // 2):
        for x0 in (0, w // 2):
            for y0 in range(shift, h, band):
                tile = grey.crop((x0, y0, x0 + w // 2, min(y0 + band, h)))
                tiles.append(ImageOps.autocontrast(tile.resize((tile.width * 4, tile.height * 4), Image.LANCZOS)))
    gap = 40
    sheet = Image.new("L", (2 * w, sum(t.height + gap for t in tiles)), 255)
    y = 0
    for t in tiles:
        sheet.paste(t, (0, y))
        y += t.height + gap
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bands.png"
        sheet.save(path)
        out = subprocess.run([TESSERACT, str(path), "stdout", "--psm", "6"], capture_output=True, text=True,
                             check=True).stdout
    return "\n".join(ln for ln in out.splitlines() if ln.strip())


def view(rrd: Path, loaded: str, timeout: float = 180.0, shot: Path | None = None
         ) -> tuple[np.ndarray, str, list[tuple[str, str]]]:
    """The web viewer's screen on ``rrd`` once it has settled (two screenshots 5 s apart
    alike) and its text shows ``loaded`` (a regex; the viewer streams the file in, and
    the last things logged show last), its text, and the page's console. TimeoutError
    when ``loaded`` never shows."""
    with served(rrd) as url, browser() as page:
        page.call("Page.navigate", url=url)
        end = time.time() + timeout
        last, text = None, ""
        while True:
            page.pump(5.0)
            img = page.screenshot()
            settled = last is not None and np.array_equal(img, last)     # streamed in, nothing moves
            last = img
            if settled:
                text = read_text(img)
                if re.search(loaded, text):
                    break
            if time.time() > end:
                break
        if shot is not None:
            Image.fromarray(img).save(shot)
        if not re.search(loaded, text):
            raise TimeoutError(f"the viewer did not show {loaded!r} in {timeout:.0f} s; it read:\n{text}")
        return img, text, page.console


# The viewer reaches for the internet (no network here): those failures are the sandbox's, not the view's.
OFFLINE = re.compile(r"ERR_NAME_NOT_RESOLVED|ERR_INTERNET_DISCONNECTED|Failed to fetch")


def errors(console: list[tuple[str, str]]) -> list[str]:
    """Console entries at error level, but the offline ones (OFFLINE)."""
    return [text for level, text in console
            if (level in ("error", "assert") or re.search(r"\bERROR\b", text)) and not OFFLINE.search(text)]
