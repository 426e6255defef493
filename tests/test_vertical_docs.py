"""docs/model.md §17 holds the vertical seat's code values: its parameter and bounds tables and
the occupants' ISO 5982 comparison are the code's."""

import dataclasses
import re
from pathlib import Path

import pytest

from seatrig.vertical import OCCUPANTS, VERTICAL_DESIGN_VARIABLES, VerticalDesignBounds, VerticalParameters, occupant
from test_docs import NAME, sections, tables

DOC = Path(__file__).resolve().parents[1] / "docs" / "model.md"


@pytest.fixture(scope="module")
def section():
    return sections(DOC.read_text(encoding="utf-8"))[17]


def test_every_vertical_parameter_has_its_default_in_the_table(section):
    [(header, body)] = [t for t in tables(section) if t[0][:1] == ["vertical parameter"]]
    code = VerticalParameters().to_dict()
    docs = {NAME.match(r[0]).group(1): r[1] for r in body}
    assert set(docs) == set(code)
    for name, cell in docs.items():
        assert (cell if isinstance(code[name], str) else float(cell)) == code[name], name
    for f in dataclasses.fields(VerticalParameters):
        source = VerticalParameters.describe(f.name)["source"]
        assert "§17" in source or "CGPM" in source, (f.name, source)


def test_the_vertical_bounds_table_is_the_code_s(section):
    [(header, body)] = [t for t in tables(section) if t[0][:1] == ["vertical variable"]]
    bounds = VerticalDesignBounds()
    docs = {NAME.match(r[0]).group(1): (float(r[1]), float(r[2])) for r in body}
    assert docs == {n: (bounds.lower[n], bounds.upper[n]) for n in VERTICAL_DESIGN_VARIABLES}


def test_the_iso5982_table_is_recomputed(section):
    [(header, body)] = [t for t in tables(section) if t[0][:1] == ["occupant"]]
    rows = {NAME.match(r[0]).group(1): r for r in body}
    assert set(rows) == set(OCCUPANTS)
    for name, row in rows.items():
        d = occupant(name).iso5982_deviation()
        assert row[1] == f"{d['rms']:.3f}" and row[2] == f"{d['max']:.3f}" and row[3] == f"{d['peak']:.2f}"
        assert row[4] == ("–" if name == "rigid75" else f"{d['peak_hz']:.2f}")
    d = occupant("giacomin").iso5982_deviation()
    assert f"its peak {d['iso_peak']:.2f} at {d['iso_peak_hz']:.2f} Hz" in section


def test_the_air_spring_rate_of_the_defaults(section):
    p, o = VerticalParameters(spring_type="air"), occupant("giacomin")
    rate = p.mid_stroke_rate(p.m_frame + o.total_mass)
    assert f"{round(rate):,} N/m for the defaults".replace(",", " ") in section


def test_the_giacomin_numbers_at_75_kg(section):
    o = occupant("giacomin")
    m, k, c = o.masses[0], o.stiffnesses[0], o.dampings[0]
    import math
    thousands = lambda x: f"{round(x):,}".replace(",", " ")
    assert f"m = {m:.2f} kg, k = {thousands(k)} N/m, c = {thousands(c)} N s/m" in section
    assert f"({math.sqrt(k / m) / (2 * math.pi):.2f} Hz, damping ratio {c / (2 * math.sqrt(k * m)):.2f})" in section


def test_the_damping_test_numbers_of_the_defaults():
    from seatrig.vertical.seat_test import damping_test
    text = sections(DOC.read_text(encoding="utf-8"))[18]
    d = damping_test(VerticalParameters())
    assert f"resonance at {d.resonance_hz:.3f} Hz with a peak transmissibility of {d.peak_transmissibility:.3f}" in text


def test_the_exposure_numbers_of_the_defaults(section):
    """§17's operator exposure of the defaults with giacomin on the default excitation (60 s)."""
    import seatrig
    from seatrig import excitation as ex
    from seatrig.exposure import exposure_of
    from seatrig.seat_models import seat_model
    floor = ex.band_limited_noise()
    e = exposure_of(seat_model("vertical").simulate(VerticalParameters(), floor, 1e-3).result)
    s, f = e["seat"], e["floor"]
    text = " ".join(section.split())
    assert (f"SEAT {e['seat_percent']:.2f} %, the seat's a_w {s['a_w']:.4f} m/s², so A(8) {s['a8']:.4f} m/s² for "
            f"8 h, below the action value 0.5 m/s², reached after {s['hours_to_eav']:.2f} h; exposure VDV "
            f"{s['vdv_exposure']:.2f} m/s^1.75 (the action value 9.1 after {s['hours_to_eav_vdv']:.1f} h); the "
            f"platform's A(8) {f['a8']:.4f} m/s²") in text
    horizontal = exposure_of(seatrig.simulate(seatrig.Parameters.nominal(), floor))
    assert f"gives A(8) {horizontal['floor']['a8']:.2f} m/s² with W_d and k = 1.4" in text
