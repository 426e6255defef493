"""ISO 2631-1 weightings against the standard's tables and the digital filters against
the analog responses. Table sources: tests/data/iso2631_sources.md."""

import numpy as np
import pytest
from scipy import signal

from seatrig import SeatrigError, iso2631

BANDS = [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80]
# ISO 2631-1:1997 Tables 3 and 4, factor x 1000 at the nominal band centres, as the public
# transcriptions print them (tests/data/iso2631_sources.md). Each cell equals the standard's
# filter at the nominal frequency rounded to the printed digits (at most 0.39 % away), except
# the two DISPUTED cells below.
TABLE = {
    "Wk": [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132],
    "Wd": [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 212, 161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1],
    "Wc": [843, 929, 972, 991, 1000, 1007, 1012, 1017, 1022, 1024, 1013, 974, 891, 776, 647, 512, 409, 325, 256, 199, 156, 118, 84.4],
    "We": [862, 939, 941, 880, 772, 632, 512, 409, 323, 253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9, 31.6, 24.7, 19.4, 14.8, 10.5],
    "Wj": [417, 458, 478, 484, 485, 483, 482, 489, 524, 528, 793, 946, 1017, 1030, 1026, 1018, 1012, 1007, 1001, 991, 972, 931, 843],
}
# Wd at 10 Hz: every transcription prints 212, 4.9 % above the standard's own filter (201.7);
# Wj at 4 Hz: the one transcription prints 528, 16 % below it (628.1). Both are asserted
# against ISO 8041-1 Annex B below; Wd's printed 212 also within ISO 8041-1's tolerance.
DISPUTED = {("Wd", 10), ("Wj", 4)}
# Wf (motion sickness), 0.02-2 Hz; above 2 Hz the table prints two significant figures only
WF_BANDS = [0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5,
            0.63, 0.8, 1.0, 1.25, 1.6, 2.0]
WF_TABLE = [24.2, 37.7, 59.7, 97.1, 157, 267, 461, 695, 895, 1006, 992, 854, 619, 384, 224, 116, 53.0,
            23.5, 9.98, 3.77, 1.55]

# ISO 8041-1:2017 Annex B, Tables B.3-B.8: the design-goal weighting factors, 4 significant
# figures, at the exact one-third-octave centres 10^(n/10) Hz, from band n = FIRST_BAND on.
ANNEX_B = {
    "Wk": (-3, [0.4188, 0.4588, 0.4767, 0.4825, 0.4846, 0.4935, 0.5308, 0.6335, 0.8071, 0.9648, 1.039, 1.054, 1.037,
                0.9884, 0.8989, 0.7743, 0.6373, 0.5103, 0.4031, 0.316, 0.2451, 0.1857, 0.1339]),
    "Wd": (-3, [0.854, 0.9443, 0.9914, 1.011, 1.007, 0.9707, 0.8913, 0.7733, 0.6398, 0.5143, 0.4081, 0.3226, 0.255,
                0.2017, 0.1597, 0.1266, 0.1004, 0.07958, 0.06299, 0.04965, 0.03872, 0.02946, 0.0213]),
    "Wc": (-3, [0.8442, 0.9292, 0.9716, 0.991, 1.0, 1.006, 1.012, 1.017, 1.023, 1.024, 1.013, 0.9739, 0.8941, 0.7762,
                0.6425, 0.5166, 0.4098, 0.3236, 0.2549, 0.2002, 0.1557, 0.1182, 0.08538]),
    "We": (-3, [0.8635, 0.9389, 0.9423, 0.8798, 0.7683, 0.6372, 0.5127, 0.407, 0.3218, 0.2543, 0.2012, 0.1594, 0.1263,
                0.1002, 0.07954, 0.06314, 0.05011, 0.03975, 0.03147, 0.02481, 0.01935, 0.01473, 0.01065]),
    "Wj": (-3, [0.4176, 0.4585, 0.4776, 0.4844, 0.4851, 0.4832, 0.4819, 0.4889, 0.5246, 0.6251, 0.7948, 0.947, 1.016,
                1.03, 1.026, 1.019, 1.012, 1.006, 1.0, 0.9911, 0.972, 0.9304, 0.8465]),
    "Wf": (-17, [0.02407, 0.03803, 0.06021, 0.09619, 0.1575, 0.2675, 0.4537, 0.6951, 0.9, 1.004, 0.9928, 0.8501,
                 0.6149, 0.3884, 0.2225, 0.1157, 0.05434, 0.02352, 0.009705, 0.003916, 0.001566]),
}
# Half a unit in the fourth significant figure is at most 0.05 % of the factor (0.1004 -> 0.00005).
ANNEX_B_ROUNDING = 5e-4
# ISO 8041-1:2017 Table 5: a human-vibration meter's weighting may depart from the design goal
# by +12 % / -11 % in the central region (between the transition frequencies ft2 = 10^(-2/10)
# and ft3 = 10^(18/10) Hz, i.e. 0.63-63 Hz, for the whole-body weightings of Table 4) and by
# +26 % / -21 % in the skirts outside it; these limits include the maximum expanded
# uncertainty of measurement (5.6.6). It is the most the standards allow a weighting that
# claims to be Wd to differ from the exact one, so it is the tolerance for a printed cell that
# the exact filter does not reproduce.
ISO_8041_CENTRAL_TOLERANCE = (-0.11, 0.12)
ISO_8041_CENTRAL_BAND_HZ = (10 ** (-2 / 10), 10 ** (18 / 10))


