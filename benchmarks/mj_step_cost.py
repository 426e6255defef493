"""What one bare MuJoCo step of the rig costs, for whichever MuJoCo is importable.

    python benchmarks/mj_step_cost.py --write-xml rig.xml      # with seatrig installed
    PYTHONPATH=DIR python benchmarks/mj_step_cost.py rig.xml   # any MuJoCo, e.g. one
                                                               # `pip install --target DIR mujoco==X` put in DIR

The first form writes the paper's rig (the mechanism, no scene) as MJCF; the second steps it
60 000 times in one `mj_step(m, d, nstep=...)` call (no Python per step), best of 7, and
prints the version and the microseconds per step: untimed, with MuJoCo's timer callback
`mjcb_time` cleared, as seatrig's Steppers step (`seatrig.mujoco_step.timer_paused`), and
as the bindings leave it (the newer bindings set their own timer at import, which reads the
clock at every stage of every step); the two kinds of run alternate. seatrig's kernel is bound
by the untimed number (docs/performance.md): comparing MuJoCo versions on one machine is
comparing seatrig on it. Only MuJoCo is imported in the second form, so it runs beside any
seatrig install.
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import os
import time


def write_xml(path: str) -> None:
    from seatrig import Parameters, rig
    with open(path, "w") as fh:
        fh.write(rig.build_spec(Parameters.nominal(), scene=False).to_xml())


def timer_slot():
    """libmujoco's global timer callback pointer `mjcb_time` (a ctypes view)."""
    import mujoco
    folder = os.path.dirname(mujoco.__file__)
    library = sorted(glob.glob(os.path.join(folder, "libmujoco.so*")) + glob.glob(os.path.join(folder, "libmujoco*.dylib"))
                     + glob.glob(os.path.join(folder, "mujoco.dll")))[0]
    return ctypes.c_void_p.in_dll(ctypes.CDLL(library), "mjcb_time")


def step_costs_us(path: str, steps: int = 60_000, repeats: int = 7) -> tuple[float, float, bool]:
    """(untimed, as installed) microseconds per step, best of `repeats` each, the two kinds of
    run alternating; and whether the bindings had set a timer of their own."""
    import mujoco
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    slot = timer_slot()
    installed = slot.value
    best = {False: float("inf"), True: float("inf")}
    try:
        for _ in range(repeats):
            for timed in (False, True):
                slot.value = installed if timed else None
                mujoco.mj_resetData(model, data)
                start = time.perf_counter()
                mujoco.mj_step(model, data, nstep=steps)
                best[timed] = min(best[timed], time.perf_counter() - start)
    finally:
        slot.value = installed
    return best[False] / steps * 1e6, best[True] / steps * 1e6, bool(installed)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/mj_step_cost.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("xml", nargs="?", help="the rig's MJCF file to step")
    parser.add_argument("--write-xml", metavar="FILE", help="write the paper's rig as MJCF (needs seatrig)")
    parser.add_argument("--repeats", type=int, default=7, help="runs of each kind, the best counts (default 7)")
    args = parser.parse_args(argv)
    if args.write_xml:
        write_xml(args.write_xml)
    if args.xml:
        import mujoco
        untimed, timed, installed = step_costs_us(args.xml, repeats=args.repeats)
        print(f"MuJoCo {mujoco.__version__}: {untimed:.2f} us per step untimed, {timed:.2f} as installed "
              f"({'the bindings set their own timer' if installed else 'no timer set'}; 60 000 steps in one "
              f"mj_step call, best of {args.repeats} each, alternating)")
    elif not args.write_xml:
        parser.error("give the MJCF file to step, or --write-xml FILE")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
