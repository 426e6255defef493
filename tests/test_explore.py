"""`seatrig explore`: the page's numbers against `seatrig.simulate`, built as a Bokeh document
without a browser, then in a real one (Chromium through pytest-playwright) on one server for
the module, a tiny Pareto study and a 6 s floor record; and the command's refusals.

The tolerances are the display's: TFE is shown with 5 decimals, travel in mm with 3.
"""

from __future__ import annotations

import json
import queue
import re
import socket
import subprocess
import sys
import threading

import pytest

from seatrig import Parameters, simulate
from seatrig import excitation as ex
from seatrig.parameters import DESIGN_VARIABLES, DesignBounds

from bokeh.document import Document

from seatrig.explore import readout
from seatrig.cases import scale_operator
from seatrig.explore.app import STEPS, ExploreSettings, Page, operator_mass, to_slider
from seatrig.explore.live import LiveWorker
from seatrig.explore.search import CANCELLED, PageSearch
from seatrig.explore.study import read_study

from explore_browser import (TFE_SHOWN, TRAVEL_SHOWN_MM, WAIT_MS, Waiter, explore_server, open_page,
                             page_numbers, readout_numbers, shown)


def seatrig_command(*args, **options):
    return subprocess.run([sys.executable, "-m", "seatrig.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=300, **options)


@pytest.fixture(scope="module")
def floor_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("floor") / "floor.csv"
    ex.band_limited_noise(duration=6.0).to_csv(path)
    return path


@pytest.fixture(scope="module")
def study(tmp_path_factory, floor_csv):
    """A tiny real study: three named points, a few evaluations each, one thread."""
    folder = tmp_path_factory.mktemp("study") / "study"
    done = seatrig_command("-q", "pareto", "--points", 3, "--budget", 8, "--fill", 0, "--hv-fraction", 0,
                           "--workers", 1, "--pool", "threads", "--excitation", floor_csv, "--out", folder)
    assert done.returncode == 0, done.stderr
    return folder


def _expected(design: dict, floor_csv) -> object:
    return simulate(Parameters.nominal().with_design(**design), ex.load_csv(floor_csv))


# --- the document, without a browser -----------------------------------------------------

def _page(floor_csv, study=None, engine=None):
    waiter = Waiter()
    settings = ExploreSettings(Parameters.nominal(), ex.load_csv(floor_csv), 1e-3, study, engine=engine)
    page = Page(Document(), settings, schedule=waiter)
    waiter.until(page, lambda p: "seatrig-tfe" in p.readout.text and p.view is not None)
    return page, waiter


def test_the_document_shows_simulate_s_numbers_and_follows_a_slider(floor_csv):
    page, waiter = _page(floor_csv)
    try:
        design, tfe, travel = readout_numbers(page)
        assert design == Parameters.nominal().design
        expected = _expected(design, floor_csv)
        assert abs(tfe - expected.tfe) <= TFE_SHOWN and abs(travel - 1e3 * expected.travel) <= TRAVEL_SHOWN_MM
        sources = page.figures.sources
        waiter.until(page, lambda p: p.drawn is p.view)
        before = {name: sources[name][0].data for name in ("elastic", "damper", "deflection")}
        floor_before = page.figures.floor_psd.data
        page.sliders["d_o"].value = 1.2  # mm
        # the numbers come first, then the plots: wait for both
        waiter.until(page, lambda p: readout_numbers(p)[0]["d_o"] == 1.2e-3 and p.drawn is p.view)
        design, tfe, travel = readout_numbers(page)
        expected = _expected(design, floor_csv)
        assert abs(tfe - expected.tfe) <= TFE_SHOWN and abs(travel - 1e3 * expected.travel) <= TRAVEL_SHOWN_MM
        # the plots show the same simulation
        assert max(sources["deflection"][0].data["u"]) == pytest.approx(1e3 * expected.u.max())
        # what the orifice changes is sent again; the spring's curve and the floor's spectrum are not
        assert sources["damper"][0].data is not before["damper"] and sources["deflection"][0].data is not before["deflection"]
        assert sources["elastic"][0].data is before["elastic"] and page.figures.floor_psd.data is floor_before
        assert "d_o = 0.0012 " in page.export_source.data["text"][0]  # the download's text
    finally:
        page.close()


def test_pins_list_compare_s_numbers_and_overlay_every_plot(floor_csv, tmp_path):
    from seatrig import comparison, parameter_files
    page, waiter = _page(floor_csv)
    try:
        page.pin()
        page.sliders["delta_f"].value = 0.5
        waiter.until(page, lambda p: readout_numbers(p)[0]["delta_f"] == 0.5)
        page.pin()
        assert page.pins[0] is not None and page.pins[1] is not None
        for sources in page.figures.sources.values():
            assert len(sources[1].data[next(iter(sources[1].data))]) > 0
        files = []
        for i, pinned in enumerate(page.pins[:2]):
            path = tmp_path / f"{i}.toml"
            path.write_text(readout.design_toml(pinned, "csv"))
            files.append(path)
        compared = comparison.compare(files, ex.load_csv(floor_csv), 1e-3)
        table = page.pins_div.text
        for label, value, fmt in comparison.ROWS:
            for d in compared:
                assert comparison.cell_text(d.summary, value, fmt) in table, label
        assert parameter_files.load_any(files[1]) == page.pins[1].parameters
        page.unpin(1)
        assert page.pins[0] is None and len(page.figures.sources["psd"][1].data["f"]) == 0
    finally:
        page.close()


def test_a_search_started_on_the_page_pins_optimize_s_answer(floor_csv):
    from seatrig import api
    page, waiter = _page(floor_csv)
    try:
        page.limit.value, page.budget.value = 8.0, 8  # mm; one generation
        page.start_search()
        waiter.until(page, lambda p: p.pins[0] is not None)
        expected = api.optimize(Parameters.nominal(), ex.load_csv(floor_csv), 8e-3, budget=8)
        assert page.pins[0].parameters.design == expected.design and page.pins[0].label.startswith("search")
        assert "done" in page.progress_div.text
        assert not page.search_button.disabled and page.cancel_button.disabled
    finally:
        page.close()


def test_a_search_from_the_page_evaluates_on_the_command_s_engine(floor_csv):
    """`explore --workers/--pool/--scheduler/--dask-local`: the page's searches run on that
    engine (started by the first search), with the same answer as `optimize` on it."""
    from seatrig import api, executors
    from seatrig.cli import build_parser
    from seatrig.commands.engine_options import engine_from

    args = build_parser().parse_args(["explore", "--workers", "1", "--pool", "threads"])
    engine = engine_from(args)
    submitted = []
    real_submit = engine.submit
    engine.submit = lambda fn, *a, **kw: submitted.append(fn) or real_submit(fn, *a, **kw)
    started = []
    page, waiter = _page(floor_csv, engine=lambda: started.append(engine) or engine)
    try:
        assert not started  # no engine until a search asks for one
        page.limit.value, page.budget.value = 8.0, 8
        page.start_search()
        waiter.until(page, lambda p: p.pins[0] is not None)
        assert started == [engine] and len(submitted) >= 8
        with executors.local(1, pool="threads") as other:
            expected = api.optimize(Parameters.nominal(), ex.load_csv(floor_csv), 8e-3, budget=8, executor=other)
        assert page.pins[0].parameters.design == expected.design
    finally:
        page.close()
        engine.shutdown()


def test_the_address_opens_a_design_clamped_into_its_bounds():
    b = DesignBounds()
    start = Parameters.nominal().design
    design, messages = readout.opening_design({"d_s": [b"0.0016"], "d_o": [b"0.0011"], "l_o": [b"0.02"],
                                               "delta_f": [b"0.5"]}, start, b)
    assert design == {"d_s": 0.0016, "d_o": 0.0011, "l_o": 0.02, "delta_f": 0.5} and not messages
    design, messages = readout.opening_design({"d_s": [b"1"], "l_o": [b"abc"], "x": [b"1"]}, start, b)
    assert design["d_s"] == b.upper["d_s"] and design["l_o"] == start["l_o"]
    assert len(messages) == 3 and "clamped" in messages[0] and "not a number" in messages[1]
    assert readout.query_string(design).startswith(f"?d_s={b.upper['d_s']!r}&d_o=")
    assert readout.query_string(design, {"F_fs": 40.0}).endswith(f"&delta_f={design['delta_f']!r}&F_fs=40.0")
    seat, messages = readout.opening_seat({"operator_mass_kg": [b"200"], "F_fs": [b"nan"]},
                                          {"operator_mass_kg": 75.0, "F_fs": 40.0},
                                          {"operator_mass_kg": (45.0, 120.0), "F_fs": (0.0, 300.0)})
    assert seat == {"operator_mass_kg": 120.0, "F_fs": 40.0}
    assert len(messages) == 2 and "clamped" in messages[0] and "not a number" in messages[1]


def test_the_address_carries_the_operators_mass_and_the_friction_where_they_were_changed(floor_csv, monkeypatch):
    monkeypatch.setattr(Page, "_arguments", lambda self: {"operator_mass_kg": [b"90"], "F_fs": [b"1e6"]})
    page, waiter = _page(floor_csv)
    try:
        friction_end = float(page.friction.end)
        assert float(page.mass.value) == 90.0 and float(page.friction.value) == friction_end
        assert any(m.startswith("F_fs=1000000.0 in the address") and "clamped" in m for m in page.messages)
        nominal = Parameters.nominal()
        expected = scale_operator(nominal, 90.0 / operator_mass(nominal)).replace(F_fs=friction_end)
        assert page.view.parameters.to_dict() == expected.to_dict()
        seat = re.search(r'id="seatrig-seat">([^<]*)<', page.readout.text).group(1)
        assert shown(seat) == {"operator_mass_kg": 90.0, "F_fs": friction_end}
        # back at the opening seat, the link names the design alone
        page.mass.value = page.opening["operator_mass_kg"]
        page.friction.value = page.opening["F_fs"]
        waiter.until(page, lambda p: "seatrig-seat" not in p.readout.text
                     and p.view.parameters.to_dict() == nominal.to_dict())
    finally:
        page.close()


def test_a_newer_request_supersedes_a_slower_older_one():
    release, delivered = threading.Event(), queue.Queue()

    def compute(p):
        if p.d_s == 1.5e-3:
            release.wait(WAIT_MS / 1e3)  # the older, slower one
        return p

    worker = LiveWorker(compute, lambda generation, outcome: delivered.put((generation, outcome)))
    try:
        nominal = Parameters.nominal()
        worker.request(nominal.with_design(d_s=1.5e-3))
        newest = worker.request(nominal.with_design(d_s=1.6e-3))
        release.set()
        generation, outcome = delivered.get(timeout=WAIT_MS / 1e3)
        assert generation == newest and outcome.d_s == 1.6e-3 and delivered.empty()
    finally:
        worker.close()


def _held(excitation, held, started: threading.Event, release: threading.Event, abandoned: list, computed: list):
    """A `LiveWorker` compute that simulates on `excitation` and notes each design's d_o in
    `computed`; the design `held(p)` picks first sets `started` and waits for `release` (a
    test makes its request meanwhile), and its simulation's `Abandoned` is noted in `abandoned`."""
    from seatrig.simulation import Abandoned

    def compute(p):
        computed.append(p.d_o)
        if held(p):
            started.set()
            release.wait(WAIT_MS / 1e3)
            try:
                return simulate(p, excitation)
            except Abandoned:
                abandoned.append(p.d_o)
                raise
        return simulate(p, excitation)
    return compute


def test_a_simulation_a_newer_request_replaces_is_abandoned_not_finished(floor_csv):
    excitation = ex.load_csv(floor_csv)
    nominal = Parameters.nominal()
    older, newer = nominal.with_design(d_o=0.9e-3), nominal.with_design(d_o=1.1e-3)
    running, newer_made, delivered, abandoned = threading.Event(), threading.Event(), queue.Queue(), []
    # the older one's simulation starts once the newer request is made
    compute = _held(excitation, lambda p: p is older, running, newer_made, abandoned, [])
    worker = LiveWorker(compute, lambda generation, outcome: delivered.put((generation, outcome)))
    try:
        worker.request(older)
        assert running.wait(WAIT_MS / 1e3)
        newest = worker.request(newer)
        newer_made.set()
        generation, outcome = delivered.get(timeout=WAIT_MS / 1e3)
        assert abandoned == [0.9e-3]  # given up, not finished
        assert generation == newest and outcome.tfe == simulate(newer, excitation).tfe
        assert delivered.empty()
    finally:
        worker.close()


def test_what_is_asked_next_is_computed_after_the_view_and_given_up_for_a_request(floor_csv):
    excitation = ex.load_csv(floor_csv)
    nominal = Parameters.nominal()
    shown, on, back, newer = (nominal.with_design(d_o=d) for d in (1.0e-3, 1.01e-3, 0.99e-3, 1.2e-3))
    computed, delivered, abandoned = [], queue.Queue(), []
    ahead_started, newer_made = threading.Event(), threading.Event()
    # the second of the views ahead is held: a request comes while it runs
    compute = _held(excitation, lambda p: p is back, ahead_started, newer_made, abandoned, computed)
    worker = LiveWorker(compute, lambda generation, outcome: delivered.put((generation, outcome)))
    try:
        first = worker.request(shown, ahead=[on, back])
        assert delivered.get(timeout=WAIT_MS / 1e3)[0] == first
        assert ahead_started.wait(WAIT_MS / 1e3)
        assert computed == [1.0e-3, 1.01e-3, 0.99e-3]  # the view first, then on, then back
        latest = worker.request(newer)
        newer_made.set()
        generation, outcome = delivered.get(timeout=WAIT_MS / 1e3)
        # the view ahead was given up for the request, and only requests were delivered
        assert abandoned == [0.99e-3] and generation == latest and outcome.parameters.d_o == 1.2e-3
        assert delivered.empty()
    finally:
        worker.close()


def test_a_view_ahead_that_is_asked_for_while_it_is_computed_is_finished_and_shown(floor_csv):
    from seatrig.simulation import Abandoned
    excitation = ex.load_csv(floor_csv)
    nominal = Parameters.nominal()
    shown, on = nominal.with_design(d_o=1.0e-3), nominal.with_design(d_o=1.01e-3)
    simulated, kept, delivered, abandoned = [], {}, queue.Queue(), []
    ahead_started, asked = threading.Event(), threading.Event()

    def compute(p):  # with a cache, as the page's `ExploreSettings.view`
        if p.d_o not in kept:
            if p is on:
                ahead_started.set()
                asked.wait(WAIT_MS / 1e3)
            simulated.append(p.d_o)
            try:
                kept[p.d_o] = simulate(p, excitation)
            except Abandoned:
                abandoned.append(p.d_o)
                raise
        return kept[p.d_o]

    worker = LiveWorker(compute, lambda generation, outcome: delivered.put((generation, outcome)))
    try:
        worker.request(shown, ahead=[on])
        delivered.get(timeout=WAIT_MS / 1e3)
        assert ahead_started.wait(WAIT_MS / 1e3)
        latest = worker.request(on)  # the key the page computed ahead for
        asked.set()
        generation, outcome = delivered.get(timeout=WAIT_MS / 1e3)
        assert generation == latest and outcome is kept[1.01e-3]
        assert abandoned == [] and simulated == [1.0e-3, 1.01e-3]  # simulated once, ahead
    finally:
        worker.close()


def test_the_page_computes_a_slider_s_next_steps_as_the_page_will_ask_for_them(floor_csv, monkeypatch):
    asked = []
    request = LiveWorker.request
    monkeypatch.setattr(LiveWorker, "request", lambda self, p, ahead=(): asked.append(list(ahead)) or request(self, p, ahead))
    page, waiter = _page(floor_csv)
    try:
        # on opening: a step each way of every design slider (the first key may be any of them)
        design = page.seat().parameters.design
        steps = [(n, sign) for n, slider in page.sliders.items() for sign in (1, -1)
                 if (slider.value < slider.end if sign > 0 else slider.value > slider.start)]
        assert len(asked[0]) == len(steps) >= len(page.sliders)  # (delta_f opens at its upper end: one step)
        for seat, (name, sign) in zip(asked[0], steps):
            assert {k for k, v in seat.parameters.design.items() if v != design[k]} == {name}
            assert (seat.parameters.design[name] - design[name]) * sign > 0
        slider = page.sliders["d_o"]
        start = slider.value
        ahead = page.ahead("d_o", start - slider.step, start)  # a step to the right: on is right
        slider.value = start + slider.step
        assert ahead[0] == page.seat()
        slider.value = start - slider.step
        assert ahead[1] == page.seat()
        # at an end, no step past it; the seat's other sliders alike
        assert len(page.ahead("d_o", slider.end - slider.step, slider.end)) == 1
        friction = page.friction
        assert [s.parameters.F_fs for s in page.ahead("F_fs", friction.value + 1, friction.value)] == \
               [friction.value - friction.step, friction.value + friction.step]
    finally:
        page.close()


def test_a_search_from_the_page_stops_cleanly_when_cancelled(floor_csv):
    progress, done = queue.Queue(), queue.Queue()
    search = PageSearch(lambda n, total: progress.put(n), done.put)
    search.start(Parameters.nominal(), ex.load_csv(floor_csv), 0.008, 400, 1e-3, DesignBounds())
    progress.get(timeout=120)  # a generation has been evaluated
    search.cancel()
    assert done.get(timeout=120) == CANCELLED and not search.running


def test_the_study_reader_takes_the_named_points_whole_seats(study):
    read = read_study(study)
    points = json.loads((study / "pareto.json").read_text())["points"]
    assert [p.number for p in read.points] == [p["point"] for p in points]
    assert [p.parameters.design for p in read.points] == [p["design"] for p in points]
    assert read.front and read.nominal is not None


# --- the command's refusals --------------------------------------------------------------

def _refused(capsys, *args) -> str:
    """The one line `seatrig explore ARGS` is refused with (status 2, nothing on stdout)."""
    from seatrig.cli import main
    try:
        status = main(["explore", "--no-browser", *map(str, args)])
    except SystemExit as exc:  # argparse's refusals
        status = exc.code
    assert status == 2
    out, err = capsys.readouterr()
    assert not out and len(err.strip().splitlines()) == 1, err
    return err.strip()


@pytest.mark.parametrize("content, args, expected", [
    (None, ["--study", "."], "is not a Pareto study"),
    (None, ["--study", "missing"], "is not a folder"),
    ('{"schema": "other/1"}', ["--study", "."], "is not a seatrig Pareto study"),
    ("d_s = 'thick'\n", ["--parameters", "in.txt"], "d_s = 'thick' is not allowed"),
    ("time,x\n0,0\n", ["--excitation", "in.txt"], "no 't' column"),
    (None, ["--excitation", "missing.csv"], "does not exist"),
    (None, ["--port", "-1"], "must be >= 0"),
])
def test_bad_input_is_refused_in_one_line_exit_2(tmp_path, monkeypatch, capsys, content, args, expected):
    monkeypatch.chdir(tmp_path)
    if content is not None:
        (tmp_path / ("pareto.json" if "schema" in content else "in.txt")).write_text(content)
    line = _refused(capsys, *args) if "--port" in args else _refused(capsys, "--port", 0, *args)
    assert expected in line


def test_a_port_in_use_is_refused_in_one_line(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        line = _refused(capsys, "--port", port)
    assert line == f"seatrig: error: port {port} on 127.0.0.1 is in use: choose another with --port, or --port 0 " \
                   "for a free one"


def test_without_bokeh_the_command_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "bokeh", None)  # what an install without the extra meets
    assert _refused(capsys, "--port", 0).endswith('pip install "seatrig[explore]"')


# --- in a real browser -------------------------------------------------------------------

@pytest.fixture(scope="module")
def server(study, floor_csv):
    """One `seatrig explore` for the module: its address, read from its first line of output."""
    yield from explore_server("--study", study, "--excitation", floor_csv)


def test_a_keyboard_step_shows_simulate_s_numbers_for_the_new_design(server, page, floor_csv):
    expect = open_page(page, server)
    handles = page.get_by_role("slider")
    b = DesignBounds()
    for i, name in enumerate(DESIGN_VARIABLES):  # the design's sliders come first, in this order
        assert float(handles.nth(i).get_attribute("aria-valuemin")) == pytest.approx(to_slider(name, b.lower[name]))
    before = page.locator("#seatrig-design").inner_text()
    handles.nth(0).focus()
    handles.nth(0).press("ArrowRight")
    expect(page.locator("#seatrig-design")).not_to_have_text(before, timeout=WAIT_MS)
    design, tfe, travel = page_numbers(page)
    assert design["d_s"] == pytest.approx(shown(before)["d_s"] + STEPS["d_s"], rel=1e-9)
    expected = _expected(design, floor_csv)
    assert abs(tfe - expected.tfe) <= TFE_SHOWN and abs(travel - 1e3 * expected.travel) <= TRAVEL_SHOWN_MM
    expect(page).to_have_url(re.compile(re.escape(f"d_s={design['d_s']!r}&")), timeout=WAIT_MS)


def test_a_named_point_loads_its_design(server, page, study):
    expect = open_page(page, server)
    points = read_study(study).points
    buttons = page.locator(".seatrig-point")
    expect(buttons).to_have_count(len(points), timeout=WAIT_MS)
    buttons.nth(1).click()
    expect(page.locator("#seatrig-design")).to_have_text(readout.design_text(points[1].parameters.design),
                                                         timeout=WAIT_MS)


def test_the_export_is_a_parameters_file_simulate_accepts(server, page, floor_csv, tmp_path):
    open_page(page, server + "?d_s=0.0016&d_o=0.0011&l_o=0.02&delta_f=0.5")
    with page.expect_download(timeout=WAIT_MS) as download:
        page.get_by_role("button", name="Download design.toml").click()
    assert download.value.suggested_filename == "design.toml"
    path = tmp_path / "design.toml"
    download.value.save_as(path)
    shown_tfe = float(page.locator("#seatrig-tfe").inner_text())
    from seatrig.cli import main
    assert main(["simulate", "--parameters", str(path), "--excitation", str(floor_csv),
                 "--json", str(tmp_path / "r.json")]) == 0
    assert abs(json.loads((tmp_path / "r.json").read_text())["tfe"] - shown_tfe) <= TFE_SHOWN


def test_the_page_works_offline(server, page):
    aborted, asked = [], []

    def only_loopback(route):
        host = re.match(r"\w+://([^/:]+)", route.request.url)
        asked.append(route.request.url)
        if host and host.group(1) in ("127.0.0.1", "localhost"):
            route.continue_()
        else:
            aborted.append(route.request.url)
            route.abort()

    page.route("**/*", only_loopback)
    expect = open_page(page, server)
    before = page.locator("#seatrig-design").inner_text()
    page.get_by_role("slider").nth(3).focus()
    page.get_by_role("slider").nth(3).press("ArrowLeft")  # (delta_f opens at its upper bound, 1)
    expect(page.locator("#seatrig-design")).not_to_have_text(before, timeout=WAIT_MS)
    assert asked and aborted == []


def test_the_address_sets_the_design_and_out_of_bounds_values_are_clamped_with_a_message(server, page):
    expect = open_page(page, server + "?d_s=0.0016&d_o=0.0011&l_o=0.02&delta_f=0.5")
    expect(page.locator("#seatrig-design")).to_have_text("d_s=0.0016 d_o=0.0011 l_o=0.02 delta_f=0.5",
                                                         timeout=WAIT_MS)
    expect(page).to_have_url(re.compile(r"\?d_s=0\.0016&d_o=0\.0011&l_o=0\.02&delta_f=0\.5$"), timeout=WAIT_MS)
    expect = open_page(page, server + "?d_s=0.0016&d_o=0.0011&l_o=0.02&delta_f=0.5&operator_mass_kg=90")
    expect(page.locator("#seatrig-seat")).to_have_text("operator_mass_kg=90.0", timeout=WAIT_MS)
    expect(page).to_have_url(re.compile(r"&delta_f=0\.5&operator_mass_kg=90\.0$"), timeout=WAIT_MS)
    expect = open_page(page, server + "?d_s=0.5&delta_f=0.5")
    upper = DesignBounds().upper["d_s"]
    expect(page.locator("#seatrig-design")).to_contain_text(f"d_s={upper!r} ", timeout=WAIT_MS)
    expect(page.locator("#seatrig-message")).to_contain_text("clamped", timeout=WAIT_MS)
