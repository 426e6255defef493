"""The MuJoCo simulation against analytic solutions and an independent integration."""

import sys
from pathlib import Path

import numpy as np
import pytest

from reference_model import integrate, parameter_vector
from seatrig import Parameters, SimulationDiverged, criteria, simulate
from seatrig import excitation as ex
from seatrig.rig import build_rig


@pytest.fixture(scope="module")
def noise():
    return ex.band_limited_noise(duration=60.0)


@pytest.fixture(scope="module")
def last_bits(noise):
    """The noise and 4 copies changed in their last bit, as another CPU's noise is
    (benchmarks/input_sensitivity.py). Under stick-slip one record's travel moves by several per
    cent with its last bits (docs/model.md §14: up to -5.3 % against the reference here, where the
    record itself gives -3.5 %), so a scheme's travel error is judged by the median over them."""
    benchmarks = str(Path(__file__).resolve().parents[1] / "benchmarks")
    sys.path.insert(0, benchmarks)
    try:
        from input_sensitivity import last_bit_copies
    finally:
        sys.path.remove(benchmarks)
    return [noise, *last_bit_copies(noise, 4)]


def linear_parameters():
    """Friction and buffer off, damper linear (no turbulent floor, equal piston areas)."""
    return Parameters.nominal().replace(F_fs=0.0, a_f=0.0, b_f=1e-6, k_b1=0.0, k_b3=0.0,
                                        zeta_turbulent=1e-12, A_A=1.64e-4, A_B=1.64e-4)


def analytic_transmissibility(p, f):
    """Seat/floor acceleration ratio from the paper's M, C, K with the suspension linear."""
    from seatrig import forces
    c_s, _, _ = forces.damper_coefficients(1.0, p.d_o, p.l_o, p.A_A, p.A_B, p.alpha_o, p.nu, p.rho, 1.0, 0.0)
    k_s = p.spring_rate
    M = np.diag([p.m1, p.m2, p.m3])
    K = np.array([[p.k12, -p.k12, 0], [-p.k12, p.k12 + p.k2 + p.k23, -p.k23], [0, -p.k23, p.k23]], float)
    C = np.array([[p.c12, -p.c12, 0], [-p.c12, p.c12 + p.c2 + p.c23, -p.c23], [0, -p.c23, p.c23]], float)
    K[0, 0] += k_s
    C[0, 0] += c_s
    w = 2 * np.pi * f
    F = np.array([k_s + 1j * w * c_s, 0, 0])
    return np.linalg.solve(-w ** 2 * M + 1j * w * C + K, F)[0]


def test_the_model_carries_the_parameters():
    p = Parameters.nominal()
    m = build_rig(p).model
    assert list(m.body("seat_frame").mass) == [p.m1]
    assert m.joint("backrest_slide").stiffness[0] == p.k2 and m.dof_damping[m.joint("head_slide").dofadr[0]] == p.c23
    t = m.tendon("body_contact").id
    assert m.tendon_stiffness[t] == p.k12 and m.tendon_damping[t] == p.c12


@pytest.mark.parametrize("f", [0.8, 1.5, 3.0, 6.0, 10.0])
def test_linear_case_matches_the_analytic_frequency_response(f):
    p = linear_parameters()
    e = ex.sine(f, 1.0 / (2 * np.pi * f) ** 2, 16.0, fade=2.0)  # 1 m/s^2 acceleration amplitude
    r = simulate(p, e)
    t = r.t
    window = (t > 9.0) & (t < 13.0)  # steady state, before the fade-out
    basis = np.column_stack([np.sin(2 * np.pi * f * t[window]), np.cos(2 * np.pi * f * t[window])])
    seat = np.linalg.lstsq(basis, r.a1[window], rcond=None)[0]
    floor = np.linalg.lstsq(basis, r.floor_a[window], rcond=None)[0]
    measured = np.hypot(*seat) / np.hypot(*floor)
    assert measured == pytest.approx(abs(analytic_transmissibility(p, f)), rel=0.01)


