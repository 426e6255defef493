"""The engineering figures (seatrig.engineering) against hand computations of MODEL.md's
formulas, written out here (not by calling seatrig's force laws), and in `simulate`'s output."""

import json
import math

import pytest

from seatrig import engineering, lab
from seatrig import excitation as ex
from seatrig.cli import main
from seatrig.parameters import Parameters

# A seat that is not the paper's: another body (k_f grows with the suspended mass), a laminar
# damper at 0.1 m/s (long thin orifice), lower friction that does not scale the static force.
OTHER = dict(m2=70.0, F_fs=120.0, d_s=1.6e-3, d_o=0.8e-3, l_o=25e-3, delta_f=0.5, delta_f_scales_static=False)


def spring_rate_by_hand(p):
    # MODEL.md §3: F_k = G d_s^4 / (8 D_s^3 n) u
    return p.G * p.d_s * p.d_s * p.d_s * p.d_s / (8.0 * p.D_s * p.D_s * p.D_s * p.n)


def damper_force_by_hand(p, w):
    # MODEL.md §5, step by step, dividing by Re as the paper writes it (seatrig's law never does)
    A_side = p.A_B if w > 0 else p.A_A
    Q = A_side * abs(w)
    A_o = math.pi * p.d_o ** 2 / 4
    v_o = Q / (p.alpha_o * A_o)
    Re = 4 * Q / (math.pi * p.d_o * p.nu)
    zeta = max(64 * p.l_o / (Re * p.d_o), 1.8)
    return math.copysign(p.rho / 2 * zeta * v_o ** 2 * A_side, w)


def friction_by_hand(p):
    # MODEL.md §6: breakaway at delta_f F_fs (the static threshold; [choice] delta_f scales it,
    # F_fs alone when it does not); steady sliding k_f / (beta_f + gamma_f) times delta_f
    breakaway = p.delta_f * p.F_fs if p.delta_f_scales_static else p.F_fs
    k_f = p.a_f * (p.m1 + p.m2 + p.m3) + p.b_f
    return breakaway, p.delta_f * k_f / (p.beta_f + p.gamma_f)


@pytest.mark.parametrize("changes", [{}, OTHER], ids=["paper's seat", "another seat"])
def test_each_figure_equals_the_hand_computation(changes):
    p = Parameters.nominal().replace(**changes)
    fig = engineering.engineering_figures(p)
    assert list(fig) == list(engineering.KEYS)
    assert fig["spring_rate_N_per_m"] == pytest.approx(spring_rate_by_hand(p), rel=1e-12)
    assert fig["damper_force_N_at_-0.1_m_per_s"] == pytest.approx(damper_force_by_hand(p, -0.1), rel=1e-12)
    assert fig["damper_force_N_at_+0.1_m_per_s"] == pytest.approx(damper_force_by_hand(p, 0.1), rel=1e-12)
    breakaway, sliding = friction_by_hand(p)
    assert fig["breakaway_friction_force_N"] == pytest.approx(breakaway, rel=1e-12)
    assert fig["sliding_friction_force_N"] == pytest.approx(sliding, rel=1e-12)
    # the lab's model figures say the same
    model = lab.model_figures(p)
    assert fig["breakaway_friction_force_N"] == model["breakaway_force_model"]
    assert fig["sliding_friction_force_N"] == model["sliding_force_model"]


def test_the_paper_s_seat_gives_model_md_s_check_values():
    fig = engineering.engineering_figures(Parameters.nominal())
    assert fig["spring_rate_N_per_m"] == pytest.approx(4959, abs=0.5)         # MODEL.md §3
    assert fig["damper_force_N_at_+0.1_m_per_s"] == pytest.approx(131, abs=0.5)  # §5: Re 454, zeta 1.83
    assert fig["breakaway_friction_force_N"] == 150.0                            # §7: F_fs, delta_f = 1
    assert fig["sliding_friction_force_N"] == pytest.approx(90.3, abs=0.05)     # §6: ~90 N
    # side A (w < 0) is turbulent at 0.1 m/s: (rho/2) 1.8 A_A^3 / (alpha A_o)^2 w^2, by hand
    A_o = math.pi * 1e-3 ** 2 / 4
    assert fig["damper_force_N_at_-0.1_m_per_s"] == pytest.approx(-445 * 1.8 * 1.77e-4 ** 3 / (0.667 * A_o) ** 2 * 0.01,
                                                                 rel=1e-12)


def test_the_other_seat_s_figures_differ_where_its_parameters_do():
    fig = engineering.engineering_figures(Parameters.nominal().replace(**OTHER))
    assert fig["breakaway_friction_force_N"] == 120.0  # F_fs itself: delta_f does not scale it here
    # k_f = 2450 (15.1 + 70 + 13.2) + 161000 = 401 835 N/m, sliding 0.5 k_f / 4000
    assert fig["sliding_friction_force_N"] == pytest.approx(0.5 * 401835 / 4000, rel=1e-12)
    # the long thin orifice is laminar at 0.1 m/s both ways: MODEL.md §5's closed form c_lam w,
    # c_lam = 8 pi rho nu l_o A_side^2 / (alpha_o^2 A_o^2), stronger on side A (larger piston)
    A_o = math.pi * 0.8e-3 ** 2 / 4
    for w, area in ((-0.1, 1.77e-4), (0.1, 1.64e-4)):
        c_lam = 8 * math.pi * 890 * 4.6e-5 * 25e-3 * area ** 2 / (0.667 ** 2 * A_o ** 2)
        assert fig[f"damper_force_N_at_{w:+g}_m_per_s"] == pytest.approx(c_lam * w, rel=1e-12)
    assert fig["damper_force_N_at_-0.1_m_per_s"] < -fig["damper_force_N_at_+0.1_m_per_s"] < 0


def test_format_is_one_line_with_units():
    text = engineering.format_engineering(engineering.engineering_figures(Parameters.nominal()))
    assert text == ("spring 4959 N/m; damper -161.9 N at -0.1 m/s, +131.1 N at +0.1 m/s; "
                    "friction breakaway 150.0 N, sliding 90.3 N")


def test_simulate_prints_and_writes_them(tmp_path, capsys):
    floor = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0).to_csv(floor)
    seat = tmp_path / "seat.toml"
    seat.write_text("".join(f"{k} = {json.dumps(v)}\n" for k, v in OTHER.items()))
    assert main(["simulate", "--excitation", str(floor), "--parameters", str(seat), "--json", str(tmp_path / "s.json")]) == 0
    out = capsys.readouterr().out
    expected = engineering.engineering_figures(Parameters.nominal().replace(**OTHER))
    assert f"engineering   {engineering.format_engineering(expected)}\n" in out
    assert json.loads((tmp_path / "s.json").read_text())["engineering"] == expected
