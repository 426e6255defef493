"""The performance benchmark: how close a seatrig simulation is to MuJoCo's own
stepping, how fast it runs, how it scales over worker processes, and what long excitations
cost in time and memory.

Measured in one run (`run_benchmark`; the command line is this script,
`python benchmarks/bench.py [--quick] [--json FILE] [--repeats N]`); each figure is
the median of several repetitions; times are wall-clock seconds (`time.perf_counter`):

- step cost: a bare `mj_step` loop on the very same compiled rig model `simulate` uses
  (`build_rig(parameters, timestep, scene=False).model`), both as a Python loop of
  `mujoco.mj_step(m, d)` and as one `mujoco.mj_step(m, d, nstep=N)` call (C loop, no
  Python per step), against the full `simulate` + TFE + travel on the same excitation; the
  figure of merit is full / bare with the faster (C-loop) bare figure — the more
  demanding ratio; the bare loops step as the Steppers do, with the bindings' stage timer
  paused (`seatrig.mujoco_step.timer_paused`);
- real-time factor on one core: simulated seconds per wall second of the full simulation;
- evaluations per second with 1 and with N local worker processes (N = usable cores);
- with a recorded (CSV-loaded) excitation: the bytes pickled per submitted task and the
  evaluations per second on N workers, with the arrays in every task (`ExcitationRef`, as
  before `executors.share`) and with the excitation sent to each worker once
  (`executors.share`), and the TFEs of both (they must be identical);
- evaluation cost: one `evaluate_design` as a candidate runs it (criteria-only record, the
  floor's side cached) against `full=True` (full record, plus the exposure); the numbers of
  the two must be identical;
- processes against threads: evaluations per second of `executors.local(N)`
  with `pool="processes"` and `pool="threads"` on the same designs in warmed-up pools, and
  each pool's start-up, the time from creating the engine to the first result, in a fresh
  process that has imported seatrig but run nothing (as a command creates its engine):
  spawning and importing the workers against starting threads;
- the default `seatrig pareto`: the whole command's wall time and its evaluations (median
  of 3 seeds, each a fresh process);
- time and peak resident memory of 60 s, 10 min and 1 h excitations, each in a fresh
  subprocess, so that linearity in duration is visible.

`--quick` shortens everything (few repetitions, 10 s and 60 s excitations, no Pareto study)
for the test suite: it checks that every figure is produced and measures what it says, not
how fast.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import pickle
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import mujoco
import numpy as np

from seatrig import executors, mujoco_step
from seatrig.errors import SeatrigError
from seatrig.evaluation import ExcitationRef, evaluate_design, resolve_excitation
from seatrig.excitation import Excitation, band_limited_noise, default_excitation, load_csv
from seatrig.parameters import DESIGN_VARIABLES, DesignBounds, Parameters
from seatrig.simulation import CHANNELS, DEFAULT_TIMESTEP_S, Stepper, simulate

from bench_table import check_targets, format_table  # noqa: E402, F401  (beside this file; check_targets for the tests)
from machine import load_average, machine  # noqa: E402

#: This folder: the benchmark's child processes import it from here.
HERE = Path(__file__).resolve().parent

#: Seeds of the default Pareto study's runs.
PARETO_SEEDS = (0, 1, 2)

FULL_DURATIONS_S = (60.0, 600.0, 3600.0)
QUICK_DURATIONS_S = (10.0, 60.0)
DEFAULT_REPEATS = 5
QUICK_REPEATS = 2
#: Iterations of the pure-CPU calibration task (about 0.1 s of one core).
BURN_ITERATIONS = 1_500_000


def _median(values: list[float]) -> float:
    return float(statistics.median(values))


def _timed(function: Callable[[], Any]) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


# --- step cost and real-time factor -----------------------------------------------------------

def _rest_data(stepper_like: Stepper, model: mujoco.MjModel) -> mujoco.MjData:
    """MjData in the initial state `simulate` starts from (docs/model.md §8)."""
    data = mujoco.MjData(model)
    r, x0, v0 = stepper_like.rig, stepper_like.excitation.x[0], stepper_like.excitation.v[0]
    data.qpos[r.seat_qpos] = data.qpos[r.backrest_qpos] = x0
    data.qvel[r.seat_dof] = data.qvel[r.backrest_dof] = v0
    data.mocap_pos[r.platform_mocap, 0] = x0
    return data


def _full_simulation(parameters: Parameters, excitation: Excitation, timestep: float) -> tuple[float, float]:
    """What one design evaluation costs: simulate, then the criteria (TFE, travel)."""
    result = simulate(parameters, excitation, timestep)
    return result.tfe, result.travel


def model_fingerprint(model: mujoco.MjModel) -> str:
    """A short SHA-256 of the compiled model (its MJB image): which model a loop stepped."""
    image = np.empty(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, image)
    return hashlib.sha256(image.tobytes()).hexdigest()[:16]


def measure_step_cost(parameters: Parameters, excitation: Excitation, timestep: float, repeats: int) -> dict:
    """Per-step wall time (s) of bare `mj_step` loops and of the full simulation, and the ratios.

    The repetitions interleave the three kinds of run so that a slow phase of the machine
    affects them alike. The bare loops step the model `simulate` steps: `simulate` is
    `Stepper(parameters, excitation, timestep, scene=False).run()`, and the bare loops step
    such a Stepper's model from the same initial state, with the bindings' stage timer paused
    as the Steppers pause it. What was run is reported with the times, so that it can be
    checked: the fingerprint of the model the bare loops stepped and the simulated time each
    reached, and the TFE and travel of the timed full runs.
    """
    _full_simulation(parameters, excitation.segment(0.0, 2.0), timestep)  # numba load/compile
    reference = Stepper(parameters, excitation, timestep, scene=False)
    model = reference.model
    fingerprint = model_fingerprint(model)
    steps = excitation.n
    bare_c, bare_python, full, stepping, criteria = [], [], [], [], []
    reached_c = reached_python = None
    full_criteria = None

    def python_loop(data):
        step = mujoco.mj_step
        for _ in range(steps):
            step(model, data)

    for _ in range(repeats):
        with mujoco_step.timer_paused():  # as the Steppers step
            data = _rest_data(reference, model)
            bare_c.append(_timed(lambda: mujoco.mj_step(model, data, nstep=steps)) / steps)
            reached_c = float(data.time)
            data = _rest_data(reference, model)
            bare_python.append(_timed(lambda: python_loop(data)) / steps)
            reached_python = float(data.time)
        start = time.perf_counter()
        result = simulate(parameters, excitation, timestep)
        simulated = time.perf_counter()
        full_criteria = (float(result.tfe), float(result.travel))
        done = time.perf_counter()
        full.append((done - start) / steps)
        stepping.append((simulated - start) / steps)
        criteria.append((done - simulated) / steps)
    c, py, f, s, k = map(_median, (bare_c, bare_python, full, stepping, criteria))
    faster = "nstep" if c <= py else "python_loop"
    bare = min(c, py)
    return {"steps": steps, "timestep_s": timestep, "repeats": repeats,
            "bare_model_fingerprint": fingerprint,
            "bare_nstep_reached_time_s": reached_c, "bare_python_loop_reached_time_s": reached_python,
            "full_tfe": full_criteria[0], "full_travel_m": full_criteria[1],
            "bare_mj_step_nstep_s": c, "bare_mj_step_python_loop_s": py,
            "full_simulation_s": f, "simulate_only_s": s, "criteria_per_step_s": k,
            "ratio_reference": faster, "ratio": f / bare,
            "ratio_vs_nstep": f / c, "ratio_vs_python_loop": f / py,
            "real_time_factor": timestep / f,
            "bare_real_time_factor": timestep / bare}


# --- evaluations per second over worker processes ---------------------------------------------

def _worker_warm_up(excitation, timestep: float) -> int:
    """Load the compiled code, build the rig and resolve the excitation in this worker; its pid."""
    excitation = resolve_excitation(excitation)  # what executors.share gave
    _full_simulation(Parameters.nominal(), excitation.segment(0.0, min(4.0, excitation.duration)), timestep)
    time.sleep(0.05)  # long enough that one worker cannot take every warm-up task
    return os.getpid()


def _cpu_burn(iterations: int) -> int:
    """Pure-Python arithmetic, no memory traffic: what the machine's cores give in parallel."""
    total = 0
    for i in range(iterations):
        total += i * i
    return total


