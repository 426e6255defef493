"""Cheaper evaluations: a candidate's evaluation records only what its criteria
need and computes the floor's side once per excitation, and gives the numbers of the full
record bit for bit; evaluations in threads give the serial records; MuJoCo's one-per-process
warning handler serves Steppers in several threads.

The reference is the full record (`simulate`, `SimulationResult.tfe/.vdv_ratio/.travel`),
today's path, which tests/test_simulation.py checks against independent numbers.
"""

from __future__ import annotations

import logging
import threading

import mujoco
import numpy as np
import pytest

from seatrig import Parameters, evaluation, executors
from seatrig.excitation import Excitation, band_limited_noise, default_excitation
from seatrig.evaluation import FULL_RECORD_KEYS, evaluate_design
from seatrig.simulation import CRITERIA_CHANNELS, Stepper, simulate, simulate_criteria

NOMINAL = Parameters.nominal()
#: Suspensions without buffers or friction, that the noise below drives past the deflection limit
RUNAWAY = NOMINAL.replace(k_b1=0.0, k_b3=0.0, F_fs=0.0, a_f=0.0, b_f=1e-6)
DESIGNS = [{}, {"d_s": 1.4e-3, "d_o": 0.7e-3, "l_o": 30e-3, "delta_f": 0.2},
           {"d_s": 2.2e-3, "d_o": 1.5e-3, "l_o": 5e-3, "delta_f": 1.0},
           {"d_s": 1.83e-3, "d_o": 1.01e-3, "l_o": 17.3e-3, "delta_f": 0.61}]


def _without_time(record: dict) -> dict:
    return {k: v for k, v in record.items() if k != "wall_time_s"}


@pytest.fixture(scope="module")
def noise():
    return default_excitation()


@pytest.mark.parametrize("design", DESIGNS)
def test_a_candidates_numbers_are_the_full_records_bit_for_bit(noise, design):
    full = simulate(NOMINAL.with_design(**design), noise)
    cheap = evaluate_design(NOMINAL, noise, design)
    assert (cheap["tfe"], cheap["vdv_ratio"], cheap["travel"]) == (full.tfe, full.vdv_ratio, full.travel)
    assert not cheap["diverged"] and cheap["error"] is None
    assert not set(FULL_RECORD_KEYS) & set(cheap)
    written = evaluate_design(NOMINAL, noise, design, full=True)  # what a search writes out
    assert {k: written[k] for k in cheap if k != "wall_time_s"} == _without_time(cheap)
    assert set(FULL_RECORD_KEYS) <= set(written)


def test_the_criteria_record_is_a1_and_the_range_of_u(noise):
    full = simulate(NOMINAL, noise)
    run = simulate_criteria(NOMINAL, noise)
    assert CRITERIA_CHANNELS == ("a1",)
    assert np.array_equal(run.a1, full.a1)
    assert run.travel == float(full.u.max() - full.u.min())
    assert Stepper(NOMINAL, noise, scene=False, record="criteria").out.shape == (1, noise.n)


@pytest.mark.parametrize("parameters, design", [(RUNAWAY, {"d_s": 0.3e-3}),      # deflection past the limit
                                                (NOMINAL.replace(k12=1e12), {})])  # non-finite state
def test_a_diverging_candidate_is_reported_as_the_full_record_reports_it(parameters, design):
    e = band_limited_noise(duration=10.0, rms_acceleration=30.0)
    cheap, full = evaluate_design(parameters, e, design), evaluate_design(parameters, e, design, full=True)
    assert cheap["diverged"] and cheap["error"].startswith("simulation diverged at t = ")
    assert _without_time(cheap) == {**_without_time(full)}
    assert cheap["tfe"] is cheap["vdv_ratio"] is cheap["travel"] is None


def test_a_floor_without_weighted_motion_is_refused_in_the_same_words(noise):
    still = Excitation(np.zeros(noise.n), np.zeros(noise.n), np.zeros(noise.n), noise.sample_rate, {"kind": "still"})
    cheap, full = evaluate_design(NOMINAL, still, {}), evaluate_design(NOMINAL, still, {}, full=True)
    assert cheap["error"] is not None and "TFE is undefined" in cheap["error"]
    assert _without_time(cheap) == _without_time(full)


