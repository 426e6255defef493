"""A floor motion read from a CSV file: missing derivatives by central differences, an
acceleration-only record by band-limited integration."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
# scipy.signal is imported inside the functions that use it: importing it is most of seatrig's
# start-up (about 1.8 s with scipy 1.17), which `seatrig --help` or a refused argument need not pay.

from .csv_records import read_record
from .motion import Excitation

#: High-pass corner of the band-limited integration of an acceleration-only record (Hz).
INTEGRATION_HIGHPASS_HZ = 0.1


def load_csv(path: str | Path, sample_rate: float | None = None, columns: dict | None = None,
             units: dict | None = None) -> Excitation:
    """Read a floor motion from CSV: a header row naming `t` (s) and any of `x` (m), `v` (m/s),
    `a` (m/s^2); comma, semicolon or tab separated; other columns are ignored (and noted).
    Logger files are read too: preamble rows above the header are skipped, columns are picked
    by header name with `columns` ({"t": "Time [s]", "a": "Acc X [g]"}), units come from the
    header ("[g]", "(mm)") or `units` ({"a": "g"}: g = 9.80665 m/s^2; also ms, mm, mm/s), and
    with a semicolon separator decimal commas are read as such (see `read_record`).

    - x, v and a all given: used exactly as given.
    - x (and possibly v) given: the missing derivatives by second-order central differences.
    - a alone (or v alone): band-limited integration in the frequency domain: the record is
      detrended, tapered over 1 s at each end (Tukey), integrated as V = A/(i w), X = -A/w^2
      above INTEGRATION_HIGHPASS_HZ (0.1 Hz) and zero below, which removes drift; x, v and a
      are then all taken from that same filtered spectrum so they stay consistent.

    Sampling must be uniform. With `sample_rate` given and different from the file's, the
    signals are resampled and the excitation's source says so. The source's "read" entry is
    the reader's one line on what it took.
    """
    record = read_record(path, columns, units)
    path, rate, step = record.path, record.sample_rate, 1.0 / record.sample_rate
    given = list(record.values)
    notes = list(record.notes)
    x, v, a = (record.values.get(q) for q in ("x", "v", "a"))
    if x is not None:
        if v is None:
            v = np.gradient(x, step, edge_order=2)
            notes.append("v derived from x by central differences")
        if a is None:
            a = np.gradient(v, step, edge_order=2)
            notes.append("a derived from v by central differences")
    else:
        if a is None:  # v alone
            a = np.gradient(v, step, edge_order=2)
        x, v, a = integrate_acceleration(a, rate)
        notes.append(f"x, v from a by band-limited integration (high-pass {INTEGRATION_HIGHPASS_HZ:g} Hz, "
                     "1 s tapers); a re-derived from the same spectrum")
    source = {"kind": "csv", "file": str(path), "columns": given, "file_sample_rate_hz": rate, "notes": notes,
              "read": record.taken}
    exc = Excitation(x, v, a, rate, source)
    if sample_rate is not None and sample_rate != rate:
        exc = exc.resampled(sample_rate)
    return exc


def integrate_acceleration(a: np.ndarray, sample_rate: float, highpass_hz: float = INTEGRATION_HIGHPASS_HZ,
                           taper_s: float = 1.0):
    """Consistent (x, v, a) from an acceleration record by band-limited frequency-domain
    integration (see `load_csv`)."""
    from scipy import signal
    n = a.size
    a = signal.detrend(np.asarray(a, float), type="linear")
    alpha = min(1.0, 2 * taper_s * sample_rate / n)
    a = a * signal.windows.tukey(n, alpha)
    n_fft = int(2 ** math.ceil(math.log2(2 * n)))  # zero-pad: no wrap-around between the ends
    A = np.fft.rfft(a, n_fft)
    f = np.fft.rfftfreq(n_fft, 1.0 / sample_rate)
    keep = f >= highpass_hz
    om = np.where(keep, 2 * np.pi * f, 1.0)
    A = np.where(keep, A, 0.0)
    a_out = np.fft.irfft(A, n_fft)[:n]
    v_out = np.fft.irfft(A / (1j * om), n_fft)[:n]
    x_out = np.fft.irfft(-A / om ** 2, n_fft)[:n]
    return x_out, v_out, a_out
