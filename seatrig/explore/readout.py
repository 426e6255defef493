"""What the page writes as text: the live design's numbers (with the stable element ids tests
and scripts read), the pinned designs' table (the rows of `seatrig compare`), the design as
a parameters file, and the opening design read from the address's query parameters.

Element ids (stable, documented in docs/explore.md): `seatrig-tfe` (the criterion, the records'
`tfe`: TFE, or SEAT/100 for the vertical seat; 5 decimals), `seatrig-travel` (travel in mm,
3 decimals), `seatrig-design` (`d_s=... d_o=... l_o=... delta_f=...`, or the vertical seat's
`spring_rate=... d_o=... delta_f=...`, SI, each value as Python writes the float);
`seatrig-seat` (the seat's other sliders, the operator's mass and F_fs as `operator_mass_kg=...
F_fs=...` (the vertical seat: `body_mass_kg=... F_fs=...`), only those changed from the seat
the page opened with: with the design they make the address that reopens the seat).

What differs between the seat models (the rows, the parameters file) comes from the page's
`models.PageModel`, passed in; without one, the paper's seat's.
"""

from __future__ import annotations

import html
import math
from typing import Mapping, Sequence

from .. import comparison
from ..parameters import DesignBounds
from ..seat_models import design_variables_of
from .live import SeatView

#: Decimals of the readout: the criterion (TFE, SEAT/100; -) and travel (mm); the tests'
#: tolerances follow from them.
TFE_DECIMALS = 5
TRAVEL_DECIMALS_MM = 3
#: The seat's other sliders the address may carry besides the design: the operator's mass (kg)
#: and the static friction force F_fs (N) (the vertical seat's: `models.VerticalPage.seat_sliders`,
#: the occupant's body mass and F_fs). A link names them only when they differ from the seat
#: the page opened with, so a design-only link stays `?d_s=...&d_o=...&l_o=...&delta_f=...`.
SEAT_QUERY = ("operator_mass_kg", "F_fs")
_BOKEH_ARGUMENTS = {"bokeh-session-id", "bokeh-autoload-element", "bokeh-absolute-url", "bokeh-app-path"}


def design_text(design: Mapping[str, float]) -> str:
    """'d_s=0.0016 d_o=0.0011 l_o=0.02 delta_f=0.5' (SI; repr of each float), in the order of
    its model's design variables ('spring_rate=10000.0 d_o=0.001 delta_f=0.3')."""
    return " ".join(f"{name}={float(design[name])!r}" for name in design_variables_of(design))


def seat_text(seat: Mapping[str, float], names: Sequence[str] = SEAT_QUERY) -> str:
    """'operator_mass_kg=90.0 F_fs=40.0' for those of `names` in `seat` ('' for none)."""
    return " ".join(f"{name}={float(seat[name])!r}" for name in names if name in seat)


def query_string(design: Mapping[str, float], seat: Mapping[str, float] | None = None,
                 names: Sequence[str] = SEAT_QUERY) -> str:
    """The address's query of a design (and the seat's changed sliders, `names`)."""
    values = {**design, **(seat or {})}
    return "?" + "&".join(f"{name}={float(values[name])!r}" for name in (*design_variables_of(design), *names)
                          if name in values)


def hours_text_with_unit(h) -> str:
    """As `seatrig compare` shows hours, with the unit."""
    text = comparison.hours_text(h)
    return text if text == "never" else f"{text} h"


def criterion_row(name: str, value: float, note: str) -> tuple[str, str, str]:
    """The readout's row of the criterion (the records' `tfe`), with its stable id."""
    return name, f'<span id="seatrig-tfe">{value:.{TFE_DECIMALS}f}</span>', note


def travel_row(summary: Mapping) -> tuple[str, str, str]:
    return "travel s_tx", f'<span id="seatrig-travel">{1e3 * summary["travel"]:.{TRAVEL_DECIMALS_MM}f}</span> mm', ""


def deflection_rows(view: SeatView) -> list[tuple[str, str, str]]:
    """max |u| against the free travel, and the buffer contact with its share of the time."""
    s = view.summary
    contact = f"yes, {100 * s['buffer_contact_fraction']:.1f} % of the time" if s["buffer_contact"] else "no"
    return [("max |u|", f'{1e3 * s["max_deflection"]:.2f} mm', f"q_C {1e3 * view.parameters.q_C:g} mm"),
            ("buffer contact", contact, "")]


