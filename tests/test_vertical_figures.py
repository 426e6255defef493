"""The vertical seat's figures (`simulate`, `compare`, `pareto` with --model vertical): written,
and what they draw is the simulation's data, read back from the matplotlib figures: the seat's
and the platform's accelerations, the deflection with its free travel and buffer lines, the
spectra and transmissibility with W_k, the preloaded spring, buffers and mounted damper by the
laws of `seatrig.forces`. Kept short: 10 s runs, the commands in this process."""

from __future__ import annotations

import numpy as np
import pytest

from seatrig import SeatrigError, forces, iso2631, plots
from seatrig import excitation as ex
from seatrig.cli import main
from seatrig.seat_models import seat_model
from seatrig.vertical import VerticalParameters
from seatrig.vertical import engineering as vertical

DURATION_S = 10.0


@pytest.fixture(scope="module")
def floor_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("platform") / "platform.csv"
    ex.band_limited_noise(duration=DURATION_S).to_csv(path)
    return path


@pytest.fixture
def drawn(monkeypatch):
    """{file name: figure} of every figure the plotting modules save (and still write)."""
    figures = {}
    for module in (plots.responses, plots.pareto):
        original = module.save

        def keep(fig, path, original=original):
            figures[path.name] = fig
            return original(fig, path)
        monkeypatch.setattr(module, "save", keep)
    return figures


def simulated(p, floor_csv):
    return seat_model("vertical").simulate(p, ex.load_csv(floor_csv), 1e-3).result


def assert_spectra_and_wk(transmissibility, psd, results):
    """The transmissibility's |H1| of each run where the platform is excited, W_k's analog
    response, the platform's and each seat's PSD: the runs' own."""
    lines = transmissibility.lines
    for line, r in zip(lines, results):
        f, H, _ = r.transmissibility
        np.testing.assert_array_equal(line.get_ydata(), np.abs(H[np.isin(f, line.get_xdata())]))
    wk = next(line for line in lines if line.get_label() == "W_k weighting")
    np.testing.assert_allclose(wk.get_ydata(), np.abs(iso2631.frequency_response("Wk", wk.get_xdata())), rtol=1e-12)
    assert transmissibility.get_ylabel() == "|seat / platform acceleration| (-)"
    assert [t.get_text() for t in transmissibility.get_legend().get_texts()][0].endswith(
        f"(SEAT {results[0].seat_percent:.1f} %)")
    np.testing.assert_array_equal(psd.lines[0].get_ydata(), results[0].psd_floor[1])
    assert psd.lines[0].get_label() == "platform"
    for line, r in zip(psd.lines[1:], results):
        np.testing.assert_array_equal(line.get_ydata(), r.psd_seat[1])


def test_simulate_model_vertical_plots_draw_the_runs_records(floor_csv, tmp_path, drawn, capsys):
    out = tmp_path / "figs"
    assert main(["simulate", "--model", "vertical", "--excitation", str(floor_csv), "--plots", str(out)]) == 0
    assert "figures       3 written to" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["psd.png", "time_histories.png", "transmissibility.png"]
    r = simulated(VerticalParameters(), floor_csv)
    acc, deflection, friction, total = drawn["time_histories.png"].axes
    np.testing.assert_array_equal(acc.lines[0].get_ydata(), r.seat_a)
    np.testing.assert_array_equal(acc.lines[1].get_ydata(), r.floor_a)
    assert [line.get_label() for line in acc.lines] == ["seat (cushion)", "platform"]
    np.testing.assert_array_equal(deflection.lines[0].get_ydata(), r.u * 1e3)
    levels = sorted(line.get_ydata()[0] for line in deflection.lines[1:])
    p = r.parameters
    assert levels == pytest.approx([-p.q_T * 1e3, -p.q_C * 1e3, p.q_C * 1e3, p.q_T * 1e3])
    assert deflection.get_ylim()[1] > p.q_T * 1e3 and deflection.get_title() == f"s_tx = {r.travel * 1e3:.2f} mm"
    window = (r.t >= 3.0) & (r.t <= 7.0)
    np.testing.assert_array_equal(friction.lines[0].get_ydata(), r.F_f[window])
    np.testing.assert_array_equal(total.lines[0].get_ydata(), (r.F_k + r.F_b + r.F_c + r.F_f)[window])
    assert_spectra_and_wk(drawn["transmissibility.png"].axes[0], drawn["psd.png"].axes[0], [r])
    assert drawn["transmissibility.png"].axes[0].get_title() == "transmissibility (H1); SEAT is W_k-weighted"


