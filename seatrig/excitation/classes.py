"""The standard vertical seat-test inputs: the machine classes of EN ISO 7096:2000 (earth-moving
machinery, EM1-EM9), EN 13490:2001 (industrial trucks, IT1-IT4) and ISO 5007:2003 (agricultural
tractors, AG1-AG3), as reproduced by the HVLab toolbox (the standards themselves were not
available here; later editions, ISO 7096:2020 say, may differ).

Each class is a target acceleration PSD Gs HP(f)^2 LP(f)^2 (squared magnitudes), with HP and LP Butterworth
magnitudes (corner in Hz, number of poles), and an RMS: the record is scaled so that its
unweighted acceleration RMS inside the band 0.89 Hz - f_up (an 8-pole Butterworth high-pass
and low-pass magnitude) is the class's. `seat_test_input` generates a record of a class:
Gaussian noise shaped in the frequency domain (a Fourier series over the record with complex
Gaussian coefficients drawn from a seeded numpy Generator, lines up to 2 f_up), integrated
exactly (V = A/(i w), X = -A/w^2: zero mean, no drift) and faded in and out with the C^2 fade
of `band_limited_noise`, so x, v and a start and end at rest and agree with each other.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import SeatrigError, finite, shown
from .motion import MAX_SAMPLE_RATE_HZ, Excitation

#: Lower corner of the band the class RMS is measured in (Hz), and the poles of its
#: Butterworth high-pass and low-pass (each side).
BAND_LOW_HZ = 0.89
BAND_POLES = 8
#: A class record holds Fourier lines up to this multiple of f_up (the band's upper corner):
#: the target PSD beyond is at most about 1 % of its peak (EM5's one-pole low-pass), and the
#: band filter takes it down by 48 dB more. The sample rate must exceed twice that frequency.
CONTENT_LIMIT_FACTOR = 2.0
#: Least number of periods of BAND_LOW_HZ that must fit between the fades.
MIN_BAND_PERIODS = 10
#: Most samples a class record may hold (about 14 h at 1 kHz).
MAX_SAMPLES = 50_000_000
#: Fade-in and fade-out of a class record (s), as band_limited_noise's default.
DEFAULT_FADE_S = 2.0


@dataclasses.dataclass(frozen=True)
class InputClass:
    """One class of the table: a target acceleration PSD and the RMS inside the band."""

    name: str
    standard: str         #: the standard and edition the values are reproduced from
    hp_hz: float          #: high-pass corner (Hz)
    hp_poles: int
    lp_hz: float          #: low-pass corner (Hz)
    lp_poles: int
    gs: float             #: PSD level Gs, (m/s^2)^2/Hz
    f_up_hz: float        #: upper corner of the band the RMS is measured in (Hz)
    rms: float            #: unweighted RMS in the band 0.89 Hz - f_up (m/s^2)
    same_as: str = ""     #: the other standard's name for the same input ("EM4" for IT3)

    def target_psd(self, f) -> np.ndarray:
        """Gs HP(f)^2 LP(f)^2 (squared magnitudes) in (m/s^2)^2/Hz at `f` (Hz): Butterworth magnitudes."""
        f = np.asarray(f, float)
        return self.gs * butterworth_power(f, self.hp_hz, self.hp_poles, "high") \
            * butterworth_power(f, self.lp_hz, self.lp_poles, "low")

    def band_power(self, f) -> np.ndarray:
        """The squared magnitude B(f)^2 of the band 0.89 Hz - f_up the RMS is measured in (8 poles each side)."""
        return band_power(np.asarray(f, float), self.f_up_hz)

    @property
    def label(self) -> str:
        """'EM6 (EN ISO 7096:2000, as reproduced by HVLab)', with the other name where there is one."""
        other = f" = {self.same_as}" if self.same_as else ""
        return f"{self.name}{other} ({self.standard}, as reproduced by HVLab)"

    @property
    def min_sample_rate(self) -> float:
        """The rate (Hz) a record must exceed: twice its highest Fourier line."""
        return 2 * CONTENT_LIMIT_FACTOR * self.f_up_hz

    def min_duration(self, fade: float = DEFAULT_FADE_S) -> float:
        """Shortest record (s): MIN_BAND_PERIODS periods of the band's lower corner between the fades."""
        return 2 * fade + MIN_BAND_PERIODS / BAND_LOW_HZ

    def row(self) -> dict:
        """The class as a result file records it (SI units)."""
        return {"name": self.name, "same_as": self.same_as or None, "standard": self.standard,
                "highpass_hz": self.hp_hz, "highpass_poles": self.hp_poles, "lowpass_hz": self.lp_hz,
                "lowpass_poles": self.lp_poles, "gs": self.gs, "band_hz": [BAND_LOW_HZ, self.f_up_hz],
                "band_poles": BAND_POLES, "band_rms": self.rms}


