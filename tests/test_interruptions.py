"""Interrupted runs: `seatrig optimize` and `seatrig pareto` stopped with SIGINT (Ctrl-C) and
killed with SIGKILL at random (seeded) moments, then resumed, end with exactly the answer of
an uninterrupted run, and no finished evaluation is simulated twice or lost (the journal
holds each one once). The journal is a run's only storage: a resume runs the searches again and
takes every journaled evaluation back. Torn and damaged journal lines are detected, reported
and simulated again.
"""

from __future__ import annotations

import collections
import csv
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from seatrig import DesignBounds, Parameters
from seatrig.cli import main
from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import OptimisationInterrupted, optimize, pareto_study

from analytic_seat import analytic

BOUNDS = DesignBounds()
PARAMS = Parameters.nominal()
ATTEMPT_TIMEOUT_S = 120


@pytest.fixture(scope="module")
def short():
    return band_limited_noise(duration=4)


@pytest.fixture(scope="module")
def short_csv(tmp_path_factory, short):
    path = tmp_path_factory.mktemp("ex") / "short.csv"
    short.to_csv(path)
    return str(path)


# --- the journal as the tests read it (independently of seatrig's reader) -------------------

def journal_keys(folder: Path) -> list[tuple[str, str]]:
    """(journal file relative to `folder`, key) of every sound evaluation line of every journal
    (a line damaged on disk, whose checksum no longer matches, is no evaluation: the run
    simulated it again)."""
    from seatrig.optimisation.journal import digest
    keys = []
    for path in sorted(folder.rglob("journal.jsonl")):
        data = path.read_bytes()
        assert data.endswith(b"\n"), f"{path} ends in a torn line"
        lines = data.decode("utf-8").splitlines()
        assert json.loads(lines[0])["schema"].startswith("seatrig-evaluation-journal/")
        entries = [json.loads(line) for line in lines[1:]]
        keys += [(str(path.relative_to(folder)), e["key"]) for e in entries
                 if e["sha256"] == digest({"key": e["key"], "record": e["record"]})]
    return keys


def journaled(folder: Path) -> int:
    """Evaluations in all journals under `folder`: complete lines after each journal's header
    (a torn last line is not one; 0 while there is no journal)."""
    return sum(max(0, p.read_bytes().count(b"\n") - 1) for p in folder.rglob("journal.jsonl")) if folder.is_dir() else 0


def wait_until(condition, what: str, timeout_s: float = ATTEMPT_TIMEOUT_S) -> None:
    """Return once `condition()` holds. The deadline only bounds a hang (AssertionError naming
    `what`): how long the condition takes under load cannot change the verdict."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {timeout_s:.0f} s for {what}")
        time.sleep(0.01)


def evaluation_rows(path: Path) -> list[dict]:
    """evaluations.csv without the wall times (which differ from run to run)."""
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(open(path))]


def without_reuse(value):
    """A result (or list of them) without `reused_evaluations`, the only field a resume changes."""
    if isinstance(value, list):
        return [without_reuse(v) for v in value]
    return {k: v for k, v in value.items() if k != "reused_evaluations"}


# --- running the command line and stopping it ---------------------------------------------------

def launch(argv: list[str], out: Path, resume: bool) -> subprocess.Popen:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.Popen([sys.executable, "-m", "seatrig.cli", *argv, "--out", str(out),
                             *(["--resume"] if resume else [])], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True)


def attempt(argv, out: Path, resume: bool, signum=None, after: int = 1):
    """One run; with `signum`, sent to its process group (workers included, like Ctrl-C in a
    terminal or a killed job) once `after` more evaluations are journaled than at its start:
    a moment in the run's own progress, not on the clock, so that load cannot move it past
    the run's end. Returns (exit status, stdout, stderr)."""
    before = journaled(out)
    process = launch(argv, out, resume)
    if signum is not None:
        wait_until(lambda: process.poll() is not None or journaled(out) >= before + after,
                   f"{after} more journaled evaluations in {out}")
        if process.poll() is None:
            try:
                os.killpg(process.pid, signum)
            except ProcessLookupError:
                pass
    stdout, stderr = process.communicate(timeout=ATTEMPT_TIMEOUT_S)
    if signum == signal.SIGKILL:  # a killed group leaves no worker behind to finish later
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return process.returncode, stdout, stderr


