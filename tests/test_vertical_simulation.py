"""The vertical rig's simulation (docs/model.md §17) against hand-computed answers: the linear
frequency response, static rest at mid-stroke, the energy balance, divergence."""

import math

import numpy as np
import pytest

from reference_model import bouc_wen_along, buffer_energy, damper_force
from seatrig import forces
from seatrig.errors import SimulationDiverged
from seatrig.excitation import Excitation
from seatrig.excitation import signals as ex
from seatrig.vertical import VerticalParameters, occupant, simulate_vertical

G = 9.80665


def linear_seat(**changes):
    """Linear elements only: no friction, the throttle damper on its laminar branch (a turbulent
    floor too small to reach at these velocities, equal piston areas), no buffer contact."""
    return VerticalParameters().replace(delta_f=0.0, zeta_turbulent=1e-12, A_B=1.77e-4, **changes)


def linear_damping(p):
    c_lam = forces.damper_coefficients(1.0, *p.damper_arguments())[0]
    return p.mounting_ratio ** 2 * c_lam


def analytic_frf(p, occ, f):
    """Seat (cushion) / platform and each sprung mass / platform, complex, from the linear
    equations written by hand: the cushion side m_c = m_frame + rigid on the suspension
    (k_s, c_s), each sprung mass m_i on (k_i, c_i) to the cushion."""
    w = 2 * np.pi * f
    k_s, c_s = p.mid_stroke_rate(p.m_frame + occ.total_mass), linear_damping(p)
    n = len(occ.masses)
    K = np.zeros((n + 1, n + 1), complex)
    K[0, 0] = -w ** 2 * (p.m_frame + occ.rigid_mass) + k_s + 1j * w * c_s
    rhs = np.zeros(n + 1, complex)
    rhs[0] = k_s + 1j * w * c_s
    for i, (m, k, c) in enumerate(zip(occ.masses, occ.stiffnesses, occ.dampings), start=1):
        z = k + 1j * w * c
        K[0, 0] += z
        K[0, i] = K[i, 0] = -z
        K[i, i] = -w ** 2 * m + z
    return np.linalg.solve(K, rhs)


def measured(signal, reference, t, f):
    """Complex amplitude ratio of two steady sines at f (least squares on sin and cos)."""
    basis = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])
    s = np.linalg.lstsq(basis, signal, rcond=None)[0]
    r = np.linalg.lstsq(basis, reference, rcond=None)[0]
    return complex(s[1], -s[0]) / complex(r[1], -r[0])  # A sin + B cos = Re[(B - jA) e^(jwt)]


#: The 1 ms scheme's error against the analytic response, measured (first order in the step,
#: as the horizontal rig's: it halves with the step): at most 0.6 % in magnitude and 17 mrad in
#: phase up to 6 Hz. The bounds leave less than a factor 2 over that.
FRF_MAGNITUDE_TOLERANCE = 1e-2
FRF_PHASE_TOLERANCE = 0.025


def _frf_errors(p, occ, f, timestep=1e-3, acceleration=0.8):
    """(seat, head) relative errors of the simulated sine response at f against the analytic one
    (platform acceleration amplitude in m/s^2)."""
    periods = max(12, int(round(4.0 * f)))
    amplitude = acceleration / (2 * np.pi * f) ** 2
    e = ex.sine(f, amplitude, (periods + 8) / f, fade=4.0 / f, sample_rate=1.0 / timestep)
    r = simulate_vertical(p, occ, e, timestep=timestep)
    assert np.max(np.abs(r.u)) < p.q_C  # linear: no buffer contact
    steady = (r.t > 6.0 / f) & (r.t < e.duration - 4.0 / f)  # between the fades, the transient gone
    want = analytic_frf(p, occ, f)
    seat = measured(r.a[steady], r.floor_a[steady], r.t[steady], f) / want[0] - 1
    head = measured(r.a_a[steady], r.floor_a[steady], r.t[steady], f) / want[1] - 1 if occ.masses else 0j
    return seat, head


@pytest.mark.parametrize("name", ["rigid75", "giacomin", "wei_griffin"])
def test_linear_rig_follows_its_analytic_frequency_response(name):
    p, occ = linear_seat(), occupant(name)
    for f in (1.0, 1.7, 3.0, 6.0):
        for err in _frf_errors(p, occ, f):
            assert abs(abs(1 + err) - 1) <= FRF_MAGNITUDE_TOLERANCE, (name, f, err)
            assert abs(np.angle(1 + err)) <= FRF_PHASE_TOLERANCE, (name, f, err)


def test_a_levelled_air_spring_at_small_amplitude_follows_its_linearised_response():
    """The air spring's mid-stroke rate n p0 A^2 / V0 in the linear response; at 0.2 m/s^2 the
    deflection stays within a few mm, where the rate changes by well under 1 %."""
    p, occ = linear_seat(spring_type="air"), occupant("giacomin")
    for f in (1.0, 1.3, 3.0):
        for err in _frf_errors(p, occ, f, acceleration=0.2):
            assert abs(abs(1 + err) - 1) <= FRF_MAGNITUDE_TOLERANCE, (f, err)
            assert abs(np.angle(1 + err)) <= FRF_PHASE_TOLERANCE, (f, err)


