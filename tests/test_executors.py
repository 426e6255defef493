"""Evaluation engines: local process pool, Dask (a LocalCluster on the loopback interface).

A seeded optimisation gives exactly the same answer in this process, on a local pool, on
Dask, and on Dask while a worker dies in the middle of an evaluation.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import functools
import os
import sys
import time
from pathlib import Path

import pytest

from seatrig import Parameters, executors
from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import evaluate_design, optimize

PARAMS = Parameters.nominal()
LIMIT = 0.009  # m, below the nominal design's travel on this excitation
BUDGET = 24


def _same(a, b) -> bool:
    """Equal evaluations (designs, criteria, objectives, order), wall times aside."""
    strip = lambda records: [dataclasses.replace(r, wall_time_s=None) for r in records]
    return strip(a) == strip(b)


@pytest.fixture(scope="module")
def short():
    return band_limited_noise(duration=8)


@pytest.fixture(scope="module")
def serial_answer(short):
    return optimize(PARAMS, short, LIMIT, budget=BUDGET, seed=4)


def test_local_refuses_zero_and_caps_at_the_cores():
    with pytest.raises(SeatrigError, match="at least 1"):
        executors.local(0)
    with pytest.raises(SeatrigError, match="whole number"):
        executors.local(1.5)
    many = executors.local(executors.cpu_count() + 7)
    try:
        assert many.workers == executors.cpu_count()
        assert any("capped" in note for note in many.notes)
    finally:
        many.shutdown()
    default = executors.local()
    try:
        assert default.workers == executors.cpu_count() and not default.notes
    finally:
        default.shutdown()


def test_local_pool_gives_the_serial_answer(short, serial_answer):
    with executors.local(2) as engine:  # serial_answer is the one-worker case
        pooled = optimize(PARAMS, short, LIMIT, budget=BUDGET, seed=4, executor=engine)
    assert _same(pooled.records, serial_answer.records)
    assert pooled.to_dict() == serial_answer.to_dict()


def test_thread_pool_gives_the_serial_answer(short, serial_answer):
    with executors.local(2, pool="threads") as engine:
        assert engine.workers == 2 and engine.description == "2 local worker threads"
        assert executors.share(engine, short) is short  # threads share this process's excitation
        threaded = optimize(PARAMS, short, LIMIT, budget=BUDGET, seed=4, executor=engine)
    assert _same(threaded.records, serial_answer.records)
    assert threaded.to_dict() == serial_answer.to_dict()


def test_local_pool_kinds_and_their_refusals():
    with pytest.raises(SeatrigError, match="pool 'fibres' is not allowed: use one of processes, threads"):
        executors.local(1, pool="fibres")
    with pytest.raises(SeatrigError, match="at least 1 worker thread"):
        executors.local(0, pool="threads")
    many = executors.local(executors.cpu_count() + 7, pool="threads")
    try:
        assert many.workers == executors.cpu_count() and any("capped" in note for note in many.notes)
    finally:
        many.shutdown()
    assert executors.local(1).description == "1 local worker process" and executors.DEFAULT_POOL == "processes"


@pytest.mark.parametrize("options, words", [
    (["--pool", "threads", "--scheduler", "tcp://127.0.0.1:9"], "not with --scheduler"),
    (["--pool", "processes", "--dask-local", "1"], "not with --dask-local"),
])
def test_pool_option_is_refused_in_one_line_off_the_local_workers(options, words):
    import argparse
    from seatrig.commands.engine_options import add_engine_options, engine_from
    parser = argparse.ArgumentParser()
    add_engine_options(parser)
    with pytest.raises(SeatrigError, match=f"--pool .* applies to local workers only: {words}"):
        engine_from(parser.parse_args(options))
    with engine_from(parser.parse_args(["--pool", "threads", "--workers", "1"])) as engine:
        assert engine.description == "1 local worker thread"
    with engine_from(parser.parse_args([])) as engine:
        assert "process" in engine.description


@pytest.mark.parametrize("command", [["optimize", "--travel-limit", "0.01"], ["pareto"]])
def test_a_refused_pool_option_writes_nothing(command, tmp_path, capsys):
    from seatrig.cli import main
    out = tmp_path / "never"
    assert main([*command, "--pool", "threads", "--dask-local", "1", "--out", str(out)]) == 2
    assert "--pool threads applies to local workers only" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.dask
def test_unreachable_scheduler_is_a_quick_one_line_error():
    pytest.importorskip("distributed", reason="the Dask tests need dask.distributed")  # not timed: its import
    start = time.monotonic()
    with pytest.raises(SeatrigError, match="cannot reach the Dask scheduler"):
        executors.dask("tcp://127.0.0.1:9", connect_timeout=2)
    assert time.monotonic() - start < 10
    with pytest.raises(SeatrigError, match="address"):
        executors.dask("  ")


class _FakeClient:
    """Stands in for a dask Client whose workers run the probe it is given, or fail."""

    class scheduler:
        address = "tcp://fake:8786"

    def __init__(self, addresses, failure=None):
        self.addresses, self.failure = addresses, failure

    def wait_for_workers(self, n, timeout):
        pass

    def run(self, fn):
        if self.failure is not None:
            raise self.failure
        return {address: fn() for address in self.addresses}

    def nthreads(self):
        return {k: 1 for k in self.addresses}


@pytest.mark.dask
def test_a_local_dask_cluster_is_used_only_once_all_its_workers_joined(monkeypatch):
    """A loaded machine starts the workers one after the other: used after the first joined,
    a recorded excitation was scattered to that worker alone and only its code was checked."""
    distributed = pytest.importorskip("distributed", reason="the Dask tests need dask.distributed")
    waited = []

    class Client(_FakeClient):
        def __init__(self, cluster, set_as_default=False):
            super().__init__(["tcp://127.0.0.1:1", "tcp://127.0.0.1:2"])

        def wait_for_workers(self, n, timeout):
            waited.append(n)

        def get_executor(self, **kwargs):
            return concurrent.futures.ThreadPoolExecutor(1)

        def close(self):
            pass

    class Cluster:
        def __init__(self, **kwargs):
            pass

        def close(self):
            pass
    monkeypatch.setattr(distributed, "LocalCluster", Cluster)
    monkeypatch.setattr(distributed, "Client", Client)
    engine = executors.dask_local(2)
    assert waited == [2]
    engine.shutdown()


def test_workers_are_checked_by_code_digest_not_version(monkeypatch):
    from seatrig import __version__
    notes = []
    assert executors._check_workers(_FakeClient(["tcp://a:1", "tcp://b:1"]), notes) == 2
    assert executors.code_digest() in notes[0]
    # same version string, other code: refused in one line naming only the worker that differs
    real = executors.worker_code
    monkeypatch.setattr(executors, "worker_code", lambda: {**real(), "digest": "0123456789abcdef"})
    with pytest.raises(SeatrigError) as refused:
        executors._check_workers(_FakeClient(["tcp://b:1"]), [])
    message = str(refused.value)
    assert "\n" not in message and "tcp://b:1 has " + __version__ + " (0123456789abcdef)" in message
    assert executors.code_digest() in message
    monkeypatch.setattr(executors, "worker_code", real)
    with pytest.raises(SeatrigError, match="cannot run seatrig"):
        executors._check_workers(_FakeClient([], ModuleNotFoundError("No module named 'seatrig'")), [])


def test_code_digest_follows_source_and_model_files_not_caches(tmp_path):
    import shutil
    from seatrig.rig import model_file
    package, models = tmp_path / "seatrig", tmp_path / "models"
    shutil.copytree(Path(executors.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(Path(model_file("seat_rig.xml")).parent, models, ignore=shutil.ignore_patterns("__pycache__"))
    roots = (("seatrig", package), ("models", models))
    before = executors.digest_of_files(roots)
    (package / "__pycache__").mkdir(exist_ok=True)
    (package / "__pycache__" / "forces.cpython-311.pyc").write_bytes(b"cache")
    assert executors.digest_of_files(roots) == before  # caches differ between machines
    xml = models / "seat_rig.xml"
    xml.write_text(xml.read_text().replace("<mujoco", "<mujoco ", 1))
    assert executors.digest_of_files(roots) != before  # one changed byte of a model file
    shutil.copy(Path(model_file("seat_rig.xml")), xml)
    assert executors.digest_of_files(roots) == before
    (package / "forces.py").write_text((package / "forces.py").read_text() + "\n")
    assert executors.digest_of_files(roots) != before  # one changed byte of the source


@pytest.mark.dask
def test_a_dask_worker_with_other_code_is_refused(dask_engine, monkeypatch):
    """On the real cluster: a probe that reports another digest on one worker only."""
    client = dask_engine._inner._client
    victim = sorted(client.nthreads())[0]
    real = executors.code_digest()

    def probe(dask_worker):  # defined here, so Dask ships it by value; client.run names the worker
        return {"version": "0.1.0", "digest": "feedfacefeedface" if dask_worker.address == victim else real}
    monkeypatch.setattr(executors, "worker_code", probe)
    with pytest.raises(SeatrigError) as refused:
        executors._check_workers(client, [])
    message = str(refused.value)
    assert "\n" not in message and f"{victim} has 0.1.0 (feedfacefeedface)" in message
    assert message.count(" has ") == 1  # the other worker agrees and is not listed


# --- an excitation sent to the workers once -----------------------------------------------------

@pytest.fixture(scope="module")
def recorded(short, tmp_path_factory):
    """`short` as a user's recorded CSV: it has no recipe, so its arrays must travel."""
    from seatrig.excitation import load_csv
    path = tmp_path_factory.mktemp("recorded") / "floor.csv"
    short.to_csv(path)
    return load_csv(path)


