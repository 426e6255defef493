"""How long `seatrig explore` takes from a slider step to the new numbers on the page.

    python benchmarks/explore_latency.py [--steps N] [--excitation FILE.csv] [--json OUT]

Starts a real server (`seatrig explore --port 0 --no-browser`, the default 60 s floor unless
--excitation), opens it in the system Chromium through playwright, and steps the d_o slider
with the keyboard N times (ArrowRight: each step a design not simulated before). Each
latency is measured inside the page, from the keydown to the frame in which #seatrig-tfe
and #seatrig-design show the new design (the readout is one element, so both change
together). Prints the median and the maximum against the 0.3 s target; the figures depend
on the machine and its load (the JSON records both, `machine.machine`).
"""

from __future__ import annotations

import argparse
import json
import queue
import shutil
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

from machine import machine

TARGET_S = 0.3
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
START_TIMEOUT_S = 180

# In the page: the time of each keydown, and a promise of the delay until the readout changes
# (Bokeh's Divs sit in shadow roots: the search walks them).
SETUP_JS = """
() => {
  const find = (root, selector) => {
    const hit = root.querySelector(selector);
    if (hit) return hit;
    for (const node of root.querySelectorAll("*")) {
      if (node.shadowRoot) { const inner = find(node.shadowRoot, selector); if (inner) return inner; }
    }
    return null;
  };
  const shown = () => {
    const tfe = find(document, "#seatrig-tfe"), design = find(document, "#seatrig-design");
    return (tfe ? tfe.textContent : "") + "|" + (design ? design.textContent : "");
  };
  document.addEventListener("keydown", () => { window.__t0 = performance.now(); window.__before = shown(); }, true);
  window.__latency = () => new Promise(resolve => {
    const tick = () => shown() !== window.__before ? resolve(performance.now() - window.__t0)
                                                   : requestAnimationFrame(tick);
    tick();
  });
}
"""


def start_server(excitation: str | None):
    command = [sys.executable, "-m", "seatrig.cli", "explore", "--no-browser", "--port", "0"]
    if excitation:
        command += ["--excitation", excitation]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout], daemon=True).start()
    try:
        return proc, lines.get(timeout=START_TIMEOUT_S).strip()
    except queue.Empty:
        proc.kill()
        raise SystemExit(f"seatrig explore printed no address in {START_TIMEOUT_S} s")


def measure(url: str, steps: int) -> list[float]:
    from playwright.sync_api import expect, sync_playwright
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1920, "height": 1080})
        page.goto(url)
        expect(page.locator("#seatrig-tfe")).to_be_visible(timeout=60_000)
        page.evaluate(SETUP_JS)
        handle = page.get_by_role("slider").nth(1)  # d_o: 1.00 mm, 50 steps below its upper bound
        handle.focus()
        latencies = []
        for _ in range(steps):
            handle.press("ArrowRight")
            latencies.append(page.evaluate("window.__latency()") / 1e3)
        browser.close()
    return latencies


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--excitation", metavar="FILE.csv", help="floor record (default: the 60 s default floor)")
    parser.add_argument("--json", metavar="OUT", help="write the latencies and the machine as JSON")
    args = parser.parse_args()
    proc, url = start_server(args.excitation)
    try:
        latencies = measure(url, args.steps)
    finally:
        proc.terminate()
        proc.wait(timeout=60)
    median, worst = statistics.median(latencies), max(latencies)
    print(f"slider step to new TFE, {len(latencies)} steps: median {median:.3f} s, max {worst:.3f} s "
          f"(target {TARGET_S:g} s: {'met' if median <= TARGET_S else 'missed'} by the median, "
          f"{'met' if worst <= TARGET_S else 'missed'} by the max)")
    if args.json:
        Path(args.json).write_text(json.dumps({"latencies_s": latencies, "median_s": median, "max_s": worst,
                                               "target_s": TARGET_S, "machine": machine(),
                                               "measured": time.strftime("%Y-%m-%dT%H:%M:%S")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