def interrupted_then_resumed(argv, out: Path, plan, damage=None):
    """Run `argv` through the (signal, evaluations before it) `plan`, then resume until it finishes.
    `damage(log)` gives a callable that may damage files after an attempt and return a text
    the next attempt must print on stderr. Returns (attempts as (signal, status, stderr),
    final stdout, the damage callable)."""
    log, expect = [], None
    between = damage(log) if damage else None
    for i, (signum, after) in enumerate(plan):
        status, stdout, stderr = attempt(argv, out, resume=i > 0, signum=signum, after=after)
        assert "Traceback" not in stderr, stderr
        if expect is not None:
            assert expect in stderr
        log.append((signum, status, stderr))
        if status == 0:
            return log, stdout, between
        expect = between(i, out) if between else None
    for _ in range(3):
        status, stdout, stderr = attempt(argv, out, resume=True)
        assert "Traceback" not in stderr, stderr
        if expect is not None:
            assert expect in stderr
            expect = None
        if status == 0:
            return log, stdout, between
        log.append((None, status, stderr))
    raise AssertionError(f"the run did not finish after {len(log)} attempts: {log[-1]}")


def check_attempts(log) -> None:
    """SIGINT ends cleanly (status 130, one line with the resume hint besides the notes and the
    progress lines, which stderr gets off a terminal); SIGKILL is -9."""
    stopped = 0
    for signum, status, stderr in log:
        if signum == signal.SIGINT:
            assert status in (0, 130), stderr
            if status == 130:
                lines = [line for line in stderr.splitlines() if line.strip()
                         and not line.startswith(("seatrig: note:", "progress: "))]
                assert len(lines) == 1 and "--resume" in lines[0] and "state saved" in lines[0], stderr
        elif signum == signal.SIGKILL:
            assert status in (0, -signal.SIGKILL), stderr
        else:
            raise AssertionError(f"an unsignalled attempt ended with status {status}: {stderr}")
        stopped += status != 0
    assert stopped >= len(log) - 1, "the runs finished before they could be stopped: nothing was tested"


class DamageAfterKills:
    """Between attempts: after the first SIGKILL, a torn line at the end of the journal (as a
    kill in the middle of a write would leave it); after the next SIGKILL, a journaled
    evaluation changed on disk (its checksum no longer matches, as a bad sector might leave
    it). Returns what the next attempt must report."""

    def __init__(self, log):
        self.log, self.torn, self.damaged = log, False, False

    def __call__(self, index: int, out: Path):
        if self.log[-1][0] != signal.SIGKILL:
            return None
        if not self.torn:
            self.torn = True
            with open(out / "journal.jsonl", "ab") as fh:
                fh.write(b'{"key":"{\\"kind\\":\\"candidate\\",\\"point\\":null,\\"values\\":[0.5,')
            return "torn last line"
        journal = out / "journal.jsonl"
        lines = journal.read_bytes().split(b"\n")
        if not self.damaged and len(lines) > 3:
            self.damaged = True
            lines[2] = lines[2].replace(b'"record":{', b'"record":{"tfe_typo":0,', 1)
            journal.write_bytes(b"\n".join(lines))
            return "ignored 1 damaged line"
        return None


# One engine each: optimize on a worker process (the default pool), pareto on a worker thread
# (no process to spawn per attempt; a thread's evaluation in flight ends with the kill too).
OPTIMIZE = ["optimize", "--travel-limit", "0.009", "--budget", "80", "--seed", "1", "--workers", "1"]
# (the ε-constraint method: its per-limit searches; every method's resume is tested in test_front)
PARETO = ["pareto", "--method", "epsilon", "--points", "3", "--travel-range", "0.006", "0.010", "--budget", "16",
          "--seed", "2", "--workers", "1", "--pool", "threads", "--format", "png"]


