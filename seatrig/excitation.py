"""Floor excitations: generated signals and CSV files, always as consistent x, v, a.

An `Excitation` holds the floor (rig platform) displacement x (m), velocity v (m/s) and
acceleration a (m/s^2) sampled uniformly at `sample_rate` (Hz). Generated signals are
defined analytically (a Fourier series, a sine, a sweep), windowed by a C^2-smooth fade
(docs/model.md §8), and differentiated exactly with the product rule, so x, v and a start and
end at rest and agree with each other.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy import signal

from . import files
from .errors import SeatrigError, finite, shown

MIN_DURATION_S = 2.0
#: Highest sample rate of a generated excitation, and so of a simulation (Hz): a 60 s run at
#: 100 kHz already holds 6 million samples per channel.
MAX_SAMPLE_RATE_HZ = 100_000
#: Allowed deviation of a CSV's sampling intervals from their median (relative).
UNIFORM_TOLERANCE = 0.01
#: High-pass corner of the band-limited integration of an acceleration-only record (Hz).
INTEGRATION_HIGHPASS_HZ = 0.1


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
        """What a result file records about the excitation."""
        return {**self.source, "sample_rate_hz": self.sample_rate, "duration_s": self.duration,
                "rms_acceleration": float(np.sqrt(np.mean(self.a ** 2))), "fingerprint": self.fingerprint}

    def resampled(self, sample_rate: float) -> "Excitation":
        """The same motion at another rate; the source notes it.

        A generated signal is generated again at the new rate (it is defined in continuous
        time, so this is exact); a recorded one is resampled (polyphase, anti-aliased).
        Resampling each of x, v, a separately leaves them slightly inconsistent (the filter's
        images differ between a signal and its derivative), so prefer records at the rate
        of the simulation.
        """
        if sample_rate == self.sample_rate:
            return self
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


# --- windowing ------------------------------------------------------------------------------

def fade_window(t: np.ndarray, duration: float, fade: float):
    """C^2-smooth fade-in/out w(t) and its first two derivatives.

    w rises from 0 to 1 over `fade` seconds with the quintic smoothstep 10s^3 - 15s^4 + 6s^5
    (zero slope and curvature at both ends) and falls back over the last `fade` seconds.
    """
    w, dw, ddw = np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
    if fade <= 0:
        return w, dw, ddw
    if 2 * fade > duration:
        raise SeatrigError(f"fade {fade:g} s is too long for a {duration:g} s signal (at most half of it)")
    for s, sign in (((t) / fade, 1.0), ((duration - t) / fade, -1.0)):
        m = s < 1.0
        sm = np.clip(s[m], 0.0, 1.0)
        w[m] *= 10 * sm ** 3 - 15 * sm ** 4 + 6 * sm ** 5
        d1 = (30 * sm ** 2 - 60 * sm ** 3 + 30 * sm ** 4) / fade * sign
        d2 = (60 * sm - 180 * sm ** 2 + 120 * sm ** 3) / fade ** 2
        other = np.where(m, 1.0, 0.0)  # the two fades never overlap (2 fade <= duration)
        dw[m] += d1 * other[m]
        ddw[m] += d2 * other[m]
    return w, dw, ddw


def _windowed(t, x, v, a, duration, fade):
    w, dw, ddw = fade_window(t, duration, fade)
    return w * x, dw * x + w * v, ddw * x + 2 * dw * v + w * a


def _time(duration: float, sample_rate: float) -> np.ndarray:
    if not (finite(duration) and duration >= MIN_DURATION_S):
        raise SeatrigError(f"duration {shown(duration)} s is not allowed: must be finite and >= {MIN_DURATION_S:g} s")
    if not (finite(sample_rate) and 10 <= sample_rate <= MAX_SAMPLE_RATE_HZ):
        raise SeatrigError(f"sample rate {shown(sample_rate)} Hz is not allowed: must be in [10, {MAX_SAMPLE_RATE_HZ}]")
    n = int(round(duration * sample_rate)) + 1
    return np.arange(n) / sample_rate


# --- generated signals ----------------------------------------------------------------------

def band_limited_noise(duration: float = 60.0, f_low: float = 0.5, f_high: float = 10.0,
                       rms_acceleration: float = 1.0, seed: int = 2017, sample_rate: float = 1000.0,
                       fade: float = 2.0) -> Excitation:
    """Band-limited white noise (docs/model.md §8): flat acceleration spectrum in [f_low, f_high] Hz,
    random phases from `seed`, a C^2 fade of `fade` s at both ends, scaled to an unweighted
    acceleration RMS of `rms_acceleration` m/s^2 over the whole record."""
    t = _time(duration, sample_rate)
    if not (0 < f_low < f_high < sample_rate / 2):
        raise SeatrigError(f"noise band {f_low:g}-{f_high:g} Hz is not allowed: need 0 < f_low < f_high < {sample_rate / 2:g} Hz")
    if not (finite(rms_acceleration) and rms_acceleration > 0):
        raise SeatrigError(f"rms_acceleration {shown(rms_acceleration)} m/s^2 must be finite and > 0")
    # One period of a Fourier series over the record, T = duration: lines k/T in the band with
    # equal acceleration amplitude and random phases. The continuous signal depends only on
    # (duration, band, seed), not on the sample rate, so any rate samples the same motion.
    T = t[-1]
    k = np.arange(max(1, math.ceil(f_low * T)), math.floor(f_high * T) + 1)
    phase = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, k.size)
    n_fft = t.size - 1  # samples per period; the last sample repeats the first
    spectrum = np.zeros(n_fft // 2 + 1, complex)
    spectrum[k] = np.exp(1j * phase)
    omega = np.ones(spectrum.size)
    omega[k] = 2 * np.pi * k / T
    periodic = lambda spec: np.append(np.fft.irfft(spec, n_fft), 0.0)
    a, v, x = (periodic(spectrum), periodic(spectrum / (1j * omega)), periodic(-spectrum / omega ** 2))
    a[-1], v[-1], x[-1] = a[0], v[0], x[0]
    x, v, a = _windowed(t, x, v, a, t[-1], fade)
    # RMS of the continuous signal (trapezoid rule: spectrally accurate for this smooth,
    # end-faded signal), so every sample rate gets the same scale.
    scale = rms_acceleration / np.sqrt(np.trapezoid(a ** 2, dx=1.0 / sample_rate) / T)
    source = _recipe("band_limited_noise", duration=duration, f_low=f_low, f_high=f_high,
                     rms_acceleration=rms_acceleration, seed=seed, fade=fade)
    return Excitation(x * scale, v * scale, a * scale, sample_rate, source)


def sine(frequency: float, amplitude: float, duration: float, sample_rate: float = 1000.0,
         fade: float = 0.0) -> Excitation:
    """Displacement sine x = amplitude sin(2 pi f t) (m), optionally faded in and out."""
    t = _time(duration, sample_rate)
    _check_positive(frequency=frequency, amplitude=amplitude)
    om = 2 * np.pi * frequency
    x, v, a = amplitude * np.sin(om * t), amplitude * om * np.cos(om * t), -amplitude * om ** 2 * np.sin(om * t)
    x, v, a = _windowed(t, x, v, a, t[-1], fade)
    return Excitation(x, v, a, sample_rate, _recipe("sine", frequency=frequency, amplitude=amplitude,
                                                    duration=duration, fade=fade))


def triangle(frequency: float, amplitude: float, duration: float, sample_rate: float = 1000.0,
             corner: float = 0.02, fade: float = 0.0) -> Excitation:
    """Displacement triangle wave of `amplitude` (m), starting at 0 and going up.

    The velocity is a square wave whose reversals are raised-cosine ramps lasting `corner`
    of a period (a real actuator cannot reverse instantly), so the acceleration stays
    finite; x, v and a are in closed form and the peaks reach exactly +/- amplitude.
    """
    t = _time(duration, sample_rate)
    _check_positive(frequency=frequency, amplitude=amplitude)
    if not 0 < corner < 0.5:
        raise SeatrigError(f"triangle corner fraction {shown(corner)} must be in (0, 0.5)")
    period = 1.0 / frequency
    tau = corner * period
    speed = amplitude / (period / 4 - tau * (0.5 - 1 / np.pi))
    ph = np.mod(t, period)

    def reversal(center):
        """+1 before, -1 after a reversal centred at `center`: value, derivative, integral."""
        lo, hi = center - tau / 2, center + tau / 2
        s = np.clip((ph - lo) / tau, 0.0, 1.0)
        value = np.cos(np.pi * s)
        slope = -np.pi / tau * np.sin(np.pi * s)
        integral = np.minimum(ph, lo) + tau / np.pi * np.sin(np.pi * s) - np.maximum(ph - hi, 0.0)
        return value, slope, integral

    r1, d1, i1 = reversal(period / 4)
    r2, d2, i2 = reversal(3 * period / 4)
    # v / speed = r1 - r2 + 1: +1 rising, -1 falling; its integral over a period is zero.
    v = speed * (r1 - r2 + 1.0)
    a = speed * (d1 - d2)
    x = speed * (i1 - i2 + ph)
    x, v, a = _windowed(t, x, v, a, t[-1], fade)
    return Excitation(x, v, a, sample_rate, _recipe("triangle", frequency=frequency, amplitude=amplitude,
                                                    duration=duration, corner=corner, fade=fade))


def swept_sine(f_start: float, f_end: float, acceleration_amplitude: float, duration: float,
               sample_rate: float = 1000.0, fade: float = 2.0) -> Excitation:
    """Exponential sine sweep from f_start to f_end Hz with a constant acceleration amplitude
    (m/s^2), so the displacement amplitude falls as 1/f^2; x, v, a in closed form."""
    t = _time(duration, sample_rate)
    _check_positive(f_start=f_start, f_end=f_end, acceleration_amplitude=acceleration_amplitude)
    T = t[-1]
    k = math.log(f_end / f_start) / T
    f = f_start * np.exp(k * t)
    if abs(k) < 1e-12:
        phi = 2 * np.pi * f_start * t
    else:
        phi = 2 * np.pi * f_start / k * (np.exp(k * t) - 1)
    dphi, ddphi = 2 * np.pi * f, 2 * np.pi * f * k
    X = acceleration_amplitude / dphi ** 2
    dX, ddX = -2 * k * X, 4 * k * k * X
    s, c = np.sin(phi), np.cos(phi)
    x = X * s
    v = dX * s + X * c * dphi
    a = ddX * s + 2 * dX * c * dphi + X * (-s * dphi ** 2 + c * ddphi)
    x, v, a = _windowed(t, x, v, a, T, fade)
    return Excitation(x, v, a, sample_rate, _recipe("swept_sine", f_start=f_start, f_end=f_end,
                                                    acceleration_amplitude=acceleration_amplitude,
                                                    duration=duration, fade=fade))


def shock_noise(duration: float = 60.0, f_low: float = 0.5, f_high: float = 10.0, rms_acceleration: float = 1.0,
                seed: int = 2017, pulse_amplitude: float = 5.0, pulse_duration: float = 0.1,
                pulse_rate: float = 0.1, sample_rate: float = 1000.0, fade: float = 2.0) -> Excitation:
    """A floor with shocks: `band_limited_noise` (same arguments, same samples) plus half-sine
    acceleration pulses of `pulse_amplitude` m/s^2 lasting `pulse_duration` s, `pulse_rate`
    per second on average.

    The pulses lie inside the un-faded part of the record, one in each of equal slots at a
    position drawn from `seed`, their signs alternating (fore, aft, ...). A half-sine
    acceleration pulse alone changes the floor's velocity by 2 A D / pi for good; so that the
    floor stays put, the pulse train's spectrum below `f_low` is removed (as the noise has
    none there) and x, v follow from the remaining spectrum exactly (V = A/(i w), X = -A/w^2).
    That takes the velocity change back over about 1 / (2 pi f_low) s, a slow tail of small
    acceleration, and lowers each pulse's peak by about 4 f_low D / pi of `pulse_amplitude`
    (6 % for 0.1 s pulses and f_low = 0.5 Hz).
    `rms_acceleration` is the noise's RMS alone. The same C^2 fade as the noise ends both
    at rest.
    """
    noise = band_limited_noise(duration=duration, f_low=f_low, f_high=f_high, rms_acceleration=rms_acceleration,
                               seed=seed, sample_rate=sample_rate, fade=fade)
    _check_positive(pulse_amplitude=pulse_amplitude, pulse_duration=pulse_duration, pulse_rate=pulse_rate)
    t = noise.t
    T = t[-1]
    span = T - 2 * fade
    count = int(round(pulse_rate * span))
    if pulse_duration < 4.0 / sample_rate:
        raise SeatrigError(f"pulse_duration {pulse_duration:g} s is too short for {sample_rate:g} Hz: "
                           f"at least 4 samples ({4.0 / sample_rate:g} s) are needed")
    if span <= 2 * pulse_duration:
        raise SeatrigError(f"duration {duration:g} s leaves {max(span, 0):g} s between the {fade:g} s fades: "
                           f"too short for {pulse_duration:g} s pulses (need a duration above "
                           f"{2 * fade + 2 * pulse_duration:g} s)")
    if count < 1 or span / count < 2 * pulse_duration:
        raise SeatrigError(f"pulse_rate {pulse_rate:g}/s with {pulse_duration:g} s pulses does not fit the "
                           f"{span:g} s between the fades: need 1 to {span / (2 * pulse_duration):.0f} pulses "
                           f"(rate in [{1 / span:.3g}, {1 / (2 * pulse_duration):.3g}]/s)")
    slot = span / count
    offsets = np.random.default_rng([seed, 1]).uniform(0.0, slot - pulse_duration, count)
    starts = fade + slot * np.arange(count) + offsets
    a_p = np.zeros_like(t)
    for i, t0 in enumerate(starts):
        inside = (t >= t0) & (t <= t0 + pulse_duration)
        a_p[inside] += (-1) ** i * pulse_amplitude * np.sin(np.pi * (t[inside] - t0) / pulse_duration)
    # one period of T, as the noise: the last sample repeats the first (both 0 here)
    n_fft = t.size - 1
    spectrum = np.fft.rfft(a_p[:n_fft])
    k = np.arange(spectrum.size)
    keep = k >= max(1, math.ceil(f_low * T))
    omega = np.where(keep, 2 * np.pi * k / T, 1.0)
    spectrum = np.where(keep, spectrum, 0.0)
    periodic = lambda spec: np.append(np.fft.irfft(spec, n_fft), 0.0)
    a, v, x = periodic(spectrum), periodic(spectrum / (1j * omega)), periodic(-spectrum / omega ** 2)
    a[-1], v[-1], x[-1] = a[0], v[0], x[0]
    x, v, a = _windowed(t, x, v, a, T, fade)
    source = _recipe("shock_noise", duration=duration, f_low=f_low, f_high=f_high, rms_acceleration=rms_acceleration,
                     seed=seed, pulse_amplitude=pulse_amplitude, pulse_duration=pulse_duration,
                     pulse_rate=pulse_rate, fade=fade)
    return Excitation(noise.x + x, noise.v + v, noise.a + a, sample_rate, source)


def _recipe(kind: str, **arguments) -> dict:
    """The source of a generated signal: its generator and the exact arguments."""
    return {"kind": kind, **arguments}


def _check_positive(**values):
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and finite(value) and value > 0):
            raise SeatrigError(f"{name} = {shown(value)} is not allowed: must be finite and > 0")


def default_excitation(sample_rate: float = 1000.0) -> Excitation:
    """The paper's default: 60 s of 0.5-10 Hz noise at 1 m/s^2 RMS, fixed seed (docs/model.md §8)."""
    return band_limited_noise(sample_rate=sample_rate)