def test_the_floor_criteria_belong_to_their_excitation_and_rate_whatever_came_before():
    """The floor's side, however it is kept between evaluations, is always that of the
    excitation and the rate at hand: a 2 kHz run after a 1 kHz one of the same signal, and a
    signal evaluated again after more other signals than any small cache holds, give the full
    record's numbers bit for bit."""
    short = band_limited_noise(duration=4.0)

    def same_as_full(excitation, timestep):
        cheap = evaluate_design(NOMINAL, excitation, {}, timestep=timestep)
        full = simulate(NOMINAL, excitation, timestep)
        assert (cheap["tfe"], cheap["vdv_ratio"]) == (full.tfe, full.vdv_ratio)
        assert evaluation.floor_criteria(full.excitation, full.sample_rate) == (full.floor_weighted_rms,
                                                                                full.floor_vdv)

    for _ in range(2):
        same_as_full(short, 1e-3)
    same_as_full(short, 0.5e-3)  # resampled to 2 kHz: another floor
    others = [band_limited_noise(duration=4.0, seed=seed) for seed in range(20)]
    for other in others:  # each its own floor, as iso2631 computes it
        assert evaluation.floor_criteria(other, 1000.0) == (evaluation.iso2631.weighted_rms(other.a, 1000.0, "Wd"),
                                                            evaluation.iso2631.vdv(other.a, 1000.0, "Wd"))
    assert len({evaluation.floor_criteria(other, 1000.0) for other in others}) == len(others)
    same_as_full(short, 1e-3)
    same_as_full(short, 0.5e-3)


def test_threads_give_the_serial_records():
    e = band_limited_noise(duration=10.0, rms_acceleration=30.0)  # strong enough for RUNAWAY to diverge
    cases = [(NOMINAL, d) for d in DESIGNS] + [(RUNAWAY, {"d_s": 0.3e-3})] * 2 + [(NOMINAL, d) for d in DESIGNS]
    serial = [_without_time(evaluate_design(p, e, d)) for p, d in cases]
    with executors.local(2, pool="threads") as engine:
        assert engine.description == "2 local worker threads" and engine.workers == 2
        shared = executors.share(engine, e)
        assert shared is e  # threads need no stand-in
        futures = [engine.submit(evaluate_design, p, shared, d) for p, d in cases]
        threaded = [_without_time(f.result()) for f in futures]
    assert threaded == serial
    assert any(r["diverged"] for r in threaded) and any(r["tfe"] is not None for r in threaded)


_PROBE = """<mujoco><option timestep="0.001"/><worldbody>
  <body><joint type="slide" axis="1 0 0"/><geom type="sphere" size="0.1" mass="2"/></body>
</worldbody></mujoco>"""


def _warn_from_mujoco() -> None:
    """One MuJoCo warning ("Nan, Inf or huge value in QVEL ...") from C, in this thread."""
    model = mujoco.MjModel.from_xml_string(_PROBE)
    data = mujoco.MjData(model)
    data.qvel[0] = 1e300
    mujoco.mj_step(model, data)


def test_mujoco_warnings_reach_the_log_of_the_thread_that_raised_them_while_other_threads_step(
        tmp_path, monkeypatch, caplog, capfd):
    """Thread A's steps start first and end while thread B's are still running: B's warning
    must still be collected (not printed by MuJoCo, nor appended to MUJOCO_LOG.TXT) and logged
    by B; the handler is gone once both are done. The order is forced by events, not timing."""
    from seatrig.simulation import _mujoco_warnings_logged
    monkeypatch.chdir(tmp_path)
    a_inside, b_inside, a_left = threading.Event(), threading.Event(), threading.Event()

    def a():
        with _mujoco_warnings_logged():
            a_inside.set()
            b_inside.wait(10)
        a_left.set()

    def b():
        a_inside.wait(10)
        with _mujoco_warnings_logged():
            b_inside.set()
            a_left.wait(10)
            _warn_from_mujoco()

    with caplog.at_level(logging.WARNING, logger="seatrig.simulation"):
        threads = [threading.Thread(target=a, name="thread-a"), threading.Thread(target=b, name="thread-b")]
        for t in threads:
            t.start()
        for t in threads:
            t.join(30)
    logged = [(r.threadName, r.getMessage()) for r in caplog.records if "Nan, Inf or huge value" in r.getMessage()]
    assert len(logged) == 1 and logged[0][0] == "thread-b", logged
    out, err = capfd.readouterr()
    assert "Nan, Inf" not in out + err and list(tmp_path.iterdir()) == []
    assert mujoco.get_mju_user_warning() is None
