"""seatrig.exposure against independent numbers: closed forms for sines, the standard's
published W_d table, the Directive's formulas, the cited caution-zone limits."""

import math

import numpy as np
import pytest

from seatrig import criteria
from seatrig import exposure as E
from seatrig import excitation as ex
from seatrig.errors import SeatrigError

FS = 1000.0
#: ISO 2631-1:1997 Table 3, W_d factors (x 1000) at 2, 4 and 8 Hz (tests/data/iso2631_sources.md);
#: printed to 3 digits, so they hold to 0.2 % (0.5 units in the last digit at 253).
WD_TABLE = {2.0: 0.890, 4.0: 0.512, 8.0: 0.253}
TABLE_TOL = 2e-3


def _sine(f, amplitude, seconds):
    t = np.arange(int(round(seconds * FS))) / FS
    return amplitude * np.sin(2 * np.pi * f * t)


@pytest.mark.parametrize("f", sorted(WD_TABLE))
def test_raw_sine_gives_the_closed_forms_through_the_standards_table(f):
    """a_w = |W_d(f)| A / sqrt 2 and VDV = |W_d(f)| A (3T/8)^(1/4): 120 s of whole cycles, so the
    filter's start transient (about 1 s) moves the whole-record values by < 0.1 %; with the
    table's rounding the tolerance is 0.3 %. Once the window is full and the transient has
    decayed (after 5 s), the running RMS equals a_w and the peak is sqrt 2 a_w (0.2 %)."""
    A, T = 1.5, 120.0
    ev = E.evaluate(_sine(f, A, T), FS)
    W = WD_TABLE[f]
    assert ev.a_w == pytest.approx(W * A / math.sqrt(2), rel=TABLE_TOL + 1e-3)
    assert ev.vdv == pytest.approx(W * A * (3 * T / 8) ** 0.25, rel=TABLE_TOL + 1e-3)
    settled = slice(int(5 * FS), None)
    assert np.max(ev.running_rms[settled]) == pytest.approx(ev.a_w, rel=2e-3)
    assert np.min(ev.running_rms[settled]) == pytest.approx(ev.a_w, rel=2e-3)
    assert np.max(np.abs(ev.weighted[settled])) / ev.a_w == pytest.approx(math.sqrt(2), rel=2e-3)
    # a sine is the textbook case for the basic method: no check fires
    assert ev.basic_method_sufficient


def test_weighted_sine_statistics_are_exact():
    """An already weighted sine (weighted=True): crest factor sqrt 2, MTVV = a_w (the window
    holds whole cycles), VDV = A (3T/8)^(1/4), VDV / (a_w T^1/4) = (3/8)^(1/4) sqrt 2."""
    A, T = 0.8, 30.0
    ev = E.evaluate(_sine(2.0, A, T), FS, weighted=True)  # 2 Hz: the peaks fall on samples
    assert ev.a_w == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert ev.crest_factor == pytest.approx(math.sqrt(2), rel=1e-6)
    assert ev.mtvv == pytest.approx(ev.a_w, rel=1e-9)
    assert ev.vdv == pytest.approx(A * (3 * T / 8) ** 0.25, rel=1e-9)
    assert ev.vdv_to_rms_ratio == pytest.approx((3 / 8) ** 0.25 * math.sqrt(2), rel=1e-9)


def test_running_rms_is_the_linear_integration_over_one_second():
    rng = np.random.default_rng(5)
    aw = rng.normal(size=5000)
    rr = E.running_rms(aw, FS)
    for i in (0, 10, 999, 1000, 3456, 4999):
        window = aw[max(0, i - 999): i + 1]  # the 1000 samples ending at i; zeros before the start
        assert rr[i] == pytest.approx(math.sqrt(np.sum(window ** 2) / 1000), rel=1e-9)