def sample_designs(count: int, seed: int = 6) -> list[dict]:
    """`count` seeded designs drawn uniformly inside the default design bounds."""
    bounds = DesignBounds()
    rng = np.random.default_rng(seed)
    return [{name: float(rng.uniform(bounds.lower[name], bounds.upper[name])) for name in DESIGN_VARIABLES}
            for _ in range(count)]


EVALUATION_BACKEND = ("seatrig.evaluation.evaluate_design through seatrig.executors.local(n), "
                      "the excitation through seatrig.executors.share")


class _Evaluations:
    """A warmed-up pool of `workers` processes and a batch runner for it."""

    def __init__(self, workers: int, excitation: Excitation, timestep: float):
        self.pool = executors.local(workers)
        self.shared = executors.share(self.pool, excitation)
        self.parameters = Parameters.nominal()
        self.workers, self.timestep = workers, timestep

    def arguments(self, design: dict, excitation=None) -> tuple:
        """What one evaluation task is submitted with (the shared stand-in unless told)."""
        return (evaluate_design, self.parameters, self.shared if excitation is None else excitation,
                design, self.timestep)

    def warm_up(self) -> None:
        """Every worker started and warm (numba loaded, rig built, excitation resolved)."""
        pids: set[int] = set()
        for _ in range(20):
            futures = [self.pool.submit(_worker_warm_up, self.shared, self.timestep) for _ in range(2 * self.workers)]
            pids |= {f.result() for f in futures}
            if len(pids) >= self.workers:
                return
        raise RuntimeError(f"only {len(pids)} of {self.workers} worker processes answered the warm-up")

    def burn(self, tasks: int, iterations: int) -> float:
        """Wall seconds for `tasks` pure CPU tasks (the machine's parallel capacity)."""
        start = time.perf_counter()
        for future in [self.pool.submit(_cpu_burn, iterations) for _ in range(tasks)]:
            future.result()
        return time.perf_counter() - start

    def run(self, designs: list[dict], excitation=None) -> tuple[float, list]:
        """Wall seconds to evaluate `designs` (with `excitation`'s stand-in, default the
        shared one), and their TFEs."""
        start = time.perf_counter()
        futures = [self.pool.submit(*self.arguments(d, excitation)) for d in designs]
        tfes = [future.result()["tfe"] for future in futures]
        return time.perf_counter() - start, tfes

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.pool.shutdown(wait=True)