@pytest.fixture(scope="module")
def recorded_serial_answer(recorded):
    return optimize(PARAMS, recorded, LIMIT, budget=BUDGET, seed=4)


def _spy_on_submissions(monkeypatch, executor):
    """Record the pickled size (bytes) of every task submitted to `executor`."""
    import pickle
    sizes, submit = [], executor.submit

    def spy(fn, *args, **kwargs):
        sizes.append(len(pickle.dumps((fn, args, kwargs))))
        return submit(fn, *args, **kwargs)
    monkeypatch.setattr(executor, "submit", spy)
    return sizes


def test_a_recorded_excitation_reaches_local_workers_once(recorded, recorded_serial_answer, monkeypatch):
    """The optimiser's tasks carry a fingerprint, not the arrays, and give the serial answer;
    an excitation shared after the pool started reaches every worker of the restarted pool."""
    import pickle
    from seatrig.evaluation import ExcitationRef
    arrays_bytes = 3 * recorded.a.nbytes
    assert len(pickle.dumps(ExcitationRef(recorded))) > arrays_bytes  # what each task carried before
    second = recorded.segment(1.0, 5.0)
    design = dict(PARAMS.design, d_s=2.2e-3)
    expected = [evaluate_design(PARAMS, e, design)["tfe"] for e in (recorded, second)]
    with executors.local(2) as engine:
        sizes = _spy_on_submissions(monkeypatch, engine._inner)
        pooled = optimize(PARAMS, recorded, LIMIT, budget=BUDGET, seed=4, executor=engine)
        assert len(sizes) >= BUDGET and max(sizes) < 2000 < arrays_bytes / 50
        first = executors.share(engine, recorded)
        assert isinstance(first, ExcitationRef) and first.installed and engine._inner.starts == 1
        assert len(pickle.dumps(first)) < 200
        later = executors.share(engine, second)
        assert engine._inner.starts == 1  # restarted on the next submit, not before
        # more tasks than workers, so that every worker of the restarted pool resolves both
        got = [f.result() for f in [engine.submit(evaluate_design, PARAMS, h, design)
                                    for _ in range(3) for h in (first, later)]]
        assert engine._inner.starts == 2
        assert [r["tfe"] for r in got] == expected * 3
        executors.share(engine, second)  # already held: no restart
        engine.submit(evaluate_design, PARAMS, later, design).result()
        assert engine._inner.starts == 2
        stray = engine.submit(evaluate_design, PARAMS, _fingerprint_only("0" * 16), design).result()
    assert _same(pooled.records, recorded_serial_answer.records)
    assert pooled.to_dict() == recorded_serial_answer.to_dict()
    assert stray["tfe"] is None and "was not shared with this worker" in stray["error"]