def test_linear_case_tfe_from_the_spectrum(noise):
    """TFE of the linear case against the analytic |W_d H|^2 weighted over the noise's lines."""
    from seatrig import iso2631
    p = linear_parameters()
    r = simulate(p, noise)
    f = np.fft.rfftfreq(noise.n - 1, noise.dt)
    A = np.abs(np.fft.rfft(noise.a[:-1]))
    band = (f > 0.3) & (f < 15)
    W = np.abs(iso2631.frequency_response("Wd", f[band]))
    H = np.abs([analytic_transmissibility(p, fi) for fi in f[band]])
    expected = np.sqrt(np.sum((W * H * A[band]) ** 2) / np.sum((W * A[band]) ** 2))
    assert r.tfe == pytest.approx(expected, rel=0.01)


DESIGNS = [{}, {"delta_f": 0.5}, {"delta_f": 0.3, "d_s": 1.6e-3, "d_o": 1.3e-3, "l_o": 25e-3},
           {"delta_f": 0.4, "d_s": 2.2e-3, "d_o": 0.7e-3, "l_o": 5e-3}]


@pytest.mark.parametrize("design", DESIGNS + [{"delta_f": 0.2, "d_s": 1.4e-3, "d_o": 0.7e-3}])
def test_nonlinear_model_matches_an_independent_integration(noise, last_bits, design):
    p = Parameters.nominal().with_design(**design)
    acc, u = integrate(noise.x, noise.v, noise.a, noise.dt, 32, parameter_vector(p))
    tfe_ref = criteria.transmissibility_factor(acc, noise.a, noise.sample_rate)
    r = simulate(p, noise)
    assert r.tfe == pytest.approx(tfe_ref, rel=0.01)
    if p.delta_f <= 0.5:  # with full friction s_tx is ill-conditioned (MODEL.md §13)
        travel = np.median([simulate(p, record).travel for record in last_bits])
        assert travel == pytest.approx(u.max() - u.min(), rel=0.05)


@pytest.mark.parametrize("design", DESIGNS)
def test_step_size_convergence(last_bits, design):
    """MODEL.md §13: TFE within 0.5 % of the model at a 4x smaller step. s_tx: MODEL.md
    expects ~2 % once delta_f <= 0.5 and ~10 % with full friction; measured here up to 2.5 %
    (delta_f = 0.5, docs/performance.md "Accuracy"), so travel is held to 5 % (MODEL.md asks 10 %).
    Each step's criteria are the medians over the noise and its last-bit copies."""
    p = Parameters.nominal().with_design(**design)
    coarse, fine = ([simulate(p, record, step) for record in last_bits] for step in (1e-3, 0.25e-3))
    median = lambda runs, name: np.median([getattr(r, name) for r in runs])  # noqa: E731
    assert median(coarse, "tfe") == pytest.approx(median(fine, "tfe"), rel=0.005)
    assert median(coarse, "travel") == pytest.approx(median(fine, "travel"), rel=0.05 if p.delta_f <= 0.5 else 0.10)


@pytest.mark.parametrize("design", [{}, {"d_s": 1.5e-3, "delta_f": 0.3}, {"d_o": 0.8e-3}])
def test_the_physics_only_model_steps_the_scene_s_record_bit_for_bit(noise, design):
    """Simulations step the mechanism without what is only drawn (rig._keep_physics_only);
    the video's scene, everything drawn, must give the same record to the last bit."""
    from seatrig.simulation import Stepper
    p = Parameters.nominal().with_design(**design)
    bare, scene = (Stepper(p, noise, scene=flag) for flag in (False, True))
    assert bare.model.ngeom == bare.model.nsite == 0 and bare.model.ntendon == 1 < scene.model.ntendon
    assert np.array_equal(bare.run().record, scene.run().record)


