"""Figures: produced headless, of the expected pixel size, non-empty; bad formats refused."""

import os
import struct

import numpy as np
import pytest

from seatrig import Parameters, SeatrigError, forces, lab, plots, simulate
from seatrig import excitation as ex
from seatrig.cli import main


def simulated(pareto, parameters, excitation):
    """The simulations of the designs the Pareto figure shows (the caller's part: figures never simulate)."""
    return [simulate(p, excitation) for _, p in plots.pareto_figure_designs(pareto, parameters)]


def png_size(path):
    """(width, height) in pixels from a PNG's IHDR chunk."""
    data = open(path, "rb").read(32)
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", data[16:24])


def expected_pixels(size):
    return int(round(size[0] * plots.FIGURE_DPI)), int(round(size[1] * plots.FIGURE_DPI))


def assert_not_blank(path):
    import matplotlib.image
    img = matplotlib.image.imread(path)
    assert img.std() > 0.05, f"{path} looks blank"


@pytest.fixture(scope="module")
def two_results():
    noise = ex.band_limited_noise(duration=8.0)
    a = simulate(Parameters.nominal(), noise)
    b = simulate(Parameters.nominal().with_design(d_s=1.5e-3, d_o=0.8e-3, delta_f=0.4), noise)
    return a, b


def test_response_figures_have_the_expected_size(tmp_path, two_results):
    paths = plots.response_figures(two_results[0], tmp_path)
    names = sorted(p.name for p in paths)
    assert names == ["psd.png", "time_histories.png", "transmissibility.png"]
    sizes = {p.name: png_size(p) for p in paths}
    assert sizes["time_histories.png"] == expected_pixels((10.0, 10.0))
    assert sizes["psd.png"] == expected_pixels(plots.PANEL_SIZE)
    for p in paths:
        assert_not_blank(p)
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".")], "a temporary file was left behind"


