"""The virtual test laboratory: the paper's characterisation tests (Fig. 5, docs/model.md §12)
run on the MuJoCo rig.

How the rig becomes a test machine
----------------------------------
In the laboratory the suspension is clamped in a test machine: one side is driven through
a prescribed deflection and a load cell on the other side measures the force. Here the same
MuJoCo rig and the same simulation kernel (`seatrig.simulation.Stepper`) do it:

- the table (floor, mocap) is driven by the test waveform x(t);
- the seat frame is *held*: its mass is set to `HELD_FRAME_MASS_KG` (1e10 kg) and it starts
  at rest, so the suspension force (a few hundred N) moves it by micrometres at most and the
  deflection is u = q1 - x = -x to within 1e-6 of the amplitude; a design whose forces move
  it by more than `HELD_FRAME_TOLERANCE` of the amplitude is reported as diverged
  (SimulationDiverged), as is a run whose figures are not finite: never numbers from a test
  that did not run;
- the seated body is decoupled (k12 = c12 = 0), as on a test bench;
- the force is *measured* like a load cell, from what MuJoCo did to the held frame:
  F = -m1 * a1, with a1 the frame's acceleration over each step from MuJoCo's velocities.
  That is the force the step actually applied (including the implicit damper correction),
  so it is paired with the deflection and velocity at mid-step;
- the friction stiffness keeps the value of the design on the seat: k_f = a_f (m1 + m2 + m3)
  + b_f depends on the suspended mass, so the lab set uses a_f = 0 and b_f = that k_f;
- a component that the test does not mount (the damper for the spring-friction tests, the
  spring, buffer and friction for the damper test, as a damper is characterised alone)
  has its force law scaled by `DETACHED_SCALE` (1e-12): the parameters must stay valid
  (positive), and 1e-12 of a few hundred N is far below any figure quoted.

Tests (docs/model.md §12; the waveforms are the `*_TEST_*` constants below, `describe_tests`
says them in words): force-deflection of the whole suspension with a slow triangle wave;
the damper alone with sines at two frequencies; friction (spring, buffer and friction
mounted, damper removed) with a small, faster triangle wave.

Identified figures (what a test engineer quotes):
- spring_rate (N/m): the mean of the slopes of force vs deflection on the loading and the
  unloading stroke, fitted inside the free travel (|u| <= FREE_TRAVEL_FRACTION * q_C);
- damping_low_velocity_B / _A (N s/m): slope of the damper force at |w| <= LOW_VELOCITY_M_S
  for each flow direction; damping_forces: the force at DAMPING_VELOCITIES_M_S;
- sliding_force (N): the friction force (load-cell force minus spring_rate * u) averaged
  over the last quarter of each stroke, where the Bouc-Wen force has settled;
- breakaway_force (N): the largest friction force, reached at the reversals (stick window).
"""

from __future__ import annotations

import dataclasses
import io
import math
from pathlib import Path

import numpy as np

from . import excitation as excitation_module
from . import files
from .errors import SeatrigError, SimulationDiverged, finite, shown
from .parameters import Parameters
from .simulation import DEFAULT_TIMESTEP_S, Stepper

HELD_FRAME_MASS_KG = 1e10
#: How far the held frame may move, as a fraction of the test amplitude (nominal: 3e-5). Beyond
#: it the design's forces drive the 1e10 kg frame (a spring some 1e8 times the nominal one): the
#: deflection no longer follows the waveform and every figure would be a number from a test
#: that did not run, so the test is reported as diverged.
HELD_FRAME_TOLERANCE = 0.01
DETACHED_SCALE = 1e-12
#: Part of the free travel q_C used to fit the spring rate (the buffer engages at q_C).
FREE_TRAVEL_FRACTION = 0.8
#: Velocity range of the low-velocity (laminar) damping fit (m/s).
LOW_VELOCITY_M_S = 0.02
#: Velocities at which the damping force is quoted (m/s).
DAMPING_VELOCITIES_M_S = (-0.1, -0.05, -0.02, 0.02, 0.05, 0.1)
#: Part of each friction stroke, at its end, over which the sliding force is averaged.
SLIDING_FRACTION = 0.25
#: [choice] Physical travel of the suspension as a multiple of q_T: the paper gives no hard
#: stop; the buffer is then compressed far into its cubic range (~740 N at the nominal 20 mm).
PHYSICAL_TRAVEL_FACTOR = 2.0
COMPONENTS = ("spring", "buffer", "damper", "friction")
#: The paper's test waveforms (Fig. 5, docs/model.md §12): the one home of these numbers (the CLI's
#: defaults and help and the report's text read them here).
SPRING_TEST_FREQUENCY_HZ = 0.1
SPRING_TEST_AMPLITUDE_M = 15e-3
DAMPER_TEST_FREQUENCIES_HZ = (0.83, 1.66)
DAMPER_TEST_AMPLITUDE_M = 12.5e-3
FRICTION_TEST_FREQUENCY_HZ = 1.0
FRICTION_TEST_AMPLITUDE_M = 2e-3
_MOUNTED_TEXT = {COMPONENTS: "whole suspension", ("damper",): "damper alone",
                 ("spring", "buffer", "friction"): "damper removed"}