@pytest.mark.parametrize("curve", sorted(TABLE))
def test_weighting_matches_the_standards_table_within_its_rounding(curve):
    """Every undisputed cell within 0.5 %: the table's rounding to three figures is at most
    0.17 % of a cell (half a unit of 1000 / 3 figures of 29.5), and the largest difference of
    the rounded filter from a printed cell is 0.39 % (Wc at 63 Hz, printed 118, filter 118.46)."""
    got = np.abs(iso2631.frequency_response(curve, BANDS)) * 1000
    keep = np.array([(curve, f) not in DISPUTED for f in BANDS])
    np.testing.assert_allclose(got[keep], np.array(TABLE[curve], float)[keep], rtol=0.005)


@pytest.mark.parametrize("curve", sorted(ANNEX_B))
def test_weighting_matches_iso_8041_annex_b_at_the_exact_band_centres(curve):
    first, factors = ANNEX_B[curve]
    f = 10.0 ** (np.arange(first, first + len(factors)) / 10.0)
    np.testing.assert_allclose(np.abs(iso2631.frequency_response(curve, f)), factors, rtol=ANNEX_B_ROUNDING)


def test_the_disputed_cells():
    # Wd, 10 Hz (n = 10: nominal and exact centre coincide): ISO 8041-1 B.3 prints 0.2017 ...
    assert abs(iso2631.frequency_response("Wd", 10.0)) == pytest.approx(0.2017, rel=ANNEX_B_ROUNDING)
    # ... and ISO 2631-1's printed 212 lies within what ISO 8041-1 Table 5 allows a Wd meter there
    low, high = ISO_8041_CENTRAL_TOLERANCE
    assert ISO_8041_CENTRAL_BAND_HZ[0] <= 10.0 <= ISO_8041_CENTRAL_BAND_HZ[1]
    assert low <= abs(iso2631.frequency_response("Wd", 10.0)) * 1000 / 212 - 1 <= high
    # Wj, 4 Hz (n = 6, exact centre 3.981 Hz): ISO 8041-1 B.7 prints 0.6251. The lone ISO 2631-1
    # transcription's 528 is 15.5 % below that, outside even Table 5's -11 %, so no conforming Wj
    # could show it: it is a transcription error and is not asserted.
    assert abs(iso2631.frequency_response("Wj", 10 ** 0.6)) == pytest.approx(0.6251, rel=ANNEX_B_ROUNDING)


def test_model_md_check_values():
    f = [0.5, 1, 2, 4, 8, 16]
    np.testing.assert_allclose(np.abs(iso2631.frequency_response("Wd", f)) * 1000, [853, 1011, 890, 512, 253, 125], rtol=0.005)
    np.testing.assert_allclose(np.abs(iso2631.frequency_response("Wk", f)) * 1000, [418, 482, 531, 967, 1036, 768], rtol=0.005)


