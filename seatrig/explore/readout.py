"""What the page writes as text: the live design's numbers (with the stable element ids tests
and scripts read), the pinned designs' table (the rows of `seatrig compare`), the design as
a parameters file, and the opening design read from the address's query parameters.

Element ids (stable, documented in docs/explore.md): `seatrig-tfe` (TFE, 5 decimals),
`seatrig-travel` (travel in mm, 3 decimals), `seatrig-design` (`d_s=... d_o=... l_o=...
delta_f=...`, SI, each value as Python writes the float); `seatrig-seat` (the operator's mass
and F_fs as `operator_mass_kg=... F_fs=...`, only those changed from the seat the page opened
with: with the design they make the address that reopens the seat).
"""

from __future__ import annotations

import html
import math
from typing import Mapping, Sequence

from .. import comparison, engineering, exposure, parameter_files
from ..parameters import DESIGN_VARIABLES, DesignBounds
from .live import SeatView

#: Decimals of the readout: TFE (-) and travel (mm); the tests' tolerances follow from them.
TFE_DECIMALS = 5
TRAVEL_DECIMALS_MM = 3
#: The seat's other sliders the address may carry besides the design: the operator's mass (kg)
#: and the static friction force F_fs (N). A link names them only when they differ from the
#: seat the page opened with, so a design-only link stays `?d_s=...&d_o=...&l_o=...&delta_f=...`.
SEAT_QUERY = ("operator_mass_kg", "F_fs")
_BOKEH_ARGUMENTS = {"bokeh-session-id", "bokeh-autoload-element", "bokeh-absolute-url", "bokeh-app-path"}


def design_text(design: Mapping[str, float]) -> str:
    """'d_s=0.0016 d_o=0.0011 l_o=0.02 delta_f=0.5' (SI; repr of each float)."""
    return " ".join(f"{name}={float(design[name])!r}" for name in DESIGN_VARIABLES)


def seat_text(seat: Mapping[str, float]) -> str:
    """'operator_mass_kg=90.0 F_fs=40.0' for those of SEAT_QUERY in `seat` ('' for none)."""
    return " ".join(f"{name}={float(seat[name])!r}" for name in SEAT_QUERY if name in seat)


def query_string(design: Mapping[str, float], seat: Mapping[str, float] | None = None) -> str:
    """The address's query of a design (and the seat's changed sliders, SEAT_QUERY)."""
    values = {**design, **(seat or {})}
    return "?" + "&".join(f"{name}={float(values[name])!r}" for name in (*DESIGN_VARIABLES, *SEAT_QUERY)
                          if name in values)


def _hours(h) -> str:
    """As `seatrig compare` shows hours, with the unit."""
    text = comparison.hours_text(h)
    return text if text == "never" else f"{text} h"


def readout_html(view: SeatView, changed_seat: Mapping[str, float] | None = None) -> str:
    """The live design's numbers, one per line; `changed_seat`: the sliders of SEAT_QUERY changed from
    the opening seat (shown, and carried into the address)."""
    s = view.summary
    seat = s["exposure"]["seat"]
    fig = s["engineering"]
    v = engineering.DAMPER_TEST_VELOCITY_M_S
    contact = f"yes, {100 * s['buffer_contact_fraction']:.1f} % of the time" if s["buffer_contact"] else "no"
    rows = [
        ("TFE", f'<span id="seatrig-tfe">{s["tfe"]:.{TFE_DECIMALS}f}</span>', "seat / floor, W_d"),
        ("travel s_tx", f'<span id="seatrig-travel">{1e3 * s["travel"]:.{TRAVEL_DECIMALS_MM}f}</span> mm', ""),
        ("max |u|", f'{1e3 * s["max_deflection"]:.2f} mm', f"q_C {1e3 * view.parameters.q_C:g} mm"),
        ("buffer contact", contact, ""),
        ("seat A(8)", f'{seat["a8"]:.4f} m/s²', f'{s["exposure"]["hours"]:g} h, k = {exposure.K_HEALTH_X:g}'),
        ("to EU action value", _hours(seat["hours_to_eav"]), f"A(8) {exposure.A8_ACTION_M_S2:g} m/s²"),
        ("spring rate", f'{fig[engineering.SPRING_RATE]:.0f} N/m', ""),
        ("damper force", f'{fig[engineering.DAMPER_FORCE_NEGATIVE]:+.1f} N / {fig[engineering.DAMPER_FORCE_POSITIVE]:+.1f} N',
         f"at -{v:g} / +{v:g} m/s"),
        ("breakaway force", f'{fig[engineering.BREAKAWAY_FRICTION]:.1f} N',
         f'sliding {fig[engineering.SLIDING_FRICTION]:.1f} N'),
    ]
    body = "".join(f"<tr><th>{name}</th><td>{value}</td><td class='note'>{note}</td></tr>" for name, value, note in rows)
    changed = f' <span id="seatrig-seat">{seat_text(changed_seat)}</span>' if changed_seat else ""
    return (f'<table class="seatrig-readout">{body}</table>'
            f'<div class="seatrig-design-line">shown: <span id="seatrig-design">{design_text(view.parameters.design)}'
            f'</span>{changed}</div>')