THROUGHPUT_EVALUATIONS_PER_WORKER = 32
#: Duration of the recorded excitation whose travel to the workers is measured (s).
SHARING_EXCITATION_S = 60.0


def measure_throughput(excitation: Excitation, timestep: float, repeats: int, workers: int,
                       evaluations_per_worker: int) -> dict:
    """Design evaluations per second with one worker process and with `workers` of them.

    Both runs evaluate the same seeded designs (`evaluations_per_worker` x `workers` of
    them, so both pools get whole batches) in warmed-up pools, repetitions alternating. The
    excitation reaches the workers as the optimiser's does (`executors.share`: a generated
    one as its recipe, a recorded one once per worker); per evaluation only a design, the
    small stand-in and the result travel. The same pools
    also time pure-CPU tasks: the speedup the machine's cores deliver at all (a shared or
    oversubscribed machine gives less than N), against which the evaluation speedup reads.
    """
    backend = EVALUATION_BACKEND
    designs = sample_designs(evaluations_per_worker * workers)
    ones, manys = [], []
    # Both pools live side by side (the idle one sleeps) and their repetitions alternate, so
    # a change of load on the machine affects both figures alike.
    with _Evaluations(1, excitation, timestep) as single, _Evaluations(workers, excitation, timestep) as pool:
        single.warm_up()
        pool.warm_up()
        burn_ones, burn_manys = [], []
        for _ in range(repeats):
            ones.append(len(designs) / single.run(designs)[0])
            manys.append(len(designs) / pool.run(designs)[0])
            burn_ones.append(len(designs) / single.burn(len(designs), BURN_ITERATIONS))
            burn_manys.append(len(designs) / pool.burn(len(designs), BURN_ITERATIONS))
    one, many = _median(ones), _median(manys)
    machine_speedup = _median(burn_manys) / _median(burn_ones)
    return {"backend": backend, "excitation_s": excitation.duration, "evaluations": len(designs),
            "repeats": repeats, "workers": workers, "one_worker_per_s": one, "n_workers_per_s": many,
            "speedup": many / one, "efficiency": many / (one * workers),
            "machine_speedup_pure_cpu": machine_speedup, "machine_efficiency_pure_cpu": machine_speedup / workers}


