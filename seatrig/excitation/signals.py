"""Generated floor signals, defined analytically (a Fourier series, a sine, a sweep), windowed
by a C^2-smooth fade (docs/model.md §8) and differentiated exactly, so x, v and a start and end
at rest and agree with each other; and the description of one generated again."""

from __future__ import annotations

import math

import numpy as np

from ..errors import SeatrigError, finite, shown
from .classes import seat_test_input
from .motion import DESCRIBED_KEYS, MAX_SAMPLE_RATE_HZ, MIN_DURATION_S, Excitation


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
              "swept_sine": swept_sine, "shock_noise": shock_noise, "seat_test_input": seat_test_input}


def from_description(description: dict) -> Excitation:
    """The generated excitation that `description` (`Excitation.describe()`, as a result file
    records it) describes, generated again: the same samples, the same fingerprint.

    SeatrigError when it is not a generated signal (a record read from a file: read the file),
    or when the signal generated again is not the one described (another fingerprint).
    """
    kind = description.get("kind")
    if kind not in GENERATORS:
        raise SeatrigError(f"excitation kind {kind!r} is not a generated signal ({', '.join(GENERATORS)}): "
                           "it cannot be generated again from its description")
    args = {k: v for k, v in description.items() if k not in ("kind", "notes", "segment_s") + DESCRIBED_KEYS}
    rate = description.get("sample_rate_hz")
    excitation = GENERATORS[kind](**args, **({} if rate is None else {"sample_rate": rate}))
    if description.get("segment_s"):
        excitation = excitation.segment(*description["segment_s"])
    wanted = description.get("fingerprint")
    if wanted is not None and excitation.fingerprint != wanted:
        raise SeatrigError(f"the {kind} excitation generated again from its description has fingerprint "
                           f"{excitation.fingerprint}, not the described {wanted}")
    return excitation