def pins_html(views: Sequence[SeatView], colours: Sequence[str]) -> str:
    """The live and pinned designs side by side, the rows of `seatrig compare`."""
    if len(views) < 2:
        return "<p class='seatrig-hint'>Pin designs to compare them here (up to four), side by side and overlaid in every plot.</p>"
    head = "".join(f"<th><span style='color:{c}'>&#9632;</span> {html.escape(v.label)}</th>"
                   for v, c in zip(views, colours))
    rows = "".join(f"<tr><th>{html.escape(label)}</th>"
                   + "".join(f"<td>{comparison.cell_text(v.summary, value, fmt)}</td>" for v in views) + "</tr>"
                   for label, value, fmt in comparison.ROWS)
    return (f"<table class='seatrig-pins'><tr><th>({views[0].summary['exposure']['hours']:g} h of exposure)</th>"
            f"{head}</tr>{rows}</table>")


def design_toml(view: SeatView, excitation_kind: str) -> str:
    """The seat as the parameters file the commands write (design.toml: every parameter)."""
    s = view.summary
    header = ["seatrig: a seat from seatrig explore",
              f"TFE {s['tfe']:.6g}, travel {s['travel'] * 1e3:.6g} mm; excitation: {' '.join(excitation_kind.split())}",
              "every parameter, SI units; use with --parameters (simulate, optimize, compare, ...)", ""]
    return parameter_files.to_toml(view.parameters.to_dict(), header)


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
                   bounds: DesignBounds) -> tuple[dict[str, float], list[str]]:
    """The design the address asks for (`?d_s=...&d_o=...`; `start` for the rest), each value
    clamped into `bounds`, and one message for each value changed or ignored."""
    messages: list[str] = []
    design = {name: _address_value(arguments, name, start[name], bounds.lower[name], bounds.upper[name], messages)
              for name in DESIGN_VARIABLES}
    unknown = sorted(set(arguments) - set(DESIGN_VARIABLES) - set(SEAT_QUERY) - _BOKEH_ARGUMENTS)
    if unknown:
        messages.append(f"ignored in the address: {', '.join(unknown)} "
                        f"(known: {', '.join((*DESIGN_VARIABLES, *SEAT_QUERY))})")
    return design, messages


def opening_seat(arguments: Mapping[str, Sequence[bytes]], start: Mapping[str, float],
                 ranges: Mapping[str, tuple[float, float]]) -> tuple[dict[str, float], list[str]]:
    """The seat's other sliders (SEAT_QUERY) as the address gives them, each clamped into its
    slider's range (`ranges`; `start` where the address is silent), and the messages."""
    messages: list[str] = []
    seat = {name: _address_value(arguments, name, start[name], *ranges[name], messages) for name in SEAT_QUERY}
    return seat, messages