def _fingerprint_only(fingerprint: str):
    """The handle a task carries for an excitation installed in its worker, as it arrives there."""
    from seatrig.evaluation import ExcitationRef
    handle = ExcitationRef.__new__(ExcitationRef)
    handle.__setstate__((fingerprint, None, None))
    return handle


def test_a_shared_excitation_that_changed_on_the_way_is_refused(recorded):
    from seatrig import evaluation
    fingerprint = recorded.fingerprint
    altered = recorded.segment(0.0, 5.0)
    evaluation._EXCITATIONS.forget(fingerprint)  # as in a fresh worker process
    try:
        evaluation.install({fingerprint: altered})
        record = evaluate_design(PARAMS, _fingerprint_only(fingerprint), PARAMS.design)
    finally:
        evaluation._EXCITATIONS.forget(fingerprint)
    assert record["tfe"] is None and "changed on the way" in record["error"]


def test_one_bounded_cache_holds_the_excitations_of_a_process(short):
    """Twelve handles of twelve excitations keep at most EXCITATION_CACHE_SIZE of them; an
    evicted one is rebuilt from its handle, the same excitation; installed ones stay."""
    from seatrig import evaluation
    from seatrig.evaluation import EXCITATION_CACHE_SIZE, ExcitationRef
    generated = [band_limited_noise(duration=5.0, seed=seed) for seed in range(12)]
    recorded = short.segment(0.0, 3.0)
    recorded = type(short)(recorded.x, recorded.v, recorded.a, recorded.sample_rate, {"kind": "csv"})
    installed = ExcitationRef(recorded, installed=True)
    try:
        refs = [ExcitationRef(e) for e in generated]
        assert all(r.recipe is not None for r in refs)
        assert len(evaluation._EXCITATIONS._rebuilt) == EXCITATION_CACHE_SIZE  # the last ones
        assert refs[0].resolve().fingerprint == generated[0].fingerprint  # evicted, rebuilt
        assert installed.resolve() is recorded
    finally:
        evaluation._EXCITATIONS.forget(recorded.fingerprint)