GENERATORS = {"band_limited_noise": band_limited_noise, "sine": sine, "triangle": triangle,
              "swept_sine": swept_sine, "shock_noise": shock_noise}


# --- CSV ---------------------------------------------------------------------------------

#: Standard gravity (m/s^2), for accelerations given in g.
STANDARD_GRAVITY = 9.80665


@dataclasses.dataclass(frozen=True)
class Quantities:
    """What a kind of CSV record holds, for `read_record`: the quantities by their header name
    (t first), the units each may be given in with their factor to SI (the SI unit first), the
    physically possible magnitudes (SI; larger values are unit or logger faults), and the texts
    the reader's messages use.

    `record` names the kind ("floor record"); `header_hint` says what the header row holds,
    `empty_hint` and `plain_header` what a plain file's header looks like; `columns_hint` and
    `units_hint` are the --columns and --units examples. `require_all`: every quantity is needed (else t and at least one).
    `min_duration_s`: the shortest record allowed (None: any with a sampling interval).
    """

    record: str
    units: dict
    max_abs_si: dict
    header_hint: str
    empty_hint: str
    plain_header: str
    columns_hint: str
    units_hint: str
    require_all: bool = False
    min_duration_s: float | None = None

    @property
    def names(self) -> tuple:
        return tuple(self.units)

    def si_unit(self, quantity: str) -> str:
        return next(iter(self.units[quantity]))


