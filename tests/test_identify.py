"""`seatrig identify`: the suspension fitted back from laboratory records.

The records are simulated on the rig (`seatrig lab --records`) for a seat whose parameters
differ from the nominal one, with sensor noise added; the fit must return the parameters
the records were made with (the reference: the inputs of the simulation, and MODEL.md §5's
damper law written out here independently of `seatrig.forces`).
"""

import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from seatrig import excitation as ex
from seatrig import lab
from seatrig.errors import SeatrigError
from seatrig.identification import fit_suspension, make_record, read_record, write_record
from seatrig.identification import suspension
from seatrig.identification.suspension import IdentificationError, summary
from seatrig.parameters import Parameters

#: The seat the records are made with: every identified parameter away from its nominal value.
TRUE = dict(d_s=1.6e-3, d_o=1.1e-3, l_o=9e-3, F_fs=120.0, b_f=200e3, beta_f=3000.0, gamma_f=1500.0,
            q_C=7e-3, q_T=9e-3, k_b1=35e3)
#: Sensor noise added to the records: a displacement transducer's 2 um, a load cell's 0.5 N (1 sigma).
NOISE_U_M, NOISE_F_N = 2e-6, 0.5
#: Stated tolerances of the round trip (relative).
TOLERANCE = {"spring_rate": 0.01, "d_s": 0.003, "q_C": 0.02, "k_b1": 0.03, "k_b3": 0.10, "d_o": 0.01,
             "l_o": 0.03, "F_fs": 0.03, "k_f": 0.03, "sliding_force": 0.02, "breakaway_force": 0.03,
             "beta_f": 0.15, "gamma_f": 0.15}


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "seatrig.cli", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def model_md_damper_force(w, p):
    """MODEL.md §5 as written there: zeta = max(64 l_o / (Re d_o), 1.8), F = rho/2 zeta v_o^2 A."""
    A = p.A_B if w > 0 else p.A_A
    Q = A * abs(w)
    A_o = math.pi * p.d_o ** 2 / 4
    v_o = Q / (p.alpha_o * A_o)
    Re = 4 * Q / (math.pi * p.d_o * p.nu)
    zeta = max(64 * p.l_o / (Re * p.d_o), 1.8)
    return math.copysign(p.rho / 2 * zeta * v_o ** 2 * A, w)


def noisy(records, seed=1):
    rng = np.random.default_rng(seed)
    return [make_record(r.name, r.kind, r.t, r.u + rng.normal(0, NOISE_U_M, r.u.size),
                        r.F + rng.normal(0, NOISE_F_N, r.F.size), r.mounted) for r in records]


@pytest.fixture(scope="module")
def true_seat():
    return Parameters.nominal().replace(**TRUE)


@pytest.fixture(scope="module")
def record_files(true_seat, tmp_path_factory):
    folder = tmp_path_factory.mktemp("records")
    return lab.write_records(true_seat, folder)


@pytest.fixture(scope="module")
def noisy_fit(record_files):
    records = [read_record(path, kind) for kind, paths in record_files.items() for path in paths]
    return fit_suspension(noisy(records))


def test_records_are_in_the_documented_format(record_files):
    path = record_files["friction"][0]
    text = path.read_text()
    assert "# mounted: spring, buffer, friction" in text and "\nt,u,F\n" in text
    rows = [ln for ln in text.splitlines() if not ln.startswith("#")]
    assert rows[0] == "t,u,F"
    data = dict(zip(("t", "u", "F"), np.loadtxt(rows[1:], delimiter=",", unpack=True)))
    assert data["u"].max() == pytest.approx(2e-3, rel=1e-3)  # the friction test's 2 mm triangle
    assert abs(data["t"][1] - data["t"][0] - 1e-3) < 1e-12
    assert set(record_files) == {"spring", "damper", "friction"} and len(record_files["damper"]) == 2


