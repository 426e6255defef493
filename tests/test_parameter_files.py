"""Parameters files (`--parameters FILE.toml`, `seatrig parameters --toml`)."""

import json
import subprocess
import sys
import tomllib

import pytest

from seatrig import excitation as ex
from seatrig import parameter_files
from seatrig.cli import build_parser
from seatrig.errors import SeatrigError
from seatrig.parameters import Parameters


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "seatrig.cli", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.mark.subprocess
def test_template_holds_every_parameter_with_its_table_value_and_unit(tmp_path, capsys):
    r = run("parameters", "--toml", str(tmp_path / "all.toml"))
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "all.toml").read_text()
    data = tomllib.loads(text)
    assert set(data) == set(Parameters.names())
    # the paper's Table 1 and 2 values, typed here independently of the code
    assert data["m2"] == 53.4 and data["k12"] == 50735.0 and data["d_s"] == 1.8e-3 and data["F_fs"] == 150.0
    assert data["breakaway_sign"] == "active_force" and data["delta_f_scales_static"] is True
    line = next(ln for ln in text.splitlines() if ln.startswith("k12 "))
    assert "N/m" in line and "stiffness" in line
    assert parameter_files.load(tmp_path / "all.toml") == Parameters.nominal()
    from seatrig.cli import main
    capsys.readouterr()
    assert main(["parameters", "--toml"]) == 0
    assert tomllib.loads(capsys.readouterr().out) == data  # to stdout without a name


def test_a_subset_file_changes_only_its_names_and_set_applies_on_top(tmp_path):
    path = tmp_path / "seat.toml"
    path.write_text("# my seat\nd_s = 1.6e-3\nF_fs = 120   # N, an integer is a number too\n"
                    'breakaway_sign = "velocity"\ndelta_f_scales_static = false\n')
    p = parameter_files.load(path)
    assert (p.d_s, p.F_fs, p.breakaway_sign, p.delta_f_scales_static) == (1.6e-3, 120.0, "velocity", False)
    assert p.replace(d_s=1.8e-3, F_fs=150.0, breakaway_sign="active_force",
                     delta_f_scales_static=True) == Parameters.nominal()
    args = build_parser().parse_args(["simulate", "--parameters", str(path), "--set", "d_s=1.7e-3"])
    from seatrig.commands.common import parameters_from
    q = parameters_from(args)
    assert q.d_s == 1.7e-3 and q.F_fs == 120.0


@pytest.mark.parametrize("content, message", [
    ("d_x = 1e-3\n", "unknown parameter 'd_x'"),
    ("F_fs = -1.0\n", "F_fs = -1.0 N is not allowed: must be finite and >= 0"),
    ("delta_f = 1.5\n", "delta_f = 1.5 - is not allowed"),
    ('d_s = "thick"\n', "d_s = 'thick' is not allowed: must be a number in m"),
    ("d_s = nan\n", "d_s = nan m is not allowed"),
    ('breakaway_sign = "sideways"\n', "must be one of active_force, velocity"),
    ("delta_f_scales_static = 1\n", "must be true or false"),
    ("q_C = 0.02\n", "q_T"),  # q_T must exceed q_C: the relation is checked too
    ("[spring]\nd_s = 1e-3\n", "unknown table 'spring'"),
    ("d_s = = 1\n", "is not valid TOML"),
])
def test_bad_files_are_refused_in_one_line_naming_file_and_parameter(tmp_path, content, message):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    with pytest.raises(SeatrigError) as info:
        parameter_files.load(path)
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text


@pytest.mark.slow
@pytest.mark.subprocess
def test_cli_refuses_a_bad_file_with_exit_2_and_writes_nothing(tmp_path):
    (tmp_path / "bad.toml").write_text("k_f = 3e5\n")
    r = run("simulate", "--parameters", "bad.toml", "--json", "out.json", cwd=tmp_path)
    assert r.returncode == 2 and "unknown parameter 'k_f'" in r.stderr and "bad.toml" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "out.json").exists()
    r = run("simulate", "--parameters", "missing.toml", cwd=tmp_path)
    assert r.returncode == 2 and "does not exist" in r.stderr


@pytest.mark.parametrize("command", ["simulate", "optimize", "pareto", "lab", "report", "render", "robustness"])
def test_every_command_with_set_takes_parameters(command, tmp_path):
    path = tmp_path / "seat.toml"
    path.write_text("F_fs = 99.0\n")
    from seatrig.commands.common import parameters_from
    required = {"optimize": ["--travel-limit", "0.02", "--out", "o"], "pareto": ["--out", "o"],
                "render": ["--out", "o.mp4"], "robustness": ["--out", "o"]}
    args = build_parser().parse_args([command, "--parameters", str(path), "--set", "d_o=1.1e-3",
                                      *required.get(command, [])])
    p = parameters_from(args)
    assert p.F_fs == 99.0 and p.d_o == 1.1e-3


