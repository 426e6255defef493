"""ISO 2631-1:1997 frequency weightings, weighted RMS and VDV.

Each weighting is defined once, as the standard's analog transfer function
H(s) = H_l H_h H_t H_s (Annex A; docs/model.md §10) in zero-pole-gain form. The analog
frequency response (`frequency_response`) and the digital filter (`digital_filter`, the
bilinear transform of the same zeros and poles, as second-order sections) both come from
that one definition, so the response that is tested is the response that is applied.

The bilinear map compresses the frequency axis towards Nyquist: for the 100 Hz band-limited
curves it stays within ISO 8041-1's tolerance in every band only from about 770 Hz up (at
401 Hz W_d is -21 % at 79.4 Hz and -68 % at 125.9 Hz). Below BILINEAR_MIN_RATE_FACTOR x f2
(1000 Hz for them) a record is therefore interpolated by a whole factor L first, filtered at
L times its rate and taken back at every L-th sample (`WeightingFilter`); at 1000 Hz and
above the bilinear filter is applied as it is.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import numpy as np
# scipy.signal is imported inside the functions that use it: importing it is most of seatrig's
# start-up (about 1.8 s with scipy 1.17), which `seatrig --help` or a refused argument need not pay.

from .errors import SeatrigError

SQRT2 = math.sqrt(2.0)


@dataclasses.dataclass(frozen=True)
class Weighting:
    """Parameters of one weighting curve (frequencies in Hz); None leaves a factor out."""

    name: str
    use: str
    f1: float  # high-pass band limit
    f2: float  # low-pass band limit
    f3: float | None = None  # acceleration-velocity transition zero (None: infinite)
    f4: float | None = None  # acceleration-velocity transition pole
    Q4: float | None = None
    f5: float | None = None  # upward step zero
    Q5: float | None = None
    f6: float | None = None  # upward step pole
    Q6: float | None = None

    def polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerator and denominator of H(s) in descending powers of s."""
        w1, w2 = 2 * np.pi * self.f1, 2 * np.pi * self.f2
        num = np.polymul([1.0, 0.0, 0.0], [w2 ** 2])             # H_l H_h numerators
        den = np.polymul([1.0, SQRT2 * w1, w1 ** 2], [1.0, SQRT2 * w2, w2 ** 2])
        if self.f4 is not None:                                    # H_t
            w4 = 2 * np.pi * self.f4
            num = np.polymul(num, [1.0 / (2 * np.pi * self.f3), 1.0] if self.f3 is not None else [1.0])
            den = np.polymul(den, [1.0 / w4 ** 2, 1.0 / (self.Q4 * w4), 1.0])
        if self.f5 is not None:                                    # H_s
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            num = np.polymul(num, [1.0, w5 / self.Q5, w5 ** 2])
            den = np.polymul(den, [1.0, w6 / self.Q6, w6 ** 2])
        return num, den

    def zpk(self):
        from scipy import signal
        return signal.tf2zpk(*self.polynomials())


