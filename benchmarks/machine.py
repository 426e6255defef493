"""What the benchmarks' figures were measured on: the machine, its load, the versions."""

from __future__ import annotations

import argparse
import os
import platform

import mujoco
import numpy as np

from seatrig import __version__, executors


def load_average() -> tuple[float, ...]:
    try:
        return tuple(round(v, 2) for v in os.getloadavg())
    except OSError:
        return ()


def machine() -> dict:
    """What the figures were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import numba
    import scipy
    return {"cores_usable": executors.cpu_count(), "load_average_1_5_15min": list(load_average()), "cores_total": os.cpu_count(), "cpu": cpu,
            "platform": platform.platform(), "python": platform.python_version(),
            "seatrig": __version__, "mujoco": mujoco.__version__, "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__}


def parser(prog: str, doc: str) -> argparse.ArgumentParser:
    """A measurement script's command line: its description from `doc`, and the options each
    has: `--workers N` (local worker processes) and `--json FILE` (every figure, atomically)."""
    out = argparse.ArgumentParser(prog=prog, description=doc.split("\n\n")[0])
    out.add_argument("--workers", type=int, default=None, metavar="N", help="local worker processes")
    out.add_argument("--json", metavar="FILE", help="also write every figure as JSON (atomically)")
    return out
