"""Hostile input: every case a fuzz campaign found giving wrong numbers, losing
data, a traceback or a leftover. A user error is one line `seatrig: error: ...` with exit
status 2 and nothing written; a simulation that diverges is exit status 3 and says so."""

import hashlib
import os

import pytest

from seatrig import Parameters, SeatrigError
from seatrig import excitation as ex
from seatrig.cli import main


def one_line_error(capsys, status_expected=2) -> str:
    """The one stderr line of a refused command (its exit status already checked), besides the
    progress lines a long command prints off a terminal before it stops."""
    err = capsys.readouterr().err
    lines = [line for line in err.strip().splitlines() if not line.startswith("progress: ")]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    if status_expected == 2:
        assert lines[0].startswith("seatrig: error: "), err
    return lines[0]


def tree(folder) -> dict:
    """Every file under `folder` with the SHA-256 of its bytes (folders as None, anything that
    is not a regular file, a FIFO say, by its mode: opening a FIFO would wait for a writer)."""
    import stat
    out = {}
    for root, dirs, names in os.walk(folder):
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), folder)] = None
        for n in names:
            path = os.path.join(root, n)
            mode = os.lstat(path).st_mode
            out[os.path.relpath(path, folder)] = hashlib.sha256(open(path, "rb").read()).hexdigest() \
                if stat.S_ISREG(mode) else stat.filemode(mode)
    return out


@pytest.fixture(scope="module")
def short_floor(tmp_path_factory):
    path = tmp_path_factory.mktemp("floor") / "floor.csv"
    ex.band_limited_noise(duration=4.0).to_csv(path)
    return str(path)


# --- parameters files and values (defects 7, 8, 14) -------------------------------------------

def test_a_huge_integer_in_a_parameters_file_is_one_line(tmp_path, capsys):
    path = tmp_path / "seat.toml"
    path.write_text("d_s = 1" + "0" * 400 + "\n")
    assert main(["simulate", "--parameters", str(path), "--json", str(tmp_path / "out.json")]) == 2
    line = one_line_error(capsys)
    assert str(path) in line and "d_s" in line and "must be a number in m" in line
    assert len(line) < 300 and "0" * 30 not in line  # the 401 digits are not quoted
    assert not (tmp_path / "out.json").exists()


@pytest.mark.parametrize("content, shown, hidden", [
    ("d_s = 1979-05-27\n", "d_s = 1979-05-27 is not allowed", "datetime"),
    ("k12 = 07:32:00\n", "k12 = 07:32:00 is not allowed", "datetime"),
    ("gamma_f = nan\n", "gamma_f = nan 1/m is not allowed: must be finite (", "finite and finite"),
])
def test_parameter_messages_show_values_as_the_file_writes_them(tmp_path, content, shown, hidden):
    from seatrig import parameter_files
    path = tmp_path / "seat.toml"
    path.write_text(content)
    with pytest.raises(SeatrigError) as exc:
        parameter_files.load(path)
    assert shown in str(exc.value) and hidden not in str(exc.value)


def test_numpy_numbers_are_shown_as_numbers_in_messages():
    import numpy as np
    with pytest.raises(SeatrigError) as exc:
        Parameters.nominal().replace(d_s=np.float64(-1e-3))
    assert "d_s = -0.001 m is not allowed" in str(exc.value) and "np." not in str(exc.value)
    from seatrig import robustness
    p = Parameters.nominal()
    with pytest.raises(SeatrigError) as exc:  # a tolerance reaching a negative diameter
        robustness.draw_samples(p, {"d_o": 2e-3}, 20, 0)
    assert "np." not in str(exc.value) and "float64" not in str(exc.value)


@pytest.mark.parametrize("name", ["m1", "m2", "m3"])
@pytest.mark.parametrize("value", ["1e-300", "1e-16", "1e-14", "0.0009"])
def test_masses_below_a_gram_are_refused_where_parameters_are_read(name, value):
    with pytest.raises(SeatrigError) as exc:
        Parameters.nominal().with_text_settings([f"{name}={value}"])
    message = str(exc.value)
    assert f"parameter {name} = " in message and ">= 0.001 kg" in message and "\n" not in message
    Parameters.nominal().replace(**{name: 1e-3})  # the bound itself is allowed


