"""`seatrig assess` on the seat's three axes (--columns t=..,ax=..,ay=..,az=..): each axis weighted
by its curve (W_d x, y; W_k z), health on the highest axis with k = 1.4, 1.4, 1 (Directive
2002/44/EC, Annex part B, point 1), comfort by the vector sum a_v (ISO 2631-1 §6.5, §8.2, k = 1), checked against
closed forms of sines: a_w = A |W(f)| / sqrt 2 and VDV = A |W(f)| (3 T / 8)^(1/4)."""

import json
import math

import numpy as np
import pytest

from seatrig import cli, exposure, iso2631
from seatrig.errors import SeatrigError

FS = 1000.0
SQRT2 = math.sqrt(2.0)
CURVES = {"x": "Wd", "y": "Wd", "z": "Wk"}
K = {"x": 1.4, "y": 1.4, "z": 1.0}
#: The W filters start from rest on an abruptly started sine: for 60 s at 2-6 Hz the whole-record
#: a_w and VDV differ from the closed forms by at most 5e-4 (measured); 2e-3 leaves room for that.
REL = 2e-3


def _gain(axis: str, f: float) -> float:
    """|W(f)| of the axis's weighting, the analog response (independent of the digital filter)."""
    return float(abs(iso2631.frequency_response(CURVES[axis], f)))


def _write(path, t, columns: dict):
    names = list(columns)
    rows = np.column_stack([t] + [columns[n] for n in names])
    path.write_text("t," + ",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n"
                                                             for row in rows))
    return path


def _assess(argv, tmp_path, name="a.json"):
    out = tmp_path / name
    code = cli.main(["assess", *map(str, argv), "--json", str(out)])
    assert code == 0
    return json.loads(out.read_text())


#: x 1.0 m/s^2 at 2 Hz, y 0.6 at 3 Hz, z 1.5 at 6 Hz, 60 s
SINES = {"x": (1.0, 2.0), "y": (0.6, 3.0), "z": (1.5, 6.0)}


@pytest.fixture(scope="module")
def three(tmp_path_factory):
    folder = tmp_path_factory.mktemp("axes")
    t = np.arange(int(60 * FS)) / FS
    path = _write(folder / "seat.csv", t, {f"a{axis}": A * np.sin(2 * np.pi * f * t)
                                           for axis, (A, f) in SINES.items()})
    return path, t.size / FS


def test_each_axis_gives_the_closed_forms_of_its_sine(three, tmp_path, capsys):
    path, T = three
    data = _assess(["--seat", path, "--columns", "t=t,ax=ax,ay=ay,az=az", "--hours", "6"], tmp_path)
    out = capsys.readouterr().out
    hours = 6.0
    for axis, (A, f) in SINES.items():
        s = data["axes"][axis]
        W = _gain(axis, f)
        a_w, vdv = A * W / SQRT2, A * W * (3 * T / 8) ** 0.25
        assert s["weighting"] == CURVES[axis] and s["k"] == K[axis] and s["k_comfort"] == 1.0
        assert s["a_w"] == pytest.approx(a_w, rel=REL)
        assert s["vdv"] == pytest.approx(vdv, rel=REL)
        assert s["k_a_w"] == pytest.approx(K[axis] * a_w, rel=REL)
        assert s["k_vdv"] == pytest.approx(K[axis] * vdv, rel=REL)
        assert s["a8"] == pytest.approx(K[axis] * a_w * math.sqrt(hours / 8), rel=REL)
        assert s["vdv_exposure"] == pytest.approx(K[axis] * vdv * (hours * 3600 / T) ** 0.25, rel=REL)
        # hours_to_* go with the square and the fourth power of the value: twice and four times REL
        assert s["hours_to_eav"] == pytest.approx(8 * (0.5 / (K[axis] * a_w)) ** 2, rel=2 * REL)
        assert s["hours_to_elv"] == pytest.approx(8 * (1.15 / (K[axis] * a_w)) ** 2, rel=2 * REL)
        assert s["hours_to_eav_vdv"] == pytest.approx(T * (9.1 / (K[axis] * vdv)) ** 4 / 3600, rel=4 * REL)
        assert s["hours_to_elv_vdv"] == pytest.approx(T * (21 / (K[axis] * vdv)) ** 4 / 3600, rel=4 * REL)
        assert s["caution_zone"]["k_a_w"] == s["k_a_w"]
    o = data["overall"]
    expected = {axis: K[axis] * A * _gain(axis, f) / SQRT2 for axis, (A, f) in SINES.items()}
    governing = max(expected, key=expected.get)
    assert governing == "z"  # x 0.89 x 1.4 / sqrt 2 = 0.88, z 1.58 / sqrt 2 = 1.12 m/s^2
    assert o["a8_axis"] == governing and o["vdv_axis"] == governing
    assert o["a8"] == data["axes"]["z"]["a8"] and o["vdv_exposure"] == data["axes"]["z"]["vdv_exposure"]
    assert o["hours_to_eav"] == data["axes"]["z"]["hours_to_eav"]
    # the comfort vector sum of the closed forms, k = 1 on every axis
    a_v = math.sqrt(sum((A * _gain(axis, f) / SQRT2) ** 2 for axis, (A, f) in SINES.items()))
    assert o["a_v"] == pytest.approx(a_v, rel=REL)
    assert o["a_v"] == pytest.approx(math.sqrt(sum(data["axes"][a]["a_w"] ** 2 for a in "xyz")), rel=1e-12)
    assert o["comfort"] == exposure.comfort_reactions(o["a_v"])
    # z's A(8) 1.12 sqrt(6/8) = 0.97: above the action value, below the limit; VDV the same way
    assert o["exceeded"] == {"a8_action": True, "a8_limit": False, "vdv_action": True, "vdv_limit": False}
    assert o["action_value_exceeded"] and not o["limit_value_exceeded"]
    assert o["axes_assessed"] == ["x", "y", "z"] and o["axes_not_given"] == []
    assert data["files"] == {"floor": None, "seat": str(path)}
    assert "the highest axis: z" in out and f"vector sum a_v {o['a_v']:.3f} m/s^2 of axes x, y, z" in out