def butterworth_power(f: np.ndarray, corner_hz: float, poles: int, kind: str) -> np.ndarray:
    """The squared magnitude H(f)^2 of an analog Butterworth filter with `poles` poles: 1 / (1 + (f/fc)^(2n)) for
    a low-pass, 1 / (1 + (fc/f)^(2n)) for a high-pass (0 at f = 0)."""
    f = np.abs(np.asarray(f, float))
    with np.errstate(divide="ignore", over="ignore"):
        ratio = f / corner_hz if kind == "low" else corner_hz / f
        return 1.0 / (1.0 + ratio ** (2 * poles))


def band_power(f: np.ndarray, f_up_hz: float) -> np.ndarray:
    """The squared magnitude B(f)^2 of the RMS band: 8-pole Butterworth high-pass at 0.89 Hz and low-pass at f_up."""
    return butterworth_power(f, BAND_LOW_HZ, BAND_POLES, "high") * butterworth_power(f, f_up_hz, BAND_POLES, "low")


def _classes() -> dict[str, InputClass]:
    iso7096, en13490, iso5007 = "EN ISO 7096:2000", "EN 13490:2001", "ISO 5007:2003"
    rows = [  # name, standard, HP Hz, poles, LP Hz, poles, Gs, f_up, RMS, same as
        ("EM1", iso7096, 1.5, 4, 2.5, 4, 2.82, 11.22, 1.71, ""),
        ("EM2", iso7096, 1.5, 4, 3.0, 4, 2.72, 11.22, 2.05, ""),
        ("EM3", iso7096, 1.5, 4, 3.0, 4, 1.93, 11.22, 1.73, ""),
        ("EM4", iso7096, 1.5, 4, 3.0, 4, 0.60, 11.22, 0.96, "IT3"),
        ("EM5", iso7096, 1.5, 4, 3.5, 1, 1.11, 17.78, 1.94, ""),
        ("EM6", iso7096, 6.5, 2, 9.0, 2, 0.79, 17.78, 1.65, ""),
        ("EM7", iso7096, 3.0, 8, 3.5, 8, 9.25, 11.22, 2.36, ""),
        ("EM8", iso7096, 3.0, 4, 3.0, 2, 1.45, 17.78, 1.05, "IT2"),
        ("EM9", iso7096, 3.5, 4, 4.0, 2, 2.10, 17.78, 1.63, ""),
        ("IT1", en13490, 4.5, 4, 5.0, 2, 1.66, 17.78, 1.58, ""),
        ("IT2", en13490, 3.0, 4, 3.0, 2, 1.45, 17.78, 1.05, "EM8"),
        ("IT3", en13490, 1.5, 4, 3.0, 4, 0.60, 11.22, 0.96, "EM4"),
        ("IT4", en13490, 1.5, 4, 3.0, 4, 1.64, 17.78, 1.59, ""),
        ("AG1", iso5007, 3.0, 8, 3.5, 8, 9.25, 11.22, 2.26, ""),
        ("AG2", iso5007, 2.1, 8, 2.6, 8, 7.22, 11.22, 1.94, ""),
        ("AG3", iso5007, 1.95, 8, 2.45, 8, 5.85, 11.22, 1.74, ""),
    ]
    return {r[0]: InputClass(*r) for r in rows}


#: Every class by name; an input two standards share (EM4 = IT3, EM8 = IT2) is under both
#: names, each with its own standard and the other name in `same_as`.
CLASSES: dict[str, InputClass] = _classes()


def input_class(name: str) -> InputClass:
    """The class called `name` (case-insensitive); SeatrigError naming the allowed ones."""
    found = CLASSES.get(str(name).strip().upper()) if isinstance(name, str) else None
    if found is None:
        raise SeatrigError(f"unknown seat-test input class {shown(name)}: allowed are {', '.join(CLASSES)}")
    return found


def band_rms(a: np.ndarray, sample_rate: float, f_up_hz: float) -> float:
    """Unweighted RMS (m/s^2) of the acceleration `a` inside the band 0.89 Hz - f_up: the
    record (zero-padded, so the filter's tail is kept) through the band's magnitude B(f),
    its whole energy over the record's samples."""
    a = np.asarray(a, float)
    n = a.size
    m = 1 << math.ceil(math.log2(n + int(math.ceil(60.0 * sample_rate))))  # 60 s: the 0.89 Hz filter's tail
    spectrum = np.fft.rfft(a, m)
    weight = np.full(spectrum.size, 2.0)
    weight[0] = 1.0
    if m % 2 == 0:
        weight[-1] = 1.0
    power = band_power(np.fft.rfftfreq(m, 1.0 / sample_rate), f_up_hz)
    energy = np.sum(weight * power * np.abs(spectrum) ** 2) / m
    return float(np.sqrt(energy / n))


