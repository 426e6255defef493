"""How long `seatrig explore` takes from a slider step, and from a slider's release after a
drag, to the new numbers on the page.

    python benchmarks/explore_latency.py [--steps N] [--drags N] [--excitation FILE.csv] [--json OUT]

Starts a real server (`seatrig explore --port 0 --no-browser`, the default 60 s floor unless
--excitation), opens it in the system Chromium through playwright, and

- steps the d_o slider with the keyboard N times (ArrowRight: each step a design not
  simulated before, but the page computes a slider's next step while it waits), each latency
  measured inside the page from the keydown to the frame in which #seatrig-tfe and
  #seatrig-design show the new design (the readout is one element, so both change together);
- steps the d_o and l_o sliders in turn N times, so that no step was computed ahead (each
  simulates after its key: the cold case);
- drags the d_o slider's handle N times with the mouse (eight moves of 15 px, 40 ms apart,
  alternately right and left: the page asks for each position as the handle passes it), each
  latency from the mouse button's release to the frame in which #seatrig-design shows the
  design the handle was released at.

Prints the medians and the maxima against the 0.3 s target; the figures depend on the machine
and its load (the JSON records both, `machine.machine`).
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
# A drag: this many mouse moves of DRAG_PX each, DRAG_PAUSE_MS apart (a brisk hand).
DRAG_MOVES, DRAG_PX, DRAG_PAUSE_MS = 8, 15, 40
# Before each cold step: the page at rest, as after a user's pause between two sliders.
COLD_PAUSE_MS = 600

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
  const findAll = (root, selector, out = []) => {  // in document order, shadow roots included
    for (const node of root.querySelectorAll("*")) {
      if (node.matches(selector)) out.push(node);
      if (node.shadowRoot) findAll(node.shadowRoot, selector, out);
    }
    return out;
  };
  const shown = () => {
    const tfe = find(document, "#seatrig-tfe"), design = find(document, "#seatrig-design");
    return (tfe ? tfe.textContent : "") + "|" + (design ? design.textContent : "");
  };
  document.addEventListener("keydown", () => { window.__t0 = performance.now(); window.__before = shown(); }, true);
  document.addEventListener("pointerup", () => { window.__released = performance.now(); }, true);
  // d_o as the handle says it (aria-valuetext, mm to the step) and as the readout shows it (SI): equal once caught up
  window.__caught_up = () => {
    const handle = findAll(document, "[role=slider]")[1];
    const design = find(document, "#seatrig-design");
    const m = design ? /d_o=([^ ]+)/.exec(design.textContent) : null;
    return m && Math.abs(parseFloat(m[1]) * 1e3 - parseFloat(handle.getAttribute("aria-valuetext"))) < 1e-9;
  };
  window.__release_latency = () => new Promise(resolve => {
    const tick = () => window.__caught_up() ? resolve(performance.now() - window.__released)
                                            : requestAnimationFrame(tick);
    tick();
  });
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


def sliders(page) -> list:
    """The page's sliders' handles (in Bokeh's shadow roots: playwright's role query pierces them)."""
    return page.get_by_role("slider")


def measure(url: str, steps: int, drags: int) -> tuple[list[float], list[float], list[float]]:
    """(keyboard step latencies along one slider, in turn on two sliders, drag release latencies), in s."""
    from playwright.sync_api import expect, sync_playwright
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1920, "height": 1080})
        page.goto(url)
        expect(page.locator("#seatrig-tfe")).to_be_visible(timeout=60_000)
        page.evaluate(SETUP_JS)
        handle = sliders(page).nth(1)  # d_o: 1.00 mm, 50 steps below its upper bound
        handle.focus()
        steps_s = []
        for _ in range(steps):
            handle.press("ArrowRight")
            steps_s.append(page.evaluate("window.__latency()") / 1e3)
        cold_s = []
        for i in range(steps):  # l_o and d_o in turn (d_o moved last): no step was computed ahead
            page.wait_for_timeout(COLD_PAUSE_MS)  # (and what was computed ahead is done or given up)
            sliders(page).nth(2 if i % 2 == 0 else 1).press("ArrowLeft")
            cold_s.append(page.evaluate("window.__latency()") / 1e3)
        releases_s = []
        for i in range(drags):
            page.wait_for_timeout(500)  # the last drag's plots drawn: each drag starts from a quiet page
            box = handle.bounding_box()
            x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            direction = -1 if i % 2 == 0 else 1  # left first: the steps above moved it right
            page.mouse.move(x, y)
            page.mouse.down()
            for move in range(1, DRAG_MOVES + 1):
                page.mouse.move(x + direction * DRAG_PX * move, y)
                page.wait_for_timeout(DRAG_PAUSE_MS)
            page.mouse.up()
            releases_s.append(page.evaluate("window.__release_latency()") / 1e3)
        browser.close()
    return steps_s, cold_s, releases_s


def verdict(name: str, latencies: list[float]) -> str:
    median, worst = statistics.median(latencies), max(latencies)
    return (f"{name}, {len(latencies)}: median {median:.3f} s, max {worst:.3f} s (target {TARGET_S:g} s: "
            f"{'met' if median <= TARGET_S else 'missed'} by the median, "
            f"{'met' if worst <= TARGET_S else 'missed'} by the max)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20, help="keyboard steps (default 20)")
    parser.add_argument("--drags", type=int, default=10, help="mouse drags of the handle (default 10)")
    parser.add_argument("--excitation", metavar="FILE.csv", help="floor record (default: the 60 s default floor)")
    parser.add_argument("--json", metavar="OUT", help="write the latencies and the machine as JSON")
    args = parser.parse_args()
    proc, url = start_server(args.excitation)
    try:
        steps, cold, releases = measure(url, args.steps, args.drags)
    finally:
        proc.terminate()
        proc.wait(timeout=60)
    print(verdict("slider step to new TFE (keyboard, one slider)", steps))
    print(verdict("slider step to new TFE (keyboard, two sliders in turn: nothing ahead)", cold))
    if releases:
        print(verdict("slider release to new TFE (mouse drag)", releases))
    if args.json:
        report = {"target_s": TARGET_S, "machine": machine(), "measured": time.strftime("%Y-%m-%dT%H:%M:%S")}
        for name, latencies in (("steps", steps), ("cold_steps", cold), ("releases", releases)):
            if latencies:
                report[name] = {"latencies_s": latencies, "median_s": statistics.median(latencies),
                                "max_s": max(latencies)}
        Path(args.json).write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
