"""Progress off a terminal: plain lines, flushed, at most one per interval of an injected
clock, one at each new phase, always the last state; nothing with quiet. No verdict here
depends on how long anything takes."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import pytest

from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.progress import INTERVAL_ENV, LINE_INTERVAL_S, Progress, line_interval


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Recording(io.StringIO):
    """A stream that is not a terminal and counts its flushes."""

    flushes = 0

    def flush(self):
        self.flushes += 1
        super().flush()


def test_off_a_terminal_lines_come_at_most_once_per_interval_and_the_last_state_always():
    clock, out = FakeClock(), Recording()
    bar = Progress(stream=out, unit="evaluations", clock=clock, interval=5.0)
    assert bar.mode == "lines" and bar.enabled
    for done, t in ((8, 0.0), (16, 1.0), (24, 4.9), (32, 5.0), (40, 9.0), (48, 9.5)):
        clock.now = 100.0 + t
        bar.show(done, 48, f"gen {done // 8}")
    assert out.getvalue().splitlines() == ["progress: 8/48 evaluations  gen 1", "progress: 32/48 evaluations  gen 4"]
    bar.finish()  # the last state, written although the interval has not passed
    lines = out.getvalue().splitlines()
    assert lines[-1] == "progress: 48/48 evaluations  gen 6" and len(lines) == 3
    assert "\r" not in out.getvalue() and out.getvalue().endswith("\n")
    assert out.flushes == 3  # each line flushed as it is written
    bar.finish()
    assert len(out.getvalue().splitlines()) == 3  # nothing new to say: nothing written twice


def test_each_new_phase_gets_a_line_with_the_last_state_of_the_phase_before():
    clock, out = FakeClock(), io.StringIO()
    bar = Progress(stream=out, unit="evaluations", clock=clock, interval=5.0)
    bar.show(8, 16, "gen 1", label="point 1/2")
    bar.show(16, 16, "gen 2", label="point 1/2")  # same phase, same instant: held back
    bar.show(8, 16, "gen 1", label="point 2/2")  # a new phase: written whatever the clock says
    bar.show(16, 16, "gen 2", label="point 2/2")
    bar.finish()
    assert out.getvalue().splitlines() == [
        "progress: point 1/2: 8/16 evaluations  gen 1", "progress: point 1/2: 16/16 evaluations  gen 2",
        "progress: point 2/2: 8/16 evaluations  gen 1", "progress: point 2/2: 16/16 evaluations  gen 2"]


def test_steps_off_a_terminal_report_rate_and_time_left_by_the_clock():
    clock, out = FakeClock(), io.StringIO()
    bar = Progress(10, stream=out, label="render", clock=clock, interval=5.0)
    for _ in range(10):
        clock.now += 1.0  # one frame a second
        bar.step()
    bar.finish()
    lines = out.getvalue().splitlines()
    assert lines == ["progress: render: 1/10 frames    1.0 frames/s     9 s left",
                     "progress: render: 6/10 frames    1.0 frames/s     4 s left",
                     "progress: render: 10/10 frames    1.0 frames/s     0 s left"]
    assert bar.rate == pytest.approx(1.0) and bar.elapsed == pytest.approx(10.0)


def test_quiet_and_disabled_write_nothing_and_a_terminal_gets_the_status_line():
    for options in ({"quiet": True}, {"enabled": False}, {"enabled": True, "quiet": True}):
        out = io.StringIO()
        bar = Progress(3, stream=out, clock=FakeClock(), **options)
        bar.step()
        bar.show(2, 3, "x")
        bar.finish()
        assert out.getvalue() == "" and bar.mode is None and not bar.enabled

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    out = Terminal()
    bar = Progress(2, stream=out, clock=FakeClock())
    bar.step()
    bar.step()
    bar.finish()
    assert bar.mode == "bar" and out.getvalue().startswith("\r[") and "2/2 frames" in out.getvalue()


def test_a_closed_stream_stops_the_lines_not_the_run():
    class Closed(io.StringIO):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

    bar = Progress(stream=Closed(), clock=FakeClock())
    bar.show(1, 2)  # no exception: the run goes on, silently
    bar.show(2, 2, label="next phase")
    bar.finish()
    assert bar.mode is None


def test_the_interval_comes_from_the_environment_and_a_bad_one_is_refused(monkeypatch):
    monkeypatch.delenv(INTERVAL_ENV, raising=False)
    assert line_interval() == LINE_INTERVAL_S
    monkeypatch.setenv(INTERVAL_ENV, "0")
    clock, out = FakeClock(), io.StringIO()
    bar = Progress(stream=out, clock=clock)
    for done in (1, 2, 3):
        bar.show(done, 3)
    assert len(out.getvalue().splitlines()) == 3  # 0 s: every update is a line
    for bad in ("soon", "-1", "inf", "nan"):
        monkeypatch.setenv(INTERVAL_ENV, bad)
        with pytest.raises(SeatrigError, match=f"{INTERVAL_ENV}="):
            Progress(stream=io.StringIO())
        assert Progress(stream=io.StringIO(), quiet=True).mode is None  # not read where nothing is shown


def test_quiet_is_accepted_before_and_after_the_command_name():
    from seatrig.cli import build_parser
    parser = build_parser()
    base = ["--travel-limit", "0.01", "--out", "x"]
    assert parser.parse_args(["optimize", *base]).quiet is False
    assert parser.parse_args(["--quiet", "optimize", *base]).quiet is True
    assert parser.parse_args(["optimize", *base, "--quiet"]).quiet is True
    assert parser.parse_args(["-q", "pareto", "--out", "x"]).quiet is True
    for command in (["pareto", "--out", "x"], ["report"], ["render", "--out", "x.mp4"],
                    ["robustness", "--out", "x"], ["identify", "--out", "x"]):
        assert parser.parse_args([*command, "-q"]).quiet is True


@pytest.fixture(scope="module")
def floor_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("floor") / "floor.csv"
    band_limited_noise(duration=4.0).to_csv(path)
    return str(path)


def _optimize(floor_csv, out, *extra, env=None):
    """`seatrig optimize` in a process of its own with stderr to a pipe (not a terminal)."""
    command = [sys.executable, "-m", "seatrig.cli", "optimize", "--travel-limit", "0.008", "--excitation", floor_csv,
               "--budget", "16", "--workers", "1", "--pool", "threads", "--out", str(out), *extra]
    return subprocess.run(command, capture_output=True, text=True, timeout=600, env={**os.environ, **(env or {})})


@pytest.mark.slow
@pytest.mark.subprocess
def test_optimize_with_stderr_to_a_pipe_prints_progress_lines_and_none_when_quiet(floor_csv, tmp_path):
    # two generations: the first line comes with the search's start, the last with its end, so two
    # lines whatever the clock (and with a 0 s interval one per generation: two as well)
    for env in ({}, {INTERVAL_ENV: "0"}):
        r = _optimize(floor_csv, tmp_path / f"run{len(env)}", env=env)
        assert r.returncode == 0, r.stderr
        lines = [line for line in r.stderr.splitlines() if line.startswith("progress: ")]
        assert len(lines) == 2, r.stderr
        assert lines[0].startswith("progress: 8/16 evaluations  gen 1  best feasible TFE ")
        assert lines[1].startswith("progress: 16/16 evaluations  gen 2  best feasible TFE ")
        assert "\r" not in r.stderr
    quiet = _optimize(floor_csv, tmp_path / "quiet", "--quiet")
    assert quiet.returncode == 0, quiet.stderr
    assert "progress" not in quiet.stderr and "\r" not in quiet.stderr
    # the same answer with and without progress
    answer = lambda name: json.loads((tmp_path / name / "result.json").read_text())["design"]  # noqa: E731
    assert answer("quiet") == answer("run0") == answer("run1")


def test_a_search_of_the_whole_front_names_itself_on_the_progress_line():
    """Each method's search of the whole front (and the polish and the gap filling) names itself on the line,
    a limit's ε-constraint search its point (the surrogate's used to be called COMO-CMA-ES)."""
    from analytic_seat import analytic
    from seatrig.commands.optimize import _search_progress
    from seatrig.optimisation import pareto_study
    from seatrig.parameters import Parameters

    excitation = band_limited_noise(duration=6.0)
    stages = {"limit polish", "gap filling"}
    for method, names in (("surrogate", {"surrogate", *stages}), ("comocma", {"COMO-CMA-ES", *stages}),
                          ("epsilon", {"point 1/2", "point 2/2", *stages})):
        out = Recording()
        bar = Progress(0, stream=out, clock=FakeClock(), interval=0.0)
        pareto_study(Parameters.nominal(), excitation, 2, None, budget=16, seed=0, method=method, fill=8,
                     evaluate=analytic, progress=_search_progress(bar))
        labels = {line.split(": ")[1] for line in out.getvalue().splitlines() if line.startswith("progress: ")}
        assert labels == names, (method, out.getvalue())
