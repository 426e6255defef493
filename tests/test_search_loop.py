"""The one ask/tell protocol and the one loop that runs every search (optimisation.protocol,
optimisation.loop), each search's own random generator, and the top-level API."""

import numpy as np
import pytest

import seatrig
from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import Candidate, OptimisationInterrupted, SearchMethod, optimize, run_search
from seatrig.optimisation.batch import BatchEvaluator
from seatrig.optimisation.journal import Journal
from seatrig.optimisation.objective import to_unit
from seatrig.parameters import DesignBounds, Parameters

BOUNDS = DesignBounds()


def analytic(parameters, excitation, design, timestep=None):
    x = to_unit(design, BOUNDS)
    return {"design": dict(design), "tfe": float(0.5 + np.sum((x - 0.3) ** 2)),
            "travel": float(0.005 + 0.01 * np.mean(x)), "diverged": False, "error": None, "wall_time_s": 0.0}


class Grid(SearchMethod):
    """A search of a given list of rounds (each a list of d_s values), for the loop's tests."""

    def __init__(self, rounds):
        self.rounds, self.told, self.generation = list(rounds), [], 0

    def stop(self):
        return "all rounds asked" if self.generation == len(self.rounds) else None

    def ask(self):
        base = Parameters.nominal().design
        return [Candidate({**base, "d_s": v}, f"grid-{v!r}") for v in self.rounds[self.generation]]

    def tell(self, candidates, evaluations):
        self.told.append([(c.design["d_s"], e["tfe"]) for c, e in zip(candidates, evaluations)])
        self.generation += 1

    def progress(self):
        return {"generation": self.generation}

    def result(self):
        return self.told


@pytest.fixture(scope="module")
def short():
    return band_limited_noise(duration=4)


def _evaluator(short, journal=None, evaluation=analytic):
    return BatchEvaluator.on(None, evaluation, Parameters.nominal(), short, 1e-3, journal)


def test_the_loop_asks_evaluates_and_tells_in_ask_order_until_the_method_stops(short):
    method, seen = Grid([[1.2e-3, 1.5e-3], [1.8e-3]]), []
    reason = run_search(method, _evaluator(short), progress=seen.append)
    assert reason == "all rounds asked" and seen == [{"generation": 1}, {"generation": 2}]
    expected = [[(v, analytic(None, None, {**Parameters.nominal().design, "d_s": v})["tfe"]) for v in r]
                for r in ([1.2e-3, 1.5e-3], [1.8e-3])]
    assert method.result() == expected


def test_the_study_rule_stops_the_loop_after_the_method_own_rule(short):
    method = Grid([[1.2e-3], [1.5e-3], [1.8e-3]])
    assert run_search(method, _evaluator(short), stop_rule=lambda: "enough" if method.generation == 2 else None) \
        == "enough"
    assert len(method.told) == 2


def test_ctrl_c_in_the_loop_is_an_interruption_naming_the_folder_and_generation(short, tmp_path):
    def interrupt(info):
        if info["generation"] == 2:
            raise KeyboardInterrupt
    with pytest.raises(OptimisationInterrupted) as caught:
        run_search(Grid([[1.2e-3], [1.5e-3], [1.8e-3]]), _evaluator(short), progress=interrupt, folder=tmp_path)
    assert caught.value.folder == tmp_path and caught.value.generation == 2


def test_a_rerun_on_the_journal_replays_without_evaluating(short, tmp_path):
    calls = []

    def counted(*args, **kw):
        calls.append(1)
        return analytic(*args, **kw)
    rounds = [[1.2e-3, 1.5e-3], [1.8e-3]]
    first = Grid(rounds)
    run_search(first, _evaluator(short, Journal(tmp_path / "j.jsonl", {"kind": "grid"}).start(), counted))
    assert len(calls) == 3
    again = Grid(rounds)
    evaluator = _evaluator(short, Journal(tmp_path / "j.jsonl", {"kind": "grid"}).load(), counted)
    run_search(again, evaluator)
    assert len(calls) == 3 and evaluator.reused == 3 and again.result() == first.result()


def test_a_method_that_asks_nothing_must_say_why(short):
    class Mute(Grid):
        def ask(self):
            return []
    with pytest.raises(RuntimeError, match="no candidate"):
        run_search(Mute([[1.0e-3]]), _evaluator(short))


def test_searches_draw_from_their_own_generator_not_numpy_global_state(short):
    """numpy's global state is neither used nor changed by a search: the same answer whatever
    it is, and it is where it was afterwards."""
    np.random.seed(1)
    before = np.random.get_state()[1].copy()
    a = optimize(Parameters.nominal(), short, 0.012, budget=32, seed=4, evaluate=analytic)
    assert np.array_equal(np.random.get_state()[1], before)
    np.random.seed(99)
    b = optimize(Parameters.nominal(), short, 0.012, budget=32, seed=4, evaluate=analytic)
    assert a.records == b.records
    c = optimize(Parameters.nominal(), short, 0.012, budget=32, seed=5, evaluate=analytic)
    assert c.records != a.records


def test_the_top_level_offers_what_the_command_line_does(short):
    for name in ("simulate", "optimize", "pareto", "assess", "compare", "identify"):
        assert callable(getattr(seatrig, name)) and name in seatrig.__all__
    r = seatrig.simulate(Parameters.nominal(), short)
    # the channels are real attributes: dir() and tab completion show them
    assert {"u", "w", "a1", "F_f", "F_c", "q1"} <= set(dir(r))
    assert np.array_equal(r.u, r.record[list(seatrig.simulation.CHANNELS).index("u")])
    with pytest.raises(AttributeError):
        r.not_a_channel  # noqa: B018
    assessment = seatrig.assess(r.a1, r.sample_rate, r.floor_a)
    assert assessment.seat_percent == pytest.approx(100 * r.tfe, rel=1e-12)
    assert assessment.to_dict()["seat"]["a8"] == assessment.a8
    assert seatrig.assess(r.a1, r.sample_rate).seat_percent is None
    with pytest.raises(SeatrigError, match="exposure time"):
        seatrig.assess(r.a1, r.sample_rate, hours=-1)
    best = seatrig.optimize(Parameters.nominal(), short, 0.012, budget=16, seed=0, evaluate=analytic)
    assert best.records == optimize(Parameters.nominal(), short, 0.012, budget=16, seed=0, evaluate=analytic).records


def test_compare_and_identify_at_the_top_level(short, tmp_path):
    from seatrig import parameter_files
    from seatrig.identification import fit_suspension, read_record
    from seatrig.lab import write_records
    nominal = Parameters.nominal()
    softer = nominal.with_design(d_s=1.8e-3)
    parameter_files.write(tmp_path / "a.toml", nominal.to_dict())
    parameter_files.write(tmp_path / "b.toml", softer.to_dict())
    compared = seatrig.compare([tmp_path / "a.toml", tmp_path / "b.toml"], short)
    assert [c.summary["tfe"] for c in compared] == [seatrig.simulate(p, short).tfe for p in (nominal, softer)]
    records = [(path, kind) for kind, paths in write_records(nominal, tmp_path / "lab").items() for path in paths]
    fit = seatrig.identify(records, nominal)
    assert fit.values == fit_suspension([read_record(*r) for r in records], nominal).values
    assert fit.values["d_o"] == pytest.approx(nominal.d_o, rel=0.01)  # the orifice, from the damper test
