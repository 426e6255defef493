"""The seat test's section of a report: a finished `seatrig seat-test` folder (seat_test.json
and its PNG figures) laid out as HTML, on a page of its own (`seat_test.html`, which the
command writes) or as a section of `seatrig report --seat-test DIR`.

Results in, page out: nothing is simulated here.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

from .. import files
from ..errors import SeatrigError
from .page import _environment

#: The section's figures: image key in the page -> file name the seat test writes.
FIGURES = {"seat_test_input_psd": "input_psd.png", "seat_test_transmissibility": "seat_transmissibility.png",
           "seat_test_damping": "damping_test.png"}
#: What the section reads of seat_test.json (the rest may grow without breaking it).
REQUIRED_KEYS = ("class", "class_row", "occupant", "seat_percent", "runs", "runs_agree", "run_agreement",
                 "damping_test", "limits", "verdict", "verdict_note")


def read_seat_test(folder) -> tuple[dict, dict[str, bytes]]:
    """seat_test.json of a `seatrig seat-test` folder and its PNG figures {image key: bytes};
    a folder that is not one (or whose figures are not PNG) is refused in one line."""
    folder = Path(folder)
    path = folder / "seat_test.json"
    if not path.is_file():
        raise SeatrigError(f"--seat-test {folder}: no seat_test.json there (a folder `seatrig seat-test --out` wrote)")
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SeatrigError(f"--seat-test {path} cannot be read as JSON: {exc}") from None
    missing = [key for key in REQUIRED_KEYS if not isinstance(summary, dict) or key not in summary]
    if missing:
        raise SeatrigError(f"--seat-test {path} is not a seat test's summary: it lacks {', '.join(missing)}")
    images = {}
    for key, name in FIGURES.items():
        figure = folder / name
        if not figure.is_file():
            raise SeatrigError(f"--seat-test {folder}: the figure {name} is missing (the page embeds the PNG "
                               "figures: run seatrig seat-test with the default --format png)")
        images[key] = figure.read_bytes()
    return summary, images


def encoded(images: dict[str, bytes]) -> dict[str, str]:
    return {key: base64.b64encode(data).decode("ascii") for key, data in images.items()}


def render_seat_test_page(summary: dict, images: dict[str, bytes]) -> str:
    """A page of its own for one seat test (the report's style, the same section)."""
    return _environment().get_template("seat_test.html.j2").render(data={"seat_test": summary},
                                                                    images=encoded(images))


def write_seat_test_page(folder) -> Path:
    """Write folder/seat_test.html from the folder's seat test (atomically)."""
    summary, images = read_seat_test(folder)
    target = Path(folder) / "seat_test.html"
    files.write_text(target, render_seat_test_page(summary, images))
    return target
