"""What one bare MuJoCo step of the rig costs, for whichever MuJoCo is importable.

    python benchmarks/mj_step_cost.py --write-xml rig.xml      # with seatrig installed
    PYTHONPATH=DIR python benchmarks/mj_step_cost.py rig.xml   # any MuJoCo, e.g. one
                                                               # `pip install --target DIR mujoco==X` put in DIR

The first form writes the paper's rig (the mechanism, no scene) as MJCF; the second steps it
60 000 times in one `mj_step(m, d, nstep=...)` call (no Python per step), best of 7, and
prints the version and the microseconds per step. seatrig's kernel is bound by this number
(docs/performance.md): comparing MuJoCo versions on one machine is comparing seatrig on it.
Only MuJoCo is imported in the second form, so it runs beside any seatrig install.
"""

from __future__ import annotations

import argparse
import time


def write_xml(path: str) -> None:
    from seatrig import Parameters, rig
    with open(path, "w") as fh:
        fh.write(rig.build_spec(Parameters.nominal(), scene=False).to_xml())


def step_cost_us(path: str, steps: int = 60_000, repeats: int = 7) -> float:
    import mujoco
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    best = float("inf")
    for _ in range(repeats):
        mujoco.mj_resetData(model, data)
        start = time.perf_counter()
        mujoco.mj_step(model, data, nstep=steps)
        best = min(best, time.perf_counter() - start)
    return best / steps * 1e6


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/mj_step_cost.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("xml", nargs="?", help="the rig's MJCF file to step")
    parser.add_argument("--write-xml", metavar="FILE", help="write the paper's rig as MJCF (needs seatrig)")
    args = parser.parse_args(argv)
    if args.write_xml:
        write_xml(args.write_xml)
    if args.xml:
        import mujoco
        print(f"MuJoCo {mujoco.__version__}: {step_cost_us(args.xml):.2f} us per step "
              "(60 000 steps in one mj_step call, best of 7)")
    elif not args.write_xml:
        parser.error("give the MJCF file to step, or --write-xml FILE")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