def test_compare_model_vertical_plots_the_seats_and_their_force_laws(floor_csv, tmp_path, drawn, capsys):
    (tmp_path / "soft.toml").write_text("spring_rate = 6000.0\n")
    (tmp_path / "air.toml").write_text('spring_type = "air"\nd_o = 0.0012\n')
    out = tmp_path / "figs"
    assert main(["compare", "--model", "vertical", str(tmp_path / "soft.toml"), str(tmp_path / "air.toml"),
                 "--excitation", str(floor_csv), "--plots", str(out)]) == 0
    assert "figures       3 written to" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["compare_forces.png", "compare_psd.png",
                                                   "compare_transmissibility.png"]
    results = [simulated(VerticalParameters(spring_rate=6000.0), floor_csv),
               simulated(VerticalParameters(spring_type="air", d_o=0.0012), floor_csv)]
    assert_spectra_and_wk(drawn["compare_transmissibility.png"].axes[0], drawn["compare_psd.png"].axes[0], results)
    assert drawn["compare_transmissibility.png"].axes[0].get_title().endswith("SEAT is W_k-weighted")
    elastic, damper = drawn["compare_forces.png"].axes  # two panels: no friction loop of its own
    person = seat_model("vertical").person
    for line, r in zip(elastic.lines, results):
        u, F_k = vertical.spring_curve(r.parameters, person)  # the coil's and the levelled air spring's
        _, F_b = vertical.buffer_curve(r.parameters, u)
        np.testing.assert_array_equal(line.get_xdata(), u * 1e3)
        np.testing.assert_array_equal(line.get_ydata(), F_k + F_b)
        assert np.interp(0.0, u, F_k) == pytest.approx(-r.parameters.preload(r.parameters.m_frame + 75.0))
    marks = {x for line in elastic.lines[len(results):] for x in line.get_xdata()}
    assert marks == {s * v * 1e3 for v in (0.04, 0.05) for s in (-1, 1)}
    curves = [line for line in damper.lines if len(line.get_xdata()) > 1]
    for line, r in zip(curves, results):
        w = line.get_xdata()
        expected = [forces.mounted_damper_force(v, r.parameters.mounting_ratio, *r.parameters.damper_arguments())
                    for v in w]
        np.testing.assert_array_equal(line.get_ydata(), expected)
    # the transitions are the damper's own, at the seat's velocity: ratio x w_t is the rod's
    dots = [line for line in damper.lines if len(line.get_xdata()) == 1]
    p = results[0].parameters
    inner = plots.damper_transition(p)
    assert sorted(d.get_xdata()[0] for d in dots[:2]) == pytest.approx(sorted(w / p.mounting_ratio for w in inner))


def test_pareto_figures_of_the_vertical_seat_draw_their_designs(floor_csv, tmp_path, drawn):
    model = seat_model("vertical")
    design = lambda k, d, f: {"spring_rate": k, "d_o": d, "delta_f": f}  # noqa: E731
    pareto = {"model": model.describe(), "nominal": {"tfe": 0.50, "travel": 0.021},
              "points": [{"point": 1, "design": design(3e4, 7e-4, 1.0), "tfe": 0.93, "travel": 0.0035,
                          "travel_limit": 0.0037, "feasible": True},
                         {"point": 2, "design": design(8e3, 1.05e-3, 0.2), "tfe": 0.42, "travel": 0.026,
                          "travel_limit": 0.048, "feasible": True}]}
    shown = [p for _, p in plots.pareto_figure_designs(pareto, VerticalParameters())]
    results = [simulated(p, floor_csv) for p in shown]
    paths = plots.pareto_figures(pareto, VerticalParameters(), results, tmp_path, friction_loops=None)
    assert [p.name for p in paths] == ["pareto_front.png", "pareto.png"] and all(p.is_file() for p in paths)
    front, elastic, damper, deflection, psd, transmissibility = drawn["pareto.png"].axes
    assert list(front.lines[0].get_ydata()) == [0.93, 0.42] and front.get_ylabel() == "SEAT/100 (-)"
    window = (results[0].t >= 3.0) & (results[0].t <= 7.0)
    for line, r in zip(deflection.lines, results):
        np.testing.assert_array_equal(line.get_ydata(), r.u[window] * 1e3)
    u, F_k = vertical.spring_curve(results[0].parameters, model.person)
    np.testing.assert_array_equal(elastic.lines[0].get_ydata(), F_k + vertical.buffer_curve(results[0].parameters, u)[1])
    assert_spectra_and_wk(transmissibility, psd, results)
    with pytest.raises(SeatrigError, match="none for the vertical seat"):
        plots.pareto_figures(pareto, VerticalParameters(), results, tmp_path, friction_loops=[])
    with pytest.raises(SeatrigError, match="none for the vertical seat"):
        plots.design_comparison_figures(results, ["a", "b", "c"], tmp_path, friction_loops=[])