@pytest.mark.slow
@pytest.mark.subprocess
def test_optimize_stopped_and_killed_at_random_moments_ends_with_the_uninterrupted_answer(short_csv, tmp_path):
    argv = OPTIMIZE + ["--excitation", short_csv]
    reference = launch(argv, tmp_path / "ref", resume=False)  # runs alongside the interrupted one
    rng = random.Random(2017)
    # (signal, evaluations journaled in that attempt before it), of 1 + 80 + 1 in all: at least
    # 3 before the second kill (a line to damage), at most 49, far from the end of the run
    plan = [(signal.SIGINT, rng.randint(5, 12)), (signal.SIGKILL, 1), (signal.SIGKILL, rng.randint(5, 12)),
            (signal.SIGINT, rng.randint(5, 12)), (signal.SIGKILL, rng.randint(5, 12))]
    out = tmp_path / "run"
    log, stdout, damage = interrupted_then_resumed(argv, out, plan, damage=DamageAfterKills)
    check_attempts(log)
    assert damage.torn and damage.damaged
    assert reference.wait(timeout=ATTEMPT_TIMEOUT_S) == 0, reference.stderr.read()
    ref = tmp_path / "ref"
    assert "resumed" in stdout and "reused from" in stdout

    mine, theirs = (json.loads((d / "result.json").read_text()) for d in (out, ref))
    assert (mine["design"], mine["tfe"], mine["travel"], mine["evaluations"]) == \
           (theirs["design"], theirs["tfe"], theirs["travel"], theirs["evaluations"])
    assert without_reuse(mine) == without_reuse(theirs)
    assert evaluation_rows(out / "evaluations.csv") == evaluation_rows(ref / "evaluations.csv")
    # every evaluation the uninterrupted run made was journaled exactly once across the attempts
    keys, reference_keys = journal_keys(out), journal_keys(ref)
    assert len(keys) == len(reference_keys) == 1 + 80 + 1  # nominal, candidates, final re-simulation
    assert collections.Counter(keys) == collections.Counter(reference_keys)


@pytest.mark.slow
@pytest.mark.subprocess
def test_pareto_stopped_and_killed_at_random_moments_ends_with_the_uninterrupted_front(short_csv, tmp_path):
    argv = PARETO + ["--excitation", short_csv]
    reference = launch(argv, tmp_path / "ref", resume=False)
    rng = random.Random(7096)
    plan = [(signal.SIGKILL, rng.randint(1, 12)), (signal.SIGINT, rng.randint(1, 12)), (signal.SIGKILL, 1),
            (signal.SIGINT, rng.randint(1, 12))]  # at most 37 of some 100 evaluations
    out = tmp_path / "run"
    log, stdout, _ = interrupted_then_resumed(argv, out, plan)
    check_attempts(log)
    assert reference.wait(timeout=ATTEMPT_TIMEOUT_S) == 0, reference.stderr.read()
    ref = tmp_path / "ref"
    assert "resumed" in stdout

    mine, theirs = (json.loads((d / "pareto.json").read_text()) for d in (out, ref))
    assert [(p["design"], p["tfe"], p["travel"], p["evaluations"]) for p in mine["points"]] == \
           [(p["design"], p["tfe"], p["travel"], p["evaluations"]) for p in theirs["points"]]
    assert without_reuse(mine) == without_reuse(theirs)
    assert mine["front"] == theirs["front"] and mine["hypervolume"] == theirs["hypervolume"]
    assert (out / "pareto.csv").read_text() == (ref / "pareto.csv").read_text()
    assert (out / "front.csv").read_text() == (ref / "front.csv").read_text()
    assert evaluation_rows(out / "evaluations.csv") == evaluation_rows(ref / "evaluations.csv")
    keys, reference_keys = journal_keys(out), journal_keys(ref)
    study = json.loads((ref / "pareto_study.json").read_text())
    named = {tuple(p["design"].values()) for p in study["points"] + study["dominated"]}
    searched = sum(study["search"]["evaluations_per_point"].values()) + study["search"]["polish"]["evaluations"] + \
        study["search"]["gap_filling"]["evaluations"]
    # nominal, corners, every search's candidates, the polish and the gap filling, the final re-simulation of each
    # named design
    assert len(keys) == len(reference_keys) == 1 + 16 + searched + len(named)
    assert collections.Counter(keys) == collections.Counter(reference_keys)


# --- in-process: exact counts of simulations, damaged files -----------------------------------

class Counting:
    """`analytic` that counts the evaluations it finishes and is interrupted (Ctrl-C inside
    an evaluation, in the middle of a generation) when it starts its `stop_at`-th one."""

    def __init__(self, stop_at: int | None = None):
        self.finished, self.stop_at = 0, stop_at

    def __call__(self, parameters, excitation, design, timestep=None):
        if self.stop_at is not None and self.finished + 1 == self.stop_at:
            raise KeyboardInterrupt
        self.finished += 1
        return analytic(parameters, excitation, design, timestep)


def run(evaluate, folder, resume=False, **kw):
    return optimize(PARAMS, kw.pop("excitation"), 0.010, budget=96, seed=3, evaluate=evaluate, out_dir=folder,
                    resume=resume, **kw)