# --- a recorded excitation: in every task, or sent to each worker once --------------------------

def recorded_copy(excitation: Excitation, folder: str) -> Excitation:
    """`excitation` written to a CSV file in `folder` and loaded back, as a user's
    measured record arrives: it has no generator recipe, so its arrays must travel."""
    path = os.path.join(folder, "recorded.csv")
    excitation.to_csv(path)
    return load_csv(path)


def measure_sharing(excitation: Excitation, timestep: float, repeats: int, workers: int,
                    evaluations_per_worker: int) -> dict:
    """With a recorded excitation on `workers` local processes: the bytes pickled per
    submitted task (`pickle.dumps` of the task's function and arguments) and evaluations
    per second, unshared (an `ExcitationRef` carrying the arrays in every task, how every
    task travelled before `executors.share`) and shared (`executors.share`: the arrays go
    to each worker once, the task carries a fingerprint). One warmed-up pool runs both,
    batches alternating; the TFEs of both, in design order, are reported (identical, or
    sharing changed an answer).
    """
    designs = sample_designs(evaluations_per_worker * workers)
    unshared_ref = ExcitationRef(excitation)
    unshared, shared = [], []
    with _Evaluations(workers, excitation, timestep) as pool:
        payload = {name: len(pickle.dumps(pool.arguments(designs[0], ref)))
                   for name, ref in (("unshared", unshared_ref), ("shared", pool.shared))}
        pool.warm_up()
        for _ in range(repeats):
            seconds, tfes_unshared = pool.run(designs, unshared_ref)
            unshared.append(len(designs) / seconds)
            seconds, tfes_shared = pool.run(designs)
            shared.append(len(designs) / seconds)
    return {"excitation_s": excitation.duration, "samples": excitation.n, "kind": excitation.source.get("kind"),
            "stand_in": type(pool.shared).__name__, "workers": workers, "evaluations": len(designs),
            "repeats": repeats, "unshared_task_bytes": payload["unshared"], "shared_task_bytes": payload["shared"],
            "unshared_per_s": _median(unshared), "shared_per_s": _median(shared),
            "tfe_unshared": tfes_unshared, "tfe_shared": tfes_shared}


# --- evaluation cost: criteria-only record against the full one ------------------------------

def measure_evaluation_cost(parameters: Parameters, excitation: Excitation, timestep: float, repeats: int) -> dict:
    """Wall seconds of one evaluation of the nominal design: `evaluate_design` as candidates
    run it (criteria-only) and with `full=True`; repetitions interleaved. `identical`: the two
    gave the same TFE, VDV ratio and travel, bit for bit."""
    design: dict = {}
    evaluate_design(parameters, excitation, design, timestep)  # numba load, rig, floor criteria cached
    cheap, full = [], []
    numbers = {}
    for _ in range(repeats):
        start = time.perf_counter()
        record = evaluate_design(parameters, excitation, design, timestep)
        cheap.append(time.perf_counter() - start)
        numbers["criteria_only"] = (record["tfe"], record["vdv_ratio"], record["travel"])
        start = time.perf_counter()
        record = evaluate_design(parameters, excitation, design, timestep, full=True)
        full.append(time.perf_counter() - start)
        numbers["full"] = (record["tfe"], record["vdv_ratio"], record["travel"])
    c, f = map(_median, (cheap, full))
    return {"excitation_s": excitation.duration, "repeats": repeats,
            "criteria_only_s": c, "full_record_s": f, "saving_vs_full": 1.0 - c / f,
            "criteria_only_record_mb": excitation.n * 8 / 2 ** 20,
            "full_record_mb": excitation.n * 8 * len(CHANNELS) / 2 ** 20,
            "tfe_vdv_ratio_travel": numbers["criteria_only"],
            "identical": numbers["criteria_only"] == numbers["full"]}


# --- processes against threads ----------------------------------------------------------------