@dataclasses.dataclass(frozen=True)
class LabTest:
    """One characterisation test: waveform ('triangle' or 'sine'), frequency (Hz), amplitude
    (m), the number of cycles run (the last one is evaluated) and the components mounted."""

    name: str
    waveform: str
    frequency: float
    amplitude: float
    cycles: int
    mounted: tuple[str, ...]

    def excitation(self, sample_rate: float):
        duration = max(self.cycles / self.frequency, excitation_module.MIN_DURATION_S)
        make = excitation_module.triangle if self.waveform == "triangle" else excitation_module.sine
        return make(self.frequency, self.amplitude, duration, sample_rate=sample_rate)


def default_tests(spring_amplitude: float | None = None, damper_amplitude: float | None = None,
                  friction_amplitude: float | None = None) -> tuple[LabTest, ...]:
    """The paper's tests (Fig. 5), amplitudes in m (None: the `*_TEST_AMPLITUDE_M` constant)."""
    spring_amplitude = SPRING_TEST_AMPLITUDE_M if spring_amplitude is None else spring_amplitude
    damper_amplitude = DAMPER_TEST_AMPLITUDE_M if damper_amplitude is None else damper_amplitude
    friction_amplitude = FRICTION_TEST_AMPLITUDE_M if friction_amplitude is None else friction_amplitude
    damper = tuple(LabTest(f"damper_{f:g}Hz", "sine", f, damper_amplitude, 3, ("damper",))
                   for f in DAMPER_TEST_FREQUENCIES_HZ)
    return (LabTest("force_deflection", "triangle", SPRING_TEST_FREQUENCY_HZ, spring_amplitude, 2, COMPONENTS),
            *damper,
            LabTest("friction", "triangle", FRICTION_TEST_FREQUENCY_HZ, friction_amplitude, 3,
                    ("spring", "buffer", "friction")))


def describe_tests(tests) -> str:
    """The tests in one line, e.g. "triangle 0.1 Hz 15 mm (whole suspension), sines 0.83 and
    1.66 Hz 12.5 mm (damper alone), ..." (for the CLI help and the report)."""
    groups: list[list[LabTest]] = []
    for test in tests:  # tests that differ only in frequency are named together
        last = groups[-1][0] if groups else None
        if last and (last.waveform, last.amplitude, last.mounted) == (test.waveform, test.amplitude, test.mounted):
            groups[-1].append(test)
        else:
            groups.append([test])
    parts = []
    for group in groups:
        first = group[0]
        waveform = first.waveform + ("s" if len(group) > 1 else "")
        frequencies = " and ".join(f"{t.frequency:g}" for t in group)
        mounted = _MOUNTED_TEXT.get(first.mounted, "with " + ", ".join(first.mounted))
        parts.append(f"{waveform} {frequencies} Hz {first.amplitude * 1e3:g} mm ({mounted})")
    return ", ".join(parts)


def physical_travel(p: Parameters) -> float:
    """The deflection (m, each way) no test may exceed: PHYSICAL_TRAVEL_FACTOR * q_T."""
    return PHYSICAL_TRAVEL_FACTOR * p.q_T


def check_amplitudes(p: Parameters, tests, travel_limit: float | None = None) -> float:
    """Refuse a test amplitude beyond the physical travel; returns the limit (m)."""
    limit = physical_travel(p) if travel_limit is None else float(travel_limit)
    if not (finite(limit) and limit > 0):
        raise SeatrigError(f"travel limit {shown(travel_limit)} m must be finite and > 0")
    for test in tests:
        if not (finite(test.amplitude) and test.amplitude > 0):
            raise SeatrigError(f"lab test {test.name}: amplitude {shown(test.amplitude)} m must be finite and > 0")
        if test.amplitude > limit:
            raise SeatrigError(f"lab test {test.name}: amplitude {test.amplitude * 1e3:g} mm would drive the "
                               f"suspension beyond its physical travel of +/-{limit * 1e3:g} mm "
                               f"({PHYSICAL_TRAVEL_FACTOR:g} q_T unless a travel limit is given)")
    return limit


