"""Driving the page from Python: the server as a subprocess and headless
Chromium through Playwright (used by the browser tests, the latency
benchmark and the README screenshot).

Playwright is told to use an installed Chromium (``executable_path``): by
default the first of $VRC_CHROMIUM, chromium, chromium-browser,
google-chrome on PATH. Playwright's own browser download is never used."""

import os
import re
import shutil
import subprocess
import sys
import threading
import time


def find_chromium():
    """The path of an installed Chromium, or None."""
    env = os.environ.get("VRC_CHROMIUM")
    if env:
        return env if os.path.exists(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


class ServerProcess:
    """``python -m vrc.view ARGS...`` in a subprocess; .url once it listens.
    Use as a context manager; the process is stopped on exit."""

    def __init__(self, args=(), timeout=60, env=None):
        self.args = list(args)
        self.timeout = timeout
        self.env = env
        self.proc = None
        self.url = None
        self.output = []

    def __enter__(self):
        self.proc = subprocess.Popen([sys.executable, "-m", "vrc.view"] + self.args, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, env=self.env)
        found = threading.Event()

        def read():
            for line in self.proc.stdout:
                self.output.append(line)
                m = re.search(r"open (http://\S+)", line)
                if m and not found.is_set():
                    self.url = m.group(1)
                    found.set()
            found.set()

        threading.Thread(target=read, daemon=True).start()
        found.wait(self.timeout)
        if self.url is None:
            self.__exit__(None, None, None)
            raise RuntimeError("vrc.view did not start: %s" % "".join(self.output))
        return self

    def __exit__(self, *exc):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def launch(playwright, executable=None):
    """A headless Chromium browser of the given (or found) executable."""
    exe = executable or find_chromium()
    if exe is None:
        raise RuntimeError("no Chromium found (apt-get install chromium, or set VRC_CHROMIUM)")
    return playwright.chromium.launch(executable_path=exe, headless=True,
                                      args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])


def open_page(browser, url, width=1200, height=720, timeout=60.0):
    """A page at `url` once its first full frame is drawn."""
    page = browser.new_page(viewport={"width": width, "height": height}, accept_downloads=True)
    page.goto(url)
    page.wait_for_function("window.vrcView && window.vrcView.framesFull > 0", timeout=timeout * 1e3)
    return page


def settle(page, timeout=60.0):
    """Wait until the page has no update pending and shows a full frame."""
    t0 = time.time()
    page.evaluate("window.vrcView.settle()")
    return time.time() - t0