POOL_EVALUATIONS_PER_WORKER = 32


def measure_pools(excitation: Excitation, timestep: float, repeats: int, workers: int,
                  evaluations_per_worker: int, startup_repeats: int, quick: bool) -> dict:
    """Evaluations per second of `workers` local processes and of `workers` threads on the
    same seeded designs (warmed-up pools side by side, repetitions alternating), whether the
    two gave the same records, and each pool's start-up (`pool_start_child`, median of
    `startup_repeats` fresh processes each)."""
    designs = sample_designs(evaluations_per_worker * workers)
    parameters = Parameters.nominal()
    rates: dict[str, list[float]] = {pool: [] for pool in executors.POOLS}
    answers: dict[str, list] = {}
    engines = {pool: executors.local(workers, pool=pool) for pool in executors.POOLS}
    try:
        shared = {pool: executors.share(engine, excitation) for pool, engine in engines.items()}
        for pool, engine in engines.items():  # warm: every worker loaded numba and built the rig
            for future in [engine.submit(evaluate_design, parameters, shared[pool], d, timestep)
                           for d in designs[:2 * workers]]:
                future.result()
        for _ in range(repeats):
            for pool, engine in engines.items():
                start = time.perf_counter()
                futures = [engine.submit(evaluate_design, parameters, shared[pool], d, timestep) for d in designs]
                records = [future.result() for future in futures]
                rates[pool].append(len(designs) / (time.perf_counter() - start))
                answers[pool] = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in records]
    finally:
        for engine in engines.values():
            engine.shutdown(wait=True)
    startup = {pool: [_run_pool_start_child(pool, workers, quick, timestep) for _ in range(startup_repeats)]
               for pool in executors.POOLS}
    per_s = {pool: _median(values) for pool, values in rates.items()}
    return {"workers": workers, "evaluations": len(designs), "repeats": repeats, "excitation_s": excitation.duration,
            "processes_per_s": per_s["processes"], "threads_per_s": per_s["threads"],
            "threads_over_processes": per_s["threads"] / per_s["processes"],
            "identical_records": answers["processes"] == answers["threads"],
            "startup_repeats": startup_repeats,
            "processes_startup_s": _median([r["engine_to_first_result_s"] for r in startup["processes"]]),
            "threads_startup_s": _median([r["engine_to_first_result_s"] for r in startup["threads"]]),
            "first_evaluation_s": _median([r["first_evaluation_s"] for r in startup["threads"]]),
            "default_pool": executors.DEFAULT_POOL}


def pool_start_child(pool: str, workers: int, quick: bool, timestep: float) -> dict:
    """Run in a fresh process that has imported seatrig: seconds from `executors.local(workers,
    pool=pool)` to the first evaluation's result (workers spawned and importing, or threads
    started; either way numba's kernel loaded and the rig built once), and that evaluation's
    own wall time."""
    excitation = band_limited_noise(duration=10.0) if quick else default_excitation()
    parameters = Parameters.nominal()
    start = time.perf_counter()
    with executors.local(workers, pool=pool) as engine:
        record = engine.submit(evaluate_design, parameters, executors.share(engine, excitation), {}, timestep).result()
        elapsed = time.perf_counter() - start
    if record["tfe"] is None:
        raise RuntimeError(f"the start-up evaluation failed: {record['error']}")
    return {"engine_to_first_result_s": elapsed, "first_evaluation_s": record["wall_time_s"]}


