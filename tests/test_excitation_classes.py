"""`seatrig excitation --class`: the seat-test input classes against their table, checked on the
written CSV files (read back by the excitation reader) with scipy's own estimators.

The table below is written out here again (not imported): as reproduced by the HVLab toolbox from
EN ISO 7096:2000, EN 13490:2001 and ISO 5007:2003. The PSD tolerances follow from Welch's
estimator (chi-square with the equivalent degrees of freedom of Hann segments overlapping by
half, computed from the window), compared with the expected estimate: the target convolved with
the segment window's spectral window, so the resolution's smoothing of the steep edges is no error.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal, stats

from seatrig import excitation as ex
from seatrig.cli import main

# name: (HP Hz, HP poles, LP Hz, LP poles, Gs (m/s^2)^2/Hz, f_up Hz, band RMS m/s^2, standard)
TABLE = {
    "EM1": (1.5, 4, 2.5, 4, 2.82, 11.22, 1.71, "EN ISO 7096:2000"),
    "EM2": (1.5, 4, 3.0, 4, 2.72, 11.22, 2.05, "EN ISO 7096:2000"),
    "EM3": (1.5, 4, 3.0, 4, 1.93, 11.22, 1.73, "EN ISO 7096:2000"),
    "EM4": (1.5, 4, 3.0, 4, 0.60, 11.22, 0.96, "EN ISO 7096:2000"),
    "EM5": (1.5, 4, 3.5, 1, 1.11, 17.78, 1.94, "EN ISO 7096:2000"),
    "EM6": (6.5, 2, 9.0, 2, 0.79, 17.78, 1.65, "EN ISO 7096:2000"),
    "EM7": (3.0, 8, 3.5, 8, 9.25, 11.22, 2.36, "EN ISO 7096:2000"),
    "EM8": (3.0, 4, 3.0, 2, 1.45, 17.78, 1.05, "EN ISO 7096:2000"),
    "EM9": (3.5, 4, 4.0, 2, 2.10, 17.78, 1.63, "EN ISO 7096:2000"),
    "IT1": (4.5, 4, 5.0, 2, 1.66, 17.78, 1.58, "EN 13490:2001"),
    "IT2": (3.0, 4, 3.0, 2, 1.45, 17.78, 1.05, "EN 13490:2001"),
    "IT3": (1.5, 4, 3.0, 4, 0.60, 11.22, 0.96, "EN 13490:2001"),
    "IT4": (1.5, 4, 3.0, 4, 1.64, 17.78, 1.59, "EN 13490:2001"),
    "AG1": (3.0, 8, 3.5, 8, 9.25, 11.22, 2.26, "ISO 5007:2003"),
    "AG2": (2.1, 8, 2.6, 8, 7.22, 11.22, 1.94, "ISO 5007:2003"),
    "AG3": (1.95, 8, 2.45, 8, 5.85, 11.22, 1.74, "ISO 5007:2003"),
}
BAND_LOW_HZ = 0.89


def target(name, f):
    hp, nh, lp, nl, gs = TABLE[name][:5]
    f = np.asarray(f, float)
    with np.errstate(divide="ignore"):
        return gs / (1 + (hp / f) ** (2 * nh)) / (1 + (f / lp) ** (2 * nl))


def band_rms(a, fs, f_up):
    """RMS in 0.89 Hz - f_up: 8-pole Butterworth high-pass and low-pass (single pass, zero
    padding so the filters' tails are kept), the whole energy over the record's samples."""
    hp = signal.butter(8, BAND_LOW_HZ, "highpass", fs=fs, output="sos")
    lp = signal.butter(8, f_up, "lowpass", fs=fs, output="sos")
    y = signal.sosfilt(lp, signal.sosfilt(hp, np.concatenate([a, np.zeros(int(60 * fs))])))
    return np.sqrt(np.sum(y ** 2) / a.size)


def level(name):
    """(table RMS / RMS of the table's PSD in the band)^2: what the record's PSD is above Gs |HP|^2 |LP|^2."""
    f = np.linspace(1e-3, 200.0, 400_001)
    f_up = TABLE[name][5]
    band = 1 / (1 + (BAND_LOW_HZ / f) ** 16) / (1 + (f / f_up) ** 16)
    return TABLE[name][6] ** 2 / np.trapezoid(target(name, f) * band, f)


def write(tmp_path, capsys, name, duration, seed=1, rate=1000.0, extra=()):
    out = tmp_path / f"{name}_{seed}_{rate:g}.csv"
    status = main(["excitation", "--class", name, "--duration", str(duration), "--seed", str(seed),
                   "--rate", str(rate), "--out", str(out), *extra])
    printed = capsys.readouterr()
    assert status == 0, printed.err
    return ex.load_csv(out), printed.out


def test_the_tables_rms_is_its_psd_in_the_band_but_for_em7():
    """The table's RMS and Gs agree within 1 % in power, but EM7's RMS (2.36, AG1's 2.26 on the same
    PSD) is 4.6 % above its PSD's: records are scaled to the RMS, so EM7's PSD lies 9.4 % above Gs."""
    for name in TABLE:
        if name != "EM7":
            assert level(name) == pytest.approx(1.0, abs=0.01), name
    assert level("EM7") == pytest.approx(1.094, abs=0.002)


@pytest.mark.parametrize("name", list(TABLE))
def test_every_class_has_its_band_rms_and_reports_its_numbers(tmp_path, capsys, name):
    """60 s at 250 Hz (the digital filters' warping at 250 Hz changes the band RMS by < 1e-4)."""
    e, out = write(tmp_path, capsys, name, 60, rate=250.0)
    rms = band_rms(e.a, e.sample_rate, TABLE[name][5])
    assert rms == pytest.approx(TABLE[name][6], rel=1e-3)
    assert TABLE[name][7] in out and name in out
    assert float(re.search(r"band RMS ([0-9.]+) m/s\^2", out).group(1)) == pytest.approx(rms, rel=1e-3)
    assert f"unweighted RMS {np.sqrt(np.mean(e.a ** 2)):.4f} m/s^2" in out
    assert f"peak-to-peak displacement {np.ptp(e.x) * 1e3:.2f} mm" in out
    for arr in (e.x, e.v, e.a):  # at rest at both ends
        assert abs(arr[0]) < 1e-9 * np.abs(arr).max() and abs(arr[-1]) < 1e-9 * np.abs(arr).max()


def welch_bounds(n, nperseg, bins, alpha=1e-3):
    """Per-bin bounds on estimate / expectation (chi-square, Bonferroni over `bins` bins) and the
    half-width of a bound on the mean of those ratios, for scipy's Welch (Hann, half overlap)."""
    w = signal.get_window("hann", nperseg)
    step = nperseg // 2
    k = (n - nperseg) // step + 1
    rho = [np.sum(w[:nperseg - j * step] * w[j * step:]) / np.sum(w ** 2) for j in range(1, min(k, 2))]
    relvar = (1 + 2 * sum((1 - (j + 1) / k) * r ** 2 for j, r in enumerate(rho))) / k
    nu = 2 / relvar
    lo, hi = stats.chi2.ppf([alpha / (2 * bins), 1 - alpha / (2 * bins)], nu) / nu
    # neighbouring bins of one segment are correlated through the window: |DFT(w^2)|^2
    w2 = np.abs(np.fft.fft(w ** 2)) ** 2
    r = w2 / w2[0]
    lags = np.abs(np.subtract.outer(np.arange(bins), np.arange(bins)))
    mean_sd = np.sqrt(relvar * np.sum(r[np.minimum(lags, nperseg - 1)]) / bins ** 2)
    return lo, hi, stats.norm.ppf(1 - alpha / 2) * mean_sd


def expected_welch(name, f, fs, nperseg, oversample=8, reach=30):
    """E[Welch estimate] at `f`: the target through the Hann segment's spectral window."""
    w = signal.get_window("hann", nperseg)
    kernel = np.abs(np.fft.fft(w, oversample * nperseg)) ** 2 / (fs * np.sum(w ** 2))
    j = np.arange(-reach * oversample, reach * oversample + 1)
    offsets = j * fs / (oversample * nperseg)
    weights = kernel[j % kernel.size] * fs / (oversample * nperseg)
    return np.array([np.sum(target(name, np.abs(fk - offsets)) * weights) for fk in f])


@pytest.mark.parametrize("name", ["EM1", "EM5", "EM6", "EM7", "EM8", "IT1", "AG3"])
def test_the_psd_of_a_class_follows_its_target(tmp_path, capsys, name):
    """600 s at 100 Hz, Welch with 10 s Hann segments (0.1 Hz): in the band where the expected
    estimate is above 10 % of its peak, every bin within its chi-square bounds and the mean ratio
    within its own (both at a 1e-3 chance of a false failure), the level that of the table's RMS."""
    fs, nperseg = 100.0, 1000
    e, _ = write(tmp_path, capsys, name, 600, seed=7, rate=fs)
    f, p = signal.welch(e.a, fs=fs, nperseg=nperseg)
    expected = level(name) * expected_welch(name, f, fs, nperseg)
    band = expected > 0.1 * expected.max()
    ratio = p[band] / expected[band]
    lo, hi, mean_tol = welch_bounds(e.n, nperseg, int(band.sum()))
    assert band.sum() >= 10
    assert lo < ratio.min() and ratio.max() < hi, (ratio.min(), ratio.max(), lo, hi)
    assert abs(ratio.mean() - 1) < mean_tol, (ratio.mean(), mean_tol)


def test_seeds_reproduce_and_differ(tmp_path, capsys):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a, _ = write(tmp_path / "a", capsys, "EM6", 30, seed=3)
    b, _ = write(tmp_path / "b", capsys, "EM6", 30, seed=3)
    c, _ = write(tmp_path, capsys, "EM6", 30, seed=4)
    assert a.fingerprint == b.fingerprint
    assert (tmp_path / "a" / "EM6_3_1000.csv").read_bytes() == (tmp_path / "b" / "EM6_3_1000.csv").read_bytes()
    assert np.corrcoef(a.a, c.a)[0, 1] < 0.1 and a.fingerprint != c.fingerprint


def test_the_shared_inputs_are_one_record_under_both_names(tmp_path, capsys):
    for one, other in (("EM4", "IT3"), ("EM8", "IT2")):
        a, out_a = write(tmp_path, capsys, one, 20)
        b, out_b = write(tmp_path, capsys, other, 20)
        np.testing.assert_array_equal(a.a, b.a)
        assert "EN ISO 7096:2000" in out_a and "EN 13490:2001" in out_b


@pytest.mark.parametrize("name", ["EM5", "EM6", "EM7"])
def test_x_v_a_are_consistent(tmp_path, capsys, name):
    """v = dx/dt and a = dv/dt: central differences (1 kHz) differ from them by no more than the
    scheme's truncation error, dt^2/6 |y'''| (y''' estimated from a), plus the CSV's rounding."""
    e, _ = write(tmp_path, capsys, name, 30)
    jerk = np.gradient(e.a, e.dt)
    for y, dy, third in ((e.x, e.v, jerk), (e.v, e.a, np.gradient(jerk, e.dt))):
        error = np.max(np.abs(np.gradient(y, e.dt)[1:-1] - dy[1:-1]))
        assert error <= 1.2 * e.dt ** 2 / 6 * np.abs(third).max() + 1e-9 * np.abs(y).max() / e.dt
    assert abs(np.mean(e.x)) < 0.02 * np.ptp(e.x)  # no drift, no offset


def test_the_motion_is_the_same_at_any_rate(tmp_path, capsys):
    slow, _ = write(tmp_path, capsys, "AG2", 20, rate=200.0)
    fast, _ = write(tmp_path, capsys, "AG2", 20, rate=1000.0)
    for q in "xva":
        np.testing.assert_allclose(getattr(fast, q)[::5], getattr(slow, q), atol=2e-4 * np.abs(getattr(fast, q)).max())


def test_the_library_builds_the_same_record_and_json_says_what_was_written(tmp_path, capsys):
    e, _ = write(tmp_path, capsys, "EM6", 20, seed=5, extra=["--json", str(tmp_path / "em6.json")])
    built = ex.seat_test_input("EM6", duration=20, seed=5, sample_rate=1000.0)
    np.testing.assert_allclose(e.a, built.a, rtol=1e-9, atol=1e-9 * np.abs(built.a).max())
    data = json.loads((tmp_path / "em6.json").read_text())
    assert data["class"]["standard"] == "EN ISO 7096:2000" and data["class"]["band_rms"] == 1.65
    figures = data["figures"]
    assert figures["band_rms"] == pytest.approx(1.65, rel=1e-9)
    assert figures["peak_to_peak_displacement"] == pytest.approx(np.ptp(built.x), rel=1e-12)
    assert ex.from_description(data["excitation"]).fingerprint == built.fingerprint


@pytest.mark.parametrize("args, message", [
    (["--class", "EM10", "--duration", "60"], "allowed are EM1, EM2"),
    (["--class", "EM6", "--duration", "10"], "at least 15.2 s"),
    (["--class", "EM6", "--duration", "60", "--rate", "50"], "must be above 71.12 Hz"),
    (["--class", "EM6", "--duration", "60", "--rate", "nope"], "--rate"),
    (["--class", "EM6", "--duration", "60", "--seed", "-1"], "--seed"),
    (["--class", "EM6", "--duration", "1e9"], "samples"),
    (["--class", "EM6", "--duration", "60", "--arg", "f_low=1"], "a class takes none"),
    (["--kind", "sawtooth", "--duration", "60"], "allowed are band_limited_noise"),
    (["--kind", "sine", "--duration", "60"], "--arg frequency=VALUE"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "out.csv"
    try:
        status = main(["excitation", *args, "--out", str(out)])
    except SystemExit as stop:  # argparse's refusals (a value that is no number)
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("seatrig: error: ") and message in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("target", ["folder", "under a file"])
def test_an_unwritable_out_is_refused_before_anything_is_written(tmp_path, capsys, target):
    (tmp_path / "folder").mkdir()
    (tmp_path / "file").write_text("x")
    out = tmp_path / "folder" if target == "folder" else tmp_path / "file" / "out.csv"
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main(["excitation", "--class", "EM6", "--duration", "20", "--out", str(out),
                 "--json", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot write" in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


@pytest.mark.subprocess
def test_a_refusal_from_the_command_line_is_one_line_without_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "seatrig.cli", "excitation", "--class", "XX", "--duration", "60",
                        "--out", "x.csv"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert "EM1" in r.stderr and "AG3" in r.stderr and not (tmp_path / "x.csv").exists()


def test_the_docs_table_of_60_s_records_is_what_the_builder_gives():
    """docs/file_formats.md's figures for 60 s at seed 1, 1000 Hz, recomputed: the band RMS by
    this file's filters, the unweighted RMS and the peak-to-peak displacement from the record."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "file_formats.md").read_text()
    rows = re.findall(r"^\| (\w+)(?: = \w+)? \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|$", text, flags=re.M)
    assert {name for name, *_ in rows} == set(TABLE) - {"IT2", "IT3"}
    for name, band, unweighted, peak_to_peak_mm in rows:
        record = ex.seat_test_input(name, duration=60, seed=1, sample_rate=1000.0)
        # each shown to its last digit (half a unit, and the band filters' 1e-3 of the RMS test)
        assert band_rms(record.a, 1000.0, TABLE[name][5]) == pytest.approx(float(band), rel=1e-3, abs=5e-5), name
        assert np.sqrt(np.mean(record.a ** 2)) == pytest.approx(float(unweighted), rel=0, abs=5.01e-5), name
        assert np.ptp(record.x) * 1e3 == pytest.approx(float(peak_to_peak_mm), rel=0, abs=0.0501), name