def test_noisy_records_are_fitted_back_within_the_stated_tolerances(noisy_fit, true_seat):
    values, errors, _ = noisy_fit.figures()
    rate = 121e9 * 1.6e-3 ** 4 / (8 * 11.9e-3 ** 3 * 19)  # MODEL.md §3 for d_s = 1.6 mm
    k_f = 2.45e3 * (15.1 + 53.4 + 13.2) + 200e3  # MODEL.md §6
    expected = {"spring_rate": rate, "d_s": 1.6e-3, "q_C": 7e-3, "k_b1": 35e3, "k_b3": 4e8, "d_o": 1.1e-3,
                "l_o": 9e-3, "F_fs": 120.0, "k_f": k_f, "sliding_force": k_f / 4500.0, "breakaway_force": 120.0,
                "beta_f": 3000.0, "gamma_f": 1500.0}
    for name, value in expected.items():
        assert values[name] == pytest.approx(value, rel=TOLERANCE[name]), name
        assert 0 < errors[name] < abs(value)  # a standard error, smaller than the value
    assert noisy_fit.not_determined == {}
    # the noise is all that is left: residual close to the load cell's 0.5 N (u noise adds a little)
    assert NOISE_F_N * 0.9 < noisy_fit.record_rms[str(noisy_fit.records[-1].name)] < 3 * NOISE_F_N
    data = summary(noisy_fit)
    for v, force in data["damper_force"]:
        assert force == pytest.approx(model_md_damper_force(v, true_seat), rel=0.01), v
    assert [v for v, _ in data["damper_force"]] == [-0.2, -0.1, -0.05, 0.05, 0.1, 0.2]
    assert data["damper_force_extrapolated"] == [-0.2, 0.2]  # the 1.66 Hz sine reaches 0.13 m/s
    assert data["delta_f"] is None and "delta_f" in data["not_determined"]
    assert set(data["standard_errors"]) >= {"spring_rate", "d_o", "l_o", "breakaway_force", "sliding_force"}


@pytest.mark.parametrize("noise_seed", [2, 3, 4])
def test_a_buffer_never_reached_and_a_laminar_only_damper_are_flagged_not_numbered(true_seat, noise_seed):
    # (several noise realisations: which of the two collinear quantities is held, and whether
    # the refit after holding it finds the other, must not hang on the last bits of one record)
    tests = (lab.LabTest("force_deflection", "triangle", 0.1, 5e-3, 2, lab.COMPONENTS),
             lab.LabTest("damper_slow", "sine", 0.83, 1e-3, 3, ("damper",)))
    records = []
    for test in tests:
        r = lab.test_record(true_seat, test)
        records.append(make_record(test.name, lab.record_kind(test), r["t"], r["u"], r["F"], test.mounted))
    fit = fit_suspension(noisy(records, seed=noise_seed))
    data = summary(fit)
    for name in ("q_C", "k_b1", "k_b3"):
        assert data[name] is None and name not in data["standard_errors"]
        assert "not reached" in data["not_determined"][name]
        assert name not in data["identified_parameters"]
    # at 5 mm/s the damper is laminar: only l_o / d_o^4 is seen, so one of the two is not determined
    flagged = [n for n in ("d_o", "l_o") if data[n] is None]
    assert len(flagged) == 1 and "not determined" in data["not_determined"][flagged[0]]
    assert flagged[0] not in data["standard_errors"]
    # ... and the laminar coefficient the pair gives is still right (MODEL.md §5's closed form)
    p = Parameters.nominal().replace(d_o=data["d_o"] or 1.0e-3, l_o=data["l_o"] or 13e-3)
    c_lam = 8 * math.pi * p.rho * p.nu * p.l_o * p.A_B ** 2 / (p.alpha_o * math.pi * p.d_o ** 2 / 4) ** 2
    true_c_lam = 8 * math.pi * 890 * 4.6e-5 * 9e-3 * 1.64e-4 ** 2 / (0.667 * math.pi * 1.1e-3 ** 2 / 4) ** 2
    assert c_lam == pytest.approx(true_c_lam, rel=0.02)
    assert data["spring_rate"] == pytest.approx(true_seat.spring_rate, rel=0.02)


def test_a_fit_that_does_not_converge_says_what_was_tried(record_files, monkeypatch):
    records = [read_record(record_files["damper"][0], "damper")]
    monkeypatch.setattr(suspension, "MAX_EVALUATIONS", 1)
    with pytest.raises(IdentificationError) as info:
        fit_suspension(records)
    text = str(info.value)
    assert "did not converge" in text and "from the given parameters" in text and "linear-regression" in text
    assert "d_o" in text and "\n" not in text


