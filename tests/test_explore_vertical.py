"""`seatrig explore --model vertical`: the vertical seat's page against `seatrig simulate --model
vertical --json` (the command itself, run in this process), built as a Bokeh document without a
browser, then in Chromium on one server for the module with a tiny vertical Pareto study on a
4 s platform record; and the command's refusals of a study of another model or occupant.

The tolerances are the display's: the criterion (SEAT/100) is shown with 5 decimals, travel in
mm with 3. Kept short: the study and the simulations run in this process, one server.
"""

from __future__ import annotations

import json
import re

import pytest

pytest.importorskip("bokeh", reason="the explore page needs Bokeh (the explore extra)")

from bokeh.document import Document

from seatrig import excitation as ex
from seatrig import forces
from seatrig.cli import main
from seatrig.explore import readout
from seatrig.explore.app import STEPS, ExploreSettings, Page, to_slider
from seatrig.explore.study import read_study
from seatrig.seat_models import seat_model
from seatrig.vertical import VERTICAL_DESIGN_VARIABLES, VerticalDesignBounds, VerticalParameters

from explore_browser import (TFE_SHOWN, TRAVEL_SHOWN_MM, WAIT_MS, Waiter, explore_server, open_page,
                             page_numbers, readout_numbers, shown)


@pytest.fixture(scope="module")
def floor_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("platform") / "platform.csv"
    ex.band_limited_noise(duration=4.0).to_csv(path)
    return path


@pytest.fixture(scope="module")
def vertical_study(tmp_path_factory, floor_csv):
    """A tiny real vertical study (`seatrig pareto --model vertical`): three named points."""
    folder = tmp_path_factory.mktemp("vstudy") / "study"
    assert main(["-q", "pareto", "--model", "vertical", "--points", "3", "--budget", "8", "--fill", "0",
                 "--hv-fraction", "0", "--workers", "1", "--pool", "threads", "--excitation", str(floor_csv),
                 "--out", str(folder)]) == 0
    return folder


def simulate_json(tmp_path, floor_csv, *args) -> dict:
    """What `seatrig simulate --model vertical ARGS --json` writes (run in this process)."""
    path = tmp_path / f"simulate{len(list(tmp_path.glob('simulate*.json')))}.json"
    assert main(["simulate", "--model", "vertical", "--excitation", str(floor_csv), *map(str, args),
                 "--json", str(path)]) == 0
    return json.loads(path.read_text())


def design_settings(design: dict) -> list[str]:
    return [item for name, value in design.items() for item in ("--set", f"{name}={value!r}")]


# --- the document, without a browser -----------------------------------------------------

