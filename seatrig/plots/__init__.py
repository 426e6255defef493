"""Figures of seatrig: force characteristics, responses, Pareto study, lab characterisation.

Figures use matplotlib figures of their own, each on its own Agg canvas (no display is
needed, and pyplot, the user's backend and the global style are left alone), SI units with
mm for deflections and Hz for frequencies, a fixed size in pixels, and are written
atomically as PNG, SVG or PDF (`seatrig.plots.canvas`). By subject:

- `seatrig.plots.characteristics`: the force laws (spring, buffer, damper, friction loop) and
  the design-variable sweep (the paper's Fig. 2);
- `seatrig.plots.responses`: time histories, PSDs and transmissibility of simulations (Fig. 6,
  `seatrig compare`), of either seat model (`seatrig.plots.seats`: what differs for the
  vertical seat: W_k, its platform, its stroke's lines, its preloaded spring and mounted damper);
- `seatrig.plots.pareto`: the Pareto study (Fig. 4) and its hypervolume;
- `seatrig.plots.laboratory`: the virtual lab (Fig. 5) and `seatrig identify`;
- `seatrig.plots.robustness`, `seatrig.plots.assessment`: `seatrig robustness` and `seatrig assess`;
- `seatrig.plots.seat_test`: `seatrig seat-test` (the vertical seat's virtual laboratory test).
"""

from .assessment import assessment_figures
from .canvas import FIGURE_DPI, FORMATS, LINE_STYLES, PANEL_SIZE, STYLE, WIDE_SIZE, check_format, check_output, save
from .characteristics import (DEFLECTION_RANGE_M, FRICTION_LOOP_AMPLITUDE_M, FRICTION_LOOP_FREQUENCY_HZ, SWEEP_VALUES,
                              VELOCITY_RANGE_M_S, buffer_curve, configuration_axes, damper_curve, damper_transition,
                              design_variable_figure, force_characteristics, friction_loop_designs, spring_curve)
from .laboratory import LAW_STYLES, identification_figure, lab_figure
from .pareto import (FRONT_LEGEND_BAND, attainment_figure, pareto_figure_designs, pareto_figures, pareto_points,
                     selected_indices)
from .responses import (DETAIL_WINDOW_S, EXCITED_FRACTION, PSD_DYNAMIC_RANGE, SPECTRUM_MAX_HZ,
                        TRANSMISSIBILITY_LEGEND_BAND, comparison_figure, design_comparison_figures, detail_window,
                        response_figures)
from .robustness import robustness_figures
from .seats import HORIZONTAL, VERTICAL, SeatFigures, seat_figures
from .seat_test import TARGET_BAND_FRACTION, seat_test_figures
