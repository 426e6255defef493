"""`seatrig assess` on measured records: the numbers, the JSON, the figures, the refusals."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from seatrig import cli
from seatrig import excitation as ex

FS = 1000.0
JSON_KEYS = {"a_w", "mtvv", "vdv", "crest_factor", "a8", "vdv_exposure", "hours_to_eav", "hours_to_elv"}


def _record(path, t, a, header=("t", "a")):
    path.write_text(",".join(header) + "\n" + "".join(f"{ti!r},{ai!r}\n" for ti, ai in zip(t.tolist(), a.tolist())))
    return path


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """A seatrig simulation's floor and seat, written with the existing CSV writers, and the
    TFE `simulate` printed for it."""
    folder = tmp_path_factory.mktemp("sim")
    floor = ex.band_limited_noise(duration=8.0)
    floor.to_csv(folder / "floor.csv")
    r = subprocess.run([sys.executable, "-m", "seatrig.cli", "simulate", "--excitation", "floor.csv",
                        "--json", "sim.json", "--csv", "history.csv"], capture_output=True, text=True, cwd=folder,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return folder, json.loads((folder / "sim.json").read_text())


@pytest.mark.subprocess
def test_assess_on_a_simulation_gives_the_tfe_of_simulate(simulated, tmp_path, capsys):
    folder, sim = simulated
    code = cli.main(["assess", "--floor", str(folder / "floor.csv"), "--seat", str(folder / "history.csv"),
                     "--seat-columns", "a=a1", "--json", str(tmp_path / "a.json")])
    out = capsys.readouterr().out
    assert code == 0
    data = json.loads((tmp_path / "a.json").read_text())
    # history.csv holds 9 significant digits: the ratio agrees to 1e-7
    assert data["seat_percent"] == pytest.approx(100 * sim["tfe"], rel=1e-7)
    assert data["seat_percent_vdv"] == pytest.approx(100 * sim["vdv_ratio"], rel=1e-7)
    assert data["seat"]["a_w"] == pytest.approx(sim["seat_weighted_rms"], rel=1e-7)
    # and `simulate --json` carries the same assessment under "exposure"
    assert sim["exposure"]["seat_percent"] == pytest.approx(data["seat_percent"], rel=1e-7)
    assert set(sim["exposure"]["seat"]) >= JSON_KEYS
    assert "a_w (m/s^2)" in out and "SEAT (ISO 10326-1)" in out and "read history.csv: t = 't' in s, a = 'a1'" in out


def test_json_keys_and_values_for_a_known_sine(tmp_path, capsys):
    """Floor: a 4 Hz sine of 2 m/s^2; seat: the same at half the amplitude. The W_d table gives
    0.512 at 4 Hz: floor a_w = 0.512 * 2 / sqrt 2 = 0.7241 m/s^2; SEAT = 50 %."""
    t = np.arange(int(60 * FS) + 1) / FS
    floor = _record(tmp_path / "floor.csv", t, 2.0 * np.sin(2 * np.pi * 4 * t))
    seat = _record(tmp_path / "seat.csv", t, 1.0 * np.sin(2 * np.pi * 4 * t))
    assert cli.main(["assess", "--floor", str(floor), "--seat", str(seat), "--hours", "4",
                     "--json", str(tmp_path / "a.json")]) == 0
    data = json.loads((tmp_path / "a.json").read_text())
    for which in ("floor", "seat"):
        assert set(data[which]) >= JSON_KEYS
    assert {"seat_percent", "seat_percent_vdv"} <= set(data)
    a_w = 0.512 * 2 / math.sqrt(2)
    assert data["floor"]["a_w"] == pytest.approx(a_w, rel=3e-3)
    assert data["floor"]["a8"] == pytest.approx(1.4 * a_w * math.sqrt(4 / 8), rel=3e-3)
    assert data["floor"]["hours_to_eav"] == pytest.approx(8 * (0.5 / (1.4 * a_w)) ** 2, rel=6e-3)
    assert data["seat_percent"] == pytest.approx(50.0, rel=1e-9)
    assert data["seat_percent_vdv"] == pytest.approx(50.0, rel=1e-9)
    out = capsys.readouterr().out
    assert "floor: A(8)" in out and "for 4 h" in out and "caution zone" in out and "comfort" in out


def test_seat_alone_is_judged_without_seat_percent(tmp_path, capsys):
    t = np.arange(int(10 * FS) + 1) / FS
    seat = _record(tmp_path / "seat.csv", t, np.sin(2 * np.pi * 2 * t))
    assert cli.main(["assess", "--seat", str(seat), "--json", str(tmp_path / "a.json")]) == 0
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["floor"] is None and data["seat_percent"] is None and set(data["seat"]) >= JSON_KEYS
    assert "SEAT" not in capsys.readouterr().out


@pytest.mark.subprocess
def test_plots_are_written(simulated, tmp_path, capsys):
    folder, _ = simulated
    assert cli.main(["assess", "--floor", str(folder / "floor.csv"), "--seat", str(folder / "history.csv"),
                     "--seat-columns", "a=a1", "--plots", str(tmp_path / "fig")]) == 0
    names = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert names == ["psd.png", "transmissibility.png", "weighted_time_histories.png"]
    assert all((tmp_path / "fig" / n).stat().st_size > 10_000 for n in names)


def _bad_inputs(tmp_path):
    t = np.arange(int(4 * FS) + 1) / FS
    a = np.sin(2 * np.pi * 3 * t)
    good = _record(tmp_path / "good.csv", t, a)
    nan = a.copy()
    nan[100] = np.nan
    jitter = t.copy()
    jitter[500] += 0.0004
    slow = np.arange(int(4 * 200) + 1) / 200.0
    short = np.arange(int(1.5 * FS) + 1) / FS
    late = t + 0.5
    return good, {
        "nan": ([_record(tmp_path / "nan.csv", t, nan)], "NaN"),
        "non-uniform": ([_record(tmp_path / "jit.csv", jitter, a)], "not uniform"),
        "slow": ([_record(tmp_path / "slow.csv", slow, np.sin(slow))], "200 Hz: W_d needs more than 400 Hz"),
        "400 Hz": ([_record(tmp_path / "s400.csv", np.arange(1601) / 400.0, np.sin(np.arange(1601) / 400.0))],
                   "W_d needs more than 400 Hz"),
        "short": ([_record(tmp_path / "short.csv", short, np.sin(short))], "at least 2 s"),
        "spans": ([good, _record(tmp_path / "late.csv", late, a)], "same time span"),
        "hours 0": ([good, "--hours", "0"], "--hours"),
        "hours -2": ([good, "--hours", "-2"], "--hours"),
        "hours nan": ([good, "--hours", "nan"], "--hours"),
        "columns": ([good, "--seat-columns", "a=acc"], "no column 'acc'"),
    }


@pytest.mark.parametrize("case", ["nan", "non-uniform", "slow", "400 Hz", "short", "spans", "hours 0", "hours -2",
                                  "hours nan", "columns"])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, case, capsys):
    good, cases = _bad_inputs(tmp_path)
    args, message = cases[case]
    seat, *rest = args
    argv = ["--seat", str(seat)]
    if rest and not str(rest[0]).startswith("--"):
        argv = ["--floor", str(seat), "--seat", str(rest[0])]
        rest = rest[1:]
    try:
        code = cli.main(["assess", *argv, *map(str, rest), "--json", str(tmp_path / "out.json"),
                         "--plots", str(tmp_path / "figs")])
    except SystemExit as exc:  # argparse's refusals: one line, status 2
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "out.json").exists() and not (tmp_path / "figs").exists()


def test_assess_is_a_listed_command():
    assert "assess" in cli.build_parser().format_help()


def test_trim_cuts_both_records_to_their_shared_span_and_says_so(tmp_path, capsys):
    # a seat record 0.5 s shorter than the floor record was refused with no way round it
    rng = np.random.default_rng(4)
    t = np.arange(int(10 * FS) + 1) / FS
    floor_a, seat_a = rng.normal(0, 1.0, t.size), rng.normal(0, 0.8, t.size)
    short = t <= 9.5
    floor = _record(tmp_path / "floor.csv", t, floor_a)
    seat = _record(tmp_path / "seat.csv", t[short], seat_a[short])
    assert cli.main(["assess", "--floor", str(floor), "--seat", str(seat)]) == 2
    assert "same time span" in capsys.readouterr().err
    assert cli.main(["assess", "--floor", str(floor), "--seat", str(seat), "--trim", "--json", str(tmp_path / "t.json")]) == 0
    out = capsys.readouterr().out
    assert "--trim: cut the floor record by 0.5 s at the end: both now cover 0 to 9.5 s" in out
    trimmed = json.loads((tmp_path / "t.json").read_text())
    # the same numbers as the floor file cut by hand
    _record(tmp_path / "floor_cut.csv", t[short], floor_a[short])
    assert cli.main(["assess", "--floor", str(tmp_path / "floor_cut.csv"), "--seat", str(seat),
                     "--json", str(tmp_path / "h.json")]) == 0
    by_hand = json.loads((tmp_path / "h.json").read_text())
    for key in ("floor", "seat", "seat_percent", "seat_percent_vdv"):
        assert trimmed[key] == by_hand[key]
    # records that share too little, and --trim without a floor, are refused in one line
    late = t + 9.0
    _record(tmp_path / "late.csv", late[short], seat_a[short])
    assert cli.main(["assess", "--floor", str(floor), "--seat", str(tmp_path / "late.csv"), "--trim"]) == 2
    assert "they share 1 s, at least 2 s are needed" in capsys.readouterr().err
    assert cli.main(["assess", "--seat", str(seat), "--trim"]) == 2