def test_the_frequency_response_converges_to_the_analytic_one():
    """A quarter of the step takes the error down about fourfold: what remains at 1 ms is the
    scheme's, not the model's."""
    p, occ = linear_seat(), occupant("giacomin")
    coarse = _frf_errors(p, occ, 6.0, 1e-3)
    fine = _frf_errors(p, occ, 6.0, 0.25e-3)
    for c, f in zip(coarse, fine):
        assert abs(f) <= 0.3 * abs(c)


@pytest.mark.parametrize("name, mass", [("rigid75", None), ("giacomin", 55.0), ("giacomin", 110.0),
                                        ("wei_griffin", 75.0)])
def test_the_weight_adjustment_holds_the_occupant_at_mid_stroke(name, mass):
    """No input: the preload (the supported weight) holds the seat at u = 0 from the start,
    with friction (delta_f = 1) and without (delta_f = 0)."""
    n = 10_001
    still = Excitation(np.zeros(n), np.zeros(n), np.zeros(n), 1000.0)
    for delta_f, spring in ((0.0, "coil"), (1.0, "coil"), (0.0, "air")):
        r = simulate_vertical(VerticalParameters(delta_f=delta_f, spring_type=spring), occupant(name, mass), still)
        assert np.max(np.abs(r.u)) < 1e-9
        assert np.max(np.abs(r.x_a)) < 1e-9 and np.max(np.abs(r.x_b)) < 1e-9
        assert np.max(np.abs(r.a)) < 1e-9


def test_a_mistuned_weight_adjustment_settles_where_statics_says():
    """Without the matching preload the seat sags by the missing weight over the spring rate
    (a check that gravity and the preload act as stated)."""
    occ = occupant("giacomin", 75.0)
    light = occupant("giacomin", 60.0)
    p = VerticalParameters(delta_f=0.0)
    n = 20_001
    still = Excitation(np.zeros(n), np.zeros(n), np.zeros(n), 1000.0)
    from seatrig.vertical.simulation import V_PRELOAD, VerticalStepper
    s = VerticalStepper(p, occ, still)
    s._p[V_PRELOAD] = p.preload(p.m_frame + light.total_mass)  # adjusted for a 60 kg person
    r = s.run()
    assert r.u[-1] == pytest.approx(-15.0 * G / p.spring_rate, rel=1e-3)


# --- the energy balance ------------------------------------------------------------------------
# Where the platform's work goes, from the recorded motion and the laws written from the page
# (tests/reference_model.py's damper and buffer), as tests/test_properties.py does for the
# horizontal rig: the platform's work = damper + body dampers + friction + change of stored
# energy (kinetic, gravity, spring with its preload, buffers, body springs). ENERGY_TOLERANCE
# is the horizontal rig's bound on what remains once the scheme's first-order term is out.
ENERGY_TOLERANCE = 2e-3


def energy_balance(r):
    p, occ, h = r.parameters, r.occupant, r.timestep
    m_c = p.m_frame + occ.rigid_mass
    M = m_c + occ.total_mass - occ.rigid_mass
    preload = M * p.gravity
    xs, vs = r.floor_x, r.floor_v
    u = r.z - xs
    sprung = [(r.x_a, r.v_a, r.a_a), (r.x_b, r.v_b, r.a_b)][:len(occ.masses)]
    if p.spring_type == "air":  # the gas's energy: p_atm A u + p0 V0 / (n - 1) ((V0 / V)^(n - 1) - 1)
        p0, A, V0, n_ = preload / p.air_area + p.atmosphere, p.air_area, p.air_volume, p.polytropic_index
        spring_energy = p.atmosphere * A * u + p0 * V0 / (n_ - 1) * ((V0 / (V0 + A * u)) ** (n_ - 1) - 1)
        spring = -(p0 * (V0 / (V0 + A * u)) ** n_ - p.atmosphere) * A
    else:
        spring_energy = 0.5 * p.spring_rate * u ** 2 - preload * u
        spring = p.spring_rate * u - preload
    stored = 0.5 * m_c * r.v ** 2 + p.gravity * m_c * r.z + spring_energy + buffer_energy(u, p)
    for (x, v, _), m, k in zip(sprung, occ.masses, occ.stiffnesses):
        ref = m * p.gravity / k
        stored = stored + 0.5 * m * (r.v + v) ** 2 + p.gravity * m * (r.z + x) + 0.5 * k * (x - ref) ** 2
    mean = lambda y: 0.5 * (y[:-1] + y[1:])
    W, VS = mean(r.v - vs), mean(vs)
    dynamic = m_c * r.a[:-1]  # the masses' momentum rate; the suspension passes it plus the weight
    for (_, _, a), m in zip(sprung, occ.masses):
        dynamic = dynamic + m * a[:-1]
    floor_power = (dynamic + M * p.gravity) * VS
    ratio = p.mounting_ratio
    w = r.v - vs
    in_window = np.abs(w) <= p.v_s * (1 + 1e-9)
    slipping = ~in_window[:-1] & ~in_window[1:]
    F_fk = bouc_wen_along(u, 0.0, p.friction_stiffness(M), p.beta_f, p.gamma_f, 64)
    friction = np.where(slipping, p.delta_f * F_fk[:-1], r.F_f[:-1])
    body = sum(c * mean(v) ** 2 for (_, v, _), c in zip(sprung, occ.dampings)) if sprung else 0.0
    terms = {"floor_work": h * np.sum(floor_power), "floor_work_gross": h * np.sum(np.abs(dynamic * VS)),  # the weight's share cancels over a run
             "damper": h * np.sum(ratio * damper_force(ratio * W, p) * W), "friction": h * np.sum(friction * W),
             "body_dampers": h * np.sum(body), "stored_change": stored[-1] - stored[0],
             "max_F_fk_difference": float(np.max(np.abs(F_fk - r.F_fk)))}
    spring = spring + np.sign(u) * (p.k_b1 * np.clip(np.abs(u) - p.q_C, 0, None)
                                    + p.k_b3 * np.clip(np.abs(u) - p.q_T, 0, None) ** 3)
    terms["scheme_first_order"] = -0.5 * h * h * np.sum(spring[:-1] * r.floor_a[:-1])
    terms["residual"] = terms["floor_work"] - (terms["damper"] + terms["friction"] + terms["body_dampers"]
                                               + terms["stored_change"])
    return terms