def bench_parameters(p: Parameters, mounted=COMPONENTS) -> Parameters:
    """The rig as a test machine: held frame, body decoupled, unmounted parts detached."""
    unknown = set(mounted) - set(COMPONENTS)
    if unknown:
        raise SeatrigError(f"unknown component {sorted(unknown)[0]!r}: allowed are {', '.join(COMPONENTS)}")
    changes = dict(m1=HELD_FRAME_MASS_KG, k12=0.0, c12=0.0, a_f=0.0, b_f=p.friction_stiffness)
    if "spring" not in mounted:
        changes["G"] = p.G * DETACHED_SCALE
    if "buffer" not in mounted:
        changes.update(k_b1=0.0, k_b3=0.0)
    if "damper" not in mounted:
        changes["rho"] = p.rho * DETACHED_SCALE  # F_c is proportional to rho in both regimes
    if "friction" not in mounted:
        changes.update(F_fs=0.0, b_f=p.friction_stiffness * DETACHED_SCALE)
    return p.replace(**changes)


def _run_bench(p: Parameters, test: LabTest, timestep: float):
    """(bench parameters, SimulationResult) of one test from rest; SimulationDiverged when the
    run diverged or the frame was not held (it moved more than HELD_FRAME_TOLERANCE of the
    amplitude)."""
    bench = bench_parameters(p, test.mounted)
    stepper = Stepper(bench, test.excitation(1.0 / timestep), timestep, scene=False)
    stepper.data.qvel[stepper.rig.seat_dof] = 0.0  # the frame is held: at rest from the start
    try:
        result = stepper.run()
    except SimulationDiverged as exc:
        raise SimulationDiverged(f"lab test {test.name}: {exc}", exc.time_s) from None
    drift = float(np.max(np.abs(result.q1)))
    if not (drift <= HELD_FRAME_TOLERANCE * test.amplitude):  # (NaN too)
        raise SimulationDiverged(
            f"lab test {test.name} diverged: the held seat frame moved {drift * 1e3:.3g} mm, more than "
            f"{HELD_FRAME_TOLERANCE:.0%} of the {test.amplitude * 1e3:g} mm amplitude, so the deflection did not "
            f"follow the test: the design's forces are beyond the virtual rig (spring rate {p.spring_rate:.3g} N/m, "
            f"k_f {p.friction_stiffness:.3g} N/m; check the parameters)")
    return bench, result


def run_test(p: Parameters, test: LabTest, timestep: float = DEFAULT_TIMESTEP_S) -> dict:
    """Run one test on the rig; the last cycle as arrays t (s), u (m), w (m/s), force (N).
    SimulationDiverged when the test did not run as a test (see `_run_bench`)."""
    bench, result = _run_bench(p, test, timestep)
    force = -bench.m1 * result.a1  # the load cell: the force MuJoCo applied to the held frame
    u_mid = 0.5 * (result.u[:-1] + result.u[1:])
    w_mid = 0.5 * (result.w[:-1] + result.w[1:])
    t_mid = result.t[:-1] + 0.5 * timestep
    period_samples = int(round(1.0 / (test.frequency * timestep)))
    last = slice(max(0, len(u_mid) - period_samples), len(u_mid))
    return {"t": t_mid[last], "u": u_mid[last], "w": w_mid[last], "force": force[:-1][last],
            "held_frame_drift": float(np.max(np.abs(result.q1)))}


#: The friction loop of the force characteristics (`friction_loop`): a sine of deflection of the
#: friction test's amplitude and frequency, the friction alone mounted, two cycles.
FRICTION_LOOP_CYCLES = 2


def friction_loop(p: Parameters, amplitude: float = FRICTION_TEST_AMPLITUDE_M,
                  frequency: float = FRICTION_TEST_FREQUENCY_HZ, timestep: float = DEFAULT_TIMESTEP_S):
    """(u in m, F_f in N) of the friction for a sine of deflection of `amplitude` (m) at
    `frequency` (Hz), run on the rig as a test machine with the friction alone mounted: F_f is
    the simulation's own friction channel, the force the kernel applied at each step (Karnopp
    window, exact Bouc-Wen step), over the last of FRICTION_LOOP_CYCLES cycles (the first starts
    from F_fk = 0). SimulationDiverged as `run_test`."""
    test = LabTest("friction_loop", "sine", frequency, amplitude, FRICTION_LOOP_CYCLES, ("friction",))
    _, result = _run_bench(p, test, timestep)
    period_samples = int(round(1.0 / (frequency * timestep)))
    return result.u[-period_samples:], result.F_f[-period_samples:]


