"""A measured floor record
========================

Run a measured floor record (CSV: t and any of x, v, a) through the nominal seat::

    python scripts/run_measured_csv.py FLOOR.csv [--set NAME=VALUE ...]

The CSV is read by seatrig.excitation.load_csv: with only `a`, x and v come from a
band-limited integration; at another rate than 1 kHz it is resampled (the notes say so).
"""

import sys

import seatrig

if len(sys.argv) < 2:
    sys.exit(__doc__)
excitation = seatrig.excitation.load_csv(sys.argv[1], sample_rate=1000.0)
parameters = seatrig.Parameters.nominal().with_text_settings([a.split("=", 1)[0] + "=" + a.split("=", 1)[1]
                                                              for a in sys.argv[2:] if "=" in a])
for note in excitation.source.get("notes", []):
    print("note:", note)
result = seatrig.simulate(parameters, excitation)
print(f"{excitation.duration:.1f} s record: TFE {result.tfe:.4f}, travel {result.travel * 1e3:.2f} mm, "
      f"seat a_w {result.seat_weighted_rms:.3f} m/s^2, VDV ratio {result.vdv_ratio:.3f}")
