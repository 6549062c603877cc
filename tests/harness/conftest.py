"""Fixtures of the harness tests: a ``harness serve`` subprocess on loopback, and a page
opened in headless chromium."""

from __future__ import annotations

import json
import shutil
import subprocess
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest


class ServeProcess:
    """A ``harness serve`` subprocess on loopback.

    Use as a context manager; on exit the process gets SIGINT and is waited for.

    Parameters
    ----------
    args : list of str
        Extra ``harness serve`` arguments (a card, ``--speed``, ...). The process listens on
        a free loopback port (``--listen udpin:127.0.0.1:0``) and, unless ``args`` has an
        ``--out``, sends nowhere else (``--out none``).
    startup_s : float
        Longest wait for the process to print its listening address, s.
    """

    def __init__(self, args: list[str] | None = None, startup_s: float = 60.0) -> None:
        import subprocess
        import sys

        extra = list(args or [])
        if "--out" not in extra:
            extra += ["--out", "none"]
        cmd = [sys.executable, "-m", "harness", "serve", "--listen", "udpin:127.0.0.1:0", *extra]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)
        self.lines: list[str] = []
        self.port = self._read_port(startup_s)
        self.url = f"udpout:127.0.0.1:{self.port}"
        self.returncode: int | None = None
        self.stderr = ""

    def _read_port(self, startup_s: float) -> int:
        import queue
        import threading

        lines: queue.Queue[str | None] = queue.Queue()
        assert self.proc.stdout is not None
        stdout = self.proc.stdout

        def reader() -> None:
            for line in stdout:
                lines.put(line.rstrip("\n"))
            lines.put(None)

        threading.Thread(target=reader, daemon=True).start()
        self._stdout_lines = lines
        deadline = time.monotonic() + startup_s
        while time.monotonic() < deadline:
            try:
                line = lines.get(timeout=0.2)
            except queue.Empty:
                continue
            if line is None:
                break
            self.lines.append(line)
            if line.startswith("listening on udpin:"):
                return int(line.strip().rsplit(":", 1)[1])
        self.stop()
        raise RuntimeError(f"harness serve did not start: {self.lines} {self.stderr}")

    def alive(self) -> bool:
        """Whether the process still runs."""
        return self.proc.poll() is None

    def stop(self, timeout_s: float = 30.0, signum: int | None = None) -> int:
        """Signal (SIGINT by default), wait, and return the exit code (output kept).

        Parameters
        ----------
        timeout_s : float
            Longest wait for the process to exit, s.
        signum : int, optional
            Signal to send instead of SIGINT.

        Returns
        -------
        int
            The process' exit code.

        Raises
        ------
        subprocess.TimeoutExpired
            When it did not exit in time (it is killed first).
        """
        import queue
        import signal

        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT if signum is None else signum)
        try:
            self.proc.wait(timeout=timeout_s)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
        assert self.proc.stderr is not None
        self.stderr = self.proc.stderr.read()
        lines = getattr(self, "_stdout_lines", None)
        while lines is not None:
            try:
                line = lines.get(timeout=2.0)
            except queue.Empty:
                break
            if line is None:
                break
            self.lines.append(line)
        self.returncode = self.proc.returncode
        return self.returncode

    def __enter__(self) -> ServeProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            try:
                self.stop()
            except Exception:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture(scope="session")
def serve_process() -> type[ServeProcess]:
    """The :class:`ServeProcess` class (start one with ``serve_process([...args])``)."""
    return ServeProcess


@pytest.fixture()
def unmarked_cache(tmp_path: Path):
    """A function giving a fresh copy of this process's compiled-law cache without the marker
    of :func:`harness.flight.compiled.compile_law` (so a process on it compiles the shipped
    laws again, loading each from the copy instead of taking 20 s): it returns the folder to
    name in ``NF15B_HARNESS_CACHE_DIR`` and the copy's cache folder."""
    from adaptive import kernels
    from harness.flight.compiled import MARKER, compile_law

    compile_law()  # this process's cache holds the shipped laws (loaded, or compiled now)
    folder = kernels.cache_folder()

    def copy() -> tuple[Path, Path]:
        copied = tmp_path / "cache" / folder.name
        shutil.rmtree(copied, ignore_errors=True)
        shutil.copytree(folder, copied)
        (copied / MARKER).unlink()
        return copied.parent, copied

    return copy


# --- a page in headless chromium ------------------------------------------------------------

#: Flags of the headless browser: no sandbox (containers), no GPU, nothing fetched on its own.
BROWSER_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync")