def test_daily_exposure_and_hours_from_the_directive_formulas():
    a_w, hours = 0.6, 4.0
    assert E.a8(a_w, hours) == pytest.approx(1.4 * 0.6 * math.sqrt(4 / 8))           # 0.59397
    assert E.a8(a_w, hours) == pytest.approx(0.593970, abs=1e-6)
    # A(8) = 0.5 when 1.4 * 0.6 * sqrt(T/8) = 0.5: T = 8 (0.5 / 0.84)^2 = 2.8345 h
    assert E.hours_to_a8(a_w, 0.5) == pytest.approx(2.834467, abs=1e-6)
    assert E.hours_to_a8(a_w, 1.15) == pytest.approx(8 * (1.15 / 0.84) ** 2)
    # exposure VDV: a 60 s record of VDV 2 repeated for 8 h: 1.4 * 2 * (28800/60)^(1/4) = 13.10594
    assert E.vdv_exposure(2.0, 60.0, 8.0) == pytest.approx(13.105945, abs=1e-5)
    # reaches 9.1 after 60 s (9.1 / 2.8)^4 = 3.25^4 60 s = 6694 s = 1.85944 h
    assert E.hours_to_vdv(2.0, 60.0, 9.1) == pytest.approx(60 * (9.1 / 2.8) ** 4 / 3600)
    assert E.hours_to_vdv(2.0, 60.0, 9.1) == pytest.approx(1.859440, abs=1e-5)
    assert E.hours_to_a8(0.0, 0.5) == math.inf


def test_record_summary_holds_the_assess_keys_in_si_units():
    ev = E.evaluate(_sine(4.0, 1.0, 60.0), FS)
    s = E.record_summary(ev, hours=2.0)
    assert {"a_w", "mtvv", "vdv", "crest_factor", "a8", "vdv_exposure", "hours_to_eav", "hours_to_elv"} <= set(s)
    assert s["a8"] == pytest.approx(1.4 * ev.a_w * 0.5)
    assert s["vdv_exposure"] == pytest.approx(1.4 * ev.vdv * (7200 / ev.duration) ** 0.25)


@pytest.mark.parametrize("hours", [0.0, -1.0, math.nan, math.inf])
def test_nonpositive_hours_are_refused(hours):
    with pytest.raises(SeatrigError, match="exposure time"):
        E.a8(1.0, hours)


def test_one_large_shock_is_flagged_by_mtvv_and_vdv_but_equal_rms_noise_is_not():
    """Stationary noise against low noise plus one 20 m/s^2 half-sine shock, scaled to the same
    a_w: ISO 2631-1 §6.3.3's ratios must tell them apart. The noise is a random-phase
    multisine (1-40 Hz, 1 Hz apart: period 1 s, so every full 1 s window holds the same
    energy). Gaussian band noise is no good here: over 120 s its 1 s running RMS itself
    reaches 1.5-1.6 a_w (measured for 0.5-80 Hz and 1-20 Hz bands), as the standard's rule allows."""
    t = np.arange(int(120 * FS)) / FS
    phases = np.random.default_rng(11).uniform(0, 2 * np.pi, 40)
    noise = sum(np.sin(2 * np.pi * k * t + phases[k - 1]) for k in range(1, 41))
    shock = 0.05 * np.random.default_rng(12).normal(size=t.size)
    t0, D = int(60 * FS), 0.1
    k = np.arange(int(D * FS) + 1)
    shock[t0 + k] += 20.0 * np.sin(np.pi * k / (D * FS))
    ev_shock = E.evaluate(shock, FS)
    ev_noise = E.evaluate(noise * ev_shock.a_w / E.evaluate(noise, FS).a_w, FS)
    assert ev_noise.a_w == pytest.approx(ev_shock.a_w, rel=1e-9)
    assert ev_shock.checks()["mtvv_ratio"]["exceeded"] and ev_shock.checks()["vdv_to_rms_ratio"]["exceeded"]
    assert ev_shock.mtvv_ratio > 1.5 and ev_shock.vdv_to_rms_ratio > 1.75
    assert not any(c["exceeded"] for c in ev_noise.checks().values()), ev_noise.checks()


def test_caution_zone_bounds_are_the_cited_values():
    """ISO 2631-1:1997 Annex B, Fig. B.1 as cited (docs/exposure.md, "The caution zone's bounds and their source"): eq. (B.1) limits
    0.43 and 0.86 m/s^2 at 8 h, 0.61 and 1.22 m/s^2 at 4 h (the a_w T^1/2 = const curve
    through the 8 h values, to the two decimals cited); the VDV form 8.5 and 17 m/s^1.75."""
    assert E.caution_zone_bounds(8.0)["a_w"] == pytest.approx((0.43, 0.86), abs=1e-12)
    assert E.caution_zone_bounds(4.0)["a_w"] == pytest.approx((0.61, 1.22), abs=0.005)
    for hours in (4.0, 8.0):
        assert E.caution_zone_bounds(hours)["vdv"] == (8.5, 17.0)