def test_the_vertical_view_is_simulate_model_vertical_json_s(floor_csv, tmp_path, monkeypatch):
    """The page's numbers, plots and download for the vertical seat: those of `simulate --model
    vertical --json` for the design shown, the laws of `seatrig.forces`, W_k; the address's
    out-of-bounds value clamped with a message; the body mass is the occupant's."""
    monkeypatch.setattr(Page, "_arguments", lambda self: {"spring_rate": [b"1e6"]})
    waiter, model = Waiter(), seat_model("vertical")
    page = Page(Document(), ExploreSettings(VerticalParameters(), ex.load_csv(floor_csv), 1e-3, model=model),
                schedule=waiter)
    try:
        waiter.until(page, lambda p: p.view is not None and p.drawn is p.view)
        assert list(page.sliders) == list(VERTICAL_DESIGN_VARIABLES)  # in the model's order
        assert list(page.seat_sliders) == ["body_mass_kg", "F_fs"]
        upper = VerticalDesignBounds().upper["spring_rate"]
        assert any(m.startswith("spring_rate=1000000.0 in the address") and "clamped" in m for m in page.messages)
        page.sliders["d_o"].value = 1.2  # mm
        waiter.until(page, lambda p: readout_numbers(p)[0]["d_o"] == 1.2e-3 and p.drawn is p.view)
        design, tfe, travel = readout_numbers(page)
        assert design == {"spring_rate": upper, "d_o": 1.2e-3, "delta_f": VerticalParameters().delta_f}
        expected = simulate_json(tmp_path, floor_csv, *design_settings(design))
        s = page.view.summary
        assert s["tfe"] == expected["criterion"] and s["seat_percent"] == expected["seat_percent"]
        assert (s["travel"], s["max_deflection"], s["buffer_contact"], s["vdv_ratio"]) == \
            (expected["travel"], expected["max_deflection"], expected["buffer_contact"], expected["vdv_ratio"])
        assert abs(tfe - expected["criterion"]) <= TFE_SHOWN
        assert abs(travel - 1e3 * expected["travel"]) <= TRAVEL_SHOWN_MM
        assert f"{expected['seat_percent']:.2f} %" in page.readout.text
        # the operator exposure (z, W_k, k = 1) and the engineering figures are simulate --json's
        assert s["exposure"] == expected["exposure"] and s["engineering"] == expected["engineering"]
        assert f"{expected['exposure']['seat']['a8']:.4f} m/s²" in page.readout.text
        # the engineering figures and the force characteristics: the simulation's laws
        p = page.view.parameters
        assert s["engineering"]["damper_force_N_at_+0.1_m_per_s"] == \
            forces.mounted_damper_force(0.1, p.mounting_ratio, *p.damper_arguments())
        preload = p.preload(p.m_frame + 75.0)
        assert s["engineering"]["preload_N"] == pytest.approx(preload, rel=1e-12)
        elastic = page.figures.sources["elastic"][0].data
        i = list(elastic["u"]).index(0.0)
        assert elastic["F"][i] == pytest.approx(-preload, rel=1e-12)  # the spring's push at mid-stroke
        shown_u = page.figures.sources["deflection"][0].data["u"]
        assert max(abs(u) for u in shown_u) == pytest.approx(1e3 * expected["max_deflection"], rel=1e-12)
        lines = page.figures.travel_lines.data  # the vertical stroke's free travel and buffer
        assert lines == {"free": [1e3 * p.q_C, -1e3 * p.q_C], "buffer": [1e3 * p.q_T, -1e3 * p.q_T]}
        assert "W_k weighting" in [item.label.value for item in page.figures.transmissibility.legend.items]
        assert "platform" in [item.label.value for item in page.figures.psd.legend.items]  # the moving base, by its name
        # the download is a parameters file `simulate --model vertical --parameters` reads to the same numbers
        path = tmp_path / "design.toml"
        path.write_text(page.export_source.data["text"][0])
        written = simulate_json(tmp_path, floor_csv, "--occupant", "giacomin", "--parameters", path)
        assert written["criterion"] == s["tfe"] and written["parameters"] == p.to_dict()
        # the occupant's body mass: its own model scaled, said in the address
        page.mass.value = 90.0
        waiter.until(page, lambda p: "seatrig-seat" in p.readout.text and p.drawn is p.view)
        assert page.view.summary["criterion"] == seat_model("vertical", "giacomin", 90.0).simulate(
            p, ex.load_csv(floor_csv), 1e-3).criterion
        assert shown(re.search(r'id="seatrig-seat">([^<]*)<', page.readout.text).group(1)) == {"body_mass_kg": 90.0}
    finally:
        page.close()


def test_a_rigid_occupant_has_no_mass_slider(floor_csv):
    page = Page(Document(), ExploreSettings(VerticalParameters(), ex.load_csv(floor_csv), 1e-3,
                                            model=seat_model("vertical", "rigid75")), schedule=lambda fn: None)
    try:
        assert page.mass is None and list(page.seat_sliders) == ["F_fs"]
    finally:
        page.close()


# --- the command -------------------------------------------------------------------------

def _refused(capsys, *args) -> str:
    """The one line `seatrig explore ARGS` is refused with (status 2, nothing on stdout)."""
    assert main(["explore", "--no-browser", "--port", "0", *map(str, args)]) == 2
    out, err = capsys.readouterr()
    assert not out and len(err.strip().splitlines()) == 1, err
    return err.strip()