#: A floor record: t and any of x, v, a. Physically possible magnitudes (checked after the
#: unit): the record is the vibration of a vehicle floor or a rig platform. 1000 m/s^2 (about
#: 100 g) is above any whole-body shock a seat is exposed to (whole-body accelerometers span
#: about +/-50 g); 10 m and 20 m/s are far past any rig's stroke and any floor's vibration
#: displacement and velocity (a band-limited record at 30 m/s^2 RMS reaches about 1.2 m and
#: 8 m/s). Larger values are unit or logger faults, or overflowed numbers.
FLOOR_RECORD = Quantities(
    record="floor record",
    units={
        "t": {"s": 1.0, "ms": 1e-3},
        "x": {"m": 1.0, "mm": 1e-3},
        "v": {"m/s": 1.0, "mm/s": 1e-3},
        "a": {"m/s^2": 1.0, "m/s²": 1.0, "m/s2": 1.0, "mm/s^2": 1e-3, "mm/s²": 1e-3, "mm/s2": 1e-3,
              "g": STANDARD_GRAVITY},
    },
    max_abs_si={"x": 10.0, "v": 20.0, "a": 1000.0},
    header_hint="t and any of x (m), v (m/s), a (m/s^2)",
    empty_hint="t and any of x, v, a",
    plain_header="t,x,v,a",
    columns_hint="t=NAME,a=NAME",
    units_hint="a=g",
    min_duration_s=MIN_DURATION_S,
)
#: A laboratory record of the suspension (seatrig.identification.records): t, the imposed
#: deflection u and the measured force F, all needed. Physically possible magnitudes: a
#: fore-aft seat suspension travels some tens of mm (docs/model.md: buffer from 8 mm) and a
#: seat test rig's actuator strokes are well under 1 m, so |u| <= 1 m; its forces are hundreds
#: of N, a few kN hard on the end-stop buffer, and seat rigs' load cells span up to some tens
#: of kN, so |F| <= 100 kN. Larger values are unit faults (mm or kN read as m or N) or
#: overflowed numbers.
LAB_RECORD = Quantities(
    record="laboratory record",
    units={"t": {"s": 1.0, "ms": 1e-3}, "u": {"m": 1.0, "mm": 1e-3}, "F": {"N": 1.0, "kN": 1e3}},
    max_abs_si={"u": 1.0, "F": 1e5},
    header_hint="t (s), u (m), F (N)",
    empty_hint="t,u,F",
    plain_header="t,u,F",
    columns_hint="t=NAME,u=NAME,F=NAME",
    units_hint="u=mm,F=kN",
    require_all=True,
)
#: The floor record's tables, under their names of before the `Quantities` tables.
MAX_ABS_SI = FLOOR_RECORD.max_abs_si
UNITS = FLOOR_RECORD.units
QUANTITIES = FLOOR_RECORD.names
#: Rows searched for the header below a logger's preamble (preambles are a few lines).
MAX_PREAMBLE_ROWS = 200


