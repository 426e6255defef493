"""What the page shows of each seat model (`seatrig.seat_models`): `page_model(model)` gives a
`PageModel`, the one place the page asks about the seat it shows.

A `PageModel` names the seat's sliders beside the design variables (the operator's or the
occupant's mass, the friction force) and builds the `Seat` they show; simulates a seat into a
`SeatView` (the numbers `seatrig compare` and `simulate --json` give for that model, with the
engineering figures); gives the spectra and force characteristics the plots draw, the
readout's and the pinned designs' rows, the plots' labels and the parameters file. The
horizontal seat's are the paper's (TFE, W_d); the vertical seat's (docs/model.md §17) are
SEAT/100 (W_k) against travel over `spring_rate`, `d_o`, `delta_f`, with its occupant.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from .. import comparison, engineering, exposure, iso2631, parameter_files
from ..cases import REFERENCE_OPERATOR_MASS_KG, scale_operator
from ..plots.characteristics import buffer_curve, damper_curve, spring_curve
from ..seat_models import HorizontalModel, SeatModel
from .live import SeatView, seat_view
from .readout import criterion_row, deflection_rows, hours_text_with_unit, travel_row


@dataclasses.dataclass(frozen=True)
class Seat:
    """What the page simulates: a seat's `parameters` and the `model` they are of (the
    vertical seat's with its occupant and body mass)."""

    parameters: Any
    model: SeatModel


@dataclasses.dataclass(frozen=True)
class SeatSlider:
    """One of the seat's sliders after the design's: its name (the address's and the
    readout's), title, range (widened to take the seat's own value), step and format."""

    name: str
    title: str
    range: tuple[float, float]
    step: float
    format: str


#: The mass sliders' range (kg): ISO 7096's light and heavy operators lie inside.
MASS_RANGE_KG = (45.0, 120.0)
#: The static friction force slider F_fs (N).
FRICTION_RANGE_N = (0.0, 300.0)
FRICTION_SLIDER = SeatSlider("F_fs", "F_fs, static friction force of the seat (N)", FRICTION_RANGE_N, 1.0, "0")


def operator_mass(p) -> float:
    """The operator mass (kg) `p`'s body stands for: the paper's subject is
    REFERENCE_OPERATOR_MASS_KG, and `cases.scale_operator` scales m2 and m3 alike."""
    from ..parameters import Parameters
    nominal = Parameters.nominal()
    return REFERENCE_OPERATOR_MASS_KG * (p.m2 + p.m3) / (nominal.m2 + nominal.m3)