def _two_axes(tmp_path, x_aw: float, z_aw: float, name: str):
    """A 20 s record of x at 2 Hz and z at 6 Hz sized to the weighted RMS x_aw and z_aw (m/s^2)."""
    t = np.arange(int(20 * FS)) / FS
    ax = x_aw * SQRT2 / _gain("x", 2.0) * np.sin(2 * np.pi * 2.0 * t)
    az = z_aw * SQRT2 / _gain("z", 6.0) * np.sin(2 * np.pi * 6.0 * t)
    return _write(tmp_path / name, t, {"ax": ax, "az": az})


@pytest.mark.parametrize("x_aw, z_aw, governing", [(0.5, 0.6, "x"), (0.4, 0.6, "z")])
def test_the_governing_axis_is_the_highest_k_a_w_not_the_highest_a_w(tmp_path, x_aw, z_aw, governing, capsys):
    # z's a_w 0.6 is the larger, but 1.4 x 0.5 = 0.70 > 0.6 governs; 1.4 x 0.4 = 0.56 < 0.6 does not
    path = _two_axes(tmp_path, x_aw, z_aw, "seat.csv")
    data = _assess(["--seat", path, "--columns", "t=t,ax=ax,az=az"], tmp_path)
    o = data["overall"]
    assert o["a8_axis"] == governing and o["vdv_axis"] == governing
    assert o["a8"] == pytest.approx(max(1.4 * x_aw, z_aw), rel=REL)  # 8 h: A(8) = k a_w
    assert o["a_v"] == pytest.approx(math.hypot(x_aw, z_aw), rel=REL)
    assert o["axes_assessed"] == ["x", "z"] and o["axes_not_given"] == ["y"]
    assert "y" not in data["axes"]
    out = capsys.readouterr().out
    assert f"the highest axis: {governing}" in out and "axis y not given" in out


def test_a_shock_axis_governs_the_vdv_while_a_steady_axis_governs_a8(tmp_path):
    """x: a steady 2 Hz sine; z: 6 Hz bursts, 1 s in every 10 s. z's a_w is the smaller, its VDV
    the larger (VDV / a_w goes with duty^(-1/4)). The expected values come from iso2631 directly."""
    t = np.arange(int(40 * FS)) / FS
    ax = 0.5 * SQRT2 / _gain("x", 2.0) * np.sin(2 * np.pi * 2.0 * t)
    burst = (t % 10.0) < 1.0
    az = np.where(burst, 1.6 * SQRT2 / _gain("z", 6.0) * np.sin(2 * np.pi * 6.0 * t), 0.0)
    path = _write(tmp_path / "seat.csv", t, {"ax": ax, "az": az})
    data = _assess(["--seat", path, "--columns", "t=t,ax=ax,az=az"], tmp_path)
    expected = {axis: (K[axis] * iso2631.weighted_rms(a, FS, CURVES[axis]), K[axis] * iso2631.vdv(a, FS, CURVES[axis]))
                for axis, a in (("x", ax), ("z", az))}
    assert expected["x"][0] > expected["z"][0] and expected["z"][1] > expected["x"][1]
    o = data["overall"]
    assert o["a8_axis"] == "x" and o["vdv_axis"] == "z"
    assert o["a8"] == pytest.approx(expected["x"][0], rel=1e-9)
    assert o["vdv_exposure"] == pytest.approx(expected["z"][1] * (8 * 3600 / 40.0) ** 0.25, rel=1e-9)
    assert o["hours_to_eav"] == data["axes"]["x"]["hours_to_eav"]
    assert o["hours_to_eav_vdv"] == data["axes"]["z"]["hours_to_eav_vdv"]