@dataclasses.dataclass(frozen=True, eq=False)
class CsvRecord:
    """The columns of a CSV file that were asked for, in SI units, uniformly sampled.

    `values` maps the quantities read ("x", "v", "a" of a floor record, "u", "F" of a
    laboratory record: those present) to arrays; `t_start` is the file's first
    time (s); `taken` is the one line saying what was read (columns, units, rate).
    """

    path: Path
    values: dict
    sample_rate: float
    t_start: float
    n: int
    taken: str
    notes: tuple = ()
    #: the file's times (s), as read
    t: np.ndarray | None = None
    #: the text of the file's '#' comment lines, '#' and surrounding blanks removed
    comments: tuple = ()

    @property
    def duration(self) -> float:
        return (self.n - 1) / self.sample_rate

    @property
    def t_end(self) -> float:
        return self.t_start + self.duration


def parse_column_choice(text: str | None, quantities: Quantities = FLOOR_RECORD, option: str = "--columns") -> dict:
    """`t=NAME,a=NAME` (the --columns option, or `option` in its messages) as {"t": "NAME", "a": "NAME"}."""
    return _pairs(text, option, quantities,
                  f"{quantities.columns_hint} (quantities {', '.join(quantities.names)}; names as in the header row)")


def parse_unit_choice(text: str | None, quantities: Quantities = FLOOR_RECORD, option: str = "--units") -> dict:
    """`a=g,t=ms` (the --units option, or `option` in its messages) as {"a": "g", "t": "ms"},
    each unit checked."""
    pairs = _pairs(text, option, quantities, f"{quantities.units_hint} (quantities {', '.join(quantities.names)})")
    for q, unit in pairs.items():
        _unit_factor(q, unit, option, quantities)
    return pairs