def test_generated_excitation_still_travels_as_its_recipe(short):
    from seatrig.evaluation import ExcitationRef
    with executors.local(1) as engine:
        ref = executors.share(engine, short)
    assert isinstance(ref, ExcitationRef) and ref.recipe is not None and ref.arrays is None
    assert executors.share(executors.serial(), short) is short and executors.share(None, short) is short


def _die_once(marker: str, parameters, excitation, design, timestep):
    """Evaluate, except that the first call anywhere kills its worker process mid-task."""
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return evaluate_design(parameters, excitation, design, timestep)
    os.close(fd)
    os._exit(1)


@pytest.fixture(scope="module")
def dask_engine():
    pytest.importorskip("distributed", reason="the Dask tests need dask.distributed (pip install seatrig[cluster])")
    engine = executors.dask_local(2)
    yield engine
    engine.shutdown()


@pytest.mark.dask
def test_dask_local_cluster_gives_the_local_answer(short, serial_answer, dask_engine):
    assert dask_engine.workers == 2 and "Dask" in dask_engine.notes[-1]
    on_dask = optimize(PARAMS, short, LIMIT, budget=BUDGET, seed=4, executor=dask_engine)
    assert _same(on_dask.records, serial_answer.records)
    assert on_dask.to_dict() == serial_answer.to_dict()


