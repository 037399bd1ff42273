"""Headless Chromium (Debian's chromium package, which scripts/setup-system.sh installs as
root) for the tests of the batch's HTML report: a screenshot of a page and, to see that
every picture decoded, its DOM after load with each image's natural size written in."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from html import unescape
from pathlib import Path

import pytest

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]
# Appended to a copy of the page beside it (the page itself has no script): after load,
# every image's [complete, naturalWidth, naturalHeight, src], the cards and the scripts.
CHECK = """<script>
addEventListener("load", () => {
  const out = document.createElement("pre");
  out.id = "skinrender-check";
  out.textContent = JSON.stringify({
    images: Array.from(document.images, i => [i.complete, i.naturalWidth, i.naturalHeight,
                                              i.getAttribute("src").slice(0, 120)]),
    cards: Array.from(document.querySelectorAll("article.card"), c => c.id),
    scripts: document.scripts.length,
    elements: document.querySelectorAll("*").length});
  document.body.append(out);
});
</script>
"""


def chromium() -> str:
    """The chromium executable, or the test skips saying how to get it."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        pytest.skip("headless Chromium is not installed: sudo apt-get install chromium "
                    "(make setup installs it when run as root)")
    return found


def load_page(page: Path, profile: Path, screenshot: Path | None = None,
              size=(1366, 900)) -> dict:
    """Open ``page`` (through a copy with CHECK added, beside it) in headless Chromium;
    returns CHECK's findings, and writes a screenshot of the window if asked."""
    check = page.with_name(page.stem + ".check.html")
    check.write_text(page.read_text(encoding="utf-8").replace("</body>", CHECK + "</body>"),
                     encoding="utf-8")
    args = [chromium(), *FLAGS, f"--user-data-dir={profile}", "--virtual-time-budget=10000",
            f"--window-size={size[0]},{size[1]}", "--dump-dom"]
    if screenshot is not None:
        args.append(f"--screenshot={screenshot}")
    try:
        done = subprocess.run([*args, check.as_uri()], capture_output=True, text=True,
                              timeout=120)
    finally:
        check.unlink()
    found = re.search(r'<pre id="skinrender-check">(.*?)</pre>', done.stdout, re.DOTALL)
    assert found, (done.returncode, done.stdout[-2000:], done.stderr[-2000:])
    return json.loads(unescape(found[1]))