def _pairs(text, option, quantities, allowed) -> dict:
    by_lower = {q.lower(): q for q in quantities.names}  # "f=kN" means F
    out = {}
    for part in (text or "").split(","):
        if not part.strip():
            continue
        q, sep, name = part.partition("=")
        q, name = by_lower.get(q.strip().lower()), name.strip()
        if not sep or q is None or not name:
            raise SeatrigError(f"{option} {part.strip()!r} is not understood: write {allowed}")
        if q in out:
            raise SeatrigError(f"{option} names {q!r} twice")
        out[q] = name
    return out


def _unit_factor(quantity: str, unit: str, where: str, quantities: Quantities = FLOOR_RECORD) -> float:
    key = unit.strip().replace(" ", "")
    key = {"m/s**2": "m/s^2", "m/s/s": "m/s^2", "mm/s**2": "mm/s^2"}.get(key, key)
    factors = quantities.units[quantity]
    for name, factor in factors.items():
        if key == name or (name != "g" and key.lower() == name.lower()) or (name == "g" and key in ("g", "G")):
            return factor
    raise SeatrigError(f"{where}: unit {unit!r} is not allowed for {quantity}: use one of {', '.join(factors)}")


def _split_name_unit(cell: str) -> tuple[str, str | None]:
    """'Acc X [g]' -> ('Acc X', 'g'); 'a (m/s^2)' -> ('a', 'm/s^2'); 'a' -> ('a', None)."""
    cell = cell.strip()
    for lo, hi in (("[", "]"), ("(", ")")):
        if cell.endswith(hi) and lo in cell:
            i = cell.rindex(lo)
            return cell[:i].strip(), cell[i + 1:-1].strip()
    return cell, None