@pytest.mark.dask
def test_every_pareto_method_gives_the_serial_front_on_dask(short, dask_engine):
    from seatrig.optimisation import pareto_study
    for method, budget in (("epsilon", 8), ("comocma", 27), ("surrogate", 16)):
        kw = dict(points=2, budget=budget, seed=2, method=method, fill=8)
        serial = pareto_study(PARAMS, short, **kw).to_dict()
        on_dask = pareto_study(PARAMS, short, executor=dask_engine, **kw).to_dict()
        assert on_dask["front"] == serial["front"] and on_dask["hypervolume"] == serial["hypervolume"]
        assert [p["design"] for p in on_dask["points"]] == [p["design"] for p in serial["points"]]


@pytest.mark.dask
def test_dask_scatters_a_recorded_excitation_once_and_gives_the_serial_answer(
        recorded, recorded_serial_answer, dask_engine, monkeypatch):
    import distributed
    dask_executor = dask_engine._inner
    sent = []
    submit = dask_executor._inner.submit

    def spy(fn, *args, **kwargs):
        sent.append(args)
        return submit(fn, *args, **kwargs)
    monkeypatch.setattr(dask_executor._inner, "submit", spy)
    # a worker killed by an earlier test of this module is restarted by its nanny, and on a
    # loaded machine that takes a while: the broadcast reaches the workers present then (a late
    # one fetches the data from a peer), so wait for both before the run scatters
    dask_executor._client.wait_for_workers(2, timeout=executors.LOCAL_WORKERS_WAIT_S)
    on_dask = optimize(PARAMS, recorded, LIMIT, budget=BUDGET, seed=4, executor=dask_engine)
    assert _same(on_dask.records, recorded_serial_answer.records)
    assert on_dask.to_dict() == recorded_serial_answer.to_dict()
    handle = executors.share(dask_engine, recorded)  # the same scatter, not a second one
    assert len(dask_executor._scattered) == 1
    future = dask_executor._scattered[handle.fingerprint]
    holders = dask_executor._client.who_has([future])[future.key]
    assert set(holders) == set(dask_executor._client.nthreads())  # broadcast to every worker
    import pickle
    assert len(sent) >= BUDGET
    for args in sent:  # each task names the data by its future; the rest is small
        assert sum(isinstance(a, distributed.Future) for a in args) == 1
        assert len(pickle.dumps([a for a in args if not isinstance(a, distributed.Future)])) < 2000


@pytest.mark.dask
def test_a_worker_killed_mid_run_does_not_change_the_answer(short, serial_answer, dask_engine, tmp_path):
    import cloudpickle
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import this test
    try:
        marker = tmp_path / "killed-one"
        evaluate = functools.partial(_die_once, str(marker))
        answer = optimize(PARAMS, short, LIMIT, budget=BUDGET, seed=4, executor=dask_engine, evaluate=evaluate)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert Path(marker).exists()  # a worker did die
    assert answer.failed_evaluations == 0
    assert _same(answer.records, serial_answer.records)
    assert answer.to_dict() == serial_answer.to_dict()