@pytest.mark.parametrize("command", [
    ["simulate"], ["pareto", "--out", "{tmp}/p"], ["optimize", "--travel-limit", "0.01", "--out", "{tmp}/o"],
    ["robustness", "--tolerance", "d_s=±1%", "--out", "{tmp}/r"], ["lab", "--out", "{tmp}/l"]])
def test_a_mass_below_mujocos_minimum_is_the_same_one_line_everywhere(tmp_path, capsys, command):
    argv = [a.format(tmp=tmp_path) for a in command] + ["--set", "m2=1e-300"]
    assert main(argv) == 2
    line = one_line_error(capsys)
    assert line == "seatrig: error: parameter m2 = 1e-300 kg is not allowed: must be finite and >= 0.001 kg " \
                   "(body part in contact with the backrest)"
    assert list(tmp_path.iterdir()) == []  # refused before any folder is made


# --- assess (defects 13, 14, 15) ------------------------------------------------------------------

def _record(path, a, rate=1000.0):
    import numpy as np
    t = np.arange(a.size) / rate
    path.write_text("t,a\n" + "\n".join(f"{ti:.4f},{ai:.6f}" for ti, ai in zip(t, a)) + "\n")
    return str(path)


@pytest.fixture()
def sine_and_zero(tmp_path):
    import numpy as np
    t = np.arange(4001) / 1000.0
    return _record(tmp_path / "sine.csv", np.sin(2 * np.pi * 3 * t)), _record(tmp_path / "zero.csv", 0 * t)


@pytest.mark.parametrize("hours", ["1e9", "24.5", "25", "0", "-1", "inf"])
def test_assess_refuses_more_hours_than_a_day_has(sine_and_zero, hours, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["assess", "--seat", sine_and_zero[0], "--hours", hours])
    assert exc.value.code == 2
    line = one_line_error(capsys)
    assert "--hours" in line and "at most 24 h" in line
    from seatrig import exposure  # the API refuses the same
    with pytest.raises(SeatrigError, match="at most 24 h"):
        exposure.a8(1.0, 25.0)


def test_assess_takes_a_whole_day(sine_and_zero, capsys):
    assert main(["assess", "--seat", sine_and_zero[0], "--hours", "24"]) == 0
    assert "for 24 h" in capsys.readouterr().out


@pytest.mark.parametrize("which", ["seat", "floor"])
def test_an_all_zero_record_is_one_line_and_leaves_no_plots_folder(sine_and_zero, tmp_path, which, capsys):
    sine, zero = sine_and_zero
    seat, floor = (zero, sine) if which == "seat" else (sine, zero)
    argv = ["assess", "--seat", seat, "--floor", floor, "--plots", str(tmp_path / "figs"),
            "--json", str(tmp_path / "a.json")]
    assert main(argv) == 2
    line = one_line_error(capsys)
    assert f"{which} file {zero}" in line and "zero throughout" in line and "nan" not in line
    assert not (tmp_path / "figs").exists() and not (tmp_path / "a.json").exists()


def test_an_all_zero_seat_record_alone_is_refused_not_printed_as_nan(sine_and_zero, capsys):
    assert main(["assess", "--seat", sine_and_zero[1]]) == 2  # it printed nan and "reached after never"
    assert "zero throughout" in one_line_error(capsys)


def test_assess_refuses_a_json_target_that_is_not_a_file_before_anything(sine_and_zero, tmp_path, capsys):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    assert main(["assess", "--seat", sine_and_zero[0], "--json", str(fifo), "--plots", str(tmp_path / "figs")]) == 2
    assert "FIFO" in one_line_error(capsys) and not (tmp_path / "figs").exists()


# --- a divergence is reported as such, exit 3 (defects 5, 10) -------------------------------------

