"""The measurement scripts whose JSON the docs quote (benchmarks/input_sensitivity.py,
benchmarks/short_records.py) measure what they say: the last-bit copies change only the last
bit, the designs nearest the front are the front's, the ordering count counts the right pairs,
and a small run of each writes its figures."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def scripts():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import input_sensitivity
        import short_records
    finally:
        sys.path.remove(str(BENCHMARKS))
    return input_sensitivity, short_records


def test_a_last_bit_copy_differs_from_its_record_in_the_last_bit_only(scripts):
    from seatrig.excitation import band_limited_noise
    base = band_limited_noise(duration=5.0)
    first, second = scripts[0].last_bit_copies(base, 2)
    for copy in (first, second):
        for a, b in ((copy.x, base.x), (copy.v, base.v), (copy.a, base.a)):
            assert np.all(np.abs(a - b) <= 2 * np.spacing(np.abs(b)))  # at most two units in the last place
        assert np.count_nonzero(copy.a != base.a) > base.a.size // 2  # about two thirds of the samples
    assert np.any(first.a != second.a)  # each copy is its own


def test_the_sensitivity_script_writes_its_spreads(tmp_path):
    out = tmp_path / "s.json"
    r = subprocess.run([sys.executable, str(BENCHMARKS / "input_sensitivity.py"), "--perturbations", "2",
                        "--workers", "2", "--json", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["perturbations"] == 2 and len(data["designs"]) == 11  # the paper's seat and 10 named points
    seat = data["designs"][0]
    low, high = seat["travel_range"]
    assert low <= seat["travel"] <= high and seat["travel_spread_percent"] == pytest.approx(
        100 * (high - low) / seat["travel"])
    assert data["max_travel_spread_percent"] == max(d["travel_spread_percent"] for d in data["designs"])


def _write_evaluations(folder: Path, rows: list[tuple]) -> None:
    with (folder / "evaluations.csv").open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["d_s", "d_o", "l_o", "delta_f", "tfe", "travel", "diverged"])
        writer.writerows(rows)


def test_the_designs_nearest_the_front_come_first_and_once(scripts, tmp_path):
    # (d_s marks each design) front: 1, 2, 3; 4 is 1 % above the front at its travel, 5 is 10 %;
    # 6 repeats 1; 7 diverged
    _write_evaluations(tmp_path, [(1, 1, 1, 1, 0.90, 0.004, 0), (2, 1, 1, 1, 0.85, 0.008, 0),
                                  (3, 1, 1, 1, 0.80, 0.012, 0), (4, 1, 1, 1, 0.8585, 0.009, 0),
                                  (5, 1, 1, 1, 0.935, 0.010, 0), (1, 1, 1, 1, 0.90, 0.004, 0),
                                  (7, 1, 1, 1, "", "", 1)])
    designs = scripts[1].near_front_designs(tmp_path, 4)
    assert [d["d_s"] for d in designs[:3]] == [1.0, 2.0, 3.0] and designs[3]["d_s"] == 4.0
    assert len(scripts[1].near_front_designs(tmp_path, 10)) == 5


def test_the_ordering_count_takes_only_the_pairs_a_screen_must_tell_apart(scripts):
    full = np.array([1.000, 1.005, 1.050])  # pairs: 0.5 % (counted), 5 % and 4.5 % (too far apart)
    assert scripts[1]._misordered(full, full) == (0.0, 1)
    assert scripts[1]._misordered(full, np.array([1.006, 1.005, 1.050])) == (1.0, 1)


def test_short_records_are_measured_against_the_full_one(scripts):
    designs = [{"d_s": 1.6e-3, "d_o": 1.0e-3, "l_o": 13e-3, "delta_f": 0.3},
               {"d_s": 1.4e-3, "d_o": 0.7e-3, "l_o": 5e-3, "delta_f": 0.2},
               {"d_s": 2.0e-3, "d_o": 1.3e-3, "l_o": 25e-3, "delta_f": 0.5}]
    data = scripts[1].measure(designs, durations=(10.0,), workers=1)
    full, short = data["records"]
    assert (full["duration_s"], short["duration_s"]) == (60.0, 10.0) and data["designs"] == 3
    assert 0 < short["cost_vs_full"] < 1 and np.isfinite(short["tfe_bias_percent"])
    assert -1 <= short["tfe_spearman"] <= 1