@pytest.mark.parametrize("name, level, delta_f, spring", [
    ("giacomin", 1.5, 0.3, "coil"), ("wei_griffin", 3.0, 0.6, "coil"), ("rigid75", 6.0, 0.2, "coil"),
    ("giacomin", 4.0, 0.3, "air")])
def test_the_platforms_work_is_dissipated_or_stored(name, level, delta_f, spring):
    e = ex.band_limited_noise(duration=10.0, f_low=0.5, f_high=10.0, seed=5, fade=1.0, rms_acceleration=level)
    r = simulate_vertical(VerticalParameters(delta_f=delta_f, spring_type=spring), occupant(name), e)
    terms = energy_balance(r)
    closing = terms["residual"] - terms["scheme_first_order"]
    print(name, {k: f"{v:.5g}" for k, v in terms.items()})
    assert abs(closing) <= ENERGY_TOLERANCE * terms["floor_work_gross"], terms
    assert terms["max_F_fk_difference"] <= 1e-3 * max(1.0, delta_f * 90.0)
    assert terms["damper"] > 0 and terms["friction"] > 0
    if name != "rigid75":
        assert terms["body_dampers"] > 0.03 * terms["floor_work"]
    if name == "rigid75":
        assert r.buffer_contact  # the buffers take part


def test_divergence_raises_never_a_number():
    e = ex.sine(4.0, 0.4, 4.0, fade=1.0)  # 0.4 m at 4 Hz: the seat cannot follow, far past its stroke
    with pytest.raises(SimulationDiverged, match="vertical simulation diverged"):
        # no buffers and next to no damping (a 20 mm orifice): nothing stops the seat
        simulate_vertical(VerticalParameters(k_b1=0.0, k_b3=0.0, d_o=0.02), occupant("rigid75"), e)


def test_seat_value_of_a_rigid_seat_is_100():
    """A seat that cannot move on its suspension (very stiff, heavily damped) passes the platform's motion."""
    e = ex.band_limited_noise(duration=8.0, seed=2, fade=1.0)
    r = simulate_vertical(VerticalParameters(spring_rate=1e8, delta_f=0.0), occupant("rigid75"), e)
    assert r.seat_percent == pytest.approx(100.0, abs=0.5)


def test_the_public_mj_step_path_gives_the_same_record(monkeypatch):
    e = ex.band_limited_noise(duration=4.0, seed=4, fade=0.5, rms_acceleration=2.0)
    p = VerticalParameters()
    fast = simulate_vertical(p, occupant("wei_griffin"), e)
    monkeypatch.setenv("SEATRIG_MJ_STEP", "public")
    public = simulate_vertical(p, occupant("wei_griffin"), e)
    assert np.array_equal(fast.record, public.record)


def test_the_vertical_rig_carries_the_values_written():
    from seatrig.vertical.rig import build_vertical_rig
    p = VerticalParameters(m_frame=20.0)
    rig = build_vertical_rig(p, occupant("wei_griffin", 80.0))
    m = rig.model
    assert m.nv == 3 and len(rig.sprung_dof) == 2
    assert float(np.sum(m.body_mass)) == pytest.approx(100.0)
    assert m.opt.gravity[2] == -p.gravity
    assert build_vertical_rig(p, occupant("rigid75")).model.nv == 1  # the sprung bodies deleted