def test_lab_reports_a_blown_up_test_as_diverged_not_as_numbers(tmp_path, capsys):
    """--set n=1e-7: a spring of 9.4e11 N/m drags the held 1e10 kg frame 16 mm; the lab printed
    'sliding -8127666.1 N' and exited 0."""
    out = tmp_path / "lab"
    status = main(["lab", "--set", "n=1e-7", "--out", str(out), "--json", str(tmp_path / "lab.json"),
                   "--records", str(tmp_path / "records")])
    captured = capsys.readouterr()
    assert status == 3, captured.err
    assert "diverged" in captured.err and len(captured.err.strip().splitlines()) == 1
    assert "sliding" not in captured.out and "spring rate" not in captured.out
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no folder, no file


@pytest.mark.parametrize("compare", [False, True])
def test_the_lab_api_and_the_reports_lab_section_raise_diverged(compare):
    from seatrig import lab
    from seatrig.errors import SimulationDiverged
    blown = Parameters.nominal().replace(n=1e-7)
    tests = lab.default_tests()
    with pytest.raises(SimulationDiverged, match="diverged"):
        if compare:  # the report characterises both designs the same way
            [lab.characterise(p, label, tests) for p, label in ((Parameters.nominal(), "conventional"),
                                                                 (blown, "optimised"))]
        else:
            lab.test_record(blown, tests[0])


FAST = ["--pool", "threads", "--workers", "1"]


def _search(command, floor, out, *extra):
    """argv of a small optimize or pareto run on the short floor."""
    size = ["--travel-limit", "0.01", "--budget", "16"] if command == "optimize" else \
        ["--points", "2", "--budget", "16", "--fill", "0"]
    return [command, "--excitation", floor, *size, *FAST, "--out", str(out), *extra]


def test_pareto_and_robustness_report_a_diverging_design_as_diverged(short_floor, tmp_path, capsys):
    """--set k12=1e12: exit 2 and "every corner design of the bounds failed to simulate"."""
    for argv in (_search("pareto", short_floor, tmp_path / "p", "--set", "k12=1e12"),
                 _search("optimize", short_floor, tmp_path / "o", "--set", "k12=1e12"),
                 ["robustness", "--excitation", short_floor, "--set", "k12=1e12", "--tolerance", "d_s=±1%",
                  "--samples", "2", *FAST[2:], "--out", str(tmp_path / "r")]):
        assert main(argv) == 3, argv
        line = one_line_error(capsys, status_expected=3)
        assert line.startswith("seatrig: ") and "diverged" in line
    assert list(tmp_path.iterdir()) == []  # and no journal, study, checkpoint or folder is left


def test_a_travel_range_below_every_design_is_refused_before_anything_is_written(short_floor, tmp_path, capsys):
    own = tmp_path / "mine"
    own.mkdir()
    (own / "notes.txt").write_text("the user's own file")
    for out in (tmp_path / "new", own):
        assert main(_search("pareto", short_floor, out, "--travel-range", "0.0001", "0.0002")) == 2
        line = one_line_error(capsys)
        assert "below every design's travel" in line and "0.1 to 0.2 mm" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]
    assert tree(own) == {"notes.txt": hashlib.sha256(b"the user's own file").hexdigest()}


@pytest.mark.parametrize("command", ["optimize", "pareto"])
def test_a_resume_into_a_folder_that_does_not_exist_makes_nothing(short_floor, tmp_path, command, capsys):
    assert main(_search(command, short_floor, tmp_path / "new", "--resume")) == 2
    assert "does not exist" in one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def finished_runs(short_floor, tmp_path_factory):
    """A finished optimize folder and a finished Pareto folder (made once for the module)."""
    root = tmp_path_factory.mktemp("runs")
    assert main(_search("optimize", short_floor, root / "opt")) == 0
    assert main(_search("pareto", short_floor, root / "front")) == 0
    return root


@pytest.mark.parametrize("case", ["pareto into optimize", "optimize into pareto", "optimize, other limit",
                                  "optimize, other seed"])
