"""Open a local HTML page in headless Chromium and report what a person would notice.

For page tests (``report.html``, the evaluation's ``index.html``): console errors, images that
did not load, the page's own state after a probe script ran, and a screenshot. No DevTools
socket is needed: the page is copied beside itself (so relative image paths still resolve) with
a probe script inserted first in ``<head>``; the probe records uncaught errors and
``console.error`` calls, loads every image (lazy ones too), runs the caller's own check and
writes the results as JSON into the DOM, which ``--dump-dom`` prints. Chromium's stderr
(``--enable-logging=stderr``) is read for console lines as well.

Debian's ``chromium`` package is used (``.ci/run`` installs it); :func:`find_chromium` returns
None where it is absent, and tests skip on that.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
BASE_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--hide-scrollbars", "--mute-audio")
RESULT_ID = "__brainnav_probe__"
# Chromium prints console messages as: [..:INFO:CONSOLE(12)] "text", source: file:///... (12)
CONSOLE_LINE = re.compile(r':(INFO|WARNING|ERROR):CONSOLE\(\d+\)\] "(.*)", source: (.*)$')

PROBE = """<script>
(function () {
  var state = {errors: [], images: [], check: null};
  window.__brainnavProbe = state;
  window.addEventListener('error', function (e) {
    if (e.target && e.target.tagName === 'IMG') { return; }
    state.errors.push('uncaught: ' + e.message);
  }, true);
  var original = console.error;
  console.error = function () {
    state.errors.push('console.error: ' + Array.prototype.join.call(arguments, ' '));
    return original.apply(console, arguments);
  };
  function settle(img) {
    return new Promise(function (done) {
      if (img.complete) { done(); return; }
      img.addEventListener('load', done); img.addEventListener('error', done);
    });
  }
  window.addEventListener('load', function () {
    var images = Array.prototype.slice.call(document.images);
    images.forEach(function (img) { img.loading = 'eager'; });
    Promise.all(images.map(settle)).then(function () {
      state.images = images.map(function (img) {
        return {src: img.getAttribute('src'), ok: img.complete && img.naturalWidth > 0};
      });
      try { state.check = (CHECK); } catch (e) { state.errors.push('check: ' + e); }
      var out = document.createElement('pre');
      out.id = 'RESULT_ID';
      out.textContent = JSON.stringify(state);
      document.body.appendChild(out);
    });
  });
})();
</script>"""


class BrowserError(RuntimeError):
    """Chromium ran but gave no probe result (it crashed, or the page never loaded)."""


@dataclass
class PageCheck:
    """What the probe found on one page."""

    errors: list[str] = field(default_factory=list)  # uncaught errors and console errors
    images: list[dict[str, Any]] = field(default_factory=list)  # {"src", "ok"} per <img>
    check: Any = None  # what the caller's check expression returned
    screenshot: Path | None = None
    dom: str = ""

    @property
    def broken_images(self) -> list[str]:
        return [str(i["src"]) for i in self.images if not i["ok"]]


def find_chromium() -> str | None:
    """The Chromium binary, or None when none is installed."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def _command(binary: str, profile: Path, *extra: str) -> list[str]:
    return [binary, *BASE_FLAGS, f"--user-data-dir={profile}", *extra]


def _probe_copy(page: Path, check_js: str) -> Path:
    """The page copied beside itself with the probe first in its <head>."""
    text = page.read_text(encoding="utf-8")
    probe = PROBE.replace("CHECK", check_js or "null").replace("RESULT_ID", RESULT_ID)
    match = re.search(r"<head[^>]*>", text, flags=re.IGNORECASE)
    at = match.end() if match else 0
    copy = page.with_name(f".probe-{page.name}")
    copy.write_text(text[:at] + probe + text[at:], encoding="utf-8")
    return copy


def _console_errors(stderr: str) -> list[str]:
    errors = []
    for line in stderr.splitlines():
        found = CONSOLE_LINE.search(line)
        if found and (found.group(1) == "ERROR" or "Uncaught" in found.group(2)):
            errors.append(f"console: {found.group(2)} ({found.group(3)})")
    return errors


def _run(command: list[str], timeout: float) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "LANG": "C.UTF-8"}
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env,
                          check=False)


def check_page(page: str | Path, work_dir: str | Path, *, check_js: str = "",
               screenshot: str | Path | None = None, window: tuple[int, int] = (1400, 1000),
               timeout: float = 90.0, binary: str | None = None) -> PageCheck:
    """Load ``page`` in headless Chromium and return what the probe found.

    ``check_js`` is a JavaScript expression evaluated after every image loaded (it may
    dispatch key events and read the DOM); its JSON value comes back as ``PageCheck.check``.
    ``screenshot`` (a PNG path) is taken of the unmodified page. ``work_dir`` holds Chromium's
    throwaway profiles.
    """
    binary = binary or find_chromium()
    if binary is None:
        raise FileNotFoundError("chromium is not installed (apt-get install -y chromium)")
    page, work = Path(page).resolve(), Path(work_dir)
    work.mkdir(parents=True, exist_ok=True)
    copy = _probe_copy(page, check_js)
    try:
        done = _run(_command(binary, work / "profile-dom", "--enable-logging=stderr", "--v=0",
                             "--virtual-time-budget=10000", "--dump-dom", copy.as_uri()),
                    timeout)
    finally:
        copy.unlink(missing_ok=True)
    found = re.search(rf'<pre id="{RESULT_ID}">(.*?)</pre>', done.stdout, flags=re.DOTALL)
    if found is None:
        raise BrowserError(f"no probe result from {page} (exit {done.returncode}): "
                           f"{done.stderr[-2000:]}")
    state = json.loads(html.unescape(found.group(1)))
    result = PageCheck(errors=[*state["errors"], *_console_errors(done.stderr)],
                       images=state["images"], check=state["check"], dom=done.stdout)
    if screenshot is not None:
        shot = Path(screenshot).resolve()
        _run(_command(binary, work / "profile-shot", f"--screenshot={shot}",
                      f"--window-size={window[0]},{window[1]}", "--virtual-time-budget=5000",
                      page.as_uri()), timeout)
        result.screenshot = shot if shot.is_file() else None
    return result
