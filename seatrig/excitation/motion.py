"""A floor motion: the `Excitation`, consistent x, v, a sampled uniformly."""

from __future__ import annotations

import dataclasses
import hashlib
import io
from fractions import Fraction
from pathlib import Path

import numpy as np
# scipy.signal is imported inside the functions that use it: importing it is most of seatrig's
# start-up (about 1.8 s with scipy 1.17), which `seatrig --help` or a refused argument need not pay.

from .. import files
from ..errors import SeatrigError, finite, shown

MIN_DURATION_S = 2.0
#: Highest sample rate of a generated excitation, and so of a simulation (Hz): a 60 s run at
#: 100 kHz already holds 6 million samples per channel.
MAX_SAMPLE_RATE_HZ = 100_000
#: The keys `Excitation.describe` adds to the source (the rest is the source as asked for).
DESCRIBED_KEYS = ("sample_rate_hz", "duration_s", "fingerprint", "measured")


@dataclasses.dataclass(frozen=True, eq=False)
class Excitation:
    """A uniformly sampled floor motion. `source` says where it came from (for reports)."""

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    sample_rate: float
    source: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        for name in ("x", "v", "a"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if not (self.x.shape == self.v.shape == self.a.shape and self.x.ndim == 1):
            raise SeatrigError("excitation x, v and a must be 1-D arrays of the same length")
        if not (finite(self.sample_rate) and self.sample_rate > 0):
            raise SeatrigError(f"excitation sample rate {shown(self.sample_rate)} Hz must be finite and > 0")
        for name in ("x", "v", "a"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise SeatrigError(f"excitation {name} contains NaN or infinite values")
        if self.duration < MIN_DURATION_S:
            raise SeatrigError(f"excitation is {self.duration:.3g} s long: at least {MIN_DURATION_S:g} s is needed")

    @property
    def n(self) -> int:
        return self.x.size

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate

    @property
    def t(self) -> np.ndarray:
        return np.arange(self.n) / self.sample_rate

    @property
    def duration(self) -> float:
        return (self.n - 1) / self.sample_rate

    @property
    def fingerprint(self) -> str:
        """A short hash of the samples: identifies the excitation in results and checkpoints."""
        h = hashlib.sha256()
        h.update(np.float64(self.sample_rate).tobytes())
        for arr in (self.x, self.v, self.a):
            h.update(arr.tobytes())
        return h.hexdigest()[:16]

    def describe(self) -> dict:
        """What a result file records about the excitation: the source as it was asked for (a
        generator's arguments, or the file read), the sample rate (Hz), the duration (s), the
        fingerprint, and under `measured` what the samples hold (`rms_acceleration`, m/s^2,
        over the whole record).

        The recipe's values are never replaced by measured ones, so the description of a
        generated signal rebuilds it exactly (`seatrig.excitation.from_description`).
        """
        return {**self.source, "sample_rate_hz": self.sample_rate, "duration_s": self.duration,
                "fingerprint": self.fingerprint, "measured": {"rms_acceleration": float(np.sqrt(np.mean(self.a ** 2)))}}

    def resampled(self, sample_rate: float) -> "Excitation":
        """The same motion at another rate; the source notes it.

        A generated signal is generated again at the new rate (it is defined in continuous
        time, so this is exact); a recorded one is resampled (polyphase, anti-aliased).
        Resampling each of x, v, a separately leaves them slightly inconsistent (the filter's
        images differ between a signal and its derivative), so prefer records at the rate
        of the simulation.
        """
        from scipy import signal
        if sample_rate == self.sample_rate:
            return self
        from .signals import GENERATORS

        kind = self.source.get("kind")
        if kind in GENERATORS and "segment_s" not in self.source:
            args = {k: v for k, v in self.source.items() if k not in ("kind", "notes")}
            return GENERATORS[kind](**args, sample_rate=sample_rate)
        ratio = Fraction(sample_rate / self.sample_rate).limit_denominator(1000)
        up, down = ratio.numerator, ratio.denominator
        if abs(up / down * self.sample_rate - sample_rate) > 1e-9 * sample_rate:
            raise SeatrigError(f"cannot resample {self.sample_rate:g} Hz to {sample_rate:g} Hz: "
                               "the rates must have a rational ratio (denominator <= 1000)")
        chans = [signal.resample_poly(arr, up, down, padtype="line") for arr in (self.x, self.v, self.a)]
        notes = list(self.source.get("notes", [])) + [f"resampled from {self.sample_rate:g} Hz to {sample_rate:g} Hz"]
        return Excitation(*chans, sample_rate=sample_rate, source={**self.source, "notes": notes})

    def segment(self, start_s: float, duration_s: float) -> "Excitation":
        """A part of the record (for quick runs and renders)."""
        i0 = int(round(start_s * self.sample_rate))
        i1 = i0 + int(round(duration_s * self.sample_rate)) + 1
        if start_s < 0 or i0 >= self.n or i1 > self.n:
            raise SeatrigError(f"segment {start_s:g}+{duration_s:g} s lies outside the excitation (0 to {self.duration:g} s)")
        return Excitation(self.x[i0:i1], self.v[i0:i1], self.a[i0:i1], self.sample_rate,
                          {**self.source, "segment_s": [start_s, duration_s]})

    def to_csv(self, path: str | Path) -> None:
        """Write t, x, v, a as CSV (atomically)."""
        buf = io.StringIO()
        buf.write("t,x,v,a\n")
        np.savetxt(buf, np.column_stack([self.t, self.x, self.v, self.a]), delimiter=",", fmt="%.10g")
        files.write_text(path, buf.getvalue())

