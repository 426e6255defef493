"""The page's plots: transmissibility with the criterion's weighting (W_d; W_k for the vertical
seat), acceleration PSDs, the deflection history with the free-travel and buffer lines, the
force characteristics, and a study's front; the labels that differ by seat model come from
the page's `models.PageModel`.

Each plot has one data source per slot (slot 0: the live design; 1..MAX_PINS: the pinned
ones), made once; showing a design replaces a slot's data, never the figure (a Bokeh
callback that rebuilt figures would redraw the whole page).
"""

from __future__ import annotations

import numpy as np
from bokeh.models import ColumnDataSource, HoverTool, Span, TapTool
from bokeh.plotting import figure

from ..parameters import Parameters
from .live import SeatView, weighting_curve

#: Pinned designs the page keeps beside the live one.
MAX_PINS = 4
#: Slot colours and dashes: the live design, then each pin (matplotlib's tab10, as the PNG figures).
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")
DASHES = ("solid", "dashed", "dotted", "dotdash", "dashdot")
PLOT_HEIGHT_PX = 290
#: The plots whose sources take a SeatView's curves, with their columns.
CURVE_PLOTS = {"transmissibility": ("f", "h"), "psd": ("f", "seat"), "deflection": ("t", "u"),
               "elastic": ("u", "F"), "damper": ("w", "F")}
TOOLS = "pan,box_zoom,wheel_zoom,reset,save"


def _update(source: ColumnDataSource, data: dict) -> None:
    """Give `source` `data` unless it holds the same already: a new array is a change to Bokeh
    even when equal, and the browser redraws the plot and is sent the data again (a step of d_o
    leaves the spring's curve as it was, and the floor's spectrum never changes)."""
    held = source.data
    if held.keys() == data.keys() and all(np.array_equal(np.asarray(held[c]), np.asarray(data[c]), equal_nan=True)
                                          for c in data):
        return
    source.data = data


def slot_name(slot: int) -> str:
    return "current" if slot == 0 else f"pin {slot}"


def _figure(title: str, x_label: str, y_label: str, **options):
    # (width: the least it takes; stretch_width widens it to its share of the row)
    p = figure(title=title, height=PLOT_HEIGHT_PX, width=320, sizing_mode="stretch_width", tools=TOOLS,
               toolbar_location="above", x_axis_label=x_label, y_axis_label=y_label, **options)
    p.title.text_font_size = "13px"
    p.toolbar.logo = None
    return p


def _small_legend(plot) -> None:
    plot.legend.location = "top_right"
    plot.legend.label_text_font_size = "11px"
    plot.legend.spacing = 0
    plot.legend.padding = 4
    plot.legend.background_fill_alpha = 0.7