def friction_loops(parameter_sets, timestep: float = DEFAULT_TIMESTEP_S) -> list:
    """`friction_loop` of each of `parameter_sets` (what the force-characteristic figures draw)."""
    return [friction_loop(p, timestep=timestep) for p in parameter_sets]


def _strokes(w: np.ndarray):
    """Index arrays of the loading (w > 0) and unloading (w < 0) strokes."""
    return np.flatnonzero(w > 0), np.flatnonzero(w < 0)


def identify_spring_rate(curve: dict, p: Parameters, amplitude: float) -> dict:
    """Spring rate (N/m) from the free-travel part of a force-deflection loop."""
    free = FREE_TRAVEL_FRACTION * min(p.q_C, amplitude)
    slopes = []
    for idx in _strokes(curve["w"]):
        sel = idx[np.abs(curve["u"][idx]) <= free]
        if sel.size < 10:
            raise SeatrigError(f"the force-deflection test has too few samples inside the free travel "
                               f"+/-{free * 1e3:g} mm to fit a spring rate")
        slope, offset = np.polyfit(curve["u"][sel], curve["force"][sel], 1)
        slopes.append((slope, offset))
    (k_up, f_up), (k_down, f_down) = slopes
    return {"spring_rate": 0.5 * (k_up + k_down), "spring_rate_loading": k_up, "spring_rate_unloading": k_down,
            "hysteresis_half_width": 0.5 * (f_up - f_down), "free_travel_fit_range": free}


def identify_damping(curves: list[dict]) -> dict:
    """Low-velocity damping per flow direction (N s/m) and forces at DAMPING_VELOCITIES_M_S."""
    w = np.concatenate([c["w"] for c in curves])
    F = np.concatenate([c["force"] for c in curves])
    out = {}
    for side, sel in (("B", (w > 0) & (w <= LOW_VELOCITY_M_S)), ("A", (w < 0) & (w >= -LOW_VELOCITY_M_S))):
        if np.count_nonzero(sel) < 10:
            raise SeatrigError(f"the damper tests have too few samples below {LOW_VELOCITY_M_S} m/s to fit damping")
        out[f"damping_low_velocity_{side}"] = float(np.polyfit(w[sel], F[sel], 1)[0])
    order = np.argsort(w)
    ws, Fs = w[order], F[order]
    forces_at = []
    for v in DAMPING_VELOCITIES_M_S:
        inside = ws[0] <= v <= ws[-1]
        forces_at.append({"velocity": v, "force": float(np.interp(v, ws, Fs)) if inside else None})
    out["damping_forces"] = forces_at
    out["peak_velocity"] = float(np.max(np.abs(w)))
    return out


def identify_friction(curve: dict, amplitude: float, spring_rate: float) -> dict:
    """Sliding and breakaway friction forces (N) from the friction loop, with the spring's
    share removed using the rate identified by the force-deflection test (as a test
    engineer would); adds that friction part of the force to `curve` as 'friction'."""
    u, F, w = curve["u"], curve["force"], curve["w"]
    friction = F - spring_rate * u
    curve["friction"] = friction
    sliding = []
    for idx, sign in zip(_strokes(w), (1.0, -1.0)):
        # the end of the stroke: the last SLIDING_FRACTION of its travel before the reversal
        end = sign * u[idx] >= (1.0 - 2 * SLIDING_FRACTION) * amplitude
        end &= sign * u[idx] <= 0.95 * amplitude
        sliding.append(float(np.mean(sign * friction[idx][end])))
    return {"sliding_force": float(np.mean(sliding)), "breakaway_force": float(np.max(np.abs(friction)))}


@dataclasses.dataclass
class LabResult:
    """The curves (last cycle of each test, arrays in SI units) and the identified figures."""

    label: str
    parameters: Parameters
    tests: tuple[LabTest, ...]
    curves: dict
    figures: dict

    @property
    def damper_tests(self) -> list[str]:
        return [t.name for t in self.tests if t.mounted == ("damper",)]

    def to_dict(self) -> dict:
        return {"label": self.label, "design": self.parameters.design, **self.figures,
                "tests": [dataclasses.asdict(t) for t in self.tests]}

    def write_csv(self, folder) -> list[Path]:
        """One CSV per test: t (s), u (m), w (m/s), force (N) (and friction (N))."""
        written = []
        for name, c in self.curves.items():
            cols = ["t", "u", "w", "force"] + (["friction"] if "friction" in c else [])
            buf = io.StringIO()
            buf.write(",".join(cols) + "\n")
            np.savetxt(buf, np.column_stack([c[k] for k in cols]), delimiter=",", fmt="%.9g")
            path = Path(folder) / f"lab_{_slug(self.label)}_{name}.csv"
            files.write_text(path, buf.getvalue())
            written.append(path)
        return written


