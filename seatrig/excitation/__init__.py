"""Floor excitations: generated signals and CSV files, always as consistent x, v, a.

An `Excitation` holds the floor (rig platform) displacement x (m), velocity v (m/s) and
acceleration a (m/s^2) sampled uniformly at `sample_rate` (Hz). Generated signals are
defined analytically (a Fourier series, a sine, a sweep), windowed by a C^2-smooth fade
(docs/model.md §8), and differentiated exactly with the product rule, so x, v and a start and
end at rest and agree with each other.

- `seatrig.excitation.motion`: the `Excitation` itself (describe, resample, segment, CSV out);
- `seatrig.excitation.signals`: the generators (`band_limited_noise`, `sine`, `triangle`,
  `swept_sine`, `shock_noise`), the fade window, and `from_description`, which generates a
  described signal again;
- `seatrig.excitation.csv_records`: the CSV reader floor and laboratory records share;
- `seatrig.excitation.floor_csv`: a floor motion from a CSV file (`load_csv`);
- `seatrig.excitation.classes`: the standard vertical seat-test inputs (EN ISO 7096:2000,
  EN 13490:2001, ISO 5007:2003 classes as reproduced by HVLab) and `seat_test_input`, which
  generates a record of one (shaped Gaussian noise, integrated exactly, faded like the noise).
"""

from .csv_records import (ASSESS_RECORD, FLOOR_RECORD, LAB_RECORD, MAX_PREAMBLE_ROWS, STANDARD_GRAVITY, UNIFORM_TOLERANCE,
                          CsvRecord, Quantities, check_finite, check_magnitudes, check_uniform_time,
                          parse_column_choice, parse_unit_choice, read_record)
from .classes import CLASSES, InputClass, band_rms, input_class, seat_test_input
from .floor_csv import INTEGRATION_HIGHPASS_HZ, integrate_acceleration, load_csv
from .motion import DESCRIBED_KEYS, MAX_SAMPLE_RATE_HZ, MIN_DURATION_S, Excitation
from .signals import (GENERATORS, band_limited_noise, default_excitation, fade_window, from_description,
                      shock_noise, sine, swept_sine, triangle)

__all__ = ["ASSESS_RECORD", "CLASSES", "CsvRecord", "DESCRIBED_KEYS", "Excitation", "FLOOR_RECORD", "GENERATORS",
           "INTEGRATION_HIGHPASS_HZ", "InputClass", "LAB_RECORD", "MAX_PREAMBLE_ROWS", "MAX_SAMPLE_RATE_HZ",
           "MIN_DURATION_S", "Quantities", "STANDARD_GRAVITY", "UNIFORM_TOLERANCE", "band_limited_noise",
           "check_finite", "check_magnitudes", "band_rms", "check_uniform_time", "default_excitation",
           "fade_window", "from_description", "input_class", "integrate_acceleration", "load_csv",
           "parse_column_choice", "parse_unit_choice", "read_record", "seat_test_input", "shock_noise", "sine",
           "swept_sine", "triangle"]
