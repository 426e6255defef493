"""Where a command's simulations run: the engine options (`--workers`, `--pool`,
`--scheduler`, `--dask-local`) shared by the commands that evaluate many designs, and the
engine they name.

One set of options and defaults for every such command, so `report` runs where `pareto`
runs: every core by default, or a Dask cluster.
"""

from __future__ import annotations

import argparse

from ..errors import SeatrigError
from .common import positive_int, whole_number

_workers = whole_number(1, "at least 1 worker process")


def add_engine_options(parser: argparse.ArgumentParser) -> None:
    """--workers N [--pool processes|threads] | --scheduler ADDRESS | --dask-local N (one of
    them; default: every core, worker processes)."""
    from ..executors import DEFAULT_POOL, POOLS
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=_workers, default=None, metavar="N",
                        help="local workers (default: the machine's cores)")
    engine.add_argument("--scheduler", metavar="ADDRESS",
                        help="evaluate on an existing Dask cluster, e.g. tcp://host:8786")
    engine.add_argument("--dask-local", type=positive_int, metavar="N",
                        help="start a local Dask cluster of N worker processes (to try the distributed path)")
    parser.add_argument("--pool", choices=POOLS, default=None,
                        help=f"local workers as processes or as threads of this process (default {DEFAULT_POOL}; "
                             "threads start at once and share the excitation; see README Performance)")


def check_engine_options(args) -> None:
    """SeatrigError for engine options that do not go together (before anything is written)."""
    pool = getattr(args, "pool", None)
    if pool is not None and (args.scheduler or args.dask_local):
        raise SeatrigError(f"--pool {pool} applies to local workers only: not with "
                           f"{'--scheduler' if args.scheduler else '--dask-local'}")


def engine_from(args):
    """The `seatrig.executors.Engine` the engine options name (the caller shuts it down)."""
    from .. import executors
    check_engine_options(args)
    pool = getattr(args, "pool", None)
    if args.scheduler:
        return executors.dask(args.scheduler)
    if args.dask_local:
        return executors.dask_local(args.dask_local)
    return executors.local(args.workers, pool=pool)