def _run_pool_start_child(pool: str, workers: int, quick: bool, timestep: float) -> dict:
    code = (f"import json, sys; sys.path.insert(0, {str(HERE)!r}); from bench import pool_start_child; "
            f"print(json.dumps(pool_start_child({pool!r}, {workers!r}, {quick!r}, {timestep!r})))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"the {pool} start-up benchmark process failed: {tail}")
    return json.loads(done.stdout.strip().splitlines()[-1])


# --- the default Pareto study -----------------------------------------------------------------

def measure_pareto(quick: bool, seeds=PARETO_SEEDS) -> dict:
    """The default `seatrig pareto`: the whole command, start-up and figures
    included, in a fresh process per seed (`seatrig pareto --seed S --out TMP`), with its
    evaluations and front's HV read from pareto_study.json; the median over `seeds`. Not run
    in quick mode (each run is about a minute)."""
    if quick:
        return {"status": "skipped (quick mode)", "wall_s": None, "evaluations": None}
    runs = []
    for seed in seeds:
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            done = subprocess.run([sys.executable, "-m", "seatrig.cli", "pareto", "--seed", str(seed), "--out", tmp],
                                  capture_output=True, text=True)
            wall = time.perf_counter() - start
            if done.returncode != 0:
                return {"status": f"failed: {done.stderr.strip().splitlines()[-1:]}", "wall_s": None,
                        "evaluations": None}
            study = json.loads((Path(tmp) / "pareto_study.json").read_text("utf-8"))
        runs.append({"seed": seed, "wall_s": wall, "evaluations": study["evaluations"],
                     "hypervolume": (study.get("hypervolume") or {}).get("value"), "method": study.get("method"),
                     "points_on_front": len(study["points"])})
    return {"status": "measured", "runs": runs, "repeats": len(runs),
            "wall_s": statistics.median(r["wall_s"] for r in runs),
            "evaluations": statistics.median(r["evaluations"] for r in runs),
            "hypervolume": statistics.median(r["hypervolume"] for r in runs if r["hypervolume"] is not None),
            "method": runs[0]["method"], "points_on_front": runs[0]["points_on_front"]}


# --- time and memory over the excitation's duration -------------------------------------------

def _rss_now_mb() -> float:
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
    except (OSError, ValueError, IndexError):
        return math.nan


def _peak_rss_mb() -> float:
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2 ** 20 if sys.platform == "darwin" else peak / 2 ** 10  # bytes on macOS, KiB on Linux


def duration_child(duration_s: float, timestep: float) -> dict:
    """Run in a fresh process: generate `duration_s` of the default noise, simulate it with
    TFE and travel, and report times (s) and resident memory (MB)."""
    _full_simulation(Parameters.nominal(), band_limited_noise(duration=4.0, sample_rate=1.0 / timestep), timestep)
    baseline = _peak_rss_mb()
    start = time.perf_counter()
    excitation = band_limited_noise(duration=duration_s, sample_rate=1.0 / timestep)
    generate = time.perf_counter() - start
    with_excitation = _rss_now_mb()
    start = time.perf_counter()
    result = simulate(Parameters.nominal(), excitation, timestep)
    stepped = time.perf_counter() - start
    tfe, travel = result.tfe, result.travel
    total = time.perf_counter() - start
    return {"duration_s": duration_s, "samples": excitation.n, "excitation_generation_s": generate,
            "simulate_s": stepped, "simulate_and_criteria_s": total,
            "per_simulated_second_s": total / duration_s,
            "baseline_rss_mb": baseline, "rss_with_excitation_mb": with_excitation,
            "peak_rss_mb": _peak_rss_mb(), "record_mb": result.record.nbytes / 2 ** 20,
            "tfe": tfe, "travel_m": travel}


def _run_duration_child(duration_s: float, timestep: float) -> dict:
    code = (f"import json, sys; sys.path.insert(0, {str(HERE)!r}); from bench import duration_child; "
            f"print(json.dumps(duration_child({duration_s!r}, {timestep!r})))")
    for attempt in range(2):  # a second try: a numba cache being rewritten can fail one load
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if done.returncode == 0:
            return json.loads(done.stdout.strip().splitlines()[-1])
    tail = (done.stderr.strip().splitlines() or ["no message"])[-1]
    raise RuntimeError(f"the {duration_s:g} s benchmark process failed: {tail}")


def measure_durations(durations: tuple[float, ...], timestep: float, repeats: int) -> list[dict]:
    """Median time and memory per duration, each repetition in a fresh subprocess (so the
    peak RSS is that duration's own)."""
    rows = []
    for duration in durations:
        runs = [_run_duration_child(duration, timestep) for _ in range(repeats)]
        row = {key: (_median([r[key] for r in runs]) if isinstance(runs[0][key], float) else runs[0][key])
               for key in runs[0]}
        row["repeats"] = repeats
        rows.append(row)
    return rows


# --- the whole benchmark ----------------------------------------------------------------------

def run_benchmark(quick: bool = False, repeats: int | None = None, timestep: float = DEFAULT_TIMESTEP_S,
                  progress: Callable[[str], None] = lambda text: None) -> dict:
    """Every figure of the benchmark, as a JSON-ready dict."""
    repeats = repeats or (QUICK_REPEATS if quick else DEFAULT_REPEATS)
    if repeats < 1:
        raise SeatrigError(f"--repeats {repeats} is not allowed: must be >= 1")
    parameters = Parameters.nominal()
    excitation = band_limited_noise(duration=10.0) if quick else default_excitation()
    workers = executors.cpu_count()
    report: dict = {"machine": machine(), "quick": quick, "repeats": repeats,
                    "excitation": excitation.describe()}
    progress(f"step cost: bare mj_step and full simulation, {excitation.duration:g} s excitation, "
             f"{repeats} repetitions")
    report["step_cost"] = measure_step_cost(parameters, excitation, timestep, repeats)
    progress(f"evaluations per second with 1 and {workers} worker processes")
    # 32 evaluations per worker (about 4 s a run): shorter runs let the pools' start and
    # finish and the machine's background load swing the ratio by +/-10 %
    report["throughput"] = measure_throughput(excitation, timestep, repeats, workers,
                                              evaluations_per_worker=2 if quick else THROUGHPUT_EVALUATIONS_PER_WORKER)
    # the default 60 s excitation even in quick mode: the size per task is the point here
    progress(f"a recorded (CSV) {SHARING_EXCITATION_S:g} s excitation: bytes per task and evaluations/s on "
             f"{workers} workers, in every task vs sent to each worker once")
    with tempfile.TemporaryDirectory(prefix="seatrig-bench-") as folder:
        recorded = recorded_copy(band_limited_noise(duration=SHARING_EXCITATION_S, sample_rate=1.0 / timestep), folder)
        report["sharing"] = measure_sharing(recorded, timestep, repeats, workers,
                                            evaluations_per_worker=2 if quick else THROUGHPUT_EVALUATIONS_PER_WORKER // 2)
    progress(f"evaluation cost: criteria-only against the full record, {excitation.duration:g} s excitation")
    report["evaluation_cost"] = measure_evaluation_cost(parameters, excitation, timestep, repeats)
    progress(f"{workers} local worker processes against {workers} threads: evaluations/s and start-up")
    report["pools"] = measure_pools(excitation, timestep, repeats, workers,
                                    evaluations_per_worker=2 if quick else POOL_EVALUATIONS_PER_WORKER,
                                    startup_repeats=1 if quick else min(repeats, 3), quick=quick)
    progress("default Pareto study" if not quick else "Pareto study: skipped in quick mode")
    report["pareto"] = measure_pareto(quick)
    durations = QUICK_DURATIONS_S if quick else FULL_DURATIONS_S
    progress(f"time and memory for {', '.join(f'{d:g} s' for d in durations)} (fresh process each)")
    report["durations"] = measure_durations(durations, timestep, repeats=min(repeats, 3))
    report["load_average_at_end_1_5_15min"] = list(load_average())
    report["targets"] = check_targets(report)
    return report


def main(argv=None) -> int:
    """The command line: the table on stdout, every figure as JSON with --json (atomically)."""
    import argparse

    from seatrig import files
    from seatrig.commands.common import positive_int
    parser = argparse.ArgumentParser(prog="benchmarks/bench.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="few repetitions, 10 s and 60 s excitations, no Pareto study (for tests)")
    parser.add_argument("--json", metavar="FILE", help="also write every figure as JSON (atomically)")
    parser.add_argument("--repeats", type=positive_int, default=None, metavar="N",
                        help=f"repetitions per figure, the median is reported (default {DEFAULT_REPEATS}, "
                             f"quick {QUICK_REPEATS}; duration runs use at most 3)")
    args = parser.parse_args(argv)
    try:
        if args.json:  # refused before minutes of measuring, not after (and nothing made for it)
            files.check_output_file(args.json)
        report = run_benchmark(quick=args.quick, repeats=args.repeats,
                               progress=lambda text: print(f"... {text}", file=sys.stderr, flush=True))
    except SeatrigError as exc:
        print(f"bench.py: error: {exc}", file=sys.stderr)
        return 2
    print(format_table(report))
    if args.json:
        files.write_json(args.json, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
