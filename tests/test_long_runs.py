"""Long-run sanity: a 1-hour record fits in memory as the benchmark reports, and repeated
evaluations (what a Pareto study does thousands of times) do not grow the process."""

import os
import subprocess
import sys

import pytest

from seatrig import Parameters, simulate
from seatrig import excitation as ex


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


@pytest.mark.slow
@pytest.mark.subprocess
def test_one_hour_at_1_khz_fits_well_under_2_gb():
    code = ("import resource, seatrig; from seatrig import excitation as ex; "
            "r = seatrig.simulate(seatrig.Parameters.nominal(), ex.band_limited_noise(duration=3600.0)); "
            "print(r.tfe, r.travel, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    tfe, travel, peak_kb = out.stdout.split()
    assert 0.5 < float(tfe) < 1.5 and 0 < float(travel) < 0.05
    assert int(peak_kb) / 1024 < 1200  # MB: interpreter + 17-channel record + excitation (docs/performance.md)


def test_repeated_evaluations_do_not_grow_the_process():
    e = ex.band_limited_noise(duration=10.0)
    designs = [Parameters.nominal().with_design(d_s=1.4e-3 + 0.01e-3 * i, delta_f=0.2 + 0.01 * i) for i in range(60)]
    for p in designs[:10]:
        simulate(p, e).tfe
    before = _rss_mb()
    for p in designs[10:]:
        r = simulate(p, e)
        r.tfe, r.travel, r.transmissibility
    assert _rss_mb() - before < 30.0  # MB over 50 more evaluations