def _slug(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in text) or "design"


def model_figures(p: Parameters) -> dict:
    """What the force laws say the lab should find (for comparison)."""
    from . import forces
    args = p.damper_arguments()
    return {"spring_rate_formula": p.spring_rate,
            "c_lam_B": forces.damper_coefficients(1.0, *args)[0],
            "c_lam_A": forces.damper_coefficients(-1.0, *args)[0],
            "sliding_force_model": p.sliding_friction_force,
            "breakaway_force_model": p.delta_f * p.F_fs if p.delta_f_scales_static else p.F_fs}


def characterise(p: Parameters, label: str = "design", tests=None, travel_limit: float | None = None,
                 timestep: float = DEFAULT_TIMESTEP_S) -> LabResult:
    """Run the lab tests on design `p` and identify its figures."""
    tests = tuple(tests) if tests is not None else default_tests()
    limit = check_amplitudes(p, tests, travel_limit)
    by_name = {t.name: t for t in tests}
    for needed in ("force_deflection", "friction"):
        if needed not in by_name:
            raise SeatrigError(f"the lab needs a {needed!r} test")
    curves = {t.name: run_test(p, t, timestep) for t in tests}
    figures = {"travel_limit": limit}
    figures.update(identify_spring_rate(curves["force_deflection"], p, by_name["force_deflection"].amplitude))
    damper = [curves[t.name] for t in tests if t.mounted == ("damper",)]
    if damper:
        figures.update(identify_damping(damper))
    figures.update(identify_friction(curves["friction"], by_name["friction"].amplitude, figures["spring_rate"]))
    figures["held_frame_drift"] = max(c.pop("held_frame_drift") for c in curves.values())
    bad = [k for k, v in figures.items() if isinstance(v, float) and not math.isfinite(v)]
    if bad:  # a figure of a test that ran is a number; anything else is not one to print
        raise SimulationDiverged(f"the lab tests of design {label!r} diverged: {bad[0]} came out as {figures[bad[0]]}")
    figures.update(model_figures(p))
    return LabResult(label, p, tests, curves, figures)


# --- records for `seatrig identify` ---------------------------------------------------------

#: Which `seatrig identify` option reads each test's record (the damper tests mount the damper alone).
RECORD_KINDS = {"force_deflection": "spring", "friction": "friction"}


def record_kind(test: LabTest) -> str:
    return RECORD_KINDS.get(test.name, "damper" if test.mounted == ("damper",) else "spring")


def test_record(p: Parameters, test: LabTest, timestep: float = DEFAULT_TIMESTEP_S) -> dict:
    """The whole run of one test as a laboratory record: t (s), u (m), F (N) from the start
    at rest (the Bouc-Wen state is 0 at the first sample), the load-cell force paired with
    the mid-step deflection as in `run_test`."""
    bench, result = _run_bench(p, test, timestep)
    return {"t": result.t[:-1] + 0.5 * timestep, "u": 0.5 * (result.u[:-1] + result.u[1:]),
            "F": (-bench.m1 * result.a1)[:-1]}


def write_records(p: Parameters, folder, tests=None, timestep: float = DEFAULT_TIMESTEP_S) -> dict[str, list[Path]]:
    """Write each test's record (`seatrig.identification.records` format) to `folder`;
    returns the paths by `seatrig identify` option (spring, damper, friction)."""
    from .identification.records import record_text
    tests = tuple(tests) if tests is not None else default_tests()
    texts, by_kind = {}, {}
    for test in tests:
        r = test_record(p, test, timestep)
        path = Path(folder) / f"{_slug(test.name)}.csv"
        texts[path] = record_text(r["t"], r["u"], r["F"], test.mounted, comments=(
            f"seatrig lab record: {test.name}, {test.waveform} {test.frequency:g} Hz, amplitude {test.amplitude:g} m, "
            f"{test.cycles} cycles from rest; identify option --{record_kind(test)}",
            "t (s), u (m, deflection of the seat frame against the floor), F (N, force on the frame, +resists +u)"))
        by_kind.setdefault(record_kind(test), []).append(path)
    for path, text in texts.items():  # written only once every test has run
        files.write_text(path, text)
    return by_kind
