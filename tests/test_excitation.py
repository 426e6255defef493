import numpy as np
import pytest

from seatrig import SeatrigError, excitation as ex
from seatrig import criteria


def consistent(e, rtol=2e-3):
    """v and a are the derivatives of x and v: their running integrals (trapezoid) agree."""
    from scipy.integrate import cumulative_trapezoid
    x = e.x[0] + cumulative_trapezoid(e.v, dx=e.dt, initial=0.0)
    v = e.v[0] + cumulative_trapezoid(e.a, dx=e.dt, initial=0.0)
    assert np.max(np.abs(x - e.x)) <= rtol * np.max(np.abs(e.x))
    assert np.max(np.abs(v - e.v)) <= rtol * np.max(np.abs(e.v))


def test_default_noise_is_model_md_section_8():
    e = ex.default_excitation()
    assert e.sample_rate == 1000.0 and e.duration == pytest.approx(60.0)
    assert np.sqrt(np.mean(e.a ** 2)) == pytest.approx(1.0, rel=1e-4)
    for arr in (e.x, e.v, e.a):
        assert arr[0] == 0.0 and abs(arr[-1]) < 1e-12
    consistent(e)
    f, p = criteria.psd(e.a, e.sample_rate)
    in_band = (f > 0.7) & (f < 9.5)
    out_band = (f > 12) & (f < 100)
    assert p[out_band].max() < 1e-3 * np.median(p[in_band])  # band-limited
    assert np.std(p[in_band]) / np.mean(p[in_band]) < 0.5     # flat (Welch variance)
    assert ex.default_excitation().fingerprint == e.fingerprint  # fixed seed


def test_noise_is_the_same_motion_at_any_sample_rate():
    e1 = ex.band_limited_noise(duration=10.0)
    e4 = ex.band_limited_noise(duration=10.0, sample_rate=4000.0)
    for c in "xva":
        np.testing.assert_allclose(getattr(e4, c)[::4], getattr(e1, c), atol=1e-8 * np.abs(getattr(e1, c)).max())
    assert e1.resampled(4000.0).fingerprint == e4.fingerprint  # generated again, not filtered


@pytest.mark.parametrize("make", [lambda: ex.sine(1.3, 0.01, 6.0, fade=1.0),
                                  lambda: ex.triangle(0.5, 0.015, 8.0),
                                  lambda: ex.swept_sine(0.5, 10.0, 1.0, 20.0)])
def test_generated_signals_are_consistent(make):
    consistent(make(), rtol=5e-3)


def test_triangle_reaches_its_amplitude_and_is_piecewise_linear():
    e = ex.triangle(0.1, 0.015, 20.0)
    assert e.x.max() == pytest.approx(0.015, rel=1e-6) and e.x.min() == pytest.approx(-0.015, rel=1e-6)
    mid = (e.t > 1.0) & (e.t < 1.5)
    assert np.ptp(e.v[mid]) < 1e-12 and e.v[mid][0] == pytest.approx(4 * 0.015 * 0.1, rel=0.03)


def test_csv_round_trip_uses_all_columns_exactly(tmp_path):
    e = ex.band_limited_noise(duration=5.0)
    path = tmp_path / "floor.csv"
    e.to_csv(path)
    back = ex.load_csv(path)
    assert back.sample_rate == 1000.0
    np.testing.assert_allclose(back.x, e.x, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(back.a, e.a, rtol=1e-9, atol=1e-15)


def test_csv_with_x_only_derives_v_and_a(tmp_path):
    e = ex.sine(2.0, 0.005, 5.0, fade=1.0)
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([e.t, e.x]), delimiter=";", header="t;x", comments="")
    back = ex.load_csv(path)
    assert any("derived" in n for n in back.source["notes"])
    np.testing.assert_allclose(back.v, e.v, atol=2e-3 * np.abs(e.v).max())
    np.testing.assert_allclose(back.a[5:-5], e.a[5:-5], atol=5e-3 * np.abs(e.a).max())


def test_csv_with_a_only_integrates_band_limited_without_drift(tmp_path):
    e = ex.band_limited_noise(duration=30.0)
    path = tmp_path / "a.csv"
    # a DC offset (a logger's bias) must not turn into a drifting displacement
    np.savetxt(path, np.column_stack([e.t, e.a + 0.05, np.zeros_like(e.t)]), delimiter=",", header="t,a,temperature", comments="")
    back = ex.load_csv(path)
    assert any("ignored columns: temperature" in n for n in back.source["notes"])
    mid = slice(3000, -3000)
    assert np.max(np.abs(back.x[mid] - e.x[mid])) < 0.05 * np.abs(e.x).max()
    assert abs(np.mean(back.x)) < 0.05 * np.abs(e.x).max()
    consistent(back, rtol=5e-3)


