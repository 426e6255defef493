"""What MuJoCo's stage timer costs a seatrig simulation, for whichever MuJoCo is importable.

    python benchmarks/timer_cost.py [--pairs N]        # with seatrig importable

The Steppers step with the Python bindings' own timer callback (`mjcb_time`, which the
bindings set since MuJoCo 3.3.1) taken out (`seatrig.mujoco_step.timer_paused`). This times,
in one process and interleaved (paused, running, paused, running, ...), N pairs of the whole
60 s simulation on the default floor (`simulate` + TFE + travel, nominal seat) with the timer
paused, as seatrig steps, and running, as before the pause (the pause replaced by a no-op);
prints the best and the median of each, the median of the pairs' ratios, and whether the two
records are the same bit for bit. On bindings that set no timer (3.3.0) both are the same run.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time

import mujoco
import numpy as np

from seatrig import mujoco_step, simulation
from seatrig.excitation import default_excitation
from seatrig.parameters import Parameters


def simulation_s(paused: bool, parameters: Parameters, excitation) -> tuple[float, np.ndarray]:
    """One 60 s simulation with the timer paused or running: (wall time s, its record)."""
    shipped = mujoco_step.timer_paused
    if not paused:
        mujoco_step.timer_paused = contextlib.nullcontext
    try:
        start = time.perf_counter()
        result = simulation.simulate(parameters, excitation)
        result.tfe, result.travel
        return time.perf_counter() - start, result.record
    finally:
        mujoco_step.timer_paused = shipped


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/timer_cost.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", type=int, default=21, help="interleaved pairs of runs (default 21)")
    args = parser.parse_args(argv)
    parameters, excitation = Parameters.nominal(), default_excitation()
    for paused in (True, False):  # numba load, first-touch costs
        simulation_s(paused, parameters, excitation)
    times = {True: [], False: []}
    records = {}
    for _ in range(args.pairs):
        for paused in (True, False):
            seconds, records[paused] = simulation_s(paused, parameters, excitation)
            times[paused].append(seconds)
    ratios = [p / r for p, r in zip(times[True], times[False])]
    shown = {paused: f"best {min(t) * 1e3:.1f} ms, median {statistics.median(t) * 1e3:.1f} ms"
             for paused, t in times.items()}
    print(f"MuJoCo {mujoco.__version__}, 60 s simulation, {args.pairs} interleaved pairs: timer paused (as seatrig "
          f"steps) {shown[True]}; timer running {shown[False]}; paused / running: median of the pairs "
          f"{statistics.median(ratios):.3f}, best / best {min(times[True]) / min(times[False]):.3f}; "
          f"records the same bit for bit: {np.array_equal(records[True], records[False])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
