"""What the explore page's tests share: the display's tolerances; for the document without a
browser, a scheduler that runs its callbacks at once and its readout's numbers; one `seatrig
explore` server in a child process, and the page's hooks read in a real browser (Chromium
through pytest-playwright: the system's, never a downloaded one)."""

from __future__ import annotations

import os
import queue
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from seatrig.explore import readout

#: Half a unit of the shown digits, and the float noise of the page's own arithmetic.
TFE_SHOWN = 0.5 * 10 ** -readout.TFE_DECIMALS + 1e-12
TRAVEL_SHOWN_MM = 0.5 * 10 ** -readout.TRAVEL_DECIMALS_MM + 1e-9
#: Generous waits: CI machines are loaded (a simulation of the 6 s record takes ~0.05 s idle).
WAIT_MS = 30_000
SERVER_START_S = 120
CHROMIUM = os.environ.get("SEATRIG_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"


def shown(text: str) -> dict:
    """`name=value ...` (the #seatrig-design hook's text) as {name: value}."""
    return {k: float(v) for k, v in re.findall(r"(\w+)=(\S+)", text)}



class Waiter:
    """Runs the page's document callbacks at once (a `Page`'s `schedule`) and lets a test wait
    for the readout."""

    def __init__(self):
        self.applied = threading.Condition()

    def __call__(self, fn):
        with self.applied:
            fn()
            self.applied.notify_all()

    def until(self, page, predicate):
        with self.applied:
            assert self.applied.wait_for(lambda: predicate(page), timeout=WAIT_MS / 1e3), page.readout.text


def readout_numbers(page) -> tuple[dict, float, float]:
    """The design, criterion and travel (mm) a `Page`'s readout shows, read from its hooks' HTML."""
    text = page.readout.text
    design = shown(re.search(r'id="seatrig-design">([^<]*)<', text).group(1))
    tfe = float(re.search(r'id="seatrig-tfe">([^<]*)<', text).group(1))
    travel = float(re.search(r'id="seatrig-travel">([^<]*)<', text).group(1))
    return design, tfe, travel


def explore_server(*args):
    """`seatrig explore --no-browser --port 0 ARGS` in a child process for a fixture to yield
    from: its address, read from its first line of output; stopped after."""
    proc = subprocess.Popen([sys.executable, "-m", "seatrig.cli", "explore", "--no-browser", "--port", "0",
                             *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout], daemon=True).start()
    try:
        line = lines.get(timeout=SERVER_START_S)
    except queue.Empty:
        proc.kill()
        pytest.fail(f"seatrig explore printed no address in {SERVER_START_S} s: {proc.stderr.read()}")
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/", line.strip()), line
    yield line.strip()
    proc.terminate()
    proc.wait(timeout=60)


def launch_args() -> dict:
    """pytest-playwright's launch of the system's Chromium (a skip with the reason where none is)."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium; .ci/run installs it)")
    return {"executable_path": CHROMIUM, "args": ["--no-sandbox"]}


def open_page(page, url):
    """Open `url` and wait for the readout: playwright's `expect`, for the test's own waits."""
    from playwright.sync_api import expect
    page.goto(url)
    expect(page.locator("#seatrig-tfe")).to_be_visible(timeout=WAIT_MS)
    return expect


def page_numbers(page) -> tuple[dict, float, float]:
    """The shown design ({name: value}), its criterion and its travel (mm), read from the hooks."""
    return (shown(page.locator("#seatrig-design").inner_text()), float(page.locator("#seatrig-tfe").inner_text()),
            float(page.locator("#seatrig-travel").inner_text()))