def test_a_resume_of_another_run_is_refused_and_changes_nothing(short_floor, finished_runs, tmp_path, case, capsys):
    import shutil
    source, command, extra, why = {
        "pareto into optimize": ("opt", "pareto", [], "is the journal of a 'seatrig optimize' run"),
        "optimize into pareto": ("front", "optimize", [], "is the journal of a 'seatrig pareto' run"),
        "optimize, other limit": ("opt", "optimize", ["--travel-limit", "0.011"], "other settings"),
        "optimize, other seed": ("opt", "optimize", ["--seed", "5"], "other settings"),
    }[case]
    folder = tmp_path / source
    shutil.copytree(finished_runs / source, folder)
    with open(folder / "journal.jsonl", "ab") as fh:  # a torn last line: a resume would repair it
        fh.write(b'{"key": "torn')
    before = tree(folder)
    capsys.readouterr()
    assert main(_search(command, short_floor, folder, *extra, "--resume")) == 2
    line = one_line_error(capsys)
    assert "--resume" in line and why in line and "nothing in the folder was changed" in line
    assert tree(folder) == before


def test_the_journal_never_replaces_another_runs_journal(tmp_path):
    from seatrig.optimisation.journal import Journal
    path = tmp_path / "journal.jsonl"
    theirs = Journal(path, {"kind": "pareto", "seed": 0}).start()
    theirs.record("a", {"tfe": 0.9})
    before = path.read_bytes()
    for settings, message in (({"kind": "body", "names": ["m2"]}, "'seatrig pareto' run, not of this "
                                                                   "'seatrig identify --fit' one"),
                              ({"kind": "pareto", "seed": 1}, "made with other settings")):
        with pytest.raises(SeatrigError, match=message):
            Journal(path, settings).load()
        assert path.read_bytes() == before
    assert Journal(path, {"kind": "pareto", "seed": 0}).load().get("a") == {"tfe": 0.9}


def test_a_journal_from_before_the_seat_model_choice_resumes_as_the_horizontal_seat(tmp_path):
    """Its settings have no "model": the horizontal seat's run, resumed by the same settings with
    the horizontal model, never by the vertical seat's."""
    from seatrig.optimisation.journal import Journal
    from seatrig.seat_models import seat_model
    path = tmp_path / "journal.jsonl"
    old = Journal(path, {"kind": "pareto", "seed": 0}).start()
    old.record("a", {"tfe": 0.9})
    before = path.read_bytes()
    horizontal = {"kind": "pareto", "seed": 0, "model": seat_model("horizontal").describe()}
    assert Journal(path, horizontal).load().get("a") == {"tfe": 0.9}
    for settings in ({"kind": "pareto", "seed": 0, "model": seat_model("vertical", "giacomin").describe()},
                     {**horizontal, "seed": 1}):
        with pytest.raises(SeatrigError, match="made with other settings"):
            Journal(path, settings).load()
        assert path.read_bytes() == before


def test_an_interrupted_pareto_study_names_its_own_folder_to_resume(short_floor, tmp_path, capsys):
    """The ε Ctrl-C hint said 'state saved in DIR/points/01', inviting a resume of that folder."""
    from seatrig.optimisation import OptimisationInterrupted, pareto_study
    from seatrig.commands.stopping import interrupted

    def stop_in_a_point(info):
        if info.get("point") == 1:
            raise KeyboardInterrupt

    floor = ex.load_csv(short_floor)
    kw = dict(points=2, budget=16, fill=0, seed=0, method="epsilon")
    with pytest.raises(OptimisationInterrupted) as caught:
        pareto_study(Parameters.nominal(), floor, out_dir=tmp_path / "study", progress=stop_in_a_point, **kw)
    assert caught.value.folder == tmp_path / "study" and "points" not in str(caught.value)
    assert interrupted(caught.value.folder, caught.value.generation, "pareto") == 130
    hint = capsys.readouterr().err
    assert f"saved in {tmp_path / 'study'} " in hint and "points" not in hint
    again = pareto_study(Parameters.nominal(), floor, out_dir=tmp_path / "study", resume=True, **kw)
    assert again.points == pareto_study(Parameters.nominal(), floor, **kw).points  # the hint's folder resumes


# --- outputs: all checked before any is written (defects 6, 13) --------------------------------------

