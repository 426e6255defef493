"""The one CSV reader on files written the way data loggers write them: a preamble, column
names with units, semicolons with decimal commas, acceleration in g, time in ms."""

import numpy as np
import pytest

from seatrig import cli
from seatrig import excitation as ex
from seatrig.errors import SeatrigError

G = 9.80665
FS = 1000.0


@pytest.fixture(scope="module")
def floor():
    """4 s of the default noise: the reference the logger files are written from."""
    return ex.band_limited_noise(duration=4.0)


def _write(path, header, rows, sep=",", decimal_comma=False, preamble=()):
    def num(v):
        text = f"{v:.9g}"
        return text.replace(".", ",") if decimal_comma else text
    lines = list(preamble) + [sep.join(header)] + [sep.join(num(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_semicolons_decimal_commas_preamble_and_g(tmp_path, floor):
    path = _write(tmp_path / "logger.csv", ["Time [s]", "Acc X [g]", "Acc Y [g]"],
                  np.column_stack([floor.t, floor.a / G, 0 * floor.a]), sep=";", decimal_comma=True,
                  preamble=["Logger;MSR 165", "Serial;12345", "Start;2026-05-04 10:00:00", "Rate;1000 Hz", ""])
    rec = ex.read_record(path, columns={"t": "Time", "a": "Acc X"}, wanted=("a",))
    assert rec.sample_rate == FS and rec.n == floor.n
    np.testing.assert_allclose(rec.values["a"], floor.a, rtol=1e-8, atol=1e-9 * G)
    # the one line says what it took: columns, units, rate, style
    for part in ("'Time [s]'", "'Acc X [g]'", "g (header)", "1000 Hz", "preamble", "decimal commas"):
        assert part in rec.taken
    assert "\n" not in rec.taken
    assert rec.notes == ("ignored columns: Acc Y [g]",)


def test_header_units_in_parentheses_and_time_in_ms(tmp_path, floor):
    path = _write(tmp_path / "ms.csv", ["t (ms)", "a (mm/s^2)"], np.column_stack([floor.t * 1e3, floor.a * 1e3]))
    rec = ex.read_record(path, wanted=("a",))
    assert rec.sample_rate == pytest.approx(FS)
    np.testing.assert_allclose(rec.values["a"], floor.a, rtol=1e-8, atol=1e-9)


def test_tab_separated_with_units_given_on_the_command_line(tmp_path, floor):
    path = _write(tmp_path / "tab.txt", ["time", "ax"], np.column_stack([floor.t, floor.a / G]), sep="\t")
    rec = ex.read_record(path, columns=ex.parse_column_choice("t=time,a=ax"), units=ex.parse_unit_choice("a=g"),
                         wanted=("a",))
    np.testing.assert_allclose(rec.values["a"], floor.a, rtol=1e-8, atol=1e-9 * G)
    assert "g (--units)" in rec.taken


def test_displacement_in_mm_from_the_header(tmp_path, floor):
    path = _write(tmp_path / "x.csv", ["t [s]", "x [mm]", "v [mm/s]", "a [m/s²]"],
                  np.column_stack([floor.t, floor.x * 1e3, floor.v * 1e3, floor.a]), sep=";", decimal_comma=True)
    back = ex.load_csv(path)
    np.testing.assert_allclose(back.x, floor.x, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(back.v, floor.v, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(back.a, floor.a, rtol=1e-8, atol=1e-9)
    assert "read" in back.source and "mm (header)" in back.source["read"]


@pytest.mark.parametrize("value, message", [
    (1e300, r"data row 3: a = 1e\+300 m/s\^2 is not physically possible .*\|a\| <= 1000 m/s\^2"),
    (-2000.0, r"data row 3: a = -2000 m/s\^2 .*\|a\| <= 1000"),
])
def test_impossible_magnitudes_are_refused_with_row_and_bound(tmp_path, value, message):
    t = np.arange(3001) / FS
    a = np.zeros_like(t)
    a[2] = value
    path = _write(tmp_path / "big.csv", ["t", "a"], np.column_stack([t, a]))
    with pytest.raises(SeatrigError, match=message):
        ex.read_record(path, wanted=("a",))


def test_magnitude_bound_applies_after_the_unit(tmp_path):
    """200 g is 1961 m/s^2: refused although the number in the file is 200."""
    t = np.arange(3001) / FS
    a = np.zeros_like(t)
    a[10] = 200.0
    path = _write(tmp_path / "g.csv", ["t", "a [g]"], np.column_stack([t, a]))
    with pytest.raises(SeatrigError, match="data row 11: a = 1961.33"):
        ex.read_record(path, wanted=("a",))
    x = np.zeros_like(t)
    x[5] = 15000.0  # mm: 15 m
    path = _write(tmp_path / "x.csv", ["t", "x [mm]"], np.column_stack([t, x]))
    with pytest.raises(SeatrigError, match=r"data row 6: x = 15 m .*\|x\| <= 10 m"):
        ex.load_csv(path)


@pytest.mark.parametrize("header, columns, units, message", [
    (["Time [s]", "Acc X [g]"], None, None, "no 't' column .*--columns t=NAME"),
    (["Time [s]", "Acc X [g]"], {"t": "Zeit", "a": "Acc X"}, None, "no column 'Zeit'"),
    (["t", "a [furlong]"], None, None, "unit 'furlong' is not allowed for a: use one of m/s\\^2"),
    (["t", "a"], None, {"a": "km"}, "unit 'km' is not allowed for a"),
])
def test_logger_header_problems_are_one_line(tmp_path, header, columns, units, message):
    t = np.arange(3001) / FS
    path = _write(tmp_path / "h.csv", header, np.column_stack([t, 0 * t]))
    with pytest.raises(SeatrigError, match=message) as exc:
        ex.read_record(path, columns=columns, units=units, wanted=("a",))
    assert "\n" not in str(exc.value)


def test_decimal_commas_with_comma_separators_are_explained(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("t,a\n0,0,1\n")
    with pytest.raises(SeatrigError):
        ex.read_record(path, wanted=("a",))
    path.write_text("t\ta\n0\t0,1\n0,001\t0,2\n")
    with pytest.raises(SeatrigError, match="decimal comma needs ';'"):
        ex.read_record(path, wanted=("a",))


@pytest.mark.parametrize("option", [("--columns", "t"), ("--columns", "q=Time"), ("--units", "a=parsec")])
def test_bad_column_and_unit_options(option):
    parse = ex.parse_column_choice if option[0] == "--columns" else ex.parse_unit_choice
    with pytest.raises(SeatrigError, match=option[0]):
        parse(option[1])


def test_simulate_reads_a_logger_file_as_the_si_file(tmp_path, floor, capfd):
    """`simulate --excitation` on a logger-style file gives the same TFE as on the SI file of the
    same samples. (The SI file holds exactly the doubles the g values convert to: the friction
    model's stick-slip switching makes a short run's TFE move in the 4th digit for a 1e-9
    relative change of the input.)"""
    in_g = [float(f"{v:.9g}") for v in floor.a / G]
    logger = _write(tmp_path / "logger.csv", ["Zeit [ms]", "Ax [g]"], np.column_stack([floor.t * 1e3, in_g]),
                    sep=";", decimal_comma=True, preamble=["Messung;Versuch 3"])
    a_only = tmp_path / "a.csv"
    a_only.write_text("t,a\n" + "".join(f"{float(t)!r},{a * G!r}\n" for t, a in zip(floor.t, in_g)))
    def run(*args):
        code = cli.main(["simulate", *args])
        out = capfd.readouterr()
        return code, out.out, out.err
    code1, out1, _ = run("--excitation", str(a_only))
    code2, out2, err2 = run("--excitation", str(logger), "--columns", "t=Zeit,a=Ax")
    assert code1 == 0 and code2 == 0, err2
    tfe = lambda out: next(line for line in out.splitlines() if line.startswith("TFE"))
    assert tfe(out1) == tfe(out2)
    assert "read logger.csv: t = 'Zeit [ms]' in ms (header), a = 'Ax [g]' in g (header)" in out2
    code3, _, err3 = run("--columns", "a=Ax")
    assert code3 == 2 and "give the file too" in err3
    big = tmp_path / "big.csv"
    big.write_text("t,a\n" + "".join(f"{i / 1000:g},{1e300 if i == 7 else 0}\n" for i in range(3001)))
    code4, _, err4 = run("--excitation", str(big), "--json", str(tmp_path / "o.json"))
    assert code4 == 2 and "data row 8" in err4 and err4.count("\n") == 1
    assert "Warning" not in err4 and "QPOS" not in err4 and not (tmp_path / "o.json").exists()


# --- hostile files: never silently read as other numbers ------------------------------------

@pytest.mark.parametrize("preamble", [(), ("Logger,MSR 165", "Serial,12345")])
@pytest.mark.parametrize("quantities, header, wanted", [
    (ex.FLOOR_RECORD, ["t", "a"], ("a",)), (ex.LAB_RECORD, ["t", "u", "F"], ("u", "F"))])
def test_decimal_commas_with_comma_separators_are_refused_naming_the_row(tmp_path, floor, preamble, quantities,
                                                                          header, wanted):
    """'0,939' split at its comma read as 0 (the extra fields dropped): a_w 0.595 for 0.939."""
    columns = [floor.t] + [floor.a + 0.5] * (len(header) - 1)
    path = _write(tmp_path / "dc.csv", header, np.column_stack(columns), decimal_comma=True, preamble=preamble)
    with pytest.raises(SeatrigError) as exc:
        ex.read_record(path, wanted=wanted, quantities=quantities)
    message = str(exc.value)
    assert str(path) in message and "data row 1:" in message and "\n" not in message
    assert f"but the header row has {len(header)}" in message and "decimal commas with ',' as the separator" in message


def test_a_row_with_more_fields_than_the_header_is_refused(tmp_path, floor):
    rows = [f"{t:.3f},{a:.6f}" for t, a in zip(floor.t, floor.a)]
    rows[7] += ",0.25"  # one row with a stray field, further down
    path = tmp_path / "extra.csv"
    path.write_text("t,a\n" + "\n".join(rows) + "\n")
    with pytest.raises(SeatrigError, match=r"data row 8: 3 fields, but the header row has 2 \(each row needs one "
                                           r"field per header column\)"):
        ex.read_record(path, wanted=("a",))
    # a separator ending every line (empty trailing fields) loses nothing and is read
    path.write_text("t,a\n" + "\n".join(f"{t:.3f},{a:.6f}," for t, a in zip(floor.t, floor.a)) + "\n")
    assert ex.read_record(path, wanted=("a",)).n == floor.n


def test_a_semicolon_file_with_decimal_commas_only_late_is_read_as_such(tmp_path, floor):
    """Whole numbers in its first 50 rows, decimal commas after: read, not told 'a decimal comma
    needs ;' (the file has ';')."""
    a = np.round(floor.a, 4)
    a[:60] = 0.0  # (time in whole ms: no comma anywhere in the first 60 rows)
    lines = ["t [ms];a"] + [f"{i};{v:.4f}".replace(".", ",") if i >= 60 else f"{i};0" for i, v in enumerate(a)]
    assert not any("," in line for line in lines[:61])
    path = tmp_path / "late.csv"
    path.write_text("\n".join(lines) + "\n")
    rec = ex.read_record(path, wanted=("a",))
    np.testing.assert_allclose(rec.values["a"], a, atol=1e-12)
    # a ';' file whose header has a units row under it is refused without telling it to use ';'
    path.write_text("t;a\nms;m/s^2\n" + "\n".join(lines[1:]) + "\n")
    with pytest.raises(SeatrigError) as exc:
        ex.read_record(path, wanted=("a",))
    assert "needs ';'" not in str(exc.value)


def test_each_unit_and_column_option_is_named_in_its_own_message(tmp_path, floor, capsys):
    path = _write(tmp_path / "r.csv", ["t", "a"], np.column_stack([floor.t, floor.a]))
    for option, value in (("--floor-units", "a=furlong"), ("--seat-units", "a=furlong"),
                          ("--floor-columns", "zz"), ("--seat-columns", "zz")):
        assert cli.main(["assess", "--seat", str(path), "--floor", str(path), option, value]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"seatrig: error: {option}") and err.count("\n") == 1, err