#: Run in the page once it has loaded: every heading (tag, id, text), every image that did
#: not decode (its alt text) and the element ids, as plain data.
_PAGE_SCRIPT = """
return {
  headings: [...document.querySelectorAll('h1,h2,h3,h4')].map(
      h => [h.tagName.toLowerCase(), h.id, h.textContent.trim()]),
  images: document.images.length,
  broken: [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(
      i => i.alt || i.src.slice(0, 80)),
  ids: [...document.querySelectorAll('[id]')].map(e => e.id),
  rendered: document.body ? document.body.dataset.rendered || null : null,
};
"""


@dataclass(frozen=True)
class OpenedPage:
    """What headless chromium made of a page.

    Attributes
    ----------
    dom : str
        The document's HTML after its scripts ran (``outerHTML``).
    console : list of str
        The browser console's warnings and errors (``SEVERE`` or ``WARNING``: script
        errors, resources that failed to load), each ``LEVEL message``.
    headings : list of (str, str, str)
        Every ``h1`` to ``h4``: tag, id and text.
    images : int
        The number of ``<img>`` elements.
    broken_images : list of str
        The alt text (or start of the source) of each image that did not decode.
    ids : list of str
        Every element id.
    rendered : str or None
        The body's ``data-rendered`` attribute (a page's script sets it when it ran to
        its end).
    """

    dom: str
    console: list[str]
    headings: list[tuple[str, str, str]]
    images: int
    broken_images: list[str]
    ids: list[str]
    rendered: str | None


class Chromium:
    """Headless chromium driven through chromedriver's WebDriver protocol (plain HTTP on
    loopback, the standard library's client): open a page, run a script in it, read its
    console.

    Use as a context manager; on exit the browser session ends and chromedriver is stopped.

    Parameters
    ----------
    browser : str
        The chromium executable.
    driver : str
        The chromedriver executable (of the same version).
    profile : Path
        A fresh folder for the browser's profile.
    """

    def __init__(self, browser: str, driver: str, profile: Path) -> None:
        self.proc = subprocess.Popen([driver, "--port=0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)
        self.port = self._read_port()
        options = {"binary": browser, "args": [*BROWSER_FLAGS, f"--user-data-dir={profile}"]}
        capabilities = {"browserName": "chrome", "goog:chromeOptions": options,
                        "goog:loggingPrefs": {"browser": "ALL"}}
        try:
            self.session = self._call("POST", "/session",
                                      {"capabilities": {"alwaysMatch": capabilities}})["sessionId"]
        except Exception:
            self._stop_driver()
            raise

    def _read_port(self) -> int:
        assert self.proc.stdout is not None
        lines = []
        for line in self.proc.stdout:  # chromedriver prints its port, then keeps quiet
            lines.append(line)
            if "started successfully on port" in line:
                return int(line.strip().rstrip(".").rsplit(" ", 1)[1])
        self._stop_driver()
        raise RuntimeError(f"chromedriver did not start: {''.join(lines)}")

    def _call(self, method: str, path: str, body: Any = None) -> Any:
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", data=data,
                                         method=method,
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=120) as response:
                return json.load(response)["value"]
        except urllib.error.HTTPError as exc:
            raise RuntimeError(f"WebDriver {method} {path}: {exc.read().decode()[:2000]}") \
                from exc

    def open(self, page: Path) -> OpenedPage:
        """Load a file (the call returns once the page has loaded) and read it.

        Parameters
        ----------
        page : Path
            The HTML file.

        Returns
        -------
        OpenedPage
            Its DOM, console messages, headings and images.
        """
        base = f"/session/{self.session}"
        self._call("POST", f"{base}/url", {"url": Path(page).resolve().as_uri()})
        found = self._call("POST", f"{base}/execute/sync", {"script": _PAGE_SCRIPT, "args": []})
        dom = self._call("POST", f"{base}/execute/sync",
                         {"script": "return document.documentElement.outerHTML", "args": []})
        log = self._call("POST", f"{base}/se/log", {"type": "browser"})
        console = [f"{e['level']} {e['message']}" for e in log
                   if e.get("level") in ("SEVERE", "WARNING")]
        return OpenedPage(dom, console, [tuple(h) for h in found["headings"]],
                          int(found["images"]), list(found["broken"]), list(found["ids"]),
                          found["rendered"])

    def _stop_driver(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout is not None:
            self.proc.stdout.close()

    def close(self) -> None:
        """End the browser session and stop chromedriver."""
        try:
            self._call("DELETE", f"/session/{self.session}")
        finally:
            self._stop_driver()

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@pytest.fixture(scope="session")
def chromium(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Chromium]:
    """A headless chromium for the session (:class:`Chromium`); the tests that use it are
    skipped, with the reason, where chromium or chromedriver is not installed."""
    browser, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if browser is None or driver is None:
        pytest.skip("no chromium or chromedriver on this machine (.ci/run installs Debian's "
                    "chromium and chromium-driver)")
    with Chromium(browser, driver, tmp_path_factory.mktemp("chromium-profile")) as opened:
        yield opened
