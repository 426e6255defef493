"""What the response, comparison and Pareto figures draw differently for the two seat models
(`seatrig.seat_models`), so that one plotting function draws either: `seat_figures(x)` of a
result or a parameter set gives its model's `SeatFigures`.

- the horizontal seat (the paper's): TFE with W_d, the floor against the seat frame, the
  deflection against the buffers at ±q_C, the helical spring and the throttle damper;
- the vertical seat (docs/model.md §17): SEAT (%) with W_k, the platform against the seat,
  the deflection against its free travel ±q_C (where the buffers engage) and ±q_T (their
  cubic term), the preloaded spring that carries the occupant (`vertical.engineering`) and
  the damper mounted with its lever ratio, as the seat feels it.

Every curve comes from the force laws the simulation applies (`seatrig.forces`).
"""

from __future__ import annotations

import math

from .. import forces, iso2631
from ..errors import SeatrigError
from .characteristics import (VELOCITY_RANGE_M_S, _design_label, buffer_curve, damper_curve, damper_transition,
                              spring_curve)


class SeatFigures:
    """The horizontal seat's (`HORIZONTAL`); `VerticalFigures` overrides what differs."""

    name = "horizontal"
    #: The criterion's name and weighting (ISO 2631-1 curve) in titles and legends
    criterion = "TFE"
    weighting = "Wd"
    #: What the moving base and the seat's acceleration are called in legends
    floor = "floor"
    seat = "seat frame"
    elastic_title = "spring and end-stop buffer (dotted: ±q_C, ±q_T)"
    damper_title = "throttle damper (o: laminar-turbulent transition)"
    #: The legend of the suspension force's history (None: none)
    suspension_force = None
    #: The fraction of a deflection panel's height kept free at its top for the legend
    deflection_legend_band = 0.0
    #: The size (inches) of compare's force characteristics: three panels (spring, damper, friction)
    forces_size = (16.0, 5.4)

    @property
    def weighting_label(self) -> str:
        return iso2631.curve_label(self.weighting)

    def criterion_text(self, result) -> str:
        """The run's criterion in a legend entry."""
        return f"TFE {result.tfe:.3f}"

    def run_label(self, result) -> str:
        """What a run's time histories are titled with: its design."""
        return _design_label(result.parameters)

    def deflection_lines(self, p) -> list[tuple[float, str, str, str]]:
        """(|u| in m, legend label, colour, line style) of the lines the deflection is drawn against."""
        return [(p.q_C, "buffer ±q_C", "C3", "--")]

    def elastic_curve(self, result):
        """(u in m, F_k + F_b in N) of a run's spring and end-stop buffer."""
        u, F_b = buffer_curve(result.parameters)
        _, F_k = spring_curve(result.parameters, u)
        return u, F_k + F_b

    def damper_curve(self, p):
        """(w in m/s, F_c in N) of the damper at the seat, both flow directions."""
        return damper_curve(p)

    def damper_transitions(self, p) -> list[tuple[float, float]]:
        """(w in m/s, F_c in N) where the damper's force turns from laminar to turbulent, within the curve's range."""
        return [(wt, forces.damper_force(wt, *p.damper_arguments())) for wt in damper_transition(p)
                if abs(wt) <= VELOCITY_RANGE_M_S]


class VerticalFigures(SeatFigures):
    name = "vertical"
    criterion = "SEAT"
    weighting = "Wk"
    floor = "platform"
    seat = "seat (cushion)"
    elastic_title = "preloaded spring + buffers (dotted: ±q_C, ±q_T)"
    damper_title = "mounted damper at the seat (o: laminar-turbulent)"
    suspension_force = "F_k + F_b + F_c + F_f (F_k with the preload that carries the seat)"
    deflection_legend_band = 0.35
    forces_size = (14.0, 5.4)  # two panels: it has no friction loop of its own

    def criterion_text(self, result) -> str:
        return f"SEAT {result.seat_percent:.1f} %"

    def run_label(self, result) -> str:
        return f"{vertical_design_label(result.parameters)}; occupant {result.occupant.name}"

    def deflection_lines(self, p):
        return [(p.q_C, "free travel ±q_C (the buffers engage)", "0.2", "--"),
                (p.q_T, "±q_T (the buffers' cubic term)", "0.45", ":")]

    def elastic_curve(self, result):
        from ..vertical import engineering
        p = result.parameters
        u, F_k = engineering.spring_curve(p, result.occupant)
        _, F_b = engineering.buffer_curve(p, u)
        return u, F_k + F_b

    def damper_curve(self, p):
        from ..vertical import engineering
        return engineering.damper_curve(p)

    def damper_transitions(self, p):
        # the rod moves at ratio w: the damper's own transition velocity, divided by the ratio
        r = p.mounting_ratio
        w = [wt / r for wt in damper_transition(p) if math.isfinite(wt)]
        return [(v, forces.mounted_damper_force(v, r, *p.damper_arguments())) for v in w
                if abs(v) <= VELOCITY_RANGE_M_S]


HORIZONTAL, VERTICAL = SeatFigures(), VerticalFigures()


def vertical_design_label(p) -> str:
    spring = "air spring" if p.spring_type == "air" else f"spring_rate={p.spring_rate:.0f} N/m"
    return f"{spring}, d_o={p.d_o * 1e3:.2f} mm, δ_f={p.delta_f:.2f}"


def seat_figures(item) -> SeatFigures:
    """The `SeatFigures` of a result (`SimulationResult`, `VerticalResult`) or a parameter set."""
    from ..vertical.parameters import VerticalParameters
    return VERTICAL if isinstance(getattr(item, "parameters", item), VerticalParameters) else HORIZONTAL


def common_seat_figures(items) -> SeatFigures:
    """The one `SeatFigures` of several results (SeatrigError when they are of different models)."""
    found = {seat_figures(item).name: seat_figures(item) for item in items}
    if len(found) > 1:
        raise SeatrigError(f"one figure draws one seat model's results, not {' and '.join(sorted(found))}")
    return next(iter(found.values()), HORIZONTAL)