def test_identify_cli_writes_a_parameters_file_that_simulate_studies(record_files, true_seat, tmp_path):
    args = ["identify", "--out", str(tmp_path / "id"), "--paper-body"]  # the records' seat has the paper's body
    for kind, paths in record_files.items():
        args += [f"--{kind}", *map(str, paths)]
    from seatrig.cli import main
    assert main(args) == 0
    data = json.loads((tmp_path / "id" / "identify.json").read_text())
    for key in ("spring_rate", "d_o", "l_o", "damper_force", "breakaway_force", "sliding_force", "standard_errors"):
        assert key in data
    assert data["spring_rate"] == pytest.approx(true_seat.spring_rate, rel=0.005)
    assert (tmp_path / "id" / "identify_fit.png").stat().st_size > 10_000
    text = (tmp_path / "id" / "identified.toml").read_text()
    toml = tomllib.loads(text)
    assert toml["d_s"] == pytest.approx(1.6e-3, rel=0.003)
    # every parameter, each saying where it comes from: delta_f is not identified (only delta_f F_fs is)
    assert set(toml) == set(Parameters.names()) and toml["delta_f"] == 1.0
    lines = {ln.split(" = ")[0]: ln for ln in text.splitlines() if " = " in ln and not ln.startswith("#")}
    assert lines["delta_f"].endswith("the paper's") and "; identified" in lines["d_s"]
    assert lines["m2"].endswith("the paper's (--paper-body)")
    # item 4: the identified seat simulated equals the true seat simulated
    floor = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=6.0).to_csv(floor)
    a = main(["simulate", "--excitation", str(floor), "--parameters", str(tmp_path / "id" / "identified.toml"),
              "--json", str(tmp_path / "a.json")])
    b = main(["simulate", "--excitation", str(floor), *sum((["--set", f"{k}={v}"] for k, v in TRUE.items()), []),
              "--json", str(tmp_path / "b.json")])
    n = main(["simulate", "--excitation", str(floor), "--json", str(tmp_path / "n.json")])
    assert a == b == n == 0
    tfe = {k: json.loads((tmp_path / f"{k}.json").read_text())["tfe"] for k in "abn"}
    assert tfe["a"] == pytest.approx(tfe["b"], rel=0.01)
    assert abs(tfe["n"] - tfe["b"]) > 5 * abs(tfe["a"] - tfe["b"])  # the seats do differ


GOOD = "t,u,F\n" + "".join(f"{i * 1e-3:g},{1e-3 * math.sin(2 * math.pi * i / 200):.6g},0\n" for i in range(600))


