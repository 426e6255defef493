"""seatrig: design passive horizontal (fore-aft) seat suspensions by simulation.

    >>> import seatrig
    >>> p = seatrig.Parameters.nominal().with_design(d_s=1.6e-3, delta_f=0.5)
    >>> result = seatrig.simulate(p, seatrig.excitation.band_limited_noise())
    >>> result.tfe, result.travel
    >>> best = seatrig.optimize(p, seatrig.excitation.band_limited_noise(), travel_limit=0.0145)
    >>> front = seatrig.pareto(p, seatrig.excitation.band_limited_noise())

The top level is what the command line does: `simulate`, `optimize`, `pareto`, `assess`,
`compare`, `identify` (`seatrig.api`); the subpackages hold the rest.

Data flows one way: parameters + excitation -> rig model (MuJoCo) -> simulation -> time
histories -> criteria (TFE, travel, spectra) -> optimisation, figures, videos, reports.
"""

import logging as _logging

# Like any library, seatrig logs (MuJoCo's warnings among other things) but prints nothing
# unless the application configures logging; `seatrig --verbose` does.
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

# Importing seatrig sets neither MUJOCO_GL nor a matplotlib backend or style: the OpenGL
# backend is chosen when a video is rendered (seatrig.render), each figure gets its own Agg
# canvas and style when it is drawn (seatrig.plots).
from . import excitation, iso2631  # noqa: E402
from .errors import SeatrigError, SimulationDiverged  # noqa: E402
from .excitation import Excitation  # noqa: E402
from .parameters import DESIGN_VARIABLES, DesignBounds, Parameters  # noqa: E402
from .simulation import SimulationResult, Stepper, simulate  # noqa: E402

__version__ = "0.3.0"

from .api import Assessment, assess, compare, identify, optimize, pareto  # noqa: E402

__all__ = ["simulate", "optimize", "pareto", "assess", "compare", "identify",
           "Parameters", "DesignBounds", "DESIGN_VARIABLES", "Excitation", "SimulationResult", "Assessment",
           "Stepper", "excitation", "iso2631", "SeatrigError", "SimulationDiverged", "__version__"]
