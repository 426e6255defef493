"""The paper's seat on the default excitation
============================================

Simulate the paper's nominal seat on the default excitation and save results and figures
(result.json, history.csv and the response figures)::

    python scripts/simulate_nominal.py [OUT_DIR] [DURATION_S]
"""

import sys
from pathlib import Path

import seatrig
from seatrig import files

out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/nominal")
duration = float(sys.argv[2]) if len(sys.argv) > 2 else 60.0

parameters = seatrig.Parameters.nominal()
excitation = seatrig.excitation.band_limited_noise(duration=duration)  # docs/model.md §8, fixed seed
result = seatrig.simulate(parameters, excitation)

print(f"TFE {result.tfe:.4f}, travel {result.travel * 1e3:.2f} mm")

# %%
# The result and its time histories, then the figures of the response.

files.write_json(out / "result.json", result.summary())  # atomic: never half-written
result.to_csv(out / "history.csv")
try:
    from seatrig import plots
    plots.response_figures(result, out)
except (ImportError, AttributeError):
    pass  # figures need seatrig.plots