@pytest.mark.parametrize("content, message", [
    (GOOD.replace(f"\n0.005,{1e-3 * math.sin(2 * math.pi * 5 / 200):.6g},", "\n0.005,nan,", 1), "NaN"),  # u = nan
    (GOOD.replace("0.003,", "0.0031,", 1), "not uniform"),
    (GOOD.replace("t,u,F", "t,u,G"), "no 'F' column"),
    ("t,u,F\n" + "".join(f"{i * 1e-3:g},{i * 1e-6:g},0\n" for i in range(600)), "motion reversal"),
    ("t,u,F\n0,0,0\n0.001,0,0\n", "at least 50"),
    (GOOD.replace("\n0.004,", "\n0.004,0.1,zz\n0.0045,", 1), "not a number"),
])
def test_bad_records_are_one_line_exit_2_and_nothing_written(tmp_path, content, message, capsys):
    from seatrig.cli import main
    (tmp_path / "bad.csv").write_text(content)
    status = main(["identify", "--damper", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2, err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.subprocess
def test_missing_record_file_and_no_records_are_refused(tmp_path):
    r = run("identify", "--spring", "missing.csv", "--out", "out", cwd=tmp_path)  # as a user runs it
    assert r.returncode == 2 and "does not exist" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    from seatrig.cli import main
    assert main(["identify", "--out", str(tmp_path / "out")]) == 2


def test_record_reader_takes_semicolons_comments_and_the_mounted_line(tmp_path):
    t = np.arange(600) * 1e-3
    u = 1e-3 * np.sin(2 * np.pi * 5 * t)
    write_record(tmp_path / "r.csv", t, u, 100 * u, ("spring", "friction"), comments=("a test",))
    r = read_record(tmp_path / "r.csv", "friction")
    assert r.mounted == ("spring", "friction") and np.allclose(r.u, u, atol=1e-12)
    assert np.max(np.abs(r.w - 2 * np.pi * 5e-3 * np.cos(2 * np.pi * 5 * t))) < 1e-4  # du/dt of the sine
    (tmp_path / "s.csv").write_text("F;u;t\n" + "".join(f"{100 * a:g};{a:g};{b:g}\n" for a, b in zip(u, t)))
    s = read_record(tmp_path / "s.csv", "damper")
    assert s.mounted == ("damper",) and np.allclose(s.F, 100 * u)
    with pytest.raises(SeatrigError, match="mounted part 'wheel'"):
        make_record("x", "spring", t, u, u, ("wheel",))


# --- the seated body (item 3) ----------------------------------------------------------------

BODY_TRUE = dict(m2=60.0, k12=40000.0, c12=700.0)
#: The seat of the seated tests: one that slides (no breakaway force, a fifth of the paper's
#: kinetic friction). Where the friction sticks, every change of a body parameter moves the
#: stick/slip events, and the transmissibility mismatch is rough on the scale of the noise (with
#: the paper's seat it is not monotonic within +/-0.5 kg of the true m2): the fit then lands
#: anywhere within about 10 % and its prediction depends on the search's path, so on the last
#: bits of the arithmetic. On this seat the mismatch is smooth and the fit's accuracy is the
#: method's (measured over seeds 1-3: within 2.4 %, unseen-record mismatch 530-3500x below the
#: nominal body's).
SLIDING_SEAT = dict(F_fs=0.0, delta_f=0.2)


@pytest.fixture(scope="module")
def seated_tests():
    """Two seated tests of the same (non-nominal) body on different floors, seat noise 5 % of RMS."""
    from seatrig.simulation import simulate
    true = Parameters.nominal().replace(**BODY_TRUE, **SLIDING_SEAT)
    rng = np.random.default_rng(0)
    out = []
    for seed in (3, 7):
        floor = ex.band_limited_noise(duration=20.0, seed=seed)
        seat = simulate(true, floor).a1
        out.append((floor, seat + rng.normal(0, 0.05 * np.std(seat), seat.size)))
    return out


@pytest.fixture(scope="module")
def body_fit(seated_tests, tmp_path_factory):
    from seatrig.identification.body import fit_body
    folder = tmp_path_factory.mktemp("body")
    floor, seat = seated_tests[0]
    return folder, fit_body(Parameters.nominal().replace(**SLIDING_SEAT), floor, seat, ["m2", "k12", "c12"], folder,
                            budget=150, seed=1)


def test_body_fitted_to_a_noisy_seated_test_predicts_tfe_on_another_excitation(body_fit, seated_tests):
    from seatrig.identification.body import predictive_check
    _, result = body_fit
    for name, value in BODY_TRUE.items():
        assert result["values"][name] == pytest.approx(value, rel=0.05), name
        assert result["profile"][name]["determined"] and result["profile"][name]["relative_rise"] > 0
    fitted = Parameters.nominal().replace(**SLIDING_SEAT, **result["values"])
    floor, seat = seated_tests[1]
    check = predictive_check(fitted, floor, seat)
    assert abs(check["tfe_error"]) < 0.02
    # TFE barely depends on the body; the transmissibility does: the fitted body explains the unseen
    # record far better than the nominal body (measured: 530-3500x over seeds; asked: 50x)
    nominal_body = Parameters.nominal().replace(**SLIDING_SEAT)
    assert check["objective"] < 0.02 * predictive_check(nominal_body, floor, seat)["objective"]


def test_body_fit_resumes_from_its_journal_without_simulating_again(body_fit, seated_tests, monkeypatch):
    from seatrig.identification import body
    folder, first = body_fit

    def no_simulation(*args, **kwargs):
        raise AssertionError("a journaled evaluation was simulated again")
    monkeypatch.setattr(body, "evaluate_body", no_simulation)
    floor, seat = seated_tests[0]
    again = body.fit_body(Parameters.nominal().replace(**SLIDING_SEAT), floor, seat, ["m2", "k12", "c12"], folder,
                          budget=150, seed=1,
                          resume=True)
    assert again["values"] == first["values"] and again["reused_from_journal"] >= first["evaluations"]


def test_body_fit_refuses_unknown_names_and_incoherent_records(seated_tests, tmp_path):
    from seatrig.identification.body import fit_body
    floor, seat = seated_tests[0]
    with pytest.raises(SeatrigError, match="'mass' is not a parameter"):
        fit_body(Parameters.nominal(), floor, seat, ["mass"], tmp_path)
    # one Welch segment makes the coherence exactly 1: a record too short to average is refused
    short_floor = ex.band_limited_noise(duration=8.0, seed=3)
    with pytest.raises(SeatrigError, match="too short for an averaged transmissibility"):
        fit_body(Parameters.nominal(), short_floor, np.random.default_rng(5).normal(0, 1.0, short_floor.n), ["m2"],
                 tmp_path)
    long_floor = ex.band_limited_noise(duration=60.0, seed=3)
    unrelated = np.random.default_rng(5).normal(0, 1.0, long_floor.n)
    with pytest.raises(SeatrigError, match="coherent"):
        fit_body(Parameters.nominal(), long_floor, unrelated, ["m2"], tmp_path)
    assert not any(tmp_path.iterdir())  # refused before anything was written


def test_identify_cli_body_fit_writes_its_files_and_refuses_half_given_options(seated_tests, tmp_path, capsys):
    from seatrig.cli import main
    for (floor, seat), name in zip(seated_tests, "ab"):
        floor.to_csv(tmp_path / f"floor_{name}.csv")
        np.savetxt(tmp_path / f"seat_{name}.csv", np.column_stack([floor.t, seat]), delimiter=",",
                   header="t,a", comments="")
    out = tmp_path / "out"
    # the body's other parameters are neither given nor said to be the paper's: refused, nothing made
    assert main(["identify", "--floor", str(tmp_path / "floor_a.csv"), "--seat", str(tmp_path / "seat_a.csv"),
                 "--fit", "k12,c12", "--out", str(out)]) == 2
    assert not out.exists()
    assert main(["identify", "--floor", str(tmp_path / "floor_a.csv"), "--seat", str(tmp_path / "seat_a.csv"),
                 "--fit", "k12,c12", "--paper-body", "--check-floor", str(tmp_path / "floor_b.csv"), "--check-seat",
                 str(tmp_path / "seat_b.csv"), "--budget", "12", "--workers", "1", "--out", str(out)]) == 0
    # stderr is not a terminal here: the fit's progress as plain lines, the first as it starts
    progress = [line for line in capsys.readouterr().err.splitlines() if line.startswith("progress: body fit: ")]
    assert progress and " evaluations  gen 1  best mismatch " in progress[0]
    data = json.loads((out / "identify_body.json").read_text())
    assert set(data["values"]) == {"k12", "c12"} and "predictive_check" in data and "profile" in data
    toml = tomllib.loads((out / "identified.toml").read_text())
    assert toml["k12"] == data["values"]["k12"]
    assert main(["identify", "--floor", str(tmp_path / "floor_a.csv"), "--fit", "k12", "--out", str(tmp_path / "x")]) == 2
    assert main(["identify", "--floor", str(tmp_path / "floor_a.csv"), "--seat", str(tmp_path / "seat_a.csv"),
                 "--fit", "k12", "--check-floor", str(tmp_path / "floor_b.csv"), "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_lab_records_option_writes_the_tests_in_the_identify_format(tmp_path, capsys):
    from seatrig.cli import main
    (tmp_path / "seat.toml").write_text("F_fs = 120.0\n")
    assert main(["lab", "--parameters", str(tmp_path / "seat.toml"), "--records", str(tmp_path / "rec"),
                 "--out", str(tmp_path / "lab")]) == 0
    assert "seatrig identify --spring" in capsys.readouterr().out
    names = sorted(p.name for p in (tmp_path / "rec").iterdir())
    assert names == ["damper_0.83Hz.csv", "damper_1.66Hz.csv", "force_deflection.csv", "friction.csv"]
    r = read_record(tmp_path / "rec" / "friction.csv", "friction")
    assert r.mounted == ("spring", "buffer", "friction")
    # at a reversal the breakaway force (120 N) opposes the new motion, the spring (4959 N/m x 2 mm) the deflection
    assert np.max(np.abs(r.F)) == pytest.approx(120.0 - 4959.4 * 2e-3, abs=0.5)


# --- laboratory records as data loggers write them (the shared CSV reader) ---------------------

def _logger_style(si_path, path, preamble=("Prüfstand;Sitzfederung", "Datum;2026-05-04")):
    """The SI record at `si_path` rewritten the way a logger writes it: a preamble, the columns
    Zeit [s]; Weg [mm]; Kraft [kN], semicolons, decimal commas; its '# mounted:' line kept."""
    lines = si_path.read_text().splitlines()
    mounted = [ln for ln in lines if ln.startswith("# mounted:")]
    t, u, F = np.loadtxt([ln for ln in lines if not ln.startswith("#")][1:], delimiter=",", unpack=True)
    rows = [";".join(f"{v:.12g}".replace(".", ",") for v in row) for row in zip(t, u * 1e3, F * 1e-3)]
    path.write_text("\n".join([*preamble, *mounted, "Zeit [s];Weg [mm];Kraft [kN]", *rows]) + "\n", encoding="utf-8")
    return path


@pytest.mark.slow
def test_identify_reads_a_logger_style_record_to_the_same_spring_rate_as_the_si_file(record_files, tmp_path, capsys):
    from seatrig.cli import main
    si = record_files["spring"][0]
    logger = _logger_style(si, tmp_path / "kraft_weg.csv")
    assert main(["identify", "--spring", str(si), "--out", str(tmp_path / "si")]) == 0
    capsys.readouterr()
    assert main(["identify", "--spring", str(logger), "--columns", "t=Zeit,u=Weg,F=Kraft",
                 "--out", str(tmp_path / "logger")]) == 0
    out = capsys.readouterr().out
    assert "read kraft_weg.csv: t = 'Zeit [s]' in s (header), u = 'Weg [mm]' in mm (header), " \
           "F = 'Kraft [kN]' in kN (header)" in out
    rate = {k: json.loads((tmp_path / k / "identify.json").read_text())["spring_rate"] for k in ("si", "logger")}
    assert rate["logger"] == pytest.approx(rate["si"], rel=1e-9)
    r = read_record(logger, "spring", columns={"t": "Zeit", "u": "Weg", "F": "Kraft"})
    assert r.mounted == ("spring", "buffer", "damper", "friction")  # the '# mounted:' line still honoured
    assert main(["identify", "--spring", str(logger), "--columns", "a=Kraft", "--out", str(tmp_path / "x")]) == 2
    assert "--columns 'a=Kraft' is not understood: write t=NAME,u=NAME,F=NAME (quantities t, u, F" \
        in capsys.readouterr().err
    assert main(["identify", "--spring", str(logger), "--out", str(tmp_path / "x")]) == 2  # no t, u, F named
    assert "has no 't' column" in capsys.readouterr().err


def test_record_units_from_the_units_option(tmp_path):
    t = np.arange(600) * 1e-3
    u = 1e-3 * np.sin(2 * np.pi * 5 * t)
    (tmp_path / "r.csv").write_text("t;u;F\n" + "".join(f"{a:g};{b * 1e3:g};{b * 100:g}\n".replace(".", ",")
                                                        for a, b in zip(t, u)))
    r = read_record(tmp_path / "r.csv", "damper", units={"u": "mm", "F": "kN"})
    np.testing.assert_allclose(r.u, u, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(r.F, 1e5 * u, rtol=1e-5, atol=1e-9)


def test_an_impossible_force_is_refused_naming_the_row(tmp_path, capsys):
    from seatrig.cli import main
    bad = GOOD.splitlines()
    bad[8] = bad[8].rsplit(",", 1)[0] + ",2.5e6"  # data row 8: 2.5 MN on a seat suspension
    (tmp_path / "bad.csv").write_text("\n".join(bad) + "\n")
    status = main(["identify", "--damper", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2
    assert "data row 8: F = 2.5e+06 N is not physically possible for a laboratory record" in err, err
    assert "|F| <= 100000 N" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_records_from_arrays_are_checked_as_files_are():
    t = np.arange(600) * 1e-3
    u = 1e-3 * np.sin(2 * np.pi * 5 * t)
    F = 100 * u
    F[41] = -3e5  # 300 kN: a force read in the wrong unit
    with pytest.raises(SeatrigError, match=r"record lab, data row 42: F = -300000 N is not physically possible"):
        make_record("lab", "damper", t, u, F)
    t[300] += 0.5e-3
    with pytest.raises(SeatrigError, match="record lab: sampling is not uniform .* data row 301"):
        make_record("lab", "damper", t, u, 100 * u)


def test_body_fit_with_seed_0_is_reproducible(seated_tests, tmp_path):
    # pycma reads seed 0 as "seed from the clock": two runs with the default --seed 0 differed
    from seatrig.identification.body import fit_body
    floor, seat = seated_tests[0]
    base = Parameters.nominal().replace(**SLIDING_SEAT)
    first, second = (fit_body(base, floor, seat, ["m2", "k12"], tmp_path / name, budget=12, seed=0)
                     for name in ("a", "b"))
    assert first["values"] == second["values"]


def _friction_record(path, F, u=None):
    t = np.arange(4000) * 1e-3
    u = 2e-3 * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * 0.5 * t)) if u is None else u
    path.write_text("# mounted: spring, buffer, friction\nt,u,F\n"
                    + "".join(f"{a:.6g},{b:.6g},{c:.6g}\n" for a, b, c in zip(t, u, F(t))))
    return path


@pytest.mark.parametrize("force, shown", [(lambda t: np.full_like(t, 100.0), "100 N"),
                                          (lambda t: np.zeros_like(t), "0 N")])
def test_a_record_whose_force_never_changes_is_refused_in_one_line(tmp_path, capsys, force, shown):
    # (these ran the laws into a ZeroDivisionError and an OverflowError)
    from seatrig.cli import main
    path = _friction_record(tmp_path / "f.csv", force)
    assert main(["identify", "--friction", str(path), "--paper-body", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"the force is {shown} throughout" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()  # a refused run leaves no folder


def test_a_record_of_load_cell_noise_alone_gives_an_answer_or_a_refusal_never_a_traceback(tmp_path, capsys):
    from seatrig.cli import main
    rng = np.random.default_rng(3)
    path = _friction_record(tmp_path / "f.csv", lambda t: rng.normal(0, 0.5, t.size))
    status = main(["identify", "--friction", str(path), "--paper-body", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status in (0, 2) and "Traceback" not in err and len(err.strip().splitlines()) <= 1


def test_a_friction_fit_without_the_masses_is_refused_and_with_them_keeps_them(record_files, tmp_path, capsys):
    # k_f = a_f (m1 + m2 + m3) + b_f: fitted with the paper's body, b_f absorbed another body's masses
    from seatrig.cli import main
    args = ["identify", "--friction", *map(str, record_files["friction"])]
    assert main([*args, "--out", str(tmp_path / "refused")]) == 2
    assert "none of m1, m2, m3 is given" in capsys.readouterr().err and not (tmp_path / "refused").exists()
    # a seat file that states the operator's mass states the body: the other masses are the paper's, and said so
    (tmp_path / "operator.toml").write_text("m2 = 70.0\n")
    assert main([*args, "--parameters", str(tmp_path / "operator.toml"), "--out", str(tmp_path / "m2")]) == 0
    assert "note: m1, m3 are the paper's in k_f" in capsys.readouterr().out
    (tmp_path / "seat.toml").write_text("m1 = 15.1\nm2 = 53.4\nm3 = 13.2\nF_fs = 120.0\n")
    assert main([*args, "--parameters", str(tmp_path / "seat.toml"), "--out", str(tmp_path / "id")]) == 0
    out = capsys.readouterr().out
    assert f"given in {tmp_path / 'seat.toml'}: m1, m2, m3" in out
    sources = json.loads((tmp_path / "id" / "identify.json").read_text())["parameter_sources"]
    assert sources["m2"] == f"given in {tmp_path / 'seat.toml'}" and sources["beta_f"] == "identified"
    assert sources["d_o"] == "the paper's"


def test_ctrl_c_in_a_body_fit_names_the_folder_to_resume(seated_tests, tmp_path, monkeypatch, capsys):
    # (it printed only "seatrig: interrupted", unlike optimize and pareto)
    import signal

    from seatrig.cli import main
    from seatrig.identification import body
    floor, seat = seated_tests[0]
    floor.to_csv(tmp_path / "floor_a.csv")
    np.savetxt(tmp_path / "seat_a.csv", np.column_stack([floor.t, seat]), delimiter=",", header="t,a", comments="")
    out = tmp_path / "out"

    def stopped(base, floor, seat, names, out_dir, **kwargs):
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "journal.jsonl").write_text("")  # what a started fit has written
        raise KeyboardInterrupt
    monkeypatch.setattr(body, "fit_body", stopped)
    before = signal.getsignal(signal.SIGINT)
    try:
        assert main(["identify", "--floor", str(tmp_path / "floor_a.csv"), "--seat", str(tmp_path / "seat_a.csv"),
                     "--fit", "k12", "--paper-body", "--workers", "1", "--out", str(out)]) == 130
    finally:
        signal.signal(signal.SIGINT, before)
    err = capsys.readouterr().err
    assert f"state saved in {out}" in err and "'seatrig identify' command again with --resume" in err
