"""Vibration-isolation criteria (docs/model.md §9): TFE, the VDV ratio, suspension travel, spectra.

Pure functions over the recorded time histories; the simulation computes them once,
vectorised, after the stepping loop.
"""

from __future__ import annotations

import numpy as np
# scipy.signal is imported inside the functions that use it: importing it is most of seatrig's
# start-up (about 1.8 s with scipy 1.17), which `seatrig --help` or a refused argument need not pay.

from . import iso2631
from .errors import SeatrigError

#: Welch segment length (s): 0.12 Hz resolution at 1 kHz, ~14 averages over 60 s with 50 % overlap.
WELCH_SEGMENT_S = 8.192


def transmissibility_factor(seat_acceleration, floor_acceleration, sample_rate: float, curve: str = "Wd") -> float:
    """TFE = RMS(W q1'') / RMS(W qs''), both filtered by the same weighting from a zero state."""
    return tfe_from(iso2631.weighted_rms(seat_acceleration, sample_rate, curve),
                    iso2631.weighted_rms(floor_acceleration, sample_rate, curve))


def tfe_from(seat_weighted_rms: float, floor_weighted_rms: float) -> float:
    """TFE from the seat's and the floor's weighted RMS accelerations (m/s^2): their ratio."""
    if not floor_weighted_rms > 0:
        raise SeatrigError("the floor's W_d-weighted acceleration is zero: TFE is undefined for this excitation")
    return seat_weighted_rms / floor_weighted_rms


def vdv_ratio(seat_acceleration, floor_acceleration, sample_rate: float, curve: str = "Wd") -> float:
    """The VDV criterion (the optimiser's `--criterion vdv`): VDV(W q1'') / VDV(W qs''), both
    filtered by the same weighting from a zero state (the counterpart of TFE)."""
    return vdv_ratio_from(iso2631.vdv(seat_acceleration, sample_rate, curve),
                          iso2631.vdv(floor_acceleration, sample_rate, curve))


def vdv_ratio_from(seat_vdv: float, floor_vdv: float) -> float:
    """The VDV ratio from the seat's and the floor's weighted VDVs (m/s^1.75): their ratio."""
    if not floor_vdv > 0:
        raise SeatrigError("the floor's W_d-weighted VDV is zero: the VDV ratio is undefined for this excitation")
    return seat_vdv / floor_vdv


def suspension_travel(deflection) -> float:
    """s_tx = max u - min u over the whole record (m)."""
    u = np.asarray(deflection)
    return float(u.max() - u.min())


def _nperseg(n: int, sample_rate: float) -> int:
    return int(min(n, 2 ** round(np.log2(WELCH_SEGMENT_S * sample_rate))))


def psd(x, sample_rate: float):
    """One-sided Welch PSD (Hann, 50 % overlap): (f in Hz, PSD in unit^2/Hz)."""
    from scipy import signal
    x = np.asarray(x, float)
    return signal.welch(x, fs=sample_rate, nperseg=_nperseg(x.size, sample_rate))


def transmissibility(floor_acceleration, seat_acceleration, sample_rate: float, nperseg: int | None = None):
    """H1 estimate of the seat/floor transmissibility: (f, H1 = P_fs / P_ff complex, coherence);
    Welch segments of `nperseg` samples (default: WELCH_SEGMENT_S, or the record if shorter)."""
    from scipy import signal
    x, y = np.asarray(floor_acceleration, float), np.asarray(seat_acceleration, float)
    nper = nperseg or _nperseg(x.size, sample_rate)
    f, pxx = signal.welch(x, fs=sample_rate, nperseg=nper)
    _, pxy = signal.csd(x, y, fs=sample_rate, nperseg=nper)
    _, coh = signal.coherence(x, y, fs=sample_rate, nperseg=nper)
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = np.where(pxx > 0, pxy / pxx, np.nan)
    return f, h1, coh
