"""The occupants (docs/model.md §17) and ISO 5982:2001's mean seat-to-head transmissibility."""

import numpy as np
import pytest

from seatrig.errors import SeatrigError
from seatrig.vertical import OCCUPANTS, iso5982_transmissibility, occupant

#: How far a biodynamic occupant may be from ISO 5982's mean curve: RMS of |H_model| - |H_iso|
#: over 0.5-20 Hz (log spaced), its principal resonance within this many Hz of ISO's
#: (4.46 Hz) and its peak within this fraction of ISO's (1.50). Both one-resonance models miss
#: the curve's second-mode plateau near 8-10 Hz, which no single mass reproduces: the RMS bound
#: alone would pass a rigid mass too (0.235; giacomin 0.238, wei_griffin 0.222), so the
#: resonance's frequency and height are what tell a body model (giacomin 3.99 Hz, +6 %;
#: wei_griffin 4.71 Hz, +20 %) from a rigid one (test below).
ISO5982_RMS_TOLERANCE = 0.25
ISO5982_PEAK_HZ_TOLERANCE = 0.5
ISO5982_PEAK_FRACTION_TOLERANCE = 0.25


def _follows_iso5982(d: dict) -> bool:
    return (d["rms"] <= ISO5982_RMS_TOLERANCE and abs(d["peak_hz"] - d["iso_peak_hz"]) <= ISO5982_PEAK_HZ_TOLERANCE
            and abs(d["peak"] / d["iso_peak"] - 1) <= ISO5982_PEAK_FRACTION_TOLERANCE)


def test_iso5982_curve_as_reproduced():
    assert abs(iso5982_transmissibility(4.0)) == pytest.approx(1.45, abs=0.03)
    assert abs(iso5982_transmissibility(0.01)) == pytest.approx(1.0, abs=1e-3)  # 275 * prod(b) / prod(d)


def test_giacomin_scaling_as_reproduced():
    o = occupant("giacomin", 75.0)
    assert o.masses[0] == pytest.approx(0.6949 * 75 ** 1.0485)
    assert o.stiffnesses[0] == pytest.approx(6701.58 * 75 ** 0.47)
    assert o.dampings[0] == pytest.approx(63.45 * 75 ** 0.74)
    assert o.total_mass == pytest.approx(75.0)  # the rest sits rigidly on the cushion
    assert o.rigid_mass == pytest.approx(75.0 - o.masses[0])


@pytest.mark.parametrize("name", ["giacomin", "wei_griffin"])
def test_biodynamic_occupants_follow_iso5982(name):
    d = occupant(name).iso5982_deviation()
    print(name, d)
    assert _follows_iso5982(d), d


def test_the_rigid_mass_is_no_biodynamic_model():
    d = occupant("rigid75").iso5982_deviation()
    assert not _follows_iso5982(d)  # the check above can fail
    assert np.all(np.abs(occupant("rigid75").transmissibility([1.0, 4.0, 16.0])) == 1.0)
    assert d["max"] == pytest.approx(abs(iso5982_transmissibility(np.geomspace(0.5, 20, 200))).max() - 1.0, abs=0.05)


def test_every_occupant_carries_its_body_mass_and_unknowns_are_refused():
    for name in OCCUPANTS:
        assert occupant(name).total_mass == pytest.approx(75.0)
    assert occupant("wei_griffin", 90.0).total_mass == pytest.approx(90.0)
    with pytest.raises(SeatrigError, match="unknown occupant"):
        occupant("rigid80")
    with pytest.raises(SeatrigError, match="body mass"):
        occupant("giacomin", -3.0)
    with pytest.raises(SeatrigError, match="rigid75"):
        occupant("rigid75", 80.0)
