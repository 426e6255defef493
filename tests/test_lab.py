"""The virtual laboratory on the MuJoCo rig: identified figures against the force laws."""

import json
import os

import numpy as np
import pytest

from seatrig import Parameters, SeatrigError, forces, lab
from seatrig.cli import main

OPTIMISED = dict(d_s=1.5e-3, d_o=0.8e-3, l_o=25e-3, delta_f=0.4)


@pytest.fixture(scope="module", params=["nominal", "optimised"])
def characterised(request):
    p = Parameters.nominal() if request.param == "nominal" else Parameters.nominal().with_design(**OPTIMISED)
    return p, lab.characterise(p, request.param)


def c_lam(p, sign):
    return forces.damper_coefficients(sign, p.d_o, p.l_o, p.A_A, p.A_B, p.alpha_o, p.nu, p.rho,
                                      p.zeta_turbulent, p.zeta_extra)[0]


def test_spring_rate_matches_the_coil_formula(characterised):
    p, r = characterised
    formula = p.G * p.d_s ** 4 / (8 * p.D_s ** 3 * p.n)
    assert r.figures["spring_rate"] == pytest.approx(formula, rel=0.02)
    # the loop is a real hysteresis: friction + damping separate the strokes
    assert r.figures["hysteresis_half_width"] > 0.5 * p.delta_f * p.friction_stiffness / (p.beta_f + p.gamma_f)


def test_the_buffer_shows_beyond_the_free_travel(characterised):
    p, r = characterised
    c = r.curves["force_deflection"]
    outer = np.abs(c["u"]) > p.q_T + 2e-3
    residual = np.abs(c["force"][outer]) - r.figures["spring_rate"] * np.abs(c["u"][outer])
    assert np.min(residual) > 0  # the buffer adds force at 12-15 mm


def test_low_velocity_damping_is_the_laminar_coefficient(characterised):
    p, r = characterised
    assert r.figures["damping_low_velocity_B"] == pytest.approx(c_lam(p, 1.0), rel=0.03)
    assert r.figures["damping_low_velocity_A"] == pytest.approx(c_lam(p, -1.0), rel=0.03)
    at = {d["velocity"]: d["force"] for d in r.figures["damping_forces"]}
    for v, F in at.items():
        law = forces.damper_force(v, p.d_o, p.l_o, p.A_A, p.A_B, p.alpha_o, p.nu, p.rho, p.zeta_turbulent, p.zeta_extra)
        assert F == pytest.approx(law, rel=0.03)


def test_friction_sliding_and_breakaway_forces(characterised):
    p, r = characterised
    asymptote = p.delta_f * p.friction_stiffness / (p.beta_f + p.gamma_f)
    assert r.figures["sliding_force"] == pytest.approx(asymptote, rel=0.01)
    assert r.figures["sliding_force"] <= asymptote  # approached from below
    assert r.figures["breakaway_force"] == pytest.approx(p.delta_f * p.F_fs, rel=0.02)


def test_the_frame_is_held(characterised):
    p, r = characterised
    assert r.figures["held_frame_drift"] < 1e-3 * 2e-3  # < 0.1 % of the smallest amplitude


def test_amplitude_beyond_the_physical_travel_is_refused():
    p = Parameters.nominal()
    with pytest.raises(SeatrigError, match="physical travel of \\+/-20 mm"):
        lab.characterise(p, tests=lab.default_tests(spring_amplitude=25e-3))
    lab.check_amplitudes(p, lab.default_tests(spring_amplitude=25e-3), travel_limit=30e-3)  # allowed when raised


def test_cli_json_csv_and_figure(tmp_path, capsys):
    out, js = tmp_path / "lab", tmp_path / "lab.json"
    assert main(["lab", "--out", str(out), "--json", str(js), "--compare", "d_s=1.5e-3", "--compare", "delta_f=0.4"]) == 0
    data = json.loads(js.read_text())
    for key in ("spring_rate", "breakaway_force", "sliding_force", "damping_forces"):
        assert key in data and key in data["compare"]
    assert data["spring_rate"] == pytest.approx(Parameters.nominal().spring_rate, rel=0.02)
    assert data["compare"]["spring_rate"] == pytest.approx(Parameters.nominal().with_design(d_s=1.5e-3).spring_rate, rel=0.02)
    assert data["compare"]["sliding_force"] < data["sliding_force"]
    names = sorted(os.listdir(out))
    assert "lab_characteristics.png" in names
    assert "lab_the_paper_s_seat_force_deflection.csv" in names and "lab_changed_friction.csv" in names
    header = (out / "lab_the_paper_s_seat_friction.csv").read_text().splitlines()[0]
    assert header == "t,u,w,force,friction"
    # a result file as the second design
    result = tmp_path / "result.json"
    result.write_text(json.dumps({"design": OPTIMISED}))
    assert main(["lab", "--out", str(tmp_path / "lab2"), "--compare", str(result), "--labels", "a", "b"]) == 0


def test_cli_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["lab", "--out", str(out), "--damper-amplitude", "0.05"]) == 2
    assert "physical travel" in capsys.readouterr().err
    assert main(["lab", "--out", str(out), "--format", "jpg"]) == 2
    assert main(["lab", "--out", str(out), "--compare", str(tmp_path / "missing.json")]) == 2
    assert not out.exists()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["lab", "--out", str(blocker / "sub")]) == 2


def test_the_test_amplitudes_have_one_home(monkeypatch, capsys):
    """The CLI's defaults and its help follow seatrig.lab's constants (changed here on purpose)."""
    from seatrig.cli import build_parser
    monkeypatch.setattr(lab, "DAMPER_TEST_AMPLITUDE_M", 11e-3)
    monkeypatch.setattr(lab, "DAMPER_TEST_FREQUENCIES_HZ", (0.5, 2.0))
    args = build_parser().parse_args(["lab"])
    assert args.damper_amplitude == 11e-3
    assert (args.spring_amplitude, args.friction_amplitude) == (lab.SPRING_TEST_AMPLITUDE_M,
                                                                 lab.FRICTION_TEST_AMPLITUDE_M)
    with pytest.raises(SystemExit) as exited:
        main(["lab", "--help"])
    assert exited.value.code == 0
    help_text = " ".join(capsys.readouterr().out.split())  # as the user reads it, rewrapped
    assert "sines 0.5 and 2 Hz 11 mm (damper alone)" in help_text
    # the paper's values (Fig. 5) in the text the CLI and the report print
    monkeypatch.undo()
    assert lab.describe_tests(lab.default_tests()) == ("triangle 0.1 Hz 15 mm (whole suspension), sines 0.83 and "
                                                       "1.66 Hz 12.5 mm (damper alone), triangle 1 Hz 2 mm "
                                                       "(damper removed)")