def seat_test_input(name: str, duration: float = 60.0, seed: int = 1, sample_rate: float = 1000.0,
                    fade: float = DEFAULT_FADE_S) -> Excitation:
    """A vertical platform record of the class called `name` (`CLASSES`): `duration` s at
    `sample_rate` Hz, realisation `seed` (a whole number >= 0; another seed, an independent
    record), x (m), v (m/s), a (m/s^2) faded in and out over `fade` s.

    Its band RMS (`band_rms`) is the class's exactly; its PSD follows the class's target
    (the target times the square of the class RMS over the target's own band RMS, 0.99-1.01
    for every class but EM7, whose table RMS is 4.6 % above its PSD's). The motion depends on
    (name, duration, seed, fade) only: any sample rate samples the same one.
    """
    cls = input_class(name)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SeatrigError(f"seed {shown(seed)} is not allowed: must be a whole number >= 0")
    if not (finite(fade) and fade > 0):
        raise SeatrigError(f"fade {shown(fade)} s is not allowed: must be finite and > 0")
    shortest = cls.min_duration(fade)
    if not (finite(duration) and duration >= shortest):
        raise SeatrigError(f"duration {shown(duration)} s is too short for class {cls.name}: its band starts at "
                           f"{BAND_LOW_HZ:g} Hz, so at least {shortest:.1f} s ({MIN_BAND_PERIODS} periods of "
                           f"{BAND_LOW_HZ:g} Hz between the {fade:g} s fades) is needed")
    if not (finite(sample_rate) and cls.min_sample_rate < sample_rate <= MAX_SAMPLE_RATE_HZ):
        raise SeatrigError(f"sample rate {shown(sample_rate)} Hz is not allowed for class {cls.name}: must be above "
                           f"{cls.min_sample_rate:g} Hz (twice its highest frequency, {CONTENT_LIMIT_FACTOR:g} x "
                           f"{cls.f_up_hz:g} Hz) and at most {MAX_SAMPLE_RATE_HZ}")
    n = int(round(duration * sample_rate)) + 1
    if n > MAX_SAMPLES:
        raise SeatrigError(f"{duration:g} s at {sample_rate:g} Hz is {n} samples: at most {MAX_SAMPLES} are allowed")
    t = np.arange(n) / sample_rate
    T = t[-1]
    # One period of a Fourier series over the record: lines k/T up to 2 f_up, each a complex
    # Gaussian coefficient (Gaussian noise) shaped by the target PSD's square root. The draws
    # depend on (duration, seed) only, not on the sample rate.
    k = np.arange(1, math.floor(CONTENT_LIMIT_FACTOR * cls.f_up_hz * T) + 1)
    draws = np.random.default_rng(seed).standard_normal((k.size, 2))
    n_fft = n - 1  # samples per period; the last sample repeats the first
    spectrum = np.zeros(n_fft // 2 + 1, complex)
    spectrum[k] = np.sqrt(cls.target_psd(k / T)) * (draws[:, 0] + 1j * draws[:, 1])
    omega = np.ones(spectrum.size)
    omega[k] = 2 * np.pi * k / T
    periodic = lambda spec: np.append(np.fft.irfft(spec, n_fft), 0.0)
    a, v, x = periodic(spectrum), periodic(spectrum / (1j * omega)), periodic(-spectrum / omega ** 2)
    a[-1], v[-1], x[-1] = a[0], v[0], x[0]
    from .signals import fade_window
    w, dw, ddw = fade_window(t, T, fade)
    x, v, a = w * x, dw * x + w * v, ddw * x + 2 * dw * v + w * a
    scale = cls.rms / band_rms(a, sample_rate, cls.f_up_hz)
    source = {"kind": "seat_test_input", "name": cls.name, "duration": duration, "seed": int(seed), "fade": fade}
    return Excitation(x * scale, v * scale, a * scale, sample_rate, source)


def record_figures(excitation: Excitation, cls: InputClass | None = None) -> dict:
    """What every written record reports: its unweighted acceleration RMS (m/s^2, whole
    record), its band RMS (m/s^2, with a class), the platform's peak-to-peak displacement
    (m), and the largest absolute v (m/s) and a (m/s^2)."""
    figures = {"rms_acceleration": float(np.sqrt(np.mean(excitation.a ** 2))),
               "peak_to_peak_displacement": float(np.ptp(excitation.x)),
               "max_abs_velocity": float(np.max(np.abs(excitation.v))),
               "max_abs_acceleration": float(np.max(np.abs(excitation.a)))}
    if cls is not None:
        figures["band_rms"] = band_rms(excitation.a, excitation.sample_rate, cls.f_up_hz)
    return figures