#: The weightings of ISO 2631-1 Table 3 / Annex A. W_d and W_k as docs/model.md §10; the others
#: from the standard (the sources checked: tests/data/iso2631_sources.md; docs/rig.md, "The files and the forces").
WEIGHTINGS: dict[str, Weighting] = {w.name: w for w in (
    Weighting("Wd", "x, y seat surface (horizontal)", 0.4, 100.0, 2.0, 2.0, 0.63),
    Weighting("Wk", "z seat surface (vertical)", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    Weighting("Wc", "x seat-back", 0.4, 100.0, 8.0, 8.0, 0.63),
    Weighting("We", "rotational (roll, pitch, yaw)", 0.4, 100.0, 1.0, 1.0, 0.63),
    Weighting("Wj", "vertical head (recumbent)", 0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91),
    Weighting("Wf", "motion sickness (z)", 0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
)}


def weighting(curve: str) -> Weighting:
    try:
        return WEIGHTINGS[curve]
    except KeyError:
        raise SeatrigError(f"unknown weighting {curve!r}: allowed are {', '.join(WEIGHTINGS)}") from None


def curve_label(curve: str) -> str:
    """The weighting `curve`'s name as figures and pages write it: "Wd" is "W_d"."""
    name = weighting(curve).name
    return name[0] + "_" + name[1:]


def frequency_response(curve: str, f) -> np.ndarray:
    """Complex analog response of the weighting `curve` ("Wd", "Wk", ...) at frequencies f (Hz)."""
    from scipy import signal
    f = np.asarray(f, dtype=float)
    z, p, k = weighting(curve).zpk()
    _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * np.atleast_1d(f).ravel())
    return h.reshape(f.shape)


#: The bilinear filter is applied as it is from this multiple of the band limit f2 up (1000 Hz
#: for the 100 Hz curves), where W_d's worst band inside ISO 8041-1's tolerance regions is
#: -12.5 % (125.9 Hz, skirt limit -21 %); it leaves the tolerance below about 7.7 f2.
BILINEAR_MIN_RATE_FACTOR = 10.0
#: The interpolation filter of an oversampled record, as scipy.signal.resample_poly designs
#: it: a Kaiser-windowed (beta 5) linear-phase FIR of 2 x 10 x L + 1 taps at L times the rate;
#: measured for L = 2, 3: within 0.21 % of 1 up to 0.4 times the input rate (160 Hz at 401 Hz,
#: beyond ft4 = 158 Hz), -6 dB at the input's Nyquist, at least 55 dB down from 0.6 times it.
INTERPOLATION_HALF_LENGTH = 10  # input samples each side: the output's delay before it is undone
INTERPOLATION_KAISER_BETA = 5.0


def _check_rate(curve: str, sample_rate: float) -> None:
    if sample_rate <= 4 * weighting(curve).f2 and curve != "Wf":
        # the 100 Hz band limit must sit well below Nyquist for the weighting to be represented
        raise SeatrigError(f"sample rate {sample_rate:g} Hz is too low for {curve}: need > {4 * weighting(curve).f2:g} Hz")


@lru_cache(maxsize=64)
def digital_filter(curve: str, sample_rate: float) -> np.ndarray:
    """Second-order sections of the weighting at `sample_rate` Hz (bilinear transform).

    This is the filter `weighted` applies from BILINEAR_MIN_RATE_FACTOR x f2 up; below it,
    `weighted` applies it at `oversampling_factor` times the rate (`WeightingFilter`).
    """
    from scipy import signal
    _check_rate(curve, sample_rate)
    z, p, k = weighting(curve).zpk()
    zd, pd, kd = signal.bilinear_zpk(z, p, k, sample_rate)
    return signal.zpk2sos(zd, pd, kd)


def oversampling_factor(curve: str, sample_rate: float) -> int:
    """The whole factor L by which a record at `sample_rate` Hz is interpolated before the
    bilinear filter: 1 from BILINEAR_MIN_RATE_FACTOR x f2 up, else the smallest L reaching it."""
    _check_rate(curve, sample_rate)
    return max(1, math.ceil(BILINEAR_MIN_RATE_FACTOR * weighting(curve).f2 / sample_rate))


@lru_cache(maxsize=16)
def _interpolation_phases(factor: int) -> tuple[np.ndarray, ...]:
    """The interpolation FIR (gain `factor`, cut-off at the input's Nyquist) split into its
    `factor` polyphase components: phase p makes the upsampled samples n L + p."""
    from scipy import signal
    taps = signal.firwin(2 * INTERPOLATION_HALF_LENGTH * factor + 1, 1.0 / factor,
                         window=("kaiser", INTERPOLATION_KAISER_BETA)) * factor
    return tuple(taps[p::factor].copy() for p in range(factor))


class WeightingFilter:
    """The weighting `curve` at `sample_rate` Hz applied chunk by chunk from a zero state: the
    filter `weighted` applies to a whole record (`process` returns one output per input).

    With `factor` (`oversampling_factor`) 1 it is the bilinear filter `digital_filter` and
    `delay` is 0. Otherwise each chunk is interpolated by `factor` (the polyphase FIR of
    `_interpolation_phases`), filtered by the bilinear filter at `factor` x `sample_rate` and
    taken back at every `factor`-th sample: a linear time-invariant filter at `sample_rate`
    whose response is the FIR's (flat over the weighting's bands) times the bilinear
    weighting's at the higher rate. The FIR is linear-phase: the output lags the input by
    `delay` = INTERPOLATION_HALF_LENGTH samples, and its first `delay` samples belong to
    times before the record's start.
    """

    def __init__(self, curve: str, sample_rate: float):
        self.factor = oversampling_factor(curve, float(sample_rate))
        self.sos = digital_filter(curve, float(sample_rate) * self.factor)
        self._zi = np.zeros((self.sos.shape[0], 2))
        self._phases = _interpolation_phases(self.factor) if self.factor > 1 else ()
        self._phase_zi = [np.zeros(h.size - 1) for h in self._phases]
        self.delay = INTERPOLATION_HALF_LENGTH if self.factor > 1 else 0

    def process(self, chunk) -> np.ndarray:
        from scipy import signal
        x = np.asarray(chunk, float)
        if self.factor == 1:
            out, self._zi = signal.sosfilt(self.sos, x, zi=self._zi)
            return out
        up = np.empty((x.size, self.factor))
        for p, h in enumerate(self._phases):
            up[:, p], self._phase_zi[p] = signal.lfilter(h, [1.0], x, zi=self._phase_zi[p])
        out, self._zi = signal.sosfilt(self.sos, up.ravel(), zi=self._zi)
        return out[::self.factor]


def weighted(acceleration: np.ndarray, sample_rate: float, curve: str = "Wd") -> np.ndarray:
    """The frequency-weighted acceleration, filtered from a zero state (`WeightingFilter`;
    an oversampled record's interpolation delay is undone, so the output is aligned with
    the input sample for sample)."""
    a = np.asarray(acceleration, float)
    filt = WeightingFilter(curve, float(sample_rate))
    if not filt.delay:
        return filt.process(a)
    return filt.process(np.concatenate([a, np.zeros(filt.delay)]))[filt.delay:]


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def weighted_rms(acceleration: np.ndarray, sample_rate: float, curve: str = "Wd") -> float:
    """Frequency-weighted RMS acceleration a_w (m/s^2) over the whole record."""
    return rms(weighted(acceleration, sample_rate, curve))


def vdv(acceleration: np.ndarray, sample_rate: float, curve: str = "Wd") -> float:
    """Vibration dose value (m/s^1.75): (integral of a_w^4 dt)^(1/4)."""
    return dose(weighted(acceleration, sample_rate, curve), sample_rate)


def dose(weighted_acceleration: np.ndarray, sample_rate: float) -> float:
    """The vibration dose value (m/s^1.75) of an already weighted record a_w(t) sampled at
    `sample_rate` Hz: (sum of a_w^4 / sample_rate)^(1/4), the one home of the VDV formula."""
    return float((np.sum(weighted_acceleration ** 4) / sample_rate) ** 0.25)