@pytest.mark.parametrize("fmt,magic", [("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_svg_and_pdf_on_request(tmp_path, two_results, fmt, magic):
    path = plots.comparison_figure(*two_results, tmp_path / f"cmp.{fmt}")
    assert path.read_bytes()[:5].startswith(magic[:4])


def test_comparison_figure(tmp_path, two_results):
    path = plots.comparison_figure(*two_results, tmp_path / "fig6.png")
    assert png_size(path) == expected_pixels((14.0, 5.5))
    assert_not_blank(path)


def test_force_characteristics_and_design_sweep(tmp_path):
    drawn = [Parameters.nominal(), Parameters.nominal().with_design(d_s=1.5e-3)]
    designs = plots.friction_loop_designs(drawn)
    # the two configurations, then the delta_f sweep around the first: the loops the caller simulates
    assert designs[:2] == drawn and [p.delta_f for p in designs[2:]] == list(np.linspace(0.2, 1.0, 5))
    with pytest.raises(SeatrigError, match="friction loops"):
        plots.force_characteristics(drawn, tmp_path, labels=["a", "b"], friction_loops=[])
    loops = lab.friction_loops(designs)
    import unittest.mock

    def no_simulation(*args, **kwargs):
        raise AssertionError("a figure simulated")
    with unittest.mock.patch("seatrig.simulation.Stepper", no_simulation), \
            unittest.mock.patch.object(lab, "_run_bench", no_simulation):  # results in, pictures out
        paths = plots.force_characteristics(drawn, tmp_path, labels=["a", "b"], friction_loops=loops)
    assert [p.name for p in paths] == ["force_characteristics.png", "design_variables.png"]
    assert png_size(paths[0]) == expected_pixels(plots.WIDE_SIZE)
    assert png_size(paths[1]) == expected_pixels((15.0, 8.0))
    for p in paths:
        assert_not_blank(p)


def test_characteristics_are_the_force_laws():
    p = Parameters.nominal()
    u, F = plots.spring_curve(p)
    assert np.allclose(F, p.spring_rate * u)
    w, F = plots.damper_curve(p, [0.1, -0.1])
    assert F[0] == pytest.approx(131.0, rel=0.01)  # MODEL.md §5 check value
    assert F[1] < -F[0]  # side A has the larger piston area
    wt_b, wt_a = plots.damper_transition(p)
    assert wt_b > 0 > wt_a
    # at the transition the laminar zeta 64 l_o/(Re d_o) equals the turbulent 1.8
    re = forces.reynolds_number(wt_b, p.d_o, p.A_A, p.A_B, p.nu)
    assert 64 * p.l_o / (re * p.d_o) == pytest.approx(p.zeta_turbulent, rel=1e-9)


def test_friction_loop_reaches_the_bouc_wen_asymptote_and_breaks_away():
    for delta_f in (1.0, 0.4):
        p = Parameters.nominal().with_design(delta_f=delta_f)
        u, F = lab.friction_loop(p)
        assert np.max(F) == pytest.approx(delta_f * p.F_fs, rel=1e-9)  # breakaway in the stick window
        mid = np.abs(u) < 0.1 * plots.FRICTION_LOOP_AMPLITUDE_M
        assert np.max(np.abs(F[mid])) == pytest.approx(p.delta_f * (p.a_f * (p.m1 + p.m2 + p.m3) + p.b_f) / (p.beta_f + p.gamma_f), rel=0.01)


def test_friction_loop_is_the_force_the_rig_applies():
    # the load cell of the virtual lab (the force MuJoCo applied to the held frame, friction alone
    # mounted) measures the loop's force: it is the rig's friction, not a law driven on its own
    p = Parameters.nominal()
    u, F = lab.friction_loop(p)
    measured = lab.run_test(p, lab.LabTest("friction", "sine", plots.FRICTION_LOOP_FREQUENCY_HZ,
                                           plots.FRICTION_LOOP_AMPLITUDE_M, 2, ("friction",)))
    assert u.size == measured["u"].size == round(1e3 / plots.FRICTION_LOOP_FREQUENCY_HZ)
    assert np.max(np.abs(measured["u"] - u)) < 1e-2 * plots.FRICTION_LOOP_AMPLITUDE_M  # (mid-step against step)
    assert np.median(np.abs(measured["force"] - F)) < 0.01


def _pareto_figures(pareto, parameters, results, folder, **kw):
    """`plots.pareto_figures` with the friction loops of its designs (which the figure does not simulate)."""
    designs = [p for _, p in plots.pareto_figure_designs(pareto, parameters)]
    return plots.pareto_figures(pareto, parameters, results, folder, friction_loops=lab.friction_loops(designs), **kw)


def test_pareto_figures_from_a_hand_made_dict(tmp_path):
    noise = ex.band_limited_noise(duration=4.0)
    pareto = {"points": [
        {"design": {"d_s": 2.0e-3, "d_o": 0.8e-3, "l_o": 13e-3, "delta_f": 0.8}, "tfe": 0.95, "travel": 6e-3,
         "travel_limit": 6e-3, "feasible": True, "evaluations": 8},
        {"design": {"d_s": 1.6e-3, "d_o": 1.0e-3, "l_o": 20e-3, "delta_f": 0.5}, "tfe": 0.85, "travel": 10e-3,
         "travel_limit": 10e-3, "feasible": True, "evaluations": 8},
        {"design": {"d_s": 1.4e-3, "d_o": 1.2e-3, "l_o": 25e-3, "delta_f": 0.3}, "tfe": 0.80, "travel": 14e-3,
         "travel_limit": 14e-3, "feasible": True, "evaluations": 8}],
        "nominal": {"tfe": 0.93, "travel": 10.4e-3}}
    paths = _pareto_figures(pareto, Parameters.nominal(), simulated(pareto, Parameters.nominal(), noise), tmp_path)
    assert [p.name for p in paths] == ["pareto_front.png", "pareto.png"]
    assert png_size(paths[1]) == expected_pixels((15.0, 9.0))
    for p in paths:
        assert_not_blank(p)
    assert plots.selected_indices(10) == [0, 4, 9]
    assert plots.selected_indices(3) == [0, 1, 2]


def test_pareto_figures_draw_the_results_they_are_given_and_refuse_others(tmp_path):
    noise = ex.band_limited_noise(duration=4.0)
    design = {"d_s": 1.6e-3, "d_o": 1.0e-3, "l_o": 20e-3, "delta_f": 0.5}
    pareto = {"nominal": {"tfe": 0.93, "travel": 10.4e-3},
              "points": [{"point": 1, "design": design, "tfe": 0.85, "travel": 10e-3, "feasible": True}]}
    designs = plots.pareto_figure_designs(pareto, Parameters.nominal())
    assert [label for label, _ in designs] == ["point 1", "conventional (the paper's seat)"]
    results = [simulate(p, noise) for _, p in designs]
    drawn = []
    import unittest.mock
    with unittest.mock.patch.object(plots.pareto, "save", lambda fig, path: drawn.append(fig) or path):
        _pareto_figures(pareto, Parameters.nominal(), results, tmp_path)
    psd = drawn[1].axes[4]  # (e): the floor, then each result's seat PSD as given
    for line, r in zip(psd.lines[1:], results):
        np.testing.assert_array_equal(line.get_ydata(), r.psd_seat[1])
    with pytest.raises(SeatrigError, match="simulations of the 2 designs"):
        _pareto_figures(pareto, Parameters.nominal(), results[::-1], tmp_path)
    with pytest.raises(SeatrigError, match="simulations of the 2 designs"):
        _pareto_figures(pareto, Parameters.nominal(), results[:1], tmp_path)


def test_the_front_is_drawn_in_the_criterion_the_study_minimised(tmp_path, monkeypatch):
    noise = ex.band_limited_noise(duration=4.0)
    design = {"d_s": 1.6e-3, "d_o": 1.0e-3, "l_o": 20e-3, "delta_f": 0.5}
    pareto = {"criterion": "vdv", "nominal": {"tfe": 0.93, "vdv_ratio": 0.97, "travel": 10.4e-3},
              "points": [{"design": design, "tfe": 0.85, "vdv_ratio": 0.91, "travel": 10e-3, "feasible": True},
                         {"design": design, "tfe": 0.80, "vdv_ratio": 0.88, "travel": 14e-3, "feasible": True}]}
    drawn = []
    monkeypatch.setattr(plots.pareto, "save", lambda fig, path: drawn.append(fig) or path)
    _pareto_figures(pareto, Parameters.nominal(), simulated(pareto, Parameters.nominal(), noise), tmp_path)
    front = drawn[0].axes[0]
    assert list(front.lines[0].get_ydata()) == [0.91, 0.88]  # the VDV ratios, not the TFEs
    assert list(front.lines[1].get_ydata()) == [0.97] and "VDV" in front.get_ylabel()
    drawn.clear()
    tfe = {**pareto, "criterion": "tfe"}
    _pareto_figures(tfe, Parameters.nominal(), simulated(tfe, Parameters.nominal(), noise), tmp_path)
    assert list(drawn[0].axes[0].lines[0].get_ydata()) == [0.85, 0.80]


def test_bad_format_and_unwritable_folder_are_refused(tmp_path, two_results):
    with pytest.raises(SeatrigError, match="png, svg, pdf"):
        plots.check_output(tmp_path, "gif")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(SeatrigError, match="cannot be written"):
        plots.check_output(blocker / "sub", "png")


def test_simulate_plots_cli(tmp_path, capsys):
    csv = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0).to_csv(csv)
    assert main(["simulate", "--excitation", str(csv), "--plots", str(tmp_path / "figs")]) == 0
    assert sorted(os.listdir(tmp_path / "figs")) == ["psd.png", "time_histories.png", "transmissibility.png"]
    assert main(["simulate", "--excitation", str(csv), "--plots", str(tmp_path / "f2"), "--format", "bmp"]) == 2
    assert not (tmp_path / "f2").exists() or not os.listdir(tmp_path / "f2")
    assert "bmp" in capsys.readouterr().err


@pytest.mark.slow
def test_the_pareto_figure_shows_the_conventional_seat_in_every_panel_and_its_legend_covers_no_point(tmp_path):
    # (panels b-f never showed the conventional seat; the front's legend covered point 8 of the default study)
    from matplotlib.figure import Figure
    from seatrig import excitation as ex
    drawn = {}
    original = Figure.savefig

    def keep(fig, *args, **kwargs):
        drawn[str(args[0])] = fig
        return original(fig, *args, **kwargs)
    points = [{"point": i + 1, "travel_limit": 2e-3 * (i + 1), "travel": 2e-3 * (i + 1), "tfe": 0.96 - 0.02 * i,
               "feasible": True, "design": {"d_s": 1.8e-3 - 4e-5 * i, "d_o": 1e-3, "l_o": 13e-3, "delta_f": 0.5}}
              for i in range(10)]
    pareto = {"points": points, "nominal": {"travel": 14.9e-3, "tfe": 0.95, "design": Parameters.nominal().design},
              "front": [{"travel": p["travel"], "tfe": p["tfe"]} for p in points], "timestep": 1e-3}
    import unittest.mock
    with unittest.mock.patch.object(Figure, "savefig", keep):
        _pareto_figures(pareto, Parameters.nominal(),
                             simulated(pareto, Parameters.nominal(), ex.band_limited_noise(duration=4.0)), tmp_path)
    fig = next(f for name, f in drawn.items() if "/.pareto.png.tmp" in name)  # (written to a temporary name)
    axes = fig.axes
    for ax in axes[1:]:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("conventional (the paper's seat)" in label for label in labels), labels
    ax = axes[0]
    fig.canvas.draw()
    box = ax.get_legend().get_window_extent()
    for p in points + [pareto["nominal"]]:
        x, y = ax.transData.transform((p["travel"] * 1e3, p["tfe"]))
        assert not box.contains(x, y), p