def test_starts_at_rest_and_records_every_channel(noise):
    r = simulate(Parameters.nominal(), ex.band_limited_noise(duration=5.0))
    for name in ("q1", "q2", "q3", "v1", "u", "w", "F_k", "F_fk"):
        assert getattr(r, name)[0] == 0.0
    assert r.record.shape == (17, 5001) and np.all(np.isfinite(r.record))
    assert r.u == pytest.approx(r.q1 - r.floor_x)
    total = r.F_k + r.F_b + r.F_c + r.F_f
    assert np.all(np.isfinite(total)) and np.max(np.abs(r.F_b)) == 0.0  # no buffer contact here


def test_stick_holds_the_seat_to_the_floor():
    """Below the breakaway force the Karnopp stick keeps the relative velocity constant."""
    e = ex.sine(1.0, 0.0005, 4.0, fade=1.0)  # a gentle floor: friction never breaks away
    r = simulate(Parameters.nominal(), e)
    v_s = Parameters.nominal().v_s
    assert np.max(np.abs(r.w)) < 1e-12 * v_s
    # u: the seat's Euler position update (q += h v_new) against the exact floor samples
    # leaves a bounded offset of about h |v_floor| / 2, never a drift
    assert np.max(np.abs(r.u)) <= 0.51 * r.timestep * np.max(np.abs(r.floor_v))
    assert np.all(r.F_f == r.F_f) and np.max(np.abs(r.F_f)) < 0.5 * 150.0


def test_hands_to_the_floor_option():
    e = ex.band_limited_noise(duration=10.0)
    base = Parameters.nominal()
    inertial, floor = simulate(base, e), simulate(base.replace(hands_reference="floor"), e)
    assert inertial.tfe != floor.tfe
    no_hands = base.replace(k2=0.0, c2=0.0)
    assert simulate(no_hands, e).tfe == simulate(no_hands.replace(hands_reference="floor"), e).tfe


def test_divergence_is_reported_never_a_number():
    e = ex.band_limited_noise(duration=10.0, rms_acceleration=30.0)
    runaway = Parameters.nominal().replace(k_b1=0.0, k_b3=0.0, d_s=0.3e-3, F_fs=0.0, a_f=0.0, b_f=1e-6)
    with pytest.raises(SimulationDiverged, match="deflection left"):
        simulate(runaway, e)
    with pytest.raises(SimulationDiverged, match="non-finite|deflection left"):
        simulate(Parameters.nominal().replace(k12=1e12), e)


def test_a_run_under_abandon_when_gives_the_same_record_and_stops_when_told():
    import math
    import threading

    from seatrig.simulation import ABANDON_CHECK_STEPS, Abandoned, abandon_when
    from seatrig.vertical import VerticalParameters
    from seatrig.vertical.simulation import simulate_vertical

    noise = ex.band_limited_noise(duration=10.0)
    p = Parameters.nominal()
    whole = simulate(p, noise)
    looks = []
    with abandon_when(lambda: looks.append(1) or False):
        chunked = simulate(p, noise)
        vertical_chunked = simulate_vertical(VerticalParameters(spring_rate=14e3), "giacomin", noise)
    # in chunks, the same record bit for bit (the vertical rig's too), one look before each chunk
    assert np.array_equal(chunked.record, whole.record)
    assert np.array_equal(vertical_chunked.record,
                          simulate_vertical(VerticalParameters(spring_rate=14e3), "giacomin", noise).record)
    assert len(looks) == 2 * math.ceil(noise.n / ABANDON_CHECK_STEPS)
    # told at the third look: given up after two chunks, with no result
    answers = iter([False, False, True])
    with pytest.raises(Abandoned, match=f"at t = {2 * ABANDON_CHECK_STEPS * 1e-3:.3f} s"):
        with abandon_when(lambda: next(answers)):
            simulate(p, noise)
    # the check is this thread's: a run on another thread is not given up
    other = []
    with abandon_when(lambda: True):
        thread = threading.Thread(target=lambda: other.append(simulate(p, noise).tfe))
        thread.start()
        thread.join()
    assert other == [whole.tfe]
    # and it ends with the block
    assert simulate(p, noise).tfe == whole.tfe
