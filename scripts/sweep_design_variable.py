"""Sweeping one design variable
=============================

Sweep one design variable and print TFE and travel for each value: the trade-off by hand::

    python scripts/sweep_design_variable.py [NAME] [N_VALUES] [DURATION_S]
    e.g. python scripts/sweep_design_variable.py d_s 5
"""

import sys

import numpy as np

import seatrig

name = sys.argv[1] if len(sys.argv) > 1 else "d_s"
count = int(sys.argv[2]) if len(sys.argv) > 2 else 5
duration = float(sys.argv[3]) if len(sys.argv) > 3 else 60.0

bounds = seatrig.DesignBounds()  # docs/model.md §11 defaults
excitation = seatrig.excitation.band_limited_noise(duration=duration)
print(f"{name:>10s} {'TFE':>8s} {'travel mm':>10s}")
for value in np.linspace(bounds.lower[name], bounds.upper[name], count):
    result = seatrig.simulate(seatrig.Parameters.nominal().with_design(**{name: float(value)}), excitation)
    print(f"{value:10.4g} {result.tfe:8.4f} {result.travel * 1e3:10.2f}")
