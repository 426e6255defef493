"""The vertical seat: a suspended seat on a laboratory vibration table with an occupant on the
cushion (docs/model.md §17), and the virtual laboratory seat test after ISO 10326-1.

`VerticalParameters` (the seat), `occupant` (the person or test mass on it), `simulate_vertical`
(the rig driven by a platform motion) and `seat_test` (SEAT values and the damping test).
"""

from .occupants import OCCUPANTS, Occupant, iso5982_transmissibility, occupant
from .parameters import VERTICAL_DESIGN_VARIABLES, VerticalDesignBounds, VerticalParameters
from .simulation import VerticalResult, VerticalStepper, simulate_vertical

__all__ = ["OCCUPANTS", "Occupant", "iso5982_transmissibility", "occupant", "VERTICAL_DESIGN_VARIABLES",
           "VerticalDesignBounds", "VerticalParameters", "VerticalResult", "VerticalStepper", "simulate_vertical"]