def test_wf_motion_sickness_band():
    got = np.abs(iso2631.frequency_response("Wf", WF_BANDS)) * 1000
    np.testing.assert_allclose(got, WF_TABLE, rtol=0.005)


@pytest.mark.parametrize("curve", ["Wd", "Wk", "Wc"])
@pytest.mark.parametrize("f", [0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
def test_digital_filter_gain_on_sines_matches_analog(curve, f):
    fs = 1000.0
    t = np.arange(int(40 * fs)) / fs
    y = iso2631.weighted(np.sin(2 * np.pi * f * t), fs, curve)
    tail = t > 20.0  # after the filter's start-up transient
    amp = np.sqrt(2) * np.sqrt(np.mean(y[tail] ** 2))
    assert amp == pytest.approx(abs(iso2631.frequency_response(curve, f)), rel=0.01)


def test_digital_and_analog_come_from_one_definition():
    sos = iso2631.digital_filter("Wd", 1000.0)
    f = np.array([0.5, 2.0, 8.0])
    _, h = signal.sosfreqz(sos, worN=f, fs=1000.0)
    np.testing.assert_allclose(np.abs(h), np.abs(iso2631.frequency_response("Wd", f)), rtol=2e-3)


def test_weighted_rms_and_vdv_of_a_sine():
    fs, f, amp = 1000.0, 4.0, 2.0
    t = np.arange(int(60 * fs)) / fs
    a = amp * np.sin(2 * np.pi * f * t)
    w = abs(iso2631.frequency_response("Wd", f))
    assert iso2631.weighted_rms(a, fs) == pytest.approx(amp * w / np.sqrt(2), rel=0.01)
    # VDV of a sine: (T * 3/8 A^4)^(1/4) with A the weighted amplitude
    assert iso2631.vdv(a, fs) == pytest.approx((60 * 3 / 8 * (amp * w) ** 4) ** 0.25, rel=0.01)


def test_unknown_curve_and_low_rate_refused():
    with pytest.raises(SeatrigError, match="unknown weighting 'Wz'"):
        iso2631.frequency_response("Wz", 1.0)
    with pytest.raises(SeatrigError, match="too low"):
        iso2631.digital_filter("Wd", 200.0)


# ISO 8041-1:2017 Table 4: the transition frequencies ft1..ft4 of the whole-body weightings,
# 10^(n/10) Hz for n = -6, -2, 18, 22 (0.251, 0.631, 63.1, 158.5 Hz); Table 5: within
# [ft2, ft3] the weighting may depart from the design goal by +12 % / -11 %, in the skirts
# (ft1, ft2) and (ft3, ft4) by +26 % / -21 %, beyond them by at most +26 % (no lower limit).
# Source: P2 (`jmrplens/phonometry`, instrumentation.py), tests/data/iso2631_sources.md §4.
ISO_8041_TRANSITIONS_HZ = tuple(10 ** (n / 10) for n in (-6, -2, 18, 22))
ISO_8041_SKIRT_TOLERANCE = (-0.21, 0.26)
# the sample rates to check: from just above the lowest seatrig accepts (400 Hz, a step below
# 2.5 ms) through the region where the bilinear design alone fails (below ~770 Hz) to the
# default 1000 Hz and above
RATES_HZ = [401.0, 450.0, 500.0, 600.0, 700.0, 770.0, 999.0, 1000.0, 2000.0, 10000.0]


def _tolerance(f):
    """(lower, upper) relative limits of ISO 8041-1 Table 5 at exact band centres f (Hz)."""
    ft1, ft2, ft3, ft4 = ISO_8041_TRANSITIONS_HZ
    lower = np.full(f.shape, -np.inf)
    upper = np.full(f.shape, ISO_8041_SKIRT_TOLERANCE[1])
    skirt = ((f > ft1) & (f < ft2)) | ((f > ft3) & (f < ft4))
    central = (f >= ft2) & (f <= ft3)
    lower[skirt], upper[skirt] = ISO_8041_SKIRT_TOLERANCE
    lower[central], upper[central] = ISO_8041_CENTRAL_TOLERANCE
    return lower, upper


def _applied_response(curve, fs, f):
    """|response| of what `iso2631.weighted` applies at fs Hz, at frequencies f: the DTFT of its
    response to a unit impulse (at sample 50, so that a linear-phase part is kept whole), over
    20 s, by which the slowest pole (the 0.4 Hz high pass, e^(-1.78 t)) has decayed to 1e-15."""
    n = int(20 * fs)
    x = np.zeros(n)
    x[50] = 1.0
    y = iso2631.weighted(x, fs, curve)
    t = np.arange(n) / fs
    return np.array([abs(np.dot(y, np.exp(-2j * np.pi * fk * t))) for fk in f])


@pytest.mark.parametrize("curve", ["Wd", "Wk"])
@pytest.mark.parametrize("fs", RATES_HZ)
def test_the_applied_weighting_is_within_iso_8041_tolerance_at_every_accepted_rate(curve, fs):
    """Every exact one-third-octave centre from 0.1 Hz up to the last one below Nyquist: within
    both limits between ft1 and ft4 (to 125.9 Hz), within +26 % beyond. The bilinear filter
    alone fails this below ~770 Hz (at 401 Hz W_d is -21.4 % at 79.4 Hz, -68 % at 125.9 Hz)."""
    n = np.arange(-10, 40)
    f = 10.0 ** (n / 10)
    f = f[f < fs / 2]
    error = _applied_response(curve, fs, f) / np.abs(iso2631.frequency_response(curve, f)) - 1
    lower, upper = _tolerance(f)
    bad = [f"{fk:.1f} Hz: {100 * e:+.1f} %" for fk, e, lo, hi in zip(f, error, lower, upper) if not lo <= e <= hi]
    assert not bad, f"{curve} at {fs:g} Hz leaves ISO 8041-1's tolerance at {', '.join(bad)}"


def test_from_1000_hz_up_the_applied_weighting_is_the_bilinear_filter_bit_for_bit():
    # the default step (1 ms) keeps every number it gave before low rates were oversampled
    x = np.random.default_rng(3).standard_normal(20000)
    for fs in (1000.0, 2000.0, 1e4):
        assert iso2631.oversampling_factor("Wd", fs) == 1
        assert np.array_equal(iso2631.weighted(x, fs), signal.sosfilt(iso2631.digital_filter("Wd", fs), x))
    assert [iso2631.oversampling_factor("Wd", fs) for fs in (401.0, 500.0, 999.0)] == [3, 2, 2]


def test_an_oversampled_record_is_aligned_and_the_same_in_chunks():
    fs, f = 500.0, 5.0
    t = np.arange(int(30 * fs)) / fs
    x = np.sin(2 * np.pi * f * t)
    y = iso2631.weighted(x, fs)
    assert y.size == x.size
    # no delay: after the start-up transient the output is the analog response's phase shift of the sine
    h = iso2631.frequency_response("Wd", f)
    expected = abs(h) * np.sin(2 * np.pi * f * t + np.angle(h))
    np.testing.assert_allclose(y[t > 20], expected[t > 20], atol=2e-3 * abs(h))
    # chunk by chunk (the video overlay): the same samples, `delay` later
    stream = iso2631.WeightingFilter("Wd", fs)
    parts = np.concatenate([stream.process(c) for c in np.array_split(x, [1, 7, 500, 4001])])
    np.testing.assert_allclose(parts[stream.delay:], y[:x.size - stream.delay], rtol=0, atol=1e-12)


def test_a_curve_s_label_is_its_name_with_the_subscript_and_an_unknown_one_is_refused():
    assert [iso2631.curve_label(c) for c in ("Wd", "Wk", "Wf")] == ["W_d", "W_k", "W_f"]
    with pytest.raises(SeatrigError, match="unknown weighting 'Wz'"):
        iso2631.curve_label("Wz")
