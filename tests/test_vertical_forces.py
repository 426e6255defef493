"""The vertical seat's force laws (docs/model.md §17): the preloaded spring and the mounted damper."""

import numpy as np
import pytest

from seatrig import forces
from seatrig.vertical import VerticalParameters, occupant


@pytest.fixture
def p():
    return VerticalParameters()


def test_preloaded_spring_carries_the_supported_weight_at_mid_stroke(p):
    occ = occupant("giacomin", 80.0)
    preload = p.preload(p.m_frame + occ.total_mass)
    assert preload == pytest.approx((15.1 + 80.0) * 9.80665)
    # at mid-stroke the spring pushes up with the preload; it resists deflection at its rate
    assert forces.preloaded_spring_force(0.0, p.spring_rate, preload) == -preload
    assert forces.preloaded_spring_force(0.01, p.spring_rate, preload) == pytest.approx(100.0 - preload)
    assert forces.preloaded_spring_force(-0.01, p.spring_rate, preload) == pytest.approx(-100.0 - preload)


def test_buffers_act_at_both_ends_of_the_stroke(p):
    f = lambda u: forces.buffer_force(u, p.k_b1, p.k_b3, p.q_C, p.q_T)
    assert f(0.0399) == 0.0 and f(-0.0399) == 0.0
    assert f(0.045) == pytest.approx(28e3 * 0.005) and f(-0.045) == pytest.approx(-28e3 * 0.005)
    assert f(-0.055) == pytest.approx(-(28e3 * 0.015 + 4e8 * 0.005 ** 3))


@pytest.mark.parametrize("ratio", [0.5, 0.7, 1.0, 1.3])
def test_a_mounted_damper_is_the_damper_with_areas_times_the_ratio(p, ratio):
    """ratio F_c(ratio w): the rod moves ratio times as fast and its force reaches the seat times
    ratio; Q = A ratio |w| and the force per area are those of a piston of area ratio A."""
    args = list(p.damper_arguments())
    scaled = args.copy()
    scaled[2], scaled[3] = ratio * args[2], ratio * args[3]  # A_A, A_B
    for w in (-0.5, -0.05, -1e-4, 0.0, 1e-4, 0.02, 0.3):
        assert forces.mounted_damper_force(w, ratio, *args) == pytest.approx(forces.damper_force(w, *scaled), rel=1e-12)
        assert forces.mounted_damper_tangent(w, ratio, *args) == pytest.approx(forces.damper_tangent(w, *scaled), rel=1e-12)
    # and the tangent is the force's slope
    for w in (-0.2, 0.01, 0.2):
        dw = 1e-7
        slope = (forces.mounted_damper_force(w + dw, ratio, *args) - forces.mounted_damper_force(w - dw, ratio, *args)) / (2 * dw)
        assert forces.mounted_damper_tangent(w, ratio, *args) == pytest.approx(slope, rel=1e-5)


def test_the_mounted_damper_at_small_velocity_is_ratio_squared_times_c_lam(p):
    c_lam = forces.damper_coefficients(1.0, *p.damper_arguments())[0]
    assert forces.mounted_damper_tangent(0.0, 0.7, *p.damper_arguments()) == pytest.approx(0.49 * c_lam)


def air_args(p, supported_mass):
    return (p.air_gauge_pressure(supported_mass), p.air_area, p.air_volume, p.polytropic_index, p.atmosphere)


def test_the_levelled_air_spring_carries_the_weight_at_mid_stroke(p):
    q = p.replace(spring_type="air")
    args = air_args(q, 90.0)
    assert forces.air_spring_force(0.0, *args) == pytest.approx(-90.0 * 9.80665, rel=1e-12)
    # compressing it (u < 0) pushes harder, polytropically: p0 (V0 / (V0 + A u))^n
    u = -0.02
    p0 = args[0] + q.atmosphere
    expected = -(p0 * (q.air_volume / (q.air_volume + q.air_area * u)) ** 1.4 - q.atmosphere) * q.air_area
    assert forces.air_spring_force(u, *args) == pytest.approx(expected, rel=1e-12)
    assert q.mid_stroke_rate(90.0) == pytest.approx(1.4 * p0 * q.air_area ** 2 / q.air_volume, rel=1e-12)
    for u in (-0.03, 0.0, 0.02):
        du = 1e-7
        slope = (forces.air_spring_force(u + du, *args) - forces.air_spring_force(u - du, *args)) / (2 * du)
        assert forces.air_spring_tangent(u, *args) == pytest.approx(slope, rel=1e-6)


def test_an_isothermal_air_spring_follows_boyle(p):
    q = p.replace(spring_type="air", polytropic_index=1.0)
    args = air_args(q, 80.0)
    p0 = args[0] + q.atmosphere
    for u in (-0.04, 0.03):
        v = q.air_volume + q.air_area * u
        gauge = -forces.air_spring_force(u, *args) / q.air_area
        assert (gauge + q.atmosphere) * v == pytest.approx(p0 * q.air_volume, rel=1e-12)


def test_spring_type_is_checked():
    from seatrig.errors import SeatrigError
    with pytest.raises(SeatrigError, match="spring_type"):
        VerticalParameters(spring_type="leaf")
    with pytest.raises(SeatrigError, match="polytropic_index"):
        VerticalParameters(polytropic_index=1.6)