def _is_number(text: str, decimal_comma: bool) -> bool:
    try:
        float(text.strip().replace(",", ".") if decimal_comma else text)
        return True
    except ValueError:
        return False


def _find_header(lines: list[str]):
    """(index of the header row, delimiter, decimal comma?): the first row followed by a row
    of numbers with as many fields; rows above it are a logger's preamble. (Failing that, the
    first followed by a row of numbers with more fields: decimal commas in a ','-separated
    file, which `read_record` then refuses naming the row.)"""
    candidates = lines[:min(len(lines) - 1, MAX_PREAMBLE_ROWS + 1)]
    for same_count in (True, False):
        for i, line in enumerate(candidates):
            delimiter = max((",", ";", "\t"), key=line.count)
            if line.count(delimiter) == 0:
                continue
            head = _fields(next(csv.reader([line], delimiter=delimiter)))
            data = _fields(next(csv.reader([lines[i + 1]], delimiter=delimiter)))
            # a ';' file with commas in its first data rows writes decimal commas (0 may have none)
            decimal_comma = delimiter == ";" and any("," in ln for ln in lines[i + 1:i + 51])
            fits = len(data) == len(head) if same_count else len(data) > len(head)
            if (fits and all(_is_number(d, decimal_comma) for d in data if d.strip())
                    and not all(_is_number(h, decimal_comma) for h in head if h.strip())):
                return i, delimiter, _decimal_comma(delimiter, lines[i + 1:])
    # no preamble recognised: the first row is the header (the errors below name what is wrong)
    delimiter = max((",", ";", "\t"), key=lambda d: lines[0].count(d))
    return 0, delimiter, _decimal_comma(delimiter, lines[1:])


def _fields(row: list[str]) -> list[str]:
    """`row` without its trailing empty fields (a logger ending each line with the separator)."""
    end = len(row)
    while end and not row[end - 1].strip():
        end -= 1
    return row[:end]


def _decimal_comma(delimiter: str, data_lines: list[str]) -> bool:
    """Whether a file writes decimal commas: it is ';'-separated and has a comma in a data row
    (anywhere: its first rows may be whole numbers, 0 has no comma)."""
    return delimiter == ";" and any("," in ln for ln in data_lines)


def check_finite(where: str, arrays: dict) -> None:
    """SeatrigError naming `where` and the data row of the first NaN or infinite value."""
    for q, arr in arrays.items():
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise SeatrigError(f"{where}, data row {bad[0] + 1}: {q} is {arr[bad[0]]} (NaN or infinite values are not allowed)")


def check_magnitudes(where: str, arrays: dict, quantities: Quantities) -> None:
    """SeatrigError naming `where`, the data row and the bound of the first value (SI) beyond
    the table's physically possible magnitudes."""
    for q, arr in arrays.items():
        if q in quantities.max_abs_si:
            bound = quantities.max_abs_si[q]
            big = np.flatnonzero(np.abs(arr) > bound)
            if big.size:
                unit = quantities.si_unit(q)
                raise SeatrigError(f"{where}, data row {big[0] + 1}: {q} = {arr[big[0]]:.6g} {unit} is not physically "
                                   f"possible for a {quantities.record}: |{q}| <= {bound:g} {unit} is allowed (check the units)")