class PageModel:
    """The horizontal seat's page (the paper's); `VerticalPage` overrides what differs."""

    #: The search's travel limit the page opens with (mm): below the seat's own travel on the default floor.
    travel_limit_mm = 8.0
    #: The seat slider of the person's mass (`seat_sliders`), where there is one.
    MASS = "operator_mass_kg"
    #: The plots' labels: what the moving base is called, the force characteristics' titles.
    floor = "floor"
    criterion_note = "seat / floor, W_d"
    elastic_title = "spring + end-stop buffer force"
    damper_title = "throttle damper force"

    def __init__(self, seat_model: SeatModel | None = None):
        self.seat_model = seat_model or HorizontalModel()

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(self.seat_model.variables)

    @property
    def criterion(self) -> str:
        """What the criterion (the records' `tfe`) is called: TFE, SEAT/100."""
        return self.seat_model.criterion

    @property
    def weighting(self) -> str:
        """The criterion's ISO 2631-1 weighting (the seat model's: "Wd", "Wk")."""
        return self.seat_model.weighting

    @property
    def weighting_label(self) -> str:
        return iso2631.curve_label(self.weighting)

    def header(self) -> str:
        """What the page's header says of the model after the excitation ('' for the paper's seat)."""
        return ""

    # --- the seat the sliders show -----------------------------------------------------------
    def seat_sliders(self) -> tuple[SeatSlider, ...]:
        return (SeatSlider(self.MASS, "operator mass (kg); the body scales at constant frequencies",
                           MASS_RANGE_KG, 0.5, "0.0"), FRICTION_SLIDER)

    def seat_values(self, base) -> dict[str, float]:
        """The seat sliders' values for the seat `base` (by `seat_sliders`' names)."""
        return {self.MASS: operator_mass(base), "F_fs": base.F_fs}

    def seat(self, base, design: dict, values: dict) -> Seat:
        """`base` with `design` and the seat sliders' `values` (the operator's mass scales the
        body, `cases.scale_operator`; F_fs replaces the seat's)."""
        p = base.with_design(**design)
        base_mass = operator_mass(base)
        if values[self.MASS] != base_mass:
            p = scale_operator(p, values[self.MASS] / base_mass)
        if values["F_fs"] != p.F_fs:
            p = p.replace(F_fs=values["F_fs"])
        return Seat(p, self.seat_model)

    def search_model(self, seat: Seat):
        """The `model` a search from the page passes `api.optimize` (None: its default, the paper's seat)."""
        return None

    # --- one design's numbers and curves -------------------------------------------------------
    def view(self, seat: Seat, excitation, timestep: float, label: str = "current") -> SeatView:
        """`seat` simulated on `excitation` at `timestep` (s) and assessed as `seatrig compare` does."""
        return seat_view(seat.parameters, excitation, timestep, label)

    def spectra(self, result):
        """(f, H1, coherence), (f, floor PSD), (f, seat PSD) of a run, seat over floor."""
        return result.transmissibility, result.psd_floor, result.psd_seat

    def characteristics(self, p, model) -> dict:
        """The force characteristics the plots draw: {"elastic": (u m, F N), "damper": (w m/s, F N)}."""
        u, F_spring = spring_curve(p)
        _, F_buffer = buffer_curve(p, u)
        return {"elastic": (u, F_spring + F_buffer), "damper": damper_curve(p)}

    def readout_rows(self, view: SeatView) -> list[tuple[str, str, str]]:
        """The readout's rows (name, value HTML, note): the criterion and travel first."""
        s = view.summary
        fig = s["engineering"]
        v = engineering.DAMPER_TEST_VELOCITY_M_S
        return [
            criterion_row("TFE", s["tfe"], self.criterion_note), travel_row(s), *deflection_rows(view),
            *exposure_rows(s["exposure"]),
            ("spring rate", f'{fig[engineering.SPRING_RATE]:.0f} N/m', ""),
            ("damper force", f'{fig[engineering.DAMPER_FORCE_NEGATIVE]:+.1f} N / '
                             f'{fig[engineering.DAMPER_FORCE_POSITIVE]:+.1f} N', f"at -{v:g} / +{v:g} m/s"),
            ("breakaway force", f'{fig[engineering.BREAKAWAY_FRICTION]:.1f} N',
             f'sliding {fig[engineering.SLIDING_FRICTION]:.1f} N'),
        ]

    def pin_rows(self):
        """The pinned designs' table rows (label, value of a summary, format): `seatrig compare`'s."""
        return comparison.ROWS

    def pins_corner(self, views) -> str:
        return f"({views[0].summary['exposure']['hours']:g} h of exposure)"

    # --- files ------------------------------------------------------------------------------
    def design_toml(self, view: SeatView, excitation_kind: str) -> str:
        """The seat as the parameters file the commands write (design.toml: every parameter)."""
        s = view.summary
        header = ["seatrig: a seat from seatrig explore",
                  f"TFE {s['tfe']:.6g}, travel {s['travel'] * 1e3:.6g} mm; excitation: "
                  f"{' '.join(excitation_kind.split())}",
                  "every parameter, SI units; use with --parameters (simulate, optimize, compare, ...)", ""]
        return parameter_files.to_toml(view.parameters.to_dict(), header)

    def from_dict(self, values: dict):
        """The seat (this model's parameters) of a result's `parameters`."""
        return type(self.seat_model.nominal()).from_dict(values)