def test_zone_verdicts_follow_k_a_w():
    # k a_w = 1.4 * 0.5 = 0.7: inside 0.43-0.86 at 8 h
    ev = E.evaluate(np.full(4000, 0.5), FS, weighted=True)
    z8 = E.record_summary(ev, 8.0)["caution_zone"]
    assert z8["a_w_form"] == "within" and z8["k_a_w"] == pytest.approx(0.7)
    assert E.record_summary(ev, 0.5)["caution_zone"]["a_w_form"] == "below"    # 1.72-3.44 at 0.5 h
    assert E.record_summary(ev, 24.0)["caution_zone"]["a_w_form"] == "above"   # 0.25-0.50 at 24 h


@pytest.mark.parametrize("a_w, reactions", [
    (0.2, ["not uncomfortable"]),
    (0.4, ["a little uncomfortable"]),
    (0.9, ["fairly uncomfortable", "uncomfortable"]),
    (1.4, ["uncomfortable", "very uncomfortable"]),
    (3.0, ["extremely uncomfortable"]),
])
def test_comfort_scale_of_annex_c(a_w, reactions):
    assert E.comfort_reactions(a_w) == reactions


def test_seat_percent_is_100_tfe_for_a_simulation():
    from seatrig.parameters import Parameters
    from seatrig.simulation import simulate
    result = simulate(Parameters.nominal(), ex.band_limited_noise(duration=8.0))
    out = E.exposure_of(result, hours=8)
    assert out["seat_percent"] == pytest.approx(100 * result.tfe, rel=1e-12)
    assert out["seat_percent_vdv"] == pytest.approx(100 * result.vdv_ratio, rel=1e-12)
    assert criteria.vdv_ratio(result.a1, result.floor_a, result.sample_rate) == result.vdv_ratio


def test_scaling_to_the_tr25398_levels():
    base = ex.band_limited_noise(duration=8.0)
    for level in E.TR25398_FORE_AFT_M_S2.values():
        scaled = E.scaled_to_floor_level(base, level)
        assert E.evaluate(scaled.a, scaled.sample_rate).a_w == pytest.approx(level, rel=1e-12)
        s = scaled.a[1000] / base.a[1000]
        assert np.allclose(scaled.x, s * base.x) and np.allclose(scaled.v, s * base.v)
    assert E.TR25398_FORE_AFT_M_S2 == {"dozing": 0.74, "ripping": 1.25, "transfer": 0.87}
    with pytest.raises(SeatrigError, match="floor level"):
        E.scaled_to_floor_level(base, 0.0)


# --- the shock excitation --------------------------------------------------------------------

def test_shock_noise_adds_half_sine_pulses_and_stays_consistent():
    noise = ex.band_limited_noise(duration=30.0)
    shocks = ex.shock_noise(duration=30.0, pulse_amplitude=4.0, pulse_duration=0.1, pulse_rate=0.2)
    pulses = shocks.a - noise.a
    # 0.2 /s over the 26 s between the fades: 5 pulses, alternating in sign
    peaks = [i for i in range(1, pulses.size - 1) if abs(pulses[i]) > 2.0 and abs(pulses[i]) >= abs(pulses[i - 1])
             and abs(pulses[i]) >= abs(pulses[i + 1])]
    assert len(peaks) == 5
    assert [np.sign(pulses[i]) for i in peaks] == [1, -1, 1, -1, 1]
    # the peak, less the removed sub-0.5 Hz part (4 f_low D / pi = 6.4 %), within 1 %
    for i in peaks:
        assert abs(pulses[i]) == pytest.approx(4.0 * (1 - 4 * 0.5 * 0.1 / math.pi), rel=0.01)
    # the half-sine's width: on the removed offset c = 4 f_low D / pi the pulse exceeds half its
    # peak where sin > (1 + c) / 2, i.e. for (1 - 2 asin((1 + c) / 2) / pi) D = 0.0643 s
    c = 4 * 0.5 * 0.1 / math.pi
    i = peaks[0]
    wide = np.flatnonzero(np.abs(pulses[i - 100:i + 100]) > 0.5 * abs(pulses[i]))
    assert (wide.size / FS) == pytest.approx((1 - 2 * math.asin((1 + c) / 2) / math.pi) * 0.1, abs=1.5e-3)
    # x, v, a agree (central differences, 1 ms), and the floor starts and ends at rest
    dt = 1.0 / FS
    assert np.max(np.abs(np.gradient(shocks.x, dt) - shocks.v)) < 1e-3 * np.max(np.abs(shocks.v))
    for arr in (shocks.x, shocks.v, shocks.a):
        assert abs(arr[0]) < 1e-9 and abs(arr[-1]) < 1e-9