@pytest.mark.slow
@pytest.mark.subprocess
def test_workers_do_not_outlive_a_killed_run(tmp_path):
    """SIGKILL of the main process: its worker processes end too (no orphans left running)."""
    import signal as sig
    import subprocess
    import sys
    import time
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "seatrig.cli", "optimize", "--travel-limit", "0.012",
                             "--budget", "2000", "--workers", "2", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        journal = out / "journal.jsonl"
        evaluated = lambda: journal.is_file() and journal.read_bytes().count(b"\n") >= 2  # noqa: E731 (the nominal's)
        deadline = time.time() + 120
        while not evaluated() and time.time() < deadline:
            time.sleep(0.2)
        assert evaluated()
        marker = str(out)

        def ours():
            found = []
            for status in __import__("pathlib").Path("/proc").glob("[0-9]*/cmdline"):
                try:
                    text = status.read_bytes().replace(b"\0", b" ").decode(errors="replace")
                except OSError:
                    continue
                if "multiprocessing" in text and int(status.parent.name) != proc.pid:
                    found.append(int(status.parent.name))
            return found
        before = {p for p in ours() if _descends_from(p, proc.pid)}
        assert before, "the run has worker processes"
    finally:
        proc.send_signal(sig.SIGKILL)
        proc.wait()
    deadline = time.time() + 120  # only bounds a hang (the workers must go, however slowly under load)
    while time.time() < deadline and any(_alive(p) for p in before):
        time.sleep(0.2)
    assert not [p for p in before if _alive(p)], marker


def _alive(pid):
    try:
        state = open(f"/proc/{pid}/stat").read().split()[2]
    except OSError:
        return False
    return state != "Z"


def _descends_from(pid, ancestor):
    while pid > 1:
        try:
            pid = int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return False
        if pid == ancestor:
            return True
    return False


def test_a_ctrl_c_while_local_workers_start_does_not_kill_them():
    """Ctrl-C reaches the whole process group; a worker still importing (before its
    initializer ignores SIGINT) used to die of it with a traceback and break the pool."""
    import concurrent.futures
    import multiprocessing
    import signal as sig
    # this process plays the parent that handles Ctrl-C (a handler, not SIG_IGN: an ignored
    # signal would stay ignored across exec and hide the fault)
    previous = sig.signal(sig.SIGINT, lambda signum, frame: None)
    others = {child.pid for child in multiprocessing.active_children()}  # e.g. a Dask cluster's
    hit = set()
    try:
        with executors.local(2) as engine, concurrent.futures.ThreadPoolExecutor(1) as thread:
            submitted = thread.submit(engine.submit, os.getpid)  # the pool starts in that thread
            while not submitted.done():
                for child in multiprocessing.active_children():
                    if child.pid not in others | hit:  # at once: it is still starting
                        os.kill(child.pid, sig.SIGINT)
                        hit.add(child.pid)
                time.sleep(0.005)
            pid = submitted.result().result(timeout=120)
            assert pid in engine._inner._pool._processes and len(engine._inner._pool._processes) == 2
    finally:
        sig.signal(sig.SIGINT, previous)
    assert len(hit) == 2  # both workers were signalled while starting


def test_a_ctrl_c_while_the_pool_starts_leaves_no_worker_and_no_traceback(capfd):
    """Interrupted while its workers start (the CLI then exits), a local pool leaves no
    worker behind to fail later, half-started, with a traceback on the user's terminal."""
    import gc
    import multiprocessing
    import signal as sig
    import threading

    def interrupt(signum, frame):
        raise KeyboardInterrupt
    previous = sig.signal(sig.SIGINT, interrupt)
    others = {child.pid for child in multiprocessing.active_children()}
    timer = threading.Timer(0.05, os.kill, (os.getpid(), sig.SIGINT))
    try:
        engine = executors.local(2)
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            engine.submit(os.getpid)
            time.sleep(5)  # started before the Ctrl-C came: nothing to check then
    finally:
        timer.cancel()
        sig.signal(sig.SIGINT, previous)
    engine.shutdown(wait=False, cancel_futures=True)
    del engine
    gc.collect()  # the pool's queues and semaphores go, as when the CLI exits
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and {c.pid for c in multiprocessing.active_children()} - others:
        time.sleep(0.1)
    assert not {c.pid for c in multiprocessing.active_children()} - others
    assert "Traceback" not in capfd.readouterr().err
