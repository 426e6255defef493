"""Laboratory records of the suspension: reading, checking, writing.

Record format (what `seatrig lab --records DIR` writes and `seatrig identify` reads): CSV
with a header row naming

- `t` (s): time, uniformly sampled;
- `u` (m): the imposed deflection of the seat frame against the floor;
- `F` (N): the measured force on the frame, positive when it resists +u: the sign of the
  model's F_k + F_b + F_c + F_f (docs/model.md §2);

comma, semicolon or tab separated; other columns are ignored. Lines starting with `#` are
comments; one of the form `# mounted: spring, buffer, damper, friction` says which parts of
the suspension were mounted in the test (default: the whole suspension for spring and
friction records, the damper alone for damper records).

The file is read by the one CSV reader, `seatrig.excitation.read_record`, with its laboratory
table `LAB_RECORD`, so data loggers' files are read too: a preamble above the header, units
from the header (`Weg [mm]`, `Kraft [kN]`) or given, semicolons with decimal commas, columns
picked by name; impossible magnitudes are refused. That reader checks the timing; this module
adds what a fit needs (MIN_SAMPLES, MIN_REVERSALS).
"""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import numpy as np
# scipy.signal is imported inside the functions that use it: importing it is most of seatrig's
# start-up (about 1.8 s with scipy 1.17), which `seatrig --help` or a refused argument need not pay.

from .. import files
from ..errors import SeatrigError
from ..excitation import LAB_RECORD, check_finite, check_magnitudes, check_uniform_time, read_record as read_csv_record

#: The parts of the suspension a test can mount (as `seatrig.lab.COMPONENTS`).
COMPONENTS = ("spring", "buffer", "damper", "friction")
#: What each kind of record mounts when its file does not say.
DEFAULT_MOUNTED = {"spring": COMPONENTS, "damper": ("damper",), "friction": COMPONENTS}
#: Fewest motion reversals a record needs (one full back-and-forth cycle).
MIN_REVERSALS = 2
#: Fewest samples a record needs.
MIN_SAMPLES = 50
#: Length of the Savitzky-Golay window that smooths u and gives w = du/dt, as a fraction of
#: the record's period (from its strongest frequency): measured deflections carry sensor
#: noise that a plain difference would amplify into w; a window short against the period
#: keeps the shape of the motion.
SMOOTHING_PERIOD_FRACTION = 0.01
SMOOTHING_ORDER = 3


@dataclasses.dataclass(frozen=True)
class Record:
    """One laboratory record: `kind` ('spring', 'damper' or 'friction'), the mounted parts,
    time t (s), measured deflection u (m) and force F (N), and, derived from u by
    Savitzky-Golay smoothing, u_smooth (m), w (m/s) and the sign of du/dt's change. A record
    read from a file has the reader's one line on what it took (`taken`) and its `notes`."""

    name: str
    kind: str
    mounted: tuple[str, ...]
    t: np.ndarray
    u: np.ndarray
    F: np.ndarray
    u_smooth: np.ndarray
    w: np.ndarray
    acceleration_sign: np.ndarray
    taken: str = ""
    notes: tuple = ()

    @property
    def sample_rate(self) -> float:
        return 1.0 / float(np.median(np.diff(self.t)))

    @property
    def reversals(self) -> int:
        return int(np.count_nonzero(np.diff(np.sign(self.w[np.abs(self.w) > 0])) != 0))

    def first_reversal(self) -> int:
        """Index of the first change of direction of the motion."""
        s = np.sign(self.w)
        change = np.flatnonzero((s[1:] != s[:-1]) & (s[1:] != 0))
        return int(change[0]) + 1 if change.size else 0


def dominant_frequency(t: np.ndarray, u: np.ndarray) -> float:
    """The strongest frequency (Hz) of the deflection record (its spectrum's peak, DC left out)."""
    spectrum = np.abs(np.fft.rfft(u - np.mean(u)))
    freqs = np.fft.rfftfreq(u.size, float(np.median(np.diff(t))))
    return float(freqs[1 + int(np.argmax(spectrum[1:]))]) if u.size > 2 else 0.0