def test_shock_noise_travels_as_a_recipe_and_is_refused_when_it_does_not_fit():
    from seatrig.evaluation import _recipe_of
    shocks = ex.shock_noise(duration=10.0)
    assert ex.GENERATORS["shock_noise"] is ex.shock_noise
    assert _recipe_of(shocks) is not None  # rebuilt exactly from its arguments on a worker
    assert np.allclose(shocks.resampled(2000.0).a[::2], shocks.a, atol=1e-3)
    with pytest.raises(SeatrigError, match="pulse_rate"):
        ex.shock_noise(duration=10.0, pulse_rate=20.0, pulse_duration=0.1)
    with pytest.raises(SeatrigError, match="pulse_amplitude"):
        ex.shock_noise(duration=10.0, pulse_amplitude=-1.0)


def test_vdv_sees_the_shocks_that_the_rms_averages_away():
    noise = E.evaluate(ex.band_limited_noise(duration=30.0).a, FS)
    shocks = E.evaluate(ex.shock_noise(duration=30.0, pulse_amplitude=8.0, pulse_rate=0.2).a, FS)
    assert shocks.vdv / noise.vdv > 1.2 * shocks.a_w / noise.a_w


# --- simulate --cases: every case's exposure --------------------------------------------------

def test_simulate_cases_prints_and_writes_each_cases_exposure(tmp_path, capsys):
    """Each case's exposure in the JSON and on screen, against the case simulated here and
    a_w recomputed with seatrig.iso2631 (not seatrig.exposure), the Directive's formulas."""
    import json
    from seatrig import iso2631
    from seatrig.cases import load_cases
    from seatrig.cli import main
    from seatrig.simulation import simulate
    (tmp_path / "c.toml").write_text('version = 1\n[[case]]\nname = "light"\noperator = "light"\n'
                                     '[case.excitation]\nkind = "band_limited_noise"\nduration = 6.0\n'
                                     '[[case]]\nname = "heavy, rough floor"\noperator = "heavy"\n'
                                     '[case.excitation]\nkind = "band_limited_noise"\nduration = 6.0\n'
                                     'rms_acceleration = 1.6\n')
    assert main(["simulate", "--cases", str(tmp_path / "c.toml"), "--json", str(tmp_path / "c.json")]) == 0
    printed = capsys.readouterr().out
    rows = json.loads((tmp_path / "c.json").read_text())["cases"]
    cases = load_cases(tmp_path / "c.toml")
    assert [r["case"] for r in rows] == [c.name for c in cases]
    for row, case in zip(rows, cases):
        result = simulate(case.parameters, case.excitation)
        seat_aw = iso2631.weighted_rms(result.a1, result.sample_rate, "Wd")
        floor_aw = iso2631.weighted_rms(result.floor_a, result.sample_rate, "Wd")
        e = row["exposure"]
        assert e["hours"] == 8.0
        assert e["seat"]["a8"] == pytest.approx(1.4 * seat_aw, rel=1e-9)
        assert e["floor"]["a_w"] == pytest.approx(floor_aw, rel=1e-9)
        assert e["seat"]["hours_to_eav"] == pytest.approx(8.0 * (0.5 / (1.4 * seat_aw)) ** 2, rel=1e-9)
        assert e["seat_percent"] == pytest.approx(100 * seat_aw / floor_aw, rel=1e-9)
        assert f"exposure of case '{case.name}'" in printed
        block = printed.split(f"exposure of case '{case.name}'")[1]
        assert f"seat: A(8) {1.4 * seat_aw:.3f} m/s^2 for 8 h" in block.split("exposure of case")[0]
    assert rows[1]["exposure"]["floor"]["a_w"] > 1.5 * rows[0]["exposure"]["floor"]["a_w"]  # the cases differ