def test_simulate_with_a_file_equals_simulate_with_set(tmp_path):
    floor = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0).to_csv(floor)
    (tmp_path / "seat.toml").write_text("d_s = 1.6e-3\ndelta_f = 0.5\n")
    from seatrig.cli import main
    t = str(tmp_path)
    assert main(["simulate", "--excitation", f"{t}/floor.csv", "--parameters", f"{t}/seat.toml", "--json", f"{t}/a.json"]) == 0
    assert main(["simulate", "--excitation", f"{t}/floor.csv", "--set", "d_s=1.6e-3", "--set", "delta_f=0.5",
                 "--json", f"{t}/b.json"]) == 0
    ja, jb = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert ja["tfe"] == jb["tfe"] and ja["parameters"]["d_s"] == 1.6e-3
    assert main(["simulate", "--excitation", f"{t}/floor.csv", "--json", f"{t}/n.json"]) == 0
    assert json.loads((tmp_path / "n.json").read_text())["tfe"] != ja["tfe"]


# --- load_any: a parameters file or a result JSON (every --parameters, seatrig compare) -------

def test_load_any_reads_a_parameters_file_as_load_does(tmp_path):
    path = tmp_path / "seat.toml"
    path.write_text("m2 = 70\nF_fs = 120.0\n")
    loaded = parameter_files.read_any(path)
    assert loaded.parameters == parameter_files.load(path) and loaded.kind == "parameters file"
    assert loaded.origin == "parameters file: its 2 values on the paper's seat"


def test_load_any_takes_every_parameter_of_a_result_json_else_its_design_on_the_paper_s_seat(tmp_path):
    seat = Parameters.nominal().replace(m2=70.0, F_fs=120.0, breakaway_sign="velocity", d_o=1.2e-3)
    values = {k: (int(v) if k == "m2" else v) for k, v in seat.to_dict().items()}  # JSON may hold an integer
    full = tmp_path / "sim.json"
    full.write_text(json.dumps({"tfe": 0.9, "parameters": values, "design": seat.design}))
    loaded = parameter_files.read_any(full)
    assert loaded.parameters == seat and isinstance(loaded.parameters.m2, float)
    assert (loaded.kind, loaded.origin) == ("result parameters", "every parameter from the file's 'parameters'")
    design = tmp_path / "result.txt"  # read as JSON by its first character, whatever its name
    design.write_text(json.dumps({"design": {"d_s": 1.6e-3, "d_o": 1.1e-3, "l_o": 0.02, "delta_f": 0.5}, "tfe": 0.8}))
    loaded = parameter_files.read_any(design)
    assert loaded.parameters == Parameters.nominal().with_design(d_s=1.6e-3, d_o=1.1e-3, l_o=0.02, delta_f=0.5)
    assert loaded.kind == "result design" and "on the paper's seat" in loaded.origin
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"parameters": {"m2": 60.0}}))
    loaded = parameter_files.read_any(partial)
    assert loaded.parameters == Parameters.nominal().replace(m2=60.0)
    assert loaded.origin == f"1 parameters from the file's 'parameters', {len(Parameters.names()) - 1} of the paper's seat"


@pytest.mark.parametrize("name, content, message", [
    ("r.json", "[1, 2]", "holds no parameters"),
    ("r.json", '{"tfe": 0.9}', "holds no parameters: a result JSON needs 'parameters'"),
    ("r.json", "{not json", "cannot read result JSON"),
    ("r.json", '{"parameters": {"k_f": 1.0}}', "unknown parameter 'k_f' under 'parameters'"),
    ("r.json", '{"parameters": {"d_s": "thick"}}', "d_s = 'thick' is not allowed: must be a number in m"),
    ("r.json", '{"parameters": {"delta_f": 2}}', "delta_f = 2.0 - is not allowed"),
    ("r.json", '{"parameters": {"breakaway_sign": 1}}', "must be one of 'active_force', 'velocity'"),
    ("r.json", '{"design": {"d_s": 1.6e-3, "l_o": 0.02, "delta_f": 0.5}}', "lacks d_o"),
    ("r.json", '{"design": {"d_s": 1.6e-3, "d_o": 1e-3, "l_o": 0.02, "delta_f": 0.5, "m2": 70}}', "has 'm2'"),
    ("r.json", '{"design": {"d_s": 1.6e-3}, "parameters": {"d_s": 1.7e-3}}', "disagree on d_s"),
    ("r.json", '{"design": {"d_s": 1.6e-3, "d_o": 1e-3, "l_o": 0.02, "delta_f": 0.5}, "versions": {"seatrig": "99.0"}}',
     "written by seatrig 99.0"),
    ("pareto.json", '{"points": [{"design": {}}]}', "holds 1 Pareto points, not one design"),
    ("cases.json", '{"cases": [{}, {}]}', "holds 2 load cases"),
    ("missing.json", None, "does not exist"),
])
def test_load_any_refuses_what_holds_no_one_seat_in_one_line_naming_the_file(tmp_path, name, content, message):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    with pytest.raises(SeatrigError) as info:
        parameter_files.load_any(path)
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text
    with pytest.raises(SeatrigError, match="is a folder"):
        parameter_files.load_any(tmp_path)