class VerticalPage(PageModel):
    """The vertical seat's page (docs/model.md §17): SEAT/100 with W_k, the occupant's body
    mass where its model scales with it, the preloaded spring and the mounted damper."""

    travel_limit_mm = 20.0
    floor = "platform"
    criterion_note = "seat / platform, W_k (SEAT / 100)"
    elastic_title = "preloaded spring + end-stop buffer force"
    damper_title = "mounted throttle damper force at the seat"
    MASS = "body_mass_kg"

    def header(self) -> str:
        from ..vertical.occupants import scales_with_body_mass
        mass = "" if scales_with_body_mass(self.seat_model.occupant) else " (a fixed mass)"
        return f"; model vertical, occupant {self.seat_model.occupant}{mass}"

    def seat_sliders(self) -> tuple[SeatSlider, ...]:
        from ..vertical.occupants import scales_with_body_mass
        friction = dataclasses.replace(FRICTION_SLIDER, title="F_fs, static friction force of the guide (N)")
        if not scales_with_body_mass(self.seat_model.occupant):
            return (friction,)
        return (SeatSlider(self.MASS, f"occupant's body mass (kg); {self.seat_model.occupant} scales with it",
                           MASS_RANGE_KG, 0.5, "0.0"), friction)

    def seat_values(self, base) -> dict[str, float]:
        from ..vertical.occupants import DEFAULT_BODY_MASS_KG
        values = {"F_fs": base.F_fs}
        if any(s.name == self.MASS for s in self.seat_sliders()):
            mass = self.seat_model.body_mass
            values = {self.MASS: DEFAULT_BODY_MASS_KG if mass is None else mass, **values}
        return values

    def seat(self, base, design: dict, values: dict) -> Seat:
        """`base` with `design` and F_fs; the body mass is the occupant's (the model's), not the seat's."""
        p = base.with_design(**design)
        if values["F_fs"] != p.F_fs:
            p = p.replace(F_fs=values["F_fs"])
        model = self.seat_model.with_body_mass(values[self.MASS]) if self.MASS in values else self.seat_model
        return Seat(p, model)

    def search_model(self, seat: Seat):
        return seat.model

    def view(self, seat: Seat, excitation, timestep: float, label: str = "current") -> SeatView:
        """`seatrig compare --model vertical`'s numbers for `seat` (`comparison.model_design`:
        with the engineering figures of `vertical.engineering` and the exposure of the z axis),
        its criterion as `tfe` (the records'), SEAT (%) and the share of time in buffer contact."""
        p, model = seat.parameters, seat.model
        run = model.simulate(p, excitation, timestep)
        summary = comparison.model_design("explore", label, model, p, run)
        summary.update(tfe=run.criterion, seat_percent=run.result.seat_percent,
                       buffer_contact_fraction=comparison.buffer_contact_fraction(run.result.u, p.q_C))
        return SeatView(p, label, summary, run.result, model)

    def characteristics(self, p, model) -> dict:
        from ..vertical import engineering as vertical
        u, F_spring = vertical.spring_curve(p, model.person)
        _, F_buffer = vertical.buffer_curve(p, u)
        return {"elastic": (u, F_spring + F_buffer), "damper": vertical.damper_curve(p)}

    def readout_rows(self, view: SeatView) -> list[tuple[str, str, str]]:
        from ..vertical.engineering import PRELOAD
        s = view.summary
        fig = s["engineering"]
        v = engineering.DAMPER_TEST_VELOCITY_M_S
        occupant = s["summary"]["occupant"]
        spring = "air spring, " if view.parameters.spring_type == "air" else ""
        return [
            criterion_row(self.criterion, s["tfe"], self.criterion_note),
            ("SEAT", f'{s["seat_percent"]:.2f} %', "ISO 10326-1"), travel_row(s), *deflection_rows(view),
            *exposure_rows(s["exposure"]),
            ("occupant", f'{occupant["name"]}, {occupant["total_mass"]:g} kg', "on the seat"),
            ("spring rate", f'{fig[engineering.SPRING_RATE]:.0f} N/m',
             f"{spring}at mid-stroke; preload {fig[PRELOAD]:.1f} N"),
            ("damper force", f'{fig[engineering.DAMPER_FORCE_NEGATIVE]:+.1f} N / '
                             f'{fig[engineering.DAMPER_FORCE_POSITIVE]:+.1f} N', f"at -{v:g} / +{v:g} m/s"),
            ("breakaway force", f'{fig[engineering.BREAKAWAY_FRICTION]:.1f} N', "delta_f F_fs"),
        ]

    def pin_rows(self):
        """`seatrig compare --model vertical`'s rows (`comparison.model_table_rows`), after the occupant."""
        def occupant(s):
            return f'{s["summary"]["occupant"]["name"]} {s["summary"]["occupant"]["total_mass"]:g} kg'
        return [("occupant", occupant, "{}"), *comparison.model_table_rows(self.seat_model)]

    def pins_corner(self, views) -> str:
        return f"(model vertical, {views[0].summary['exposure']['hours']:g} h)"

    def design_toml(self, view: SeatView, excitation_kind: str) -> str:
        """The seat as `seatrig pareto --model vertical` writes its points' design.toml; the
        header names the occupant (not a seat parameter) and how to simulate it."""
        from ..vertical.parameters import VerticalParameters
        s, model = view.summary, view.model
        occupant = model.occupant
        mass = "" if model.body_mass is None else \
            (f"; body mass {model.body_mass:g} kg (the commands take the occupant's own 75 kg: "
             f"seat-test --body-mass {model.body_mass:g} takes this one)")
        header = ["seatrig: a vertical seat from seatrig explore",
                  f"{model.criterion} {s['tfe']:.6g}, travel {s['travel'] * 1e3:.6g} mm; occupant {occupant}{mass}; "
                  f"excitation: {' '.join(excitation_kind.split())}",
                  f"every parameter, SI units; use with --model vertical --occupant {occupant} --parameters "
                  "(simulate, optimize, compare, ...)", ""]
        return parameter_files.to_toml(view.parameters.to_dict(), header, parameters_class=VerticalParameters)


def exposure_rows(e: dict) -> list[tuple[str, str, str]]:
    """The readout's rows of a run's operator exposure `e` (`exposure.exposure_of`): the seat's
    A(8) with its hours and k (and its axis, where it says one), the hours to the EU action value."""
    seat, axis = e["seat"], f', axis {e["axis"]}' if e.get("axis") else ""
    return [("seat A(8)", f'{seat["a8"]:.4f} m/s²', f'{e["hours"]:g} h, k = {e.get("k_health", exposure.K_HEALTH_X):g}'
                                                     f'{axis}'),
            ("to EU action value", hours_text_with_unit(seat["hours_to_eav"]), f"A(8) {exposure.A8_ACTION_M_S2:g} m/s²")]


def page_model(seat_model: SeatModel | None = None) -> PageModel:
    """The page of `seat_model` (None: the paper's horizontal seat)."""
    if seat_model is not None and seat_model.name == "vertical":
        return VerticalPage(seat_model)
    return PageModel(seat_model)