def test_one_axis_alone_is_assessed_and_said_so(three, tmp_path, capsys):
    path, T = three
    full = _assess(["--seat", path, "--columns", "t=t,ax=ax,ay=ay,az=az"], tmp_path, "full.json")
    capsys.readouterr()
    only = _assess(["--seat", path, "--columns", "t=t,az=az"], tmp_path, "z.json")
    out = capsys.readouterr().out
    assert list(only["axes"]) == ["z"] and only["axes"]["z"] == full["axes"]["z"]
    o = only["overall"]
    assert o["axes_assessed"] == ["z"] and o["axes_not_given"] == ["x", "y"]
    assert o["a8_axis"] == "z" and o["a_v"] == only["axes"]["z"]["a_w"]
    assert "assessed: axis z of the seat surface (z W_k, k = 1); axes x, y not given" in out
    assert "vector sum a_v" in out and "of axis z:" in out


def test_x_read_as_an_axis_gives_the_one_axis_numbers(three, tmp_path, capsys):
    """ax= and a= on the same column: x is W_d with k = 1.4 either way, so the axis's summary holds
    the one-axis seat summary unchanged; the one-axis JSON keeps its keys and has no new ones."""
    path, _ = three
    one = _assess(["--seat", path, "--columns", "t=t,a=ax"], tmp_path, "one.json")
    axis = _assess(["--seat", path, "--columns", "t=t,ax=ax"], tmp_path, "axis.json")
    x = axis["axes"]["x"]
    assert {k: x[k] for k in one["seat"]} == one["seat"]
    assert set(x) - set(one["seat"]) == {"weighting", "k", "k_comfort", "k_a_w", "k_vdv"}
    assert set(one) == {"hours", "k_health", "k_comfort", "weighting", "floor", "seat", "seat_percent",
                        "seat_percent_vdv", "files"}
    assert one["weighting"] == "Wd" and one["k_health"] == 1.4
    assert axis["overall"]["a8"] == one["seat"]["a8"]


def test_units_a_is_the_unit_of_every_axis_without_its_own(tmp_path):
    t = np.arange(int(10 * FS)) / FS
    ax, az = 0.3 * np.sin(2 * np.pi * 2 * t), 0.5 * np.sin(2 * np.pi * 5 * t)
    si = _write(tmp_path / "si.csv", t, {"ax": ax, "az": az})
    mixed = _write(tmp_path / "g.csv", t, {"ax": ax / 9.80665, "az": az * 1000})
    ref = _assess(["--seat", si, "--columns", "t=t,ax=ax,az=az"], tmp_path, "si.json")
    got = _assess(["--seat", mixed, "--columns", "t=t,ax=ax,az=az", "--units", "a=g,az=mm/s^2"], tmp_path, "g.json")
    for axis in ("x", "z"):
        assert got["axes"][axis]["a_w"] == pytest.approx(ref["axes"][axis]["a_w"], rel=1e-12)


def test_the_api_refuses_an_unknown_axis():
    a = np.sin(2 * np.pi * 2 * np.arange(4000) / FS)
    with pytest.raises(SeatrigError, match="unknown axis 'w'"):
        exposure.evaluate_axes({"w": a}, FS)
    with pytest.raises(SeatrigError, match="unknown axis 'w'"):
        exposure.axes_assessment({"w": exposure.evaluate(a, FS)})
    with pytest.raises(SeatrigError, match="no axis"):
        exposure.axes_assessment({})