def test_ctrl_c_inside_a_generation_loses_and_repeats_nothing(short, tmp_path):
    full_count = Counting()
    full = run(full_count, tmp_path / "a", excitation=short)
    assert full_count.finished == 1 + 96 + 1 and full.reused_evaluations == 0
    total = 0
    for stop_at in (5, 3, 7):  # three Ctrl-Cs, each in the middle of a generation of 8
        first = Counting(stop_at)
        with pytest.raises(OptimisationInterrupted) as caught:
            run(first, tmp_path / "b", resume=total > 0, excitation=short)
        assert caught.value.folder == tmp_path / "b"
        total += first.finished
    rest = Counting()
    resumed = run(rest, tmp_path / "b", resume=True, excitation=short)
    total += rest.finished
    assert total == full_count.finished  # each evaluation done exactly once over the four runs
    # the last run took back what the three interrupted runs had journaled (4 + 2 + 6)
    assert resumed.reused_evaluations == total - rest.finished == 12
    assert resumed.records == full.records and without_reuse(resumed.to_dict()) == without_reuse(full.to_dict())
    lines = (tmp_path / "b" / "journal.jsonl").read_text().splitlines()
    assert len(lines) == 1 + full_count.finished


def test_pareto_ctrl_c_in_the_corners_and_in_a_point_repeats_nothing(short, tmp_path):
    kw = dict(points=3, travel_range=(0.007, 0.011), budget=40, seed=1, method="epsilon")
    full_count = Counting()
    full = pareto_study(PARAMS, short, evaluate=full_count, out_dir=tmp_path / "a", **kw)
    total = 0
    for stop_at in (9, 30, 25):  # in the corners, in point 3, in point 2
        stopped = Counting(stop_at)
        with pytest.raises(OptimisationInterrupted):
            pareto_study(PARAMS, short, evaluate=stopped, out_dir=tmp_path / "b", resume=total > 0, **kw)
        total += stopped.finished
    rest = Counting()
    again = pareto_study(PARAMS, short, evaluate=rest, out_dir=tmp_path / "b", resume=True, **kw)
    d = full.to_dict()
    searched = sum(d["search"]["evaluations_per_point"].values()) + d["search"]["polish"]["evaluations"] + \
        d["search"]["gap_filling"]["evaluations"]
    named = {tuple(p["design"].values()) for p in d["points"] + d["dominated"]}
    # nominal, corners, the searches' candidates, the polish and the gap filling, one final re-simulation per named
    # design
    assert total + rest.finished == full_count.finished == 1 + 16 + searched + len(named)
    assert again.points == full.points  # (a named point carries no reuse count)
    assert again.to_dict()["front"] == d["front"] and again.to_dict()["hypervolume"] == d["hypervolume"]
    assert again.reused_evaluations > 0


def test_a_resume_takes_every_journaled_evaluation_back_and_simulates_only_the_rest(short, tmp_path):
    full = run(Counting(), tmp_path / "a", excitation=short)
    with pytest.raises(OptimisationInterrupted) as caught:
        run(Counting(stop_at=44), tmp_path / "b", excitation=short)  # nominal + 5 generations + 2
    assert caught.value.generation == 5 and not list((tmp_path / "b").glob("checkpoint*"))
    rest = Counting()
    resumed = run(rest, tmp_path / "b", resume=True, excitation=short)
    assert resumed.records == full.records and without_reuse(resumed.to_dict()) == without_reuse(full.to_dict())
    # the nominal, 5 generations of 8 and two of generation 6 came from the journal, not the simulator
    assert resumed.reused_evaluations == 1 + 5 * 8 + 2 and rest.finished == (1 + 96 + 1) - 43