class Figures:
    """The plots and their sources; `show(slot, view)` draws a design, `clear(slot)` removes it."""

    def __init__(self, page=None):
        if page is None:
            from .models import PageModel
            page = PageModel()
        w = page.weighting_label
        self.transmissibility = _figure(f"transmissibility (H1); {page.criterion.split('/')[0]} is {w}-weighted",
                                        "frequency (Hz)", f"|seat / {page.floor} acceleration| (-)", x_range=(0, 20))
        self.psd = _figure("power spectral density of acceleration", "frequency (Hz)",
                           "acceleration PSD ((m/s²)²/Hz)", y_axis_type="log", x_range=(0, 20))
        self.deflection = _figure("suspension deflection history", "time (s)", "deflection u (mm)")
        self.elastic = _figure(page.elastic_title, "deflection u (mm)", "force F_k + F_b (N)")
        self.damper = _figure(page.damper_title, "relative velocity w (m/s)", "damper force F_c (N)")
        self.sources = {name: [ColumnDataSource({c: [] for c in columns}) for _ in range(MAX_PINS + 1)]
                        for name, columns in CURVE_PLOTS.items()}
        self.floor_psd = ColumnDataSource({"f": [], "floor": []})
        self.psd.line("f", "floor", source=self.floor_psd, color="black", line_width=1, legend_label=page.floor)
        weighting = ColumnDataSource(weighting_curve(page.weighting))
        self.transmissibility.line("f", "h", source=weighting, color="grey", line_dash="dotted", line_width=1.5,
                                   legend_label=f"{w} weighting")
        self.transmissibility.add_layout(Span(location=1.0, dimension="width", line_color="black", line_width=0.6))
        for slot in range(MAX_PINS + 1):
            style = {"color": COLOURS[slot], "line_dash": DASHES[slot], "line_width": 2 if slot == 0 else 1.6}
            for name, (x, y) in CURVE_PLOTS.items():
                plot = getattr(self, name)
                label = {"legend_label": slot_name(slot)} if name in ("transmissibility", "psd") else {}
                plot.line(x, y, source=self.sources[name][slot], **style, **label)
        self.travel_lines = ColumnDataSource({"free": [0.0, 0.0], "buffer": [0.0, 0.0]})
        self.deflection.hspan(y="free", source=self.travel_lines, line_color="#555555", line_dash="dashed",
                              legend_label="±q_C free travel (buffer contact)")
        self.deflection.hspan(y="buffer", source=self.travel_lines, line_color="#aa3333", line_dash="dotted",
                              legend_label="±q_T cubic buffer term")
        for plot in (self.transmissibility, self.psd, self.deflection):
            _small_legend(plot)
            plot.legend.click_policy = "hide"
        self.deflection.legend.location = "bottom_right"
        # below the spectra's low-frequency part, where the curves are highest
        self.psd.legend.location = "bottom_left"
        self.legend_items = [{item.label.value: item for item in plot.legend.items}
                             for plot in (self.transmissibility, self.psd)]
        for slot in range(1, MAX_PINS + 1):
            self._legend(slot, False)

    def _legend(self, slot: int, visible: bool) -> None:
        for items in self.legend_items:
            items[slot_name(slot)].visible = visible

    def show(self, slot: int, view: SeatView) -> None:
        for name, columns in CURVE_PLOTS.items():
            curves = view.curves[name]
            _update(self.sources[name][slot], {c: curves[c] for c in columns})
        if slot == 0:
            _update(self.floor_psd, {"f": view.curves["psd"]["f"], "floor": view.curves["psd"]["floor"]})
            self.mark_travel(view.parameters)
        else:
            self._legend(slot, True)

    def clear(self, slot: int) -> None:
        for name, columns in CURVE_PLOTS.items():
            self.sources[name][slot].data = {c: [] for c in columns}
        self._legend(slot, False)

    def mark_travel(self, p: Parameters) -> None:
        """The free travel ±q_C (where the buffer engages) and ±q_T (its cubic term), in mm."""
        _update(self.travel_lines, {"free": [1e3 * p.q_C, -1e3 * p.q_C], "buffer": [1e3 * p.q_T, -1e3 * p.q_T]})

    def plots(self) -> list:
        return [self.transmissibility, self.psd, self.deflection, self.elastic, self.damper]


class FrontFigure:
    """A study's front: every non-dominated evaluation, the named points (tap one to load it),
    the nominal seat, and the live design on the page's own excitation."""

    def __init__(self, study):
        self.plot = _figure("the study's front (on its excitation); tap a named point to load it",
                            "suspension travel s_tx (mm)", f"{study.criterion} (-)")
        front = ColumnDataSource({"travel": [1e3 * t for t, _ in study.front], "tfe": [f for _, f in study.front]})
        self.plot.scatter("travel", "tfe", source=front, size=5, color="#999999", legend_label="non-dominated")
        self.points = ColumnDataSource({"travel": [1e3 * p.travel for p in study.points],
                                        "tfe": [p.tfe for p in study.points],
                                        "number": [p.number for p in study.points],
                                        "label": [p.label for p in study.points]})
        named = self.plot.scatter("travel", "tfe", source=self.points, size=11, color="#1f77b4",
                                  legend_label="named points", selection_color="#d62728",
                                  nonselection_alpha=0.6)
        self.plot.add_tools(TapTool(renderers=[named]), HoverTool(renderers=[named], tooltips="@label"))
        if study.nominal is not None:
            travel, tfe = study.nominal
            self.plot.scatter([1e3 * travel], [tfe], marker="x", size=12, line_width=2, color="black",
                              legend_label="nominal seat")
        self.current = ColumnDataSource({"travel": [], "tfe": []})
        self.plot.scatter("travel", "tfe", source=self.current, marker="star", size=15, color=COLOURS[0],
                          legend_label="current (this page's excitation)")
        _small_legend(self.plot)
        # below the front, which falls from the top left: the nominal seat, at large travel and
        # high TFE, sits at the top right
        self.plot.legend.location = "bottom_left"

    def show_current(self, view: SeatView) -> None:
        self.current.data = {"travel": [1e3 * view.summary["travel"]], "tfe": [view.summary["tfe"]]}