def _bad(tmp_path):
    t = np.arange(int(4 * FS)) / FS
    a = np.sin(2 * np.pi * 3 * t)
    good = _write(tmp_path / "good.csv", t, {"ax": a, "ay": a, "az": a})
    nan = a.copy()
    nan[100] = np.nan
    slow_t = np.arange(800) / 200.0
    return {
        "unknown key": (["--seat", good, "--columns", "t=t,ax=ax,aq=ay"], "--columns 'aq=ay' is not understood"),
        "missing column": (["--seat", good, "--columns", "t=t,ax=ax,az=AccZ"], "has no column 'AccZ'"),
        "nan": (["--seat", _write(tmp_path / "nan.csv", t, {"ax": a, "ay": nan}), "--columns", "t=t,ax=ax,ay=ay"],
                "data row 101: ay is nan"),
        "zero axis": (["--seat", _write(tmp_path / "zero.csv", t, {"ax": a, "az": 0 * a}), "--columns",
                       "t=t,ax=ax,az=az"], "the z acceleration (az = 'az') is zero throughout"),
        "slow": (["--seat", _write(tmp_path / "slow.csv", slow_t, {"az": np.sin(slow_t)}), "--columns", "t=t,az=az"],
                 "200 Hz: W_d and W_k need more than 400 Hz"),
        "a and an axis": (["--seat", good, "--columns", "t=t,a=ax,az=az"], "names both a=ax"),
        "floor": (["--seat", good, "--floor", good, "--seat-columns", "t=t,az=az"], "--floor with the seat's axes"),
        "floor axes": (["--seat", good, "--floor", good, "--floor-columns", "az=az", "--seat-columns", "a=ax"],
                       "the floor is one record"),
        "plots": (["--seat", good, "--columns", "t=t,az=az", "--plots", tmp_path / "figs"], "--plots draws one"),
        "unit of an axis not read": (["--seat", good, "--columns", "t=t,az=az", "--units", "ax=g"],
                                     "the axis ax is not read"),
        "unit of an axis, one record": (["--seat", good, "--columns", "t=t,a=ax", "--units", "az=g"],
                                        "no axis column is read"),
        "hours": (["--seat", good, "--columns", "t=t,az=az", "--hours", "25"], "--hours"),
    }


@pytest.mark.parametrize("case", ["unknown key", "missing column", "nan", "zero axis", "slow", "a and an axis",
                                  "floor", "floor axes", "plots", "unit of an axis not read",
                                  "unit of an axis, one record", "hours"])
def test_bad_axes_input_is_one_line_exit_2_and_writes_nothing(tmp_path, case, capsys):
    argv, message = _bad(tmp_path)[case]
    try:
        code = cli.main(["assess", *map(str, argv), "--json", str(tmp_path / "out.json")])
    except SystemExit as exc:  # argparse's refusals: one line, status 2
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "out.json").exists() and not (tmp_path / "figs").exists()


def test_the_docs_example_and_factor_table_are_a_run_and_the_code_s(three, tmp_path, capsys):
    """docs/exposure.md, "The seat's three axes": its table of factors is exposure.AXES, its example
    table is this run of the 60 s sines (--hours 6), as printed, and so are the sentences after it."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "exposure.md").read_text()
    section = text[text.index("## The seat's three axes"):text.index("## What is computed")]
    rows = {cells[0]: cells[1:] for cells in ([c.strip() for c in line.strip().strip("|").split("|")]
                                              for line in section.splitlines() if line.lstrip().startswith("|"))}
    for axis, name in (("x", "x (fore-aft)"), ("y", "y (lateral)"), ("z", "z (vertical)")):
        weighting, k_health, k_comfort = rows[name]
        spec = exposure.AXES[axis]
        assert (weighting, float(k_health), float(k_comfort)) == (spec["weighting"].replace("W", "W_"),
                                                                  spec["k_health"], spec["k_comfort"])
    path, _ = three
    data = _assess(["--seat", path, "--columns", "t=t,ax=ax,ay=ay,az=az", "--hours", "6"], tmp_path)
    capsys.readouterr()
    for label, key, fmt in (("a_w (m/s²)", "a_w", "{:.4f}"), ("k a_w (m/s²)", "k_a_w", "{:.4f}"),
                            ("VDV (m/s^1.75)", "vdv", "{:.4f}"), ("A(8) for 6 h (m/s²)", "a8", "{:.4f}"),
                            ("exposure VDV for 6 h (m/s^1.75)", "vdv_exposure", "{:.2f}")):
        assert rows[label] == [fmt.format(data["axes"][a][key]) for a in "xyz"], label
    o = data["overall"]
    assert f"A(8) = {o['a8']:.3f} m/s² and the exposure VDV {o['vdv_exposure']:.1f} m/s^1.75, both from z" in section
    assert f"a_v = {o['a_v']:.3f} m/s² (\"{' / '.join(o['comfort'])}\")" in " ".join(section.split())
    # the closed forms quoted: A |W| / sqrt 2 and A |W| (3T/8)^(1/4) of the sines
    for axis, (A, f) in SINES.items():
        W = _gain(axis, f)
        assert f"{W:.3f}" in section and f"{A * W / SQRT2:.4f}" in section and f"{A * W * (3 * 60 / 8) ** 0.25:.4f}" in section