@pytest.mark.slow
def test_a_journal_without_a_valid_header_is_said_and_the_run_starts_again(short_csv, tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["optimize", "--travel-limit", "0.009", "--excitation", short_csv, "--budget", "16", "--seed", "1",
            "--workers", "1", "--out", str(out)]
    assert main(argv) == 0
    first = json.loads((out / "result.json").read_text())
    (out / "journal.jsonl").write_bytes(b"\x00garbage\n")
    capsys.readouterr()
    assert main(argv + ["--resume"]) == 0
    err = capsys.readouterr().err
    assert "has no valid header; its evaluations are not used (starting a new journal)" in err
    assert without_reuse(json.loads((out / "result.json").read_text())) == without_reuse(first)
    # a journal of other settings is refused, naming the setting, and left as it is
    before = (out / "journal.jsonl").read_bytes()
    assert main([*argv[:2], "0.008", *argv[3:], "--resume"]) == 2
    assert "other settings (travel_limit = 0.009, now 0.008)" in capsys.readouterr().err
    assert (out / "journal.jsonl").read_bytes() == before


def test_damaged_journal_lines_are_ignored_and_redone(short, tmp_path, capsys):
    full = run(Counting(), tmp_path / "a", excitation=short)
    with pytest.raises(OptimisationInterrupted):
        run(Counting(stop_at=45), tmp_path / "b", excitation=short)
    path = tmp_path / "b" / "journal.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    entry = json.loads(lines[-1])
    entry["record"]["tfe"] = 0.0  # a tempting wrong number: its checksum no longer matches
    lines[-1] = json.dumps(entry) + "\n"
    path.write_text("".join(lines) + '{"key": "torn')
    capsys.readouterr()
    rest = Counting()
    resumed = run(rest, tmp_path / "b", resume=True, excitation=short)
    err = capsys.readouterr().err
    assert "torn last line" in err and "ignored 1 damaged line" in err
    assert resumed.records == full.records and resumed.tfe == full.tfe
    assert resumed.reused_evaluations == 44 - 1  # of the 44 journaled, one was damaged
    assert rest.finished == (1 + 96 + 1) - 44 + 1
    # a journal of other settings is another run's work: refused, and left as it is (it was replaced)
    optimize(PARAMS, short, 0.011, budget=96, seed=3, evaluate=Counting(), out_dir=tmp_path / "c")
    (tmp_path / "c" / "journal.jsonl").write_bytes(path.read_bytes())
    with pytest.raises(SeatrigError, match="other settings.*nothing in the folder was changed"):
        optimize(PARAMS, short, 0.011, budget=96, seed=3, evaluate=Counting(), out_dir=tmp_path / "c", resume=True)
    assert (tmp_path / "c" / "journal.jsonl").read_bytes() == path.read_bytes()


def test_resume_without_anything_to_resume_is_refused(short, tmp_path):
    with pytest.raises(SeatrigError, match="nothing to resume.*the folder does not exist"):
        run(Counting(), tmp_path / "empty", resume=True, excitation=short)
    (tmp_path / "empty2").mkdir()
    with pytest.raises(SeatrigError, match="nothing to resume.*no journal.jsonl"):
        pareto_study(PARAMS, short, points=2, travel_range=(0.007, 0.011), budget=16, evaluate=Counting(),
                     out_dir=tmp_path / "empty2", resume=True)


#: Run as `python -c`: seatrig's command line, whose last exit handler (registered first, so run
#: after every other) tells the test it is there and waits for the test's go, so that SIGINTs
#: can be sent while the process is exiting, at a moment no load can move.
_AT_EXIT_HANDSHAKE = """
import atexit, os, sys
told, go = (int(fd) for fd in os.environ["SEATRIG_TEST_HANDSHAKE_FDS"].split(","))
def handshake():
    os.write(told, b"at exit\\n")
    os.read(go, 1)
atexit.register(handshake)
from seatrig.cli import main
sys.argv[0] = "seatrig"
sys.exit(main())
"""


@pytest.mark.slow
@pytest.mark.subprocess
def test_sigints_after_the_resume_hint_cannot_change_the_exit_status(short_csv, tmp_path):
    """Ctrl-C, then more SIGINTs to the whole group from the moment the resume hint is printed
    until the process has gone (through the pool's shutdown, atexit and the interpreter's
    finalisation, where Python's default disposition is back): still status 130, the hint
    the only line, no traceback. (The race behind a rare -2 under load: a second SIGINT, or
    the first one delivered late, once the run had decided to stop.) An exit handler holds
    the process until the test has sent SIGINTs from inside its exit."""
    import threading
    out = tmp_path / "run"
    told_r, told_w = os.pipe()
    go_r, go_w = os.pipe()
    env = {**os.environ, "MPLBACKEND": "Agg", "SEATRIG_TEST_HANDSHAKE_FDS": f"{told_w},{go_r}"}
    process = subprocess.Popen([sys.executable, "-c", _AT_EXIT_HANDSHAKE, *OPTIMIZE, "--excitation", short_csv,
                                "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env, start_new_session=True, pass_fds=(told_w, go_r))
    os.close(told_w)
    os.close(go_r)
    lines, hinted, at_exit = [], threading.Event(), threading.Event()

    def read_stderr():
        for line in process.stderr:
            lines.append(line)
            if "--resume" in line:
                hinted.set()

    def read_told():
        if os.read(told_r, 64):
            at_exit.set()

    readers = [threading.Thread(target=f, daemon=True) for f in (read_stderr, read_told)]
    for reader in readers:
        reader.start()
    sent = 0
    try:
        wait_until(lambda: process.poll() is not None or journaled(out) >= 1, "the first journaled evaluation")
        os.killpg(process.pid, signal.SIGINT)
        assert hinted.wait(ATTEMPT_TIMEOUT_S), "".join(lines)
        deadline = time.monotonic() + ATTEMPT_TIMEOUT_S  # only bounds a hang
        while not at_exit.is_set() and process.poll() is None and time.monotonic() < deadline:
            os.killpg(process.pid, signal.SIGINT)  # from the hint to the exit handler
            at_exit.wait(0.001)
        assert at_exit.is_set(), (process.poll(), "".join(lines))
        for _ in range(10):  # held in the exit handler: these arrive while the process exits
            os.killpg(process.pid, signal.SIGINT)
            sent += 1
        os.write(go_w, b"g")
        while True:  # through the interpreter's finalisation, until it has gone
            try:
                os.killpg(process.pid, signal.SIGINT)
            except ProcessLookupError:
                break
            try:
                process.wait(timeout=0.001)
                break
            except subprocess.TimeoutExpired:
                pass
        process.wait(timeout=ATTEMPT_TIMEOUT_S)
    finally:
        os.close(go_w)
        os.close(told_r)
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    readers[0].join(timeout=10)
    stderr = "".join(lines)
    assert sent == 10
    assert process.returncode == 130, (process.returncode, stderr)
    check_attempts([(signal.SIGINT, process.returncode, stderr)])
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr


@pytest.mark.parametrize("block_thread", [False, True])
def test_a_sigint_inside_a_held_block_is_raised_at_its_end(block_thread):
    """`sigint_held` (behind interrupts_deferred and the pool's start-up): the block runs to its
    end, then the Ctrl-C is a KeyboardInterrupt; the handler and the thread's mask are put back."""
    from seatrig.sigint import sigint_held
    handler, mask = signal.getsignal(signal.SIGINT), signal.pthread_sigmask(signal.SIG_BLOCK, set())
    finished = False
    with pytest.raises(KeyboardInterrupt):
        with sigint_held(block_thread=block_thread):
            # to this thread (raise(3)), not the process: the kernel may hand a process-directed
            # signal to another thread (a test plugin's, a timer's), whose C handler can then run
            # after the block has ended, and the KeyboardInterrupt escapes this test. Sent to a
            # thread that blocks it, it waits for the unblock at the block's end.
            signal.raise_signal(signal.SIGINT)
            for _ in range(1000):  # bytecode boundaries, where Python runs its signal handlers
                pass
            finished = True
    assert finished
    assert signal.getsignal(signal.SIGINT) is handler and signal.pthread_sigmask(signal.SIG_BLOCK, set()) == mask


def test_a_sigint_another_thread_takes_inside_a_held_block_is_raised_at_its_end():
    """A Ctrl-C goes to the process: with the main thread blocking SIGINT (block_thread), the
    kernel hands it to another thread, where the C handler runs; the main thread's Python handler
    must still only record it until the block's end. The wakeup fd says when that C handler has
    run, so the test waits for the signal itself, not for a time."""
    import socket
    import threading
    from seatrig.sigint import sigint_held
    receiver, sender = socket.socketpair()
    sender.setblocking(False)
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)  # started before the block: SIGINT unblocked
    other.start()
    previous_fd = signal.set_wakeup_fd(sender.fileno())
    finished = False
    try:
        with pytest.raises(KeyboardInterrupt):
            with sigint_held(block_thread=True):
                signal.pthread_kill(other.ident, signal.SIGINT)
                receiver.settimeout(ATTEMPT_TIMEOUT_S)  # bounds a hang only
                assert receiver.recv(1) == bytes([signal.SIGINT])  # the other thread's C handler ran
                for _ in range(1000):  # bytecode boundaries: the main thread runs the Python handler
                    pass
                finished = True
    finally:
        signal.set_wakeup_fd(previous_fd)
        stop.set()
        receiver.close()
        sender.close()
    assert finished
