"""`seatrig compare`: designs side by side on one floor; each design's numbers are exactly what
`simulate --parameters FILE --json` writes for it (and, for a result.json, what the
optimisation recorded), and every bad input is one line with nothing written."""

import json

import pytest

from seatrig import comparison as compare
from seatrig import excitation as ex
from seatrig.cli import main
from seatrig.parameters import Parameters

# a seat that is not the paper's (heavier operator, less friction, thinner spring wire)
MY_SEAT = {"m2": 70.0, "F_fs": 120.0, "d_s": 1.6e-3}
RUNAWAY = "k_b1 = 0.0\nk_b3 = 0.0\nd_s = 0.3e-3\nF_fs = 0.0\na_f = 0.0\nb_f = 1e-6\n"  # no buffer, no spring


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A 6 s floor, two parameters files, optimize's own result.json (of the paper's seat), the
    same without 'parameters' (design only, as seatrig wrote it before it recorded the whole
    seat) and one that records every parameter of MY_SEAT at that design."""
    d = tmp_path_factory.mktemp("compare")
    ex.band_limited_noise(duration=6.0).to_csv(d / "floor.csv")
    (d / "my_seat.toml").write_text("".join(f"{k} = {v!r}\n" for k, v in MY_SEAT.items()))
    (d / "soft.toml").write_text("delta_f = 0.5\nd_o = 1.2e-3\n")
    assert main(["optimize", "--travel-limit", "0.02", "--budget", "8", "--excitation", str(d / "floor.csv"),
                 "--out", str(d / "opt"), "--workers", "1", "--pool", "threads"]) == 0
    result = json.loads((d / "opt" / "result.json").read_text())
    result.pop("parameters", None)
    (d / "old").mkdir()
    (d / "old" / "result.json").write_text(json.dumps(result))
    full = Parameters.nominal().replace(**MY_SEAT).with_design(**result["design"])
    (d / "full").mkdir()
    (d / "full" / "result.json").write_text(json.dumps({**result, "parameters": full.to_dict()}))
    return d


def _compare(work, *files, extra=()):
    return main(["compare", *(str(work / f) for f in files), "--excitation", str(work / "floor.csv"), *extra])


def test_each_design_s_json_is_exactly_simulate_s(work, tmp_path, capsys):
    files = ["my_seat.toml", "opt/result.json", "old/result.json", "full/result.json", "soft.toml"]
    assert _compare(work, *files, extra=["--json", str(tmp_path / "c.json")]) == 0
    designs = json.loads((tmp_path / "c.json").read_text())["designs"]
    assert [d["source"] for d in designs] == [str(work / f) for f in files]
    for f, design in zip(files, designs):
        out = tmp_path / f"{f.replace('/', '_')}.json"
        assert main(["simulate", "--parameters", str(work / f), "--excitation", str(work / "floor.csv"),
                     "--json", str(out)]) == 0
        simulated = json.loads(out.read_text())
        assert set(simulated) <= set(design)
        for key, value in simulated.items():  # every number, the parameters, the exposure, the engineering
            assert design[key] == value, f"{f}: {key}"
    by = dict(zip(files, designs))
    # a parameters file is on the paper's seat; so is a result.json's bare design; 'parameters' wins
    assert by["my_seat.toml"]["parameters"] == Parameters.nominal().replace(**MY_SEAT).to_dict()
    assert by["old/result.json"]["parameters"] == by["opt/result.json"]["parameters"]  # optimised on the paper's
    assert by["old/result.json"]["parameters"]["m2"] == 53.4 and by["full/result.json"]["parameters"]["m2"] == 70.0
    assert by["old/result.json"]["parameters_from"].startswith("its design variables on the paper's seat")
    assert by["full/result.json"]["parameters_from"] == "every parameter from the file's 'parameters'"
    assert by["my_seat.toml"]["differs_from_paper"] == {"m2": 70.0, "d_s": 1.6e-3, "F_fs": 120.0}
    assert by["my_seat.toml"]["engineering"]["breakaway_friction_force_N"] == 120.0
    for d in designs:  # the share of samples beyond the free travel, from the record
        assert (d["buffer_contact_fraction"] > 0) == d["buffer_contact"] and 0 <= d["buffer_contact_fraction"] < 1


def test_a_result_json_gives_the_numbers_its_optimisation_recorded(work, tmp_path):
    # optimize re-simulated its answer on the same floor: compare must find the very same numbers
    assert _compare(work, "opt/result.json", "soft.toml", extra=["--json", str(tmp_path / "c.json")]) == 0
    design = json.loads((tmp_path / "c.json").read_text())["designs"][0]
    recorded = json.loads((work / "opt" / "result.json").read_text())
    for key in ("tfe", "travel", "vdv_ratio", "max_deflection", "buffer_contact", "exposure"):
        assert design[key] == recorded[key], key


def test_a_simulate_json_is_a_design_with_every_parameter(work, tmp_path):
    sim = tmp_path / "sim.json"
    assert main(["simulate", "--parameters", str(work / "my_seat.toml"), "--set", "delta_f=0.6",
                 "--excitation", str(work / "floor.csv"), "--json", str(sim)]) == 0
    assert _compare(work, sim, "soft.toml", extra=["--json", str(tmp_path / "c.json")]) == 0
    design = json.loads((tmp_path / "c.json").read_text())["designs"][0]
    simulated = json.loads(sim.read_text())
    assert design["parameters_from"] == "every parameter from the file's 'parameters'"
    assert design["parameters"]["m2"] == 70.0 and design["parameters"]["delta_f"] == 0.6
    assert all(design[key] == value for key, value in simulated.items())


def test_the_table_has_the_designs_as_columns(work, capsys):
    assert _compare(work, "my_seat.toml", "old/result.json", extra=["--hours", "4"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert any(ln.startswith("design 1") and "differs from the paper's seat in m2=70, d_s=0.0016, F_fs=120" in ln
               for ln in lines)
    assert any(ln.startswith("design 2") and "its design variables on the paper's seat" in ln for ln in lines)
    header = next(ln for ln in lines if ln.startswith("(4 h of exposure)"))
    assert header.split()[-2:] == ["my_seat.toml", "result.json"]
    for row in ("TFE (-)", "travel s_tx (mm)", "max |u| (mm)", "buffer contact", "seat A(8) (m/s^2)",
                "seat VDV (m/s^1.75)", "h to EAV A(8) 0.5", "h to ELV A(8) 1.15", "SEAT (%)", "spring rate (N/m)",
                "damper at -0.1 m/s (N)", "damper at +0.1 m/s (N)", "breakaway friction (N)", "sliding friction (N)"):
        assert sum(ln.startswith(row) for ln in lines) == 1, row
    # 4959 N/m x (1.6 / 1.8)^4 for the 1.6 mm wire (MODEL.md §3, k_s proportional to d_s^4)
    assert next(ln for ln in lines if ln.startswith("spring rate (N/m)")).split()[-2] == "3096"
    assert "for 4 h" in lines[-1] and lines[-1].startswith("floor (the same for every design)")


def test_plots_overlay_every_design(work, tmp_path, capsys):
    folder = tmp_path / "figs"
    assert _compare(work, "my_seat.toml", "soft.toml", extra=["--plots", str(folder)]) == 0
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["compare_forces.png", "compare_psd.png", "compare_transmissibility.png"]
    assert all((folder / n).stat().st_size > 10_000 for n in names)


def test_labels_tell_equal_file_names_apart():
    assert compare.labels_for(["front/points/03/result.json", "front/points/07/result.json", "seat.toml"]) == \
        ["03/result.json", "07/result.json", "seat.toml"]
    assert compare.labels_for(["a/seat.toml", "a/seat.toml"]) == ["seat.toml", "seat.toml (2)"]


@pytest.mark.parametrize("files, content, status, message", [
    (["my_seat.toml", "missing.toml"], None, 2, "missing.toml does not exist"),
    (["my_seat.toml", "empty.json"], '{"tfe": 0.9, "travel": 0.01}', 2, "empty.json holds no parameters"),
    (["my_seat.toml", "pareto.json"], '{"points": [{"design": {}}, {"design": {}}]}', 2, "holds 2 Pareto points"),
    (["my_seat.toml"], None, 2, "compare needs at least 2 designs"),
    (["my_seat.toml", "runaway.toml"], RUNAWAY, 3, "design {work}/runaway.toml: simulation diverged"),
])
def test_bad_input_is_one_line_and_writes_nothing(work, tmp_path, capsys, files, content, status, message):
    if content is not None:
        (tmp_path / files[-1]).write_text(content)
    paths = [str(work / f) if (work / f).exists() else str(tmp_path / f) for f in files]
    floor = ex.band_limited_noise(duration=10.0, rms_acceleration=30.0) if status == 3 else None
    if floor is not None:  # loud enough for the runaway seat to leave +/-0.2 m
        floor.to_csv(tmp_path / "loud.csv")
    capsys.readouterr()
    code = main(["compare", *paths, "--excitation", str(tmp_path / "loud.csv") if floor else str(work / "floor.csv"),
                 "--json", str(tmp_path / "c.json"), "--plots", str(tmp_path / "figs")])
    err = capsys.readouterr()
    assert code == status
    assert message.format(work=tmp_path) in err.err and err.err.count("\n") == 1
    assert not (tmp_path / "c.json").exists() and not (tmp_path / "figs").exists()
    assert "TFE" not in err.out


def test_compare_is_a_command_of_the_cli(capsys):
    with pytest.raises(SystemExit) as info:
        main(["compare", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "FILE [FILE ...]" in out and "--hours" in out and "--plots" in out and "result.json" in out


def test_every_parameters_option_takes_a_result_json(work):
    from seatrig.cli import build_parser
    from seatrig.commands.common import parameters_from
    design = json.loads((work / "opt" / "result.json").read_text())["design"]
    args = build_parser().parse_args(["simulate", "--parameters", str(work / "old" / "result.json"),
                                      "--set", "F_fs=99"])
    p = parameters_from(args)
    assert p.design == design and p.F_fs == 99.0
    args = build_parser().parse_args(["optimize", "--parameters", str(work / "full" / "result.json"),
                                      "--travel-limit", "0.02", "--out", "o"])
    assert parameters_from(args) == Parameters.nominal().replace(**MY_SEAT).with_design(**design)