def smoothed_motion(t: np.ndarray, u: np.ndarray):
    """(u smoothed, w = du/dt, sign of d2u/dt2) by a Savitzky-Golay filter over
    SMOOTHING_PERIOD_FRACTION of the record's period."""
    from scipy import signal
    dt = float(np.median(np.diff(t)))
    f = dominant_frequency(t, u)
    length = SMOOTHING_PERIOD_FRACTION / f if f > 0 else 0.0
    window = max(SMOOTHING_ORDER + 2, int(round(length / dt)))
    window += 1 - window % 2  # odd
    if window > u.size:
        window = u.size - 1 + u.size % 2
    u_s = signal.savgol_filter(u, window, SMOOTHING_ORDER, mode="interp")
    w = signal.savgol_filter(u, window, SMOOTHING_ORDER, deriv=1, delta=dt, mode="interp")
    acc = signal.savgol_filter(u, window, SMOOTHING_ORDER, deriv=2, delta=dt, mode="interp")
    return u_s, w, np.sign(acc)


def make_record(name: str, kind: str, t, u, F, mounted=None) -> Record:
    """A checked `Record` from arrays (SeatrigError naming `name` when they cannot be fitted):
    finite and possible values, uniform increasing time (the shared reader's checks), then
    `_fit_ready`."""
    t, u, F = (np.asarray(a, dtype=float) for a in (t, u, F))
    arrays = {"t": t, "u": u, "F": F}
    check_finite(f"record {name}", arrays)
    check_magnitudes(f"record {name}", arrays, LAB_RECORD)
    _check_samples(name, t)
    check_uniform_time(f"record {name}", t)
    return _fit_ready(name, kind, t, u, F, mounted)


def _check_samples(name: str, t: np.ndarray) -> None:
    if t.size < MIN_SAMPLES:
        raise SeatrigError(f"record {name} has {t.size} data rows: at least {MIN_SAMPLES} are needed")


def _fit_ready(name: str, kind: str, t, u, F, mounted) -> Record:
    """The `Record` of checked, uniformly sampled arrays, after the checks a fit needs: the
    kind and mounted parts allowed, at least MIN_REVERSALS reversals of the motion."""
    if kind not in DEFAULT_MOUNTED:
        raise SeatrigError(f"record kind {kind!r} is not allowed: use one of {', '.join(DEFAULT_MOUNTED)}")
    mounted = tuple(mounted) if mounted else DEFAULT_MOUNTED[kind]
    unknown = [m for m in mounted if m not in COMPONENTS]
    if unknown:
        raise SeatrigError(f"record {name}: mounted part {unknown[0]!r} is not allowed: use {', '.join(COMPONENTS)}")
    u_s, w, acc_sign = smoothed_motion(t, u)
    record = Record(name, kind, mounted, t, u, F, u_s, w, acc_sign)
    if record.reversals < MIN_REVERSALS:
        raise SeatrigError(f"record {name} has {record.reversals} motion reversal(s): at least {MIN_REVERSALS} "
                           "(one full cycle) are needed to fit it")
    if not np.ptp(F) > 0:
        # a force that never changes carries no spring, damper or friction (and a fit of it ran
        # the laws to a zero or infinite stiffness)
        raise SeatrigError(f"record {name}: the force is {F[0]:g} N throughout: a laboratory record must measure "
                           "the force the suspension answers the motion with (check the F column and its unit)")
    return record


def read_record(path: str | Path, kind: str, columns: dict | None = None, units: dict | None = None) -> Record:
    """Read a laboratory record (format in the module docstring). `columns` and `units` are as
    for `seatrig.excitation.read_record` with quantities t, u, F ({"u": "Weg"}, {"F": "kN"})."""
    csv_record = read_csv_record(path, columns, units, wanted=("u", "F"), what="record file", quantities=LAB_RECORD)
    name = str(csv_record.path)
    mounted = None
    for comment in csv_record.comments:
        key, sep, rest = comment.partition(":")
        if sep and key.strip().lower() == "mounted":
            mounted = tuple(m.strip() for m in rest.split(",") if m.strip())
    _check_samples(name, csv_record.t)
    record = _fit_ready(name, kind, csv_record.t, csv_record.values["u"], csv_record.values["F"], mounted)
    return dataclasses.replace(record, taken=csv_record.taken, notes=csv_record.notes)


def record_text(t, u, F, mounted, comments=()) -> str:
    """A record file's text (t, u, F columns) with its `# mounted:` line."""
    buf = io.StringIO()
    for c in comments:
        buf.write(f"# {c}\n")
    buf.write(f"# mounted: {', '.join(mounted)}\n")
    buf.write("t,u,F\n")
    np.savetxt(buf, np.column_stack([t, u, F]), delimiter=",", fmt="%.10g")
    return buf.getvalue()


def write_record(path: str | Path, t, u, F, mounted, comments=()) -> Path:
    files.write_text(path, record_text(t, u, F, mounted, comments))
    return Path(path)