def check_uniform_time(where: str, t: np.ndarray) -> float:
    """The typical sampling interval (s) of times `t` (at least 2), after checking that they
    increase, each interval within UNIFORM_TOLERANCE of the median (SeatrigError naming `where`
    and the data row otherwise)."""
    if t.size < 2:
        raise SeatrigError(f"{where} has {t.size} data row{'s' if t.size != 1 else ''}: "
                           "at least 2 are needed for a sampling interval")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise SeatrigError(f"{where}: time is not increasing at data row {i + 2} "
                           f"(t = {t[i]:g} then {t[i + 1]:g}); times must increase uniformly")
    step = float(np.median(dt))
    worst = int(np.argmax(np.abs(dt - step)))
    if abs(dt[worst] - step) > UNIFORM_TOLERANCE * step:
        raise SeatrigError(f"{where}: sampling is not uniform (interval {dt[worst]:g} s at data row "
                           f"{worst + 2}, typical {step:g} s); resample the record to a constant rate first")
    return step


def read_record(path: str | Path, columns: dict | None = None, units: dict | None = None,
                wanted: tuple = ("x", "v", "a"), what: str = "excitation file",
                quantities: Quantities = FLOOR_RECORD) -> CsvRecord:
    """Read t and any of `wanted` from a CSV file, in SI units (see `load_csv` for the formats).

    `quantities` is what the kind of record holds (FLOOR_RECORD: t, x, v, a; LAB_RECORD: t, u,
    F): names, units, magnitude bounds. `columns` picks columns by header name ({"t": "Time",
    "a": "Acc X"}; a name may carry its unit as in the header, "Acc X [g]"); otherwise the
    columns named as the quantities (with or without a unit, in any case) are used. Units come
    from `units` ({"a": "g"}), else from the header ("[g]", "(m/s^2)"), else SI. Lines starting
    with '#' are comments (kept in the result's `comments`, '#' removed); rows of a preamble
    above the header are skipped; with a semicolon separator, decimal commas are read as such.
    Magnitudes beyond the table's bounds are refused (the row and the bound are named): they
    are unit or logger faults.
    """
    path = Path(path)
    columns, units = dict(columns or {}), dict(units or {})
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SeatrigError(f"{what} {path} does not exist") from None
    except OSError as exc:
        raise SeatrigError(f"{what} {path} cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SeatrigError(f"{what} {path} is not UTF-8 text (byte {exc.start}): "
                           f"save it as a plain CSV with a header row {quantities.plain_header}") from None
    comments = tuple(ln.lstrip()[1:].strip() for ln in text.splitlines() if ln.lstrip().startswith("#"))
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise SeatrigError(f"{what} {path} is empty: expected a header row with {quantities.empty_hint}")
    skipped, delimiter, decimal_comma = _find_header(lines)
    cells = [h.strip() for h in next(csv.reader([lines[skipped]], delimiter=delimiter))]
    split = [_split_name_unit(h) for h in cells]
    names = [n.lower() for n, _ in split]

    def find(q):
        if q in columns:
            want = columns[q].strip()
            for j, cell in enumerate(cells):
                if cell == want or split[j][0] == want:
                    return j
            lowered = [j for j, cell in enumerate(cells) if cell.lower() == want.lower() or names[j] == want.lower()]
            if lowered:
                return lowered[0]
            raise SeatrigError(f"{what} {path} has no column {want!r} (asked for by --columns {q}={want}): "
                               f"its header row is {cells[:8]}")
        hits = [j for j, n in enumerate(names) if n == q.lower()]
        if len(hits) > 1:
            raise SeatrigError(f"{what} {path} has the column {q!r} more than once")
        return hits[0] if hits else None

    cols = {q: j for q in ("t",) + tuple(wanted) if (j := find(q)) is not None}
    missing = [q for q in ("t",) + tuple(wanted) if q not in cols] if quantities.require_all else []
    if "t" not in cols or missing:
        q = "t" if "t" not in cols else missing[0]
        raise SeatrigError(f"{what} {path} has no {q!r} column in its header {[c.lower() for c in cells[:6]]}: "
                           f"expected a header row with {quantities.header_hint}, "
                           f"or name the columns with --columns {quantities.columns_hint}")
    given = [q for q in wanted if q in cols]
    if not given:
        allowed = ", ".join(f"{q} ({quantities.si_unit(q)})" for q in wanted)
        raise SeatrigError(f"{what} {path} has a 't' column but none of {allowed}"
                           + (" (or name it with --columns a=NAME)" if "a" in wanted else ""))
    factor, unit_text = {}, {}
    for q, j in cols.items():
        unit, origin = units.get(q), "--units"
        if unit is None:
            unit, origin = split[j][1], "header"
        if unit is None:
            unit, origin = quantities.si_unit(q), "SI default"
        factor[q] = _unit_factor(q, unit, f"{what} {path}, column {cells[j]!r}", quantities)
        unit_text[q] = f"{unit} ({origin})" if origin != "SI default" else unit
    values = {q: [] for q in cols}
    for rowno, row in enumerate(csv.reader(lines[skipped + 1:], delimiter=delimiter), start=1):
        if len(_fields(row)) > len(_fields(cells)):
            # dropping the extra fields would read 0,123 as 0: a silently wrong record
            text = delimiter.join(row)
            text = text if len(text) <= 40 else text[:37] + "..."
            decimal_commas = delimiter == "," and not any("." in field for field in row)
            why = (f"decimal commas with ',' as the separator? {text!r} is read as {len(_fields(row))} fields: "
                   "write decimal points, or separate the fields with ';'" if decimal_commas else
                   "each row needs one field per header column")
            raise SeatrigError(f"{what} {path}, data row {rowno}: {len(_fields(row))} fields, but the header row has "
                               f"{len(_fields(cells))} ({why})")
        for q, j in cols.items():
            try:
                cell = row[j]
            except IndexError:
                raise SeatrigError(f"{what} {path}, data row {rowno}: missing value for {q!r}") from None
            try:
                values[q].append(float(cell.strip().replace(",", ".") if decimal_comma else cell))
            except ValueError:
                hint = " (a decimal comma needs ';' as the separator)" \
                    if "," in cell and not decimal_comma and delimiter != ";" else ""
                raise SeatrigError(f"{what} {path}, data row {rowno}: {q} = {cell!r} is not a number{hint}") from None
    arrays = {q: np.asarray(v, dtype=float) * factor[q] for q, v in values.items()}
    for q, arr in arrays.items():
        check_finite(f"{what} {path}", {q: arr})
        check_magnitudes(f"{what} {path}", {q: arr}, quantities)
    t = arrays["t"]
    if quantities.min_duration_s is not None and t.size < 3:
        raise SeatrigError(f"{what} {path} has {t.size} data rows: at least {quantities.min_duration_s:g} s of samples are needed")
    check_uniform_time(f"{what} {path}", t)
    # the mean interval, not the median: clock jitter averages out of it, so a jittered
    # 200 Hz log reads as 200 Hz (and can be resampled), not as 200.001 Hz
    rate = (t.size - 1) / (t[-1] - t[0])
    if abs(rate - round(rate)) < 1e-4 * rate:
        rate = float(round(rate))
    duration = t[-1] - t[0]
    if quantities.min_duration_s is not None and duration < quantities.min_duration_s:
        raise SeatrigError(f"{what} {path} is {duration:.3g} s long: at least {quantities.min_duration_s:g} s is needed")
    notes = []
    ignored = [c for j, c in enumerate(cells) if j not in cols.values()]
    if ignored:
        lowered = {q.lower() for q in quantities.names}
        notes.append(f"ignored columns: {', '.join(c.lower() if c.lower() in lowered else c for c in ignored)}")
    style = []
    if skipped:
        style.append(f"{skipped} preamble row{'s' if skipped > 1 else ''} skipped")
    if delimiter != ",":
        style.append({";": "';'", "\t": "tab"}[delimiter] + "-separated" + (", decimal commas" if decimal_comma else ""))
    taken = (f"read {path.name}: " + ", ".join(f"{q} = {cells[j]!r} in {unit_text[q]}" for q, j in cols.items())
             + f"; {t.size} rows at {rate:g} Hz, {duration:g} s" + (f" ({'; '.join(style)})" if style else ""))
    return CsvRecord(path=path, values={q: arrays[q] for q in given}, sample_rate=rate, t_start=float(t[0]),
                     n=int(t.size), taken=taken, notes=tuple(notes), t=t, comments=comments)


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