def _page(page):
    if page is None:
        from .models import PageModel
        return PageModel()
    return page


def readout_html(view: SeatView, changed_seat: Mapping[str, float] | None = None, page=None) -> str:
    """The live design's numbers, one per line (`page.readout_rows`); `changed_seat`: the seat's
    sliders changed from the opening seat (shown, and carried into the address)."""
    rows = _page(page).readout_rows(view)
    body = "".join(f"<tr><th>{name}</th><td>{value}</td><td class='note'>{note}</td></tr>" for name, value, note in rows)
    changed = f' <span id="seatrig-seat">{seat_text(changed_seat, tuple(changed_seat))}</span>' if changed_seat else ""
    return (f'<table class="seatrig-readout">{body}</table>'
            f'<div class="seatrig-design-line">shown: <span id="seatrig-design">{design_text(view.parameters.design)}'
            f'</span>{changed}</div>')


def pins_html(views: Sequence[SeatView], colours: Sequence[str], page=None) -> str:
    """The live and pinned designs side by side, the rows of `seatrig compare` (`page.pin_rows`)."""
    if len(views) < 2:
        return "<p class='seatrig-hint'>Pin designs to compare them here (up to four), side by side and overlaid in every plot.</p>"
    page = _page(page)
    head = "".join(f"<th><span style='color:{c}'>&#9632;</span> {html.escape(v.label)}</th>"
                   for v, c in zip(views, colours))
    rows = "".join(f"<tr><th>{html.escape(label)}</th>"
                   + "".join(f"<td>{comparison.cell_text(v.summary, value, fmt)}</td>" for v in views) + "</tr>"
                   for label, value, fmt in page.pin_rows())
    return f"<table class='seatrig-pins'><tr><th>{page.pins_corner(views)}</th>{head}</tr>{rows}</table>"


def design_toml(view: SeatView, excitation_kind: str, page=None) -> str:
    """The seat as the parameters file the commands write (design.toml: every parameter)."""
    return _page(page).design_toml(view, excitation_kind)


def _address_value(arguments: Mapping[str, Sequence[bytes]], name: str, current: float, lo: float, hi: float,
                   messages: list[str]) -> float:
    """The value the address gives `name` (the last one given), clamped into [lo, hi]; `current`
    where none or not a number is given. Each change or refusal is said in `messages`."""
    given = arguments.get(name)
    if not given:
        return current
    text = given[-1].decode("utf-8", "replace") if isinstance(given[-1], bytes) else str(given[-1])
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        messages.append(f"{name}={text[:30]!r} in the address is not a number: kept {current!r}")
        return current
    if not lo <= value <= hi:
        clamped = min(max(value, lo), hi)
        messages.append(f"{name}={value!r} in the address is outside its bounds [{lo!r}, {hi!r}]: "
                        f"clamped to {clamped!r}")
        return clamped
    return value


def opening_design(arguments: Mapping[str, Sequence[bytes]], start: Mapping[str, float],
                   bounds: DesignBounds, seat_names: Sequence[str] = SEAT_QUERY) -> tuple[dict[str, float], list[str]]:
    """The design the address asks for (`?d_s=...&d_o=...`; `start` for the rest), each value
    clamped into `bounds` (of its model's design variables), and one message for each value
    changed or ignored (`seat_names`: the seat's other sliders' names, known too)."""
    messages: list[str] = []
    variables = tuple(bounds.variables)
    design = {name: _address_value(arguments, name, start[name], bounds.lower[name], bounds.upper[name], messages)
              for name in variables}
    unknown = sorted(set(arguments) - set(variables) - set(seat_names) - _BOKEH_ARGUMENTS)
    if unknown:
        messages.append(f"ignored in the address: {', '.join(unknown)} "
                        f"(known: {', '.join((*variables, *seat_names))})")
    return design, messages


def opening_seat(arguments: Mapping[str, Sequence[bytes]], start: Mapping[str, float],
                 ranges: Mapping[str, tuple[float, float]]) -> tuple[dict[str, float], list[str]]:
    """The seat's other sliders (those of `ranges`, in its order) as the address gives them,
    each clamped into its slider's range (`start` where the address is silent), and the messages."""
    messages: list[str] = []
    seat = {name: _address_value(arguments, name, start[name], *ranges[name], messages) for name in ranges}
    return seat, messages