def test_csv_at_another_rate_is_resampled_and_noted(tmp_path):
    e = ex.band_limited_noise(duration=5.0, sample_rate=500.0)
    path = tmp_path / "slow.csv"
    e.to_csv(path)
    back = ex.load_csv(path, sample_rate=1000.0)
    assert back.sample_rate == 1000.0 and "resampled from 500 Hz to 1000 Hz" in back.source["notes"]


@pytest.mark.parametrize("content, message", [
    (b"", "is empty"),
    (b"time,x\n0,0\n1,0\n", "no 't' column"),
    (b"t,y\n0,0\n", "none of x"),
    (b"t,x\n0,0\n0.001,abc\n", "is not a number"),
    (b"t,x\n0,0\n0.001,nan\n", "NaN or infinite"),
    (b"t,x\n0,0\n0.002,0\n0.001,0\n", "not increasing"),
    (b"t,x\n" + b"".join(b"%g,0\n" % (i * 0.01) for i in range(100)) + b"1.5,0\n", "not uniform"),
    (b"t,x\n" + b"".join(b"%g,0\n" % (i * 0.01) for i in range(100)), "at least 2 s"),
    (b"t,x\n\xff\xfe,1\n", "not UTF-8"),
    (b"t,x\n0,0\n0.001\n", "missing value"),
])
def test_bad_csv_gives_one_line_errors(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_bytes(content)
    with pytest.raises(SeatrigError, match=message) as exc:
        ex.load_csv(path)
    assert "\n" not in str(exc.value)


def test_missing_file_and_bad_generator_arguments(tmp_path):
    with pytest.raises(SeatrigError, match="does not exist"):
        ex.load_csv(tmp_path / "nope.csv")
    with pytest.raises(SeatrigError, match="duration"):
        ex.band_limited_noise(duration=1.0)
    with pytest.raises(SeatrigError, match="noise band"):
        ex.band_limited_noise(f_low=5, f_high=2)


@pytest.mark.parametrize("make", [
    lambda: ex.band_limited_noise(duration=6.0, rms_acceleration=1.0),
    lambda: ex.band_limited_noise(duration=6.0, sample_rate=2000.0),
    lambda: ex.shock_noise(duration=12.0, pulse_rate=0.5, seed=3),
    lambda: ex.sine(1.3, 0.01, 6.0, fade=1.0),
    lambda: ex.triangle(0.5, 0.015, 8.0),
    lambda: ex.swept_sine(0.5, 10.0, 1.0, 20.0),
    lambda: ex.band_limited_noise(duration=10.0).segment(2.0, 4.0),
    lambda: ex.band_limited_noise(duration=6.0).resampled(500.0),
])
def test_a_description_rebuilds_its_own_signal(make):
    e = make()
    description = e.describe()
    rebuilt = ex.from_description(description)
    assert rebuilt.fingerprint == e.fingerprint
    for c in "xva":
        np.testing.assert_array_equal(getattr(rebuilt, c), getattr(e, c))


def test_a_description_keeps_the_recipe_and_the_measurement_apart():
    # the noise is scaled to its RMS over the continuous signal: the samples' RMS differs in the 5th digit
    e = ex.band_limited_noise(duration=6.0, rms_acceleration=1.5)
    d = e.describe()
    assert d["rms_acceleration"] == 1.5  # as asked for
    assert d["measured"]["rms_acceleration"] == float(np.sqrt(np.mean(e.a ** 2))) != 1.5
    # a shock floor's recipe RMS is the noise's alone; the measurement includes the pulses
    s = ex.shock_noise(duration=12.0, pulse_rate=0.5).describe()
    assert s["rms_acceleration"] == 1.0 and s["measured"]["rms_acceleration"] > 1.1


def test_a_description_that_is_no_generated_signal_or_another_one_is_refused(tmp_path):
    path = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0).to_csv(path)
    with pytest.raises(SeatrigError, match="'csv' is not a generated signal"):
        ex.from_description(ex.load_csv(path).describe())
    d = ex.band_limited_noise(duration=4.0).describe()
    with pytest.raises(SeatrigError, match="fingerprint"):
        ex.from_description({**d, "seed": d["seed"] + 1})
