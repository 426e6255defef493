"""The page: one Bokeh document per browser session, built from widgets and the figures of
`figures`, changed only through its data sources and texts.

Simulations never run on the server's event loop: the live design on `live.LiveWorker`'s
thread, a search on `search.PageSearch`'s; each hands its outcome to the document's next tick
(`doc.add_next_tick_callback`), where a live view is applied only if no newer change was
made meanwhile. The numbers are applied before the plots' curves are computed, so they show first.
While the page waits, the worker computes the moved slider's next step on and back, so that a
keyboard step finds its view ready (`Page.ahead`).

What differs between the seat models (the design variables, the seat's other sliders, the
numbers, the curves' laws, the labels) the page asks its `models.PageModel` (`--model`).
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Callable

from bokeh.document import Document
from bokeh.layouts import column, row
from bokeh.models import (Button, ColumnDataSource, CustomJS, Div, InlineStyleSheet, NumericInput, Slider)

from ..errors import SeatrigError, one_line
from ..excitation import Excitation
from ..optimisation.settings import DEFAULT_BUDGET
from ..parameters import DesignBounds, Parameters
from ..seat_models import SeatModel
from .figures import COLOURS, MAX_PINS, Figures, FrontFigure, slot_name
from .live import LiveWorker, SeatView
from .models import MASS_RANGE_KG, Seat, operator_mass, page_model  # (operator_mass: as before, from here too)
from .readout import design_toml, opening_design, opening_seat, pins_html, readout_html
from .search import PageSearch
from .study import Study

#: The design sliders show lengths in mm (what a data sheet gives, and what noUiSlider's
#: two-decimal aria-valuetext can say), the vertical seat's spring rate in N/m; the design
#: itself stays in SI. Scale: slider / SI. (d_o and delta_f mean the same in both seats.)
SCALES = {"d_s": 1e3, "d_o": 1e3, "l_o": 1e3, "delta_f": 1.0, "spring_rate": 1.0}
#: One slider step (ArrowRight) of each design variable, in SI (m, m, m, -, N/m).
STEPS = {"d_s": 1e-5, "d_o": 1e-5, "l_o": 1e-4, "delta_f": 0.01, "spring_rate": 10.0}
FORMATS = {"d_s": "0.00", "d_o": "0.00", "l_o": "0.0", "delta_f": "0.00", "spring_rate": "0"}
TITLES = {"d_s": "d_s, spring wire diameter (mm)", "d_o": "d_o, orifice diameter (mm)",
          "l_o": "l_o, orifice length (mm)", "delta_f": "delta_f, friction reduction ratio (-)",
          "spring_rate": "spring_rate, coil spring rate (N/m)"}
#: The operator's mass slider (kg): ISO 7096's light and heavy operators lie inside.
OPERATOR_MASS_RANGE_KG = MASS_RANGE_KG
CONTROLS_WIDTH_PX = 420
#: Designs whose views are kept (all sessions together): reopening or re-pinning one is instant
#: (each holds its curves, some 100 kB).
CACHED_VIEWS = 64

CSS = """
table { border-collapse: collapse; font-size: 13px; }
th { text-align: left; font-weight: 600; padding: 1px 10px 1px 0; white-space: nowrap; }
td { padding: 1px 10px 1px 0; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.note { color: #666; font-size: 12px; }
.seatrig-pins td { text-align: right; }
.seatrig-pins tr:nth-child(even) { background: #f4f6f8; }
.seatrig-design-line { font-size: 11px; color: #444; margin-top: 4px; word-break: break-all; }
.seatrig-hint { color: #666; font-size: 13px; }
.seatrig-message { color: #a33; font-size: 13px; }
.bar { width: 100%; height: 10px; background: #e6e6e6; border-radius: 3px; }
.bar > div { height: 10px; background: #1f77b4; border-radius: 3px; }
"""

# The page: the controls' roots in a column of their own beside the plots' (`Page._roots`).
PAGE_TEMPLATE = """
{% block preamble %}<style>
.seatrig-page { display: flex; align-items: flex-start; gap: 10px; }
.seatrig-controls { flex: none; width: CONTROLS_WIDTH_PXpx; }
.seatrig-plots { flex: 1 1 auto; min-width: 0; }
</style>{% endblock %}
{% block contents %}
<div class="seatrig-page">
  <div class="seatrig-controls">{{ embed(roots.sliders) }}{{ embed(roots.readout) }}{{ embed(roots.pinning) }}
    {{ embed(roots.search) }}{{ embed(roots.messages) }}</div>
  <div class="seatrig-plots">{{ embed(roots.plots) }}{{ embed(roots.pins) }}</div>
</div>
{% endblock %}
""".replace("CONTROLS_WIDTH_PX", str(CONTROLS_WIDTH_PX))

# The address carries the shown design (and the operator's mass and F_fs where changed), so
# that a link reopens the seat (no reload, no history entry).
URL_JS = """
const m = /id="seatrig-design">([^<]*)</.exec(readout.text);
if (m) {
  const seat = /id="seatrig-seat">([^<]*)</.exec(readout.text);
  const words = (m[1] + " " + (seat ? seat[1] : "")).trim().split(/\\s+/);
  const query = "?" + words.join("&");
  if (window.location.search !== query)
    window.history.replaceState(null, "", window.location.pathname + query);
}
"""
# A download made in the browser from the text the server keeps current (no request, works offline).
DOWNLOAD_JS = """
const blob = new Blob([source.data.text[0]], {type: "application/toml"});
const a = document.createElement("a");
a.href = URL.createObjectURL(blob);
a.download = "design.toml";
document.body.appendChild(a);
a.click();
a.remove();
setTimeout(() => URL.revokeObjectURL(a.href), 10000);
"""


@dataclasses.dataclass(frozen=True, eq=False)
class ExploreSettings:
    """What every page of one `seatrig explore` shows: the seat it opens with, the excitation
    and step (s) it simulates on, the study (or None) and the sliders' design bounds;
    `engine()`: the engine searches from the page evaluate on (the command's `--workers`,
    `--pool`, `--scheduler` or `--dask-local`, started at the first search; None: in the
    search's own thread); `model`: the seat model (`--model`, `--occupant`; None: the paper's
    seat), whose `models.PageModel` is `page`, and whose default bounds `bounds` None stands
    for. `view(seat)` simulates a `models.Seat`."""

    parameters: Parameters
    excitation: Excitation
    timestep: float
    study: Study | None = None
    bounds: DesignBounds | None = None
    engine: Callable[[], object] | None = None
    model: SeatModel | None = None

    def __post_init__(self):
        object.__setattr__(self, "page", page_model(self.model))
        if self.bounds is None:  # the model's defaults
            object.__setattr__(self, "bounds", self.page.seat_model.bounds())
        object.__setattr__(self, "view", functools.lru_cache(CACHED_VIEWS)(self._view))

    def _view(self, seat: Seat) -> SeatView:
        return self.page.view(seat, self.excitation, self.timestep)

    def opening(self) -> Seat:
        """The seat the pages open with (`parameters`, of the model)."""
        return Seat(self.parameters, self.page.seat_model)


def to_slider(name: str, value: float) -> float:
    return round(value * SCALES[name], 9)


def from_slider(name: str, value: float) -> float:
    """The SI value of a slider position, as its shortest decimal (1.81 mm: 0.00181 m)."""
    return round(float(value) / SCALES[name], 12)


class Page:
    """One session's document: the sliders, the readout, the plots, pins, search and export."""

    def __init__(self, doc: Document, settings: ExploreSettings, schedule: Callable[[Callable], None] | None = None):
        """`schedule(fn)`: run `fn` on the document's thread (default: its next tick; a test
        without a server runs it at once)."""
        self.doc, self.settings = doc, settings
        self.described = settings.page  # what differs by seat model
        self.variables = self.described.variables
        self._schedule = schedule or doc.add_next_tick_callback
        self.style = InlineStyleSheet(css=CSS)  # a model belongs to one document: one per page
        self.bounds = settings.bounds
        self.base = settings.parameters
        self.view: SeatView | None = None  # the design the numbers show
        self.drawn: SeatView | None = None  # the design the plots show (drawn after the numbers)
        self.pins: list[SeatView | None] = [None] * MAX_PINS
        self._loading = False
        self.messages: list[str] = []
        self.worker = LiveWorker(self._compute, lambda g, outcome: self._next_tick(self._apply, g, outcome),
                                 lambda g, view: self._next_tick(self._draw, g, view))
        self.search = PageSearch(lambda done, total: self._next_tick(self._progress, done, total),
                                 self._search_done)
        self.figures = Figures(self.described)
        self.front = FrontFigure(settings.study) if settings.study is not None else None
        self._build_widgets()
        messages: list[str] = []
        start = self._clamped(self.base.design, messages)
        design, asked = opening_design(self._arguments(), start, self.bounds, tuple(self.seat_sliders))
        self._set_sliders(design, self.base)
        self.opening = self.described.seat_values(self.base)
        seat, asked_seat = opening_seat(self._arguments(), self.opening,
                                        {name: (s.start, s.end) for name, s in self.seat_sliders.items()})
        self.messages += messages + asked + asked_seat
        self._loading = True
        try:
            for name, slider in self.seat_sliders.items():
                slider.value = seat[name]
        finally:
            self._loading = False
        for name, root in self._roots().items():
            root.name = name
            doc.add_root(root)
        doc.template = PAGE_TEMPLATE
        doc.title = "seatrig explore"
        doc.js_on_event("document_ready", CustomJS(args={"readout": self.readout}, code=URL_JS))
        doc.on_session_destroyed(lambda _: self.close())
        self._show_messages()
        self.request(opening=True)

    # --- widgets ------------------------------------------------------------------------
    def _build_widgets(self) -> None:
        b = self.bounds
        self.sliders = {n: Slider(start=to_slider(n, b.lower[n]), end=to_slider(n, b.upper[n]),
                                  value=to_slider(n, b.lower[n]), step=to_slider(n, STEPS[n]),
                                  title=TITLES[n], format=FORMATS[n], sizing_mode="stretch_width")
                        for n in self.variables}
        self._set_at: dict[str, tuple[float, float]] = {}  # name: (slider value set, its exact SI value)
        # the seat's other sliders (the operator's or occupant's mass where it applies, F_fs), by address name
        self.seat_sliders = {s.name: Slider(start=s.range[0], end=s.range[1], value=s.range[0], step=s.step,
                                            format=s.format, sizing_mode="stretch_width", title=s.title)
                             for s in self.described.seat_sliders()}
        self.mass = self.seat_sliders.get(self.described.MASS)  # (None where the mass is fixed)
        self.friction = self.seat_sliders["F_fs"]
        for name, slider in (*self.sliders.items(), *self.seat_sliders.items()):
            slider.on_change("value", functools.partial(self._changed, name))
        self.readout = self._div("<p class='seatrig-hint'>simulating...</p>", sizing_mode="stretch_width")
        self.readout.js_on_change("text", CustomJS(args={"readout": self.readout}, code=URL_JS))
        self.message_div = self._div("", sizing_mode="stretch_width")
        self.export_source = ColumnDataSource({"text": [""]})
        self.export = Button(label="Download design.toml", button_type="primary", width=190)
        self.export.js_on_click(CustomJS(args={"source": self.export_source}, code=DOWNLOAD_JS))
        self.pin_button = Button(label="Pin this design", width=190)
        self.pin_button.on_click(lambda: self.pin())
        self.unpin_buttons = []
        for slot in range(1, MAX_PINS + 1):
            button = Button(label=f"unpin {slot}", visible=False, width=90, button_type="light")
            button.on_click(functools.partial(self.unpin, slot))
            self.unpin_buttons.append(button)
        self.pins_div = self._div(pins_html([], COLOURS), sizing_mode="stretch_width")
        self.limit = NumericInput(title="travel limit (mm)", value=self.described.travel_limit_mm, low=0.5,
                                  high=100.0, mode="float", width=120)
        self.budget = NumericInput(title="evaluations", value=DEFAULT_BUDGET, low=8, high=5000, mode="int", width=100)
        self.search_button = Button(label="Search", button_type="success", width=80, align="end")
        self.search_button.on_click(self.start_search)
        self.cancel_button = Button(label="Cancel", disabled=True, width=80, align="end")
        self.cancel_button.on_click(lambda: self.search.cancel())
        self.progress_div = self._div("", sizing_mode="stretch_width")
        self.point_buttons = []
        if self.settings.study is not None:
            for i, point in enumerate(self.settings.study.points):
                button = Button(label=point.label, css_classes=["seatrig-point"], sizing_mode="stretch_width",
                                button_type="light")
                button.on_click(functools.partial(self.load_point, i))
                self.point_buttons.append(button)
            self.front.points.selected.on_change("indices", self._tapped)

    def _roots(self) -> dict:
        """The page's parts, each a document root of its own (placed by `PAGE_TEMPLATE`): BokehJS
        lays a root out again whenever a Div in it changes, so the readout (every step), the pins'
        table and the messages are roots of their own, and their changes never lay out the plots
        (some 35 ms of the browser's time per step with all of them in one root)."""
        header = self._div(f"<b style='font-size:16px'>seatrig explore</b> &nbsp; <span class='seatrig-hint'>"
                      f"{self._excitation_line()}</span>", sizing_mode="stretch_width")
        controls = [self._div("<b>Search</b> <span class='seatrig-hint'>(seatrig optimize from this seat)</span>"),
                    row(self.limit, self.budget, self.search_button, self.cancel_button), self.progress_div]
        if self.point_buttons:
            controls += [self._div(f"<b>Named points</b> <span class='seatrig-hint'>of {self.settings.study.folder}</span>"),
                         *self.point_buttons]
        plots = ([self.front.plot] if self.front is not None else []) + self.figures.plots()
        rows = [row(*plots[i:i + 2], sizing_mode="stretch_width") for i in range(0, len(plots), 2)]
        return {"sliders": column(header, *self.sliders.values(), *self.seat_sliders.values(), width=CONTROLS_WIDTH_PX),
                "readout": column(self.readout, width=CONTROLS_WIDTH_PX),
                "pinning": column(row(self.pin_button, self.export), row(*self.unpin_buttons), width=CONTROLS_WIDTH_PX),
                "search": column(*controls, width=CONTROLS_WIDTH_PX),
                "messages": column(self.message_div, width=CONTROLS_WIDTH_PX),
                "plots": column(*rows, sizing_mode="stretch_width"),
                "pins": column(self.pins_div, sizing_mode="stretch_width")}

    def _excitation_line(self) -> str:
        e = self.settings.excitation
        line = f"excitation: {e.source.get('kind', 'floor')}, {e.duration:g} s at {e.sample_rate:g} Hz"
        line += self.described.header()
        study = self.settings.study
        if study is not None and study.excitation and study.excitation.get("kind") != e.source.get("kind"):
            line += f"; the study's front was found on its own ({study.excitation.get('kind')})"
        return line

    def _div(self, text: str = "", **options) -> Div:
        return Div(text=text, stylesheets=[self.style], **options)

    # --- the live design ----------------------------------------------------------------
    def _arguments(self) -> dict:
        context = self.doc.session_context
        request = getattr(context, "request", None) if context is not None else None
        return dict(getattr(request, "arguments", None) or {})

    def _clamped(self, design: dict, messages: list[str]) -> dict:
        out = {}
        for n in self.variables:
            lo, hi = self.bounds.lower[n], self.bounds.upper[n]
            out[n] = min(max(design[n], lo), hi)
            if out[n] != design[n]:
                messages.append(f"the seat's {n}={design[n]!r} is outside the bounds [{lo!r}, {hi!r}]: "
                                f"clamped to {out[n]!r}")
        return out

    def _set_sliders(self, design: dict, base: Parameters) -> None:
        """Show `design` on `base`'s seat without a simulation per slider."""
        self._loading = True
        try:
            self.base = base
            for n in self.variables:
                # a design off the sliders' grid (a named point, the address) is shown exactly
                self._set_at[n] = (to_slider(n, design[n]), design[n])
                self.sliders[n].value = self._set_at[n][0]
            # the seat's other sliders at `base`'s values, their ranges widened to take them
            ranges = {s.name: s.range for s in self.described.seat_sliders()}
            for name, value in self.described.seat_values(base).items():
                slider, (lo, hi) = self.seat_sliders[name], ranges[name]
                slider.start, slider.end = min(lo, value), max(hi, value)
                slider.value = value
        finally:
            self._loading = False

    def seat(self, moved: tuple[str, float] | None = None) -> Seat:
        """The seat the sliders show: `base` with the design and the seat's other sliders
        (the operator's mass and F_fs; for the vertical seat the occupant's body mass);
        `moved` (slider name, position): as if that slider were there."""
        design = {n: self._design_value(n) for n in self.variables}
        values = {name: float(s.value) for name, s in self.seat_sliders.items()}
        if moved is not None:
            name, position = moved
            if name in design:
                design[name] = from_slider(name, position)
            else:
                values[name] = float(position)
        return self.described.seat(self.base, design, values)

    def ahead(self, name: str, old: float, new: float) -> list[Seat]:
        """The seats one step on and one step back from slider `name`'s move from `old` to
        `new` (on first: a keyboard user goes on the same way), within its range: what the
        live worker computes while the page waits (`LiveWorker.request`'s `ahead`)."""
        slider = self.sliders.get(name) or self.seat_sliders[name]
        on = 1.0 if new >= old else -1.0
        seats = []
        for x in (float(new) + on * float(slider.step), float(new) - on * float(slider.step)):
            x = min(max(x, float(slider.start)), float(slider.end))
            if abs(x - float(new)) > 1e-9 * float(slider.step):  # (not a step past an end)
                seats.append(self.seat((name, x)))
        return seats

    def _design_value(self, name: str) -> float:
        value = float(self.sliders[name].value)
        set_at, exact = self._set_at.get(name, (None, None))
        return exact if value == set_at else from_slider(name, value)

    def _changed_seat(self) -> dict[str, float]:
        """The seat's other sliders that differ from the seat the page opened with."""
        shown = {name: float(s.value) for name, s in self.seat_sliders.items()}
        return {name: shown[name] for name in shown if shown[name] != self.opening[name]}

    def _changed(self, name: str, attr, old, new) -> None:
        if not self._loading:
            self.request(moved=(name, old, new))

    def request(self, moved: tuple[str, float, float] | None = None, opening: bool = False) -> None:
        """Simulate the seat the sliders show; `moved` (slider, old, new position): the change
        that asks, whose next steps are computed ahead; `opening`: the page's first design,
        with a step each way of every design slider ahead (the first key may be any of them)."""
        try:
            seat = self.seat()
        except SeatrigError as exc:
            self.say(one_line(exc))
            return
        try:
            if moved is not None:
                ahead = self.ahead(*moved)
            elif opening:
                ahead = [step for name, slider in self.sliders.items()
                         for step in self.ahead(name, slider.value, slider.value)]
            else:
                ahead = []
        except SeatrigError:  # a step off the seat's valid values: nothing to compute ahead
            ahead = []
        self.worker.request(seat, ahead)

    def _compute(self, seat: Seat) -> SeatView:
        return self.settings.view(seat)

    def _next_tick(self, fn: Callable, *args) -> None:
        try:
            self._schedule(functools.partial(fn, *args))
        except Exception:  # the session has gone: nothing left to show it to
            pass

    def _apply(self, generation: int, outcome) -> None:
        if not self.worker.is_current(generation):
            return  # a newer change is on its way: never show an older one last
        if isinstance(outcome, str):
            self.say(f"not simulated: {outcome}")
            return
        self.view = outcome
        self.readout.text = readout_html(outcome, self._changed_seat(), self.described)
        self.export_source.data = {"text": [design_toml(outcome, self.settings.excitation.source.get("kind", "?"),
                                                        self.described)]}

    def _draw(self, generation: int, view: SeatView) -> None:
        if not self.worker.is_current(generation):
            return
        self.figures.show(0, view)
        self.drawn = view
        if self.front is not None:
            self.front.show_current(view)
        self._show_pins()

    # --- messages, pins -----------------------------------------------------------------
    def say(self, message: str) -> None:
        self.messages = (self.messages + [message])[-6:]
        self._show_messages()

    def _show_messages(self) -> None:
        import html
        self.message_div.text = "".join(f"<p id='seatrig-message' class='seatrig-message'>{html.escape(m)}</p>"
                                        for m in self.messages)

    def pin(self, view: SeatView | None = None, label: str | None = None) -> None:
        view = view if view is not None else self.view
        if view is None:
            return
        free = [i for i, pinned in enumerate(self.pins) if pinned is None]
        if not free:
            self.say(f"{MAX_PINS} designs are pinned already: unpin one first")
            return
        slot = free[0] + 1
        pinned = view.relabelled(label or slot_name(slot))
        self.pins[slot - 1] = pinned
        self.figures.show(slot, pinned)
        self.unpin_buttons[slot - 1].visible = True
        self._show_pins()

    def unpin(self, slot: int) -> None:
        self.pins[slot - 1] = None
        self.figures.clear(slot)
        self.unpin_buttons[slot - 1].visible = False
        self._show_pins()

    def _show_pins(self) -> None:
        views = [self.view.relabelled("current")] if self.view is not None else []
        colours = [COLOURS[0]]
        for slot, pinned in enumerate(self.pins, 1):
            if pinned is not None:
                views.append(pinned)
                colours.append(COLOURS[slot])
        self.pins_div.text = pins_html(views, colours, self.described)

    # --- the study ----------------------------------------------------------------------
    def load_point(self, index: int) -> None:
        point = self.settings.study.points[index]
        messages: list[str] = []
        self._set_sliders(self._clamped(point.parameters.design, messages), point.parameters)
        for m in messages:
            self.say(m)
        self.request()

    def _tapped(self, attr, old, new) -> None:
        if new:
            self.load_point(new[0])

    # --- search -------------------------------------------------------------------------
    def start_search(self) -> None:
        try:
            limit_mm = float(self.limit.value)
            budget = int(self.budget.value)
            engine = self.settings.engine() if self.settings.engine is not None else None
            seat = self.seat()
            self.search.start(seat.parameters, self.settings.excitation, limit_mm * 1e-3, budget,
                              self.settings.timestep, self.bounds, executor=engine,
                              model=self.described.search_model(seat))
        except (SeatrigError, TypeError, ValueError) as exc:
            self.say(f"search not started: {one_line(exc)}")
            return
        self._search_limit_mm, self._search_model = limit_mm, seat.model
        self.search_button.disabled, self.cancel_button.disabled = True, False
        self._progress(0, budget)

    def _progress(self, done: int, total: int) -> None:
        share = 100.0 * min(done, total) / max(total, 1)
        self.progress_div.text = (f"<div class='bar'><div style='width:{share:.1f}%'></div></div>"
                                  f"<span class='seatrig-hint'>{done} of {total} evaluations</span>")

    def _search_done(self, outcome) -> None:
        """On the search's thread: simulate the answer here too, then pin it on the page."""
        if not isinstance(outcome, str):
            try:
                p = self.described.from_dict(outcome.parameters)
                view = self.settings.view(Seat(p, self._search_model))
                view.curves  # (computed here, off the event loop)
                feasible = "" if outcome.feasible else ", limit not met"
                outcome = (view, f"search ≤ {self._search_limit_mm:g} mm{feasible}")
            except Exception as exc:
                outcome = f"search answer not simulated: {one_line(exc)}"
        self._next_tick(self._search_finished, outcome)

    def _search_finished(self, outcome) -> None:
        self.search_button.disabled, self.cancel_button.disabled = False, True
        if isinstance(outcome, str):
            self.progress_div.text = f"<span class='seatrig-hint'>{outcome}</span>"
            return
        view, label = outcome
        self.progress_div.text = (f"<span class='seatrig-hint'>done: {self.described.criterion} "
                                  f"{view.summary['tfe']:.4f}, travel "
                                  f"{1e3 * view.summary['travel']:.2f} mm; pinned as '{label}'</span>")
        self.pin(view, label)

    def close(self) -> None:
        self.worker.close()
        self.search.cancel()