def test_a_study_of_another_model_or_occupant_is_refused_in_one_line(vertical_study, tmp_path, capsys):
    horizontal = tmp_path / "horizontal"
    horizontal.mkdir()
    (horizontal / "pareto.json").write_text(json.dumps({"schema": "seatrig-pareto/2", "points": []}))
    assert _refused(capsys, "--model", "vertical", "--study", horizontal).endswith(
        "is the result of a --model horizontal run, not of the vertical seat: give --model horizontal to read it")
    assert _refused(capsys, "--study", vertical_study).endswith(
        "is the result of a --model vertical run, not of the horizontal seat: give --model vertical to read it")
    assert _refused(capsys, "--model", "vertical", "--occupant", "rigid75", "--study", vertical_study).endswith(
        "run with --occupant giacomin, not with --occupant rigid75: give --occupant giacomin to read it")
    assert "unknown vertical seat parameter 'd_s'" in _refused(capsys, "--model", "vertical", "--set", "d_s=1e-3")


# --- in a real browser -------------------------------------------------------------------

@pytest.fixture(scope="module")
def server(vertical_study, floor_csv):
    """One `seatrig explore --model vertical --study DIR` for the module: its address."""
    yield from explore_server("--model", "vertical", "--study", vertical_study, "--excitation", floor_csv)


def test_a_keyboard_step_shows_simulate_model_vertical_s_numbers(server, page, floor_csv, tmp_path):
    expect = open_page(page, server)
    handles = page.get_by_role("slider")
    b = VerticalDesignBounds()
    for i, name in enumerate(VERTICAL_DESIGN_VARIABLES):  # the design's sliders come first, in this order
        assert float(handles.nth(i).get_attribute("aria-valuemin")) == pytest.approx(to_slider(name, b.lower[name]))
    before = page.locator("#seatrig-design").inner_text()
    handles.nth(0).focus()
    handles.nth(0).press("ArrowRight")
    expect(page.locator("#seatrig-design")).not_to_have_text(before, timeout=WAIT_MS)
    design, tfe, travel = page_numbers(page)
    assert design["spring_rate"] == shown(before)["spring_rate"] + STEPS["spring_rate"]
    expected = simulate_json(tmp_path, floor_csv, *design_settings(design))
    assert abs(tfe - expected["criterion"]) <= TFE_SHOWN and abs(travel - 1e3 * expected["travel"]) <= TRAVEL_SHOWN_MM
    expect(page).to_have_url(re.compile(re.escape(f"?spring_rate={design['spring_rate']!r}&d_o=")), timeout=WAIT_MS)


def test_a_named_point_loads_its_whole_seat_and_downloads_as_simulate_reads_it(server, page, vertical_study,
                                                                              floor_csv, tmp_path):
    expect = open_page(page, server)
    points = read_study(vertical_study, seat_model("vertical")).points
    buttons = page.locator(".seatrig-point")
    expect(buttons).to_have_count(len(points), timeout=WAIT_MS)
    expect(buttons.nth(1)).to_contain_text(f"point {points[1].number}: SEAT/100 ")
    buttons.nth(1).click()
    expect(page.locator("#seatrig-design")).to_have_text(readout.design_text(points[1].parameters.design),
                                                         timeout=WAIT_MS)
    shown_tfe = float(page.locator("#seatrig-tfe").inner_text())
    with page.expect_download(timeout=WAIT_MS) as download:
        page.get_by_role("button", name="Download design.toml").click()
    path = tmp_path / "design.toml"
    download.value.save_as(path)
    written = simulate_json(tmp_path, floor_csv, "--occupant", "giacomin", "--parameters", path)
    assert written["parameters"] == points[1].parameters.to_dict()  # the point's whole seat, every parameter
    assert abs(written["criterion"] - shown_tfe) <= TFE_SHOWN and abs(written["criterion"] - points[1].tfe) <= 1e-12
