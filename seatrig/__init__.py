"""seatrig: design passive seat suspensions by simulation: horizontal (fore-aft), and vertical
(`seatrig.vertical`, `seatrig.seat_models`).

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
__version__ = "0.3.0"

# The top level is imported lazily (PEP 562): `import seatrig` and the command line's start
# (`seatrig --help`, a refused argument) do not pay for MuJoCo, numba and scipy.signal until a
# name that needs them is used.
_EXPORTS = {
    "excitation": (".excitation", None), "iso2631": (".iso2631", None),
    "SeatrigError": (".errors", "SeatrigError"), "SimulationDiverged": (".errors", "SimulationDiverged"),
    "Excitation": (".excitation", "Excitation"),
    "DESIGN_VARIABLES": (".parameters", "DESIGN_VARIABLES"), "DesignBounds": (".parameters", "DesignBounds"),
    "Parameters": (".parameters", "Parameters"),
    "SimulationResult": (".simulation", "SimulationResult"), "Stepper": (".simulation", "Stepper"),
    "simulate": (".simulation", "simulate"),
    **{name: (".api", name) for name in ("Assessment", "assess", "compare", "identify", "optimize", "pareto")},
}


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'seatrig' has no attribute {name!r}")
    import importlib
    module_name, attribute = _EXPORTS[name]
    module = importlib.import_module(module_name, __name__)
    value = module if attribute is None else getattr(module, attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = ["simulate", "optimize", "pareto", "assess", "compare", "identify",
           "Parameters", "DesignBounds", "DESIGN_VARIABLES", "Excitation", "SimulationResult", "Assessment",
           "Stepper", "excitation", "iso2631", "SeatrigError", "SimulationDiverged", "__version__"]