@pytest.mark.parametrize("bad", ["folder", "fifo", "file's folder"])
def test_simulate_checks_every_output_before_writing_any(short_floor, tmp_path, bad, capsys):
    """--json out.json --csv DIR wrote out.json, then failed on the folder."""
    target = {"folder": tmp_path / "histories", "fifo": tmp_path / "pipe.csv",
              "file's folder": tmp_path / "plain.txt" / "h.csv"}[bad]
    if bad == "folder":
        target.mkdir()
    elif bad == "fifo":
        os.mkfifo(target)
    else:
        target.parent.write_text("a file, not a folder")
    before = tree(tmp_path)
    argv = ["simulate", "--excitation", short_floor, "--json", str(tmp_path / "out.json"), "--csv", str(target),
            "--plots", str(tmp_path / "figs")]
    assert main(argv) == 2
    assert str(target) in one_line_error(capsys) or bad == "file's folder"
    assert tree(tmp_path) == before  # no out.json, no figs folder


def test_simulate_writes_through_a_symlink_and_keeps_it(short_floor, tmp_path, capsys):
    real = tmp_path / "results" / "out.json"
    real.parent.mkdir()
    real.write_text("{}")
    link = tmp_path / "latest.json"
    link.symlink_to(real)
    assert main(["simulate", "--excitation", short_floor, "--json", str(link)]) == 0
    import json
    assert link.is_symlink() and "tfe" in json.loads(real.read_text())


def test_a_fifo_as_parameters_template_is_refused_not_replaced(tmp_path, capsys):
    import stat
    fifo = tmp_path / "seat.toml"
    os.mkfifo(fifo)
    assert main(["parameters", "--toml", str(fifo)]) == 2
    assert "FIFO" in one_line_error(capsys) and stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.parametrize("case, shown", [
    ("body = { m2 = 1" + "0" * 400 + " }", "m2 = an integer of 401 digits kg is not allowed"),
    ("body = { m2 = 1e-300 }", "m2 = 1e-300 kg is not allowed: must be finite and >= 0.001 kg"),
    ("weight = 1979-05-27", "weight = 1979-05-27 must be a finite number > 0"),
    ("mass_ratio = 1" + "0" * 400, "mass_ratio = an integer of 401 digits is not allowed"),
    ('excitation = { kind = "sine", frequency = 1, amplitude = 0.01, duration = 1' + "0" * 400 + " }",
     "duration an integer of 401 digits s is not allowed"),
])
def test_a_cases_file_with_hostile_values_is_one_line(tmp_path, case, shown):
    from seatrig.cases import load_cases
    path = tmp_path / "cases.toml"
    path.write_text(f'[[case]]\nname = "a"\n{case}\n')
    with pytest.raises(SeatrigError) as exc:
        load_cases(path, Parameters.nominal())
    message = str(exc.value)
    assert shown in message and str(path) in message and "datetime" not in message and "\n" not in message


def test_search_settings_show_numpy_numbers_as_numbers():
    import numpy as np
    from seatrig.optimisation import SearchSettings
    for options, shown in (({"sigma0": np.float64(2.0)}, "sigma0 2.0 is not"),
                           ({"penalty": np.float64(-1.0)}, "penalty weight -1.0 is not"),
                           ({"timestep": np.float64(0.01)}, "timestep 0.01 s is not")):
        with pytest.raises(SeatrigError) as exc:
            SearchSettings(**options)
        assert shown in str(exc.value) and "np." not in str(exc.value)
    with pytest.raises(SeatrigError, match="sigma0 an integer of 401 digits"):
        SearchSettings(sigma0=10 ** 400)


@pytest.mark.parametrize("command", ["simulate", "lab", "robustness"])
@pytest.mark.parametrize("step", ["1e-7", "9e-6"])
def test_a_step_beyond_the_excitations_highest_rate_is_one_line(short_floor, tmp_path, command, step, capsys):
    """--timestep 1e-7 with a CSV floor tried to allocate 5 GiB (a traceback) or waited for it."""
    argv = {"simulate": ["simulate", "--excitation", short_floor],
            "lab": ["lab", "--out", str(tmp_path / "lab")],
            "robustness": ["robustness", "--excitation", short_floor, "--tolerance", "d_s=±1%",
                           "--out", str(tmp_path / "r")]}[command]
    assert main([*argv, "--timestep", step]) == 2
    line = one_line_error(capsys)
    assert "--timestep" in line and "at least 1e-05 s" in line
    assert list(tmp_path.iterdir()) == []
