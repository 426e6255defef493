"""Where candidate designs are evaluated: local worker processes or a Dask cluster.

Every engine is a `concurrent.futures.Executor` (`submit`, `map`, `shutdown`, context
manager), so the optimiser does not care where a simulation runs:

- `local(workers, pool)`: a pool of worker processes on this machine (default: one worker
  per core), or with `pool="threads"` a pool of threads in this process;
- `dask(address)`: an existing `dask.distributed` cluster, through `Client.get_executor()`;
- `dask_local(n)`: a Dask `LocalCluster` of `n` single-threaded worker processes on the
  loopback interface, for trying the distributed path on one machine.

Each engine also says what it is (`description`, `workers`) and what it changed or noticed
(`notes`, e.g. a worker count capped at the core count). Workers build and cache their own
compiled rig (`seatrig.rig` caches it per process); only parameters, a small excitation
handle and the results travel with a task. `share(engine, excitation)` sends a recorded
excitation to each worker once (the local pool's initializer; Dask's `scatter` with
`broadcast=True`) and returns the `ExcitationRef` to submit; a generated one travels as its recipe.

Starting a cluster on several machines (any shell, same Python environment and the same
seatrig source and model files everywhere: the workers' code digest is checked):

    machine A:   dask scheduler --port 8786
    each worker: dask worker tcp://A:8786 --nthreads 1 --nworkers <cores>
    anywhere:    seatrig pareto --scheduler tcp://A:8786

Threads: the stepping kernel is compiled `nogil` (MuJoCo's `mj_step` is called from inside
it), so evaluations in threads of one process run in parallel for most of their time; only
the set-up (rig copy, MjData) and the criteria's numpy/scipy calls take turns at the GIL.
A thread pool needs no worker start-up (spawn, import, numba load) and no excitation
travels: tasks get the object itself. What evaluations share in a process is made safe for
threads: the rig cache (`functools.lru_cache`: at worst two threads compile the same rig
once each), one MuJoCo model copy and MjData per Stepper, MuJoCo's process-wide warning
handler (`simulation._WarningRouter`), the excitation and floor-criteria caches of
`seatrig.evaluation` (a lock), numba's first compile (numba's own compiler lock). A Dask
worker still runs one thread (`--nthreads 1`): the measured figures are in the README.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import multiprocessing
import os
import signal
import sys
from pathlib import Path

from .errors import SeatrigError
from .sigint import sigint_held

#: Seconds to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT_S = 5.0
#: Seconds to wait for the first worker of a cluster to join.
WORKER_WAIT_S = 20.0
#: Seconds to wait for every worker of a local cluster to join (they start together; on a
#: loaded machine that takes a while, and a cluster used before all joined would scatter a
#: recorded excitation to some workers only and check the code of some only).
LOCAL_WORKERS_WAIT_S = 120.0
#: How often Dask re-runs a task whose worker died (the engine's own retries).
TASK_RETRIES = 3


def cpu_count() -> int:
    """Cores this process may use (the affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def share(engine, excitation):
    """What to submit to `engine` for `excitation`: the one place that decides how an
    excitation reaches the evaluations (`seatrig.evaluation.evaluate_design` and the like
    take an `Excitation` or an `ExcitationRef`).

    - no engine (None), the serial engine or a thread pool: the excitation itself (the
      evaluations run in this process);
    - a generated excitation, any other engine: an `ExcitationRef` with its recipe;
    - a recorded one, a local process pool or Dask: sent to each worker once (the pool's
      initializer; Dask's `scatter` with `broadcast=True`) and an `ExcitationRef` with only
      its fingerprint;
    - a recorded one, any other `concurrent.futures.Executor`: an `ExcitationRef` with the
      arrays, which then travel with every task.

    Call it once per run, not per task: on a local pool that has already started, a recorded
    excitation it does not hold yet restarts the pool.
    """
    from .evaluation import ExcitationRef
    inner = engine._inner if isinstance(engine, Engine) else engine
    if inner is None or isinstance(inner, (_SerialExecutor, _ThreadPool)):
        return excitation
    ref = ExcitationRef(excitation)
    send = getattr(inner, "send_to_workers", None)
    if ref.recipe is not None or send is None:
        return ref
    send(excitation)
    return ExcitationRef(excitation, installed=True)


def _ignore_interrupt() -> None:
    """Worker initialiser: Ctrl-C is the parent's business (it saves state and stops the pool);
    and on Linux a worker ends when its parent does, so a killed run leaves no orphans."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            return
        if os.getppid() == 1:  # the parent died before prctl took effect
            os._exit(1)


#: Seconds a local pool waits for all its workers to start (import seatrig, numba, MuJoCo).
WORKER_START_S = 300.0
_READY = None  # in a local worker: the barrier its pool's start waits at


def _start_worker(shared: dict, ready) -> None:
    """Local pool initialiser: interrupts and parent death as `_ignore_interrupt`, then the
    excitations shared with the pool (fingerprint -> Excitation) installed, once per worker.

    The worker was started with SIGINT blocked (`_LocalPool`), so a Ctrl-C that reached the
    process group while it was still starting is pending here; it is discarded once SIGINT
    is ignored, instead of killing the worker with a traceback mid-import."""
    global _READY
    _ignore_interrupt()
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _READY = ready
    if shared:
        from .evaluation import install
        install(shared)


def _report_ready() -> int:
    """The first task of each local worker: wait until every worker of the pool has started."""
    _READY.wait(timeout=WORKER_START_S)
    return os.getpid()


def _start_method() -> str:
    """'spawn': no fork of a process holding MuJoCo, numba and threads; and unlike
    'forkserver' the workers are children of the run itself, so they end with it."""
    return "spawn"


class Engine(concurrent.futures.Executor):
    """A `concurrent.futures.Executor` that delegates to another and owns its resources.

    Attributes: `description` (one line for logs and results), `workers` (evaluations that
    can run at once), `notes` (lines the CLI prints: caps, version checks). `map` is
    `Executor.map`, i.e. it goes through `submit`. What to submit for an excitation: `share`.
    """

    def __init__(self, inner, description: str, workers: int, notes=(), closers=()):
        self._inner = inner
        self.description = description
        self.workers = int(workers)
        self.notes = list(notes)
        self._closers = list(closers)

    def submit(self, fn, /, *args, **kwargs):
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        try:
            self._inner.shutdown(wait=wait, cancel_futures=cancel_futures)
        except TypeError:  # executors without cancel_futures
            self._inner.shutdown(wait=wait)
        for close in reversed(self._closers):
            try:
                close()
            except Exception:  # closing a cluster that is already gone
                pass
        self._closers = []

    def __repr__(self) -> str:
        return f"<Engine {self.description}>"


#: The kinds of local pool: worker processes, or threads of this process.
POOLS = ("processes", "threads")
#: What `local` uses when no pool is named.
DEFAULT_POOL = "processes"


def local(workers: int | None = None, pool: str | None = None) -> Engine:
    """A pool of `workers` local workers (default: the number of cores): processes
    (`pool="processes"`, the default `DEFAULT_POOL`), started on the first submitted task,
    or threads of this process (`pool="threads"`, see the module's note on threads).

    More workers than cores are capped at the core count (they would only share the same
    cores and slow each other down), and `notes` says so; fewer than 1 is refused.
    """
    pool = DEFAULT_POOL if pool is None else pool
    if pool not in POOLS:
        raise SeatrigError(f"pool {pool!r} is not allowed: use one of {', '.join(POOLS)}")
    cores = cpu_count()
    notes = []
    if workers is None:
        workers = cores
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise SeatrigError(f"workers = {workers!r} is not allowed: must be a whole number >= 1")
    kind = "process" if pool == "processes" else "thread"
    if workers < 1:
        raise SeatrigError(f"workers = {workers} is not allowed: need at least 1 worker {kind}")
    if workers > cores:
        notes.append(f"--workers {workers} capped at {cores}, the number of cores of this machine "
                     f"(more {pool} than cores only share them)")
        workers = cores
    plural = ("es" if kind == "process" else "s") if workers > 1 else ""
    inner = _LocalPool(workers) if pool == "processes" else _ThreadPool(workers)
    return Engine(inner, f"{workers} local worker {kind}{plural}", workers, notes)


class _ThreadPool(concurrent.futures.ThreadPoolExecutor):
    """A `ThreadPoolExecutor` whose tasks receive an excitation as the object itself (`share`:
    the threads share this process's memory, nothing to send, nothing to check)."""

    #: `submit` starts no processes (read by `optimisation.interrupts.children_shielded`)
    starts_processes = False

    def __init__(self, workers: int):
        super().__init__(max_workers=workers, thread_name_prefix="seatrig-worker")
        self.workers = workers


class _LocalPool(concurrent.futures.Executor):
    """A `ProcessPoolExecutor` started on the first `submit`, whose workers receive every
    recorded excitation shared so far through the initializer (pickled once per worker
    process, not once per task). Sharing a new one after the start restarts the pool
    (running tasks finish first), so that every worker holds it."""

    #: `submit` may start processes (read by `optimisation.interrupts.children_shielded`)
    starts_processes = True

    def __init__(self, workers: int):
        self.workers = workers
        self.starts = 0           # pools started so far (a restart is a second start)
        self._pool = None
        self._shared: dict = {}   # fingerprint -> Excitation, handed to each new worker
        self._pool_holds: frozenset = frozenset()
        self._closed = False

    def send_to_workers(self, excitation) -> None:
        """Hand `excitation` to every worker once, through the initializer (`share`)."""
        fingerprint = excitation.fingerprint
        self._shared.setdefault(fingerprint, excitation)
        if self._pool is not None and fingerprint not in self._pool_holds:
            self._pool.shutdown(wait=True)
            self._pool = None

    def submit(self, fn, /, *args, **kwargs):
        if self._closed:
            raise RuntimeError("cannot schedule new futures after shutdown")
        if self._pool is None:
            self._start()
        return self._pool.submit(fn, *args, **kwargs)

    def _start(self) -> None:
        """Start every worker now and wait until all have run their initializer: a pool
        that spawned its second worker on a later submit (the stdlib spawns on demand) had a
        worker still importing when a Ctrl-C came, long after the run had started."""
        context = multiprocessing.get_context(_start_method())
        ready = context.Barrier(self.workers + 1)
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=self.workers, mp_context=context, initializer=_start_worker,
            initargs=(dict(self._shared), ready))
        try:  # a Ctrl-C held during the spawns is raised as the block ends: inside this try
            with sigint_held(block_thread=True):  # no worker is idle yet: each of these submits spawns one
                waits = [pool.submit(_report_ready) for _ in range(self.workers)]
            ready.wait(timeout=WORKER_START_S)
            for wait in waits:
                wait.result()
        except BaseException:  # Ctrl-C while starting: end the half-started workers quietly,
            # or one still unpickling its queues after this process exits prints a traceback
            workers = list(getattr(pool, "_processes", {}).values())
            for process in workers:
                process.terminate()
            for process in workers:
                process.join(timeout=10)
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        self._pool, self._pool_holds = pool, frozenset(self._shared)
        self.starts += 1

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._closed = True
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def serial() -> Engine:
    """Evaluate in this process, one candidate after the other (no pool)."""
    return Engine(_SerialExecutor(), "this process (serial)", 1)


class _SerialExecutor(concurrent.futures.Executor):
    def submit(self, fn, /, *args, **kwargs):
        future = concurrent.futures.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
            if isinstance(exc, KeyboardInterrupt):
                raise
            future.set_exception(exc)
        return future


# --- what code a worker runs ------------------------------------------------------------------

_CODE_DIGEST: str | None = None


def _digested_files(root: Path):
    """Every file under `root` that is code or data (not caches), in a fixed order."""
    return sorted((p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                   and p.suffix not in (".pyc", ".pyo")), key=lambda p: p.relative_to(root).as_posix())


def digest_of_files(roots) -> str:
    """A short SHA-256 over the files under each (label, folder) in `roots`: their paths
    relative to the folder and their contents; caches (`__pycache__`, *.pyc) left out."""
    digest = hashlib.sha256()
    for label, root in roots:
        root = Path(root)
        for path in _digested_files(root):
            digest.update(f"{label}/{path.relative_to(root).as_posix()}\0".encode())
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


def code_digest() -> str:
    """`digest_of_files` of the seatrig package and of the model files this process imports
    and reads: what decides a simulation's answer, unlike the version number. Computed once
    per process (the same way on the client and on every worker)."""
    global _CODE_DIGEST
    if _CODE_DIGEST is None:
        from .rig import model_file
        _CODE_DIGEST = digest_of_files((("seatrig", Path(__file__).resolve().parent),
                                        ("models", Path(model_file("seat_rig.xml")).resolve().parent)))
    return _CODE_DIGEST


def worker_code() -> dict:
    """What this process runs: {"version", "digest"} (the probe run on each Dask worker)."""
    from . import __version__
    return {"version": __version__, "digest": code_digest()}


# --- Dask ---------------------------------------------------------------------------------

def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise SeatrigError("Dask is not installed: pip install 'dask[distributed]' to use --scheduler "
                           "or --dask-local") from None
    return distributed


def _check_workers(client, notes: list[str], expected: int = 1, wait_s: float = WORKER_WAIT_S) -> int:
    """Wait for `expected` workers, check every worker runs the same seatrig code and model
    files as this process (`code_digest`); return the worker count."""
    from . import __version__
    try:
        client.wait_for_workers(expected, timeout=wait_s)
    except Exception:
        if expected > 1:
            raise SeatrigError(f"only {len(client.nthreads())} of the {expected} Dask workers joined the scheduler "
                               f"{client.scheduler.address} within {wait_s:g} s") from None
        raise SeatrigError(f"the Dask scheduler {client.scheduler.address} has no workers "
                           f"(none joined within {wait_s:g} s): start some with "
                           f"'dask worker {client.scheduler.address} --nthreads 1'") from None
    try:
        found = client.run(worker_code)
    except Exception as exc:
        name = type(exc).__name__
        raise SeatrigError(f"the Dask workers cannot run seatrig ({name}: {str(exc).splitlines()[0] if str(exc) else ''}): "
                           f"install seatrig {__version__} in the workers' Python environment") from None
    ours = code_digest()
    other = {addr: code for addr, code in found.items()
             if not isinstance(code, dict) or code.get("digest") != ours}
    if other:
        listed = ", ".join(f"{addr} has {code.get('version') if isinstance(code, dict) else code} "
                           f"({code.get('digest') if isinstance(code, dict) else 'no digest'})"
                           for addr, code in sorted(other.items()))
        raise SeatrigError(f"Dask workers run other seatrig code or model files than this process "
                           f"(seatrig {__version__}, code digest {ours}): {listed}; install the same seatrig "
                           "and models everywhere")
    threads = sum(client.nthreads().values())
    notes.append(f"Dask: {len(found)} worker(s), {threads} thread(s), seatrig {__version__} "
                 f"(code digest {ours}) on all")
    return threads


def _with_scattered(fn, fingerprints: tuple, /, *args, **kwargs):
    """Run on a Dask worker: the first len(`fingerprints`) of `args` are the scattered
    excitations the task names (Dask resolved their futures here); install them in this
    worker (`seatrig.evaluation.install` checks each arrived intact, once per object), then
    call `fn` with the rest, whose `ExcitationRef`s carry only the fingerprint."""
    from .evaluation import install
    n = len(fingerprints)
    install(dict(zip(fingerprints, args[:n])))
    return fn(*args[n:], **kwargs)


class _DaskExecutor(concurrent.futures.Executor):
    """`Client.get_executor()` that sends a recorded excitation to the workers once: it is
    scattered to every worker (`broadcast=True`), and a task whose arguments hold its
    fingerprint-only `ExcitationRef` also names its future, which Dask resolves on the
    worker (a worker joining later fetches it from a peer): `_with_scattered`."""

    def __init__(self, client):
        self._client = client
        self._inner = client.get_executor(pure=False, retries=TASK_RETRIES)
        self._scattered: dict = {}  # fingerprint -> the Dask future of the excitation

    def send_to_workers(self, excitation) -> None:
        """Scatter `excitation` to every worker, once per fingerprint (`share`)."""
        fingerprint = excitation.fingerprint
        if fingerprint not in self._scattered:
            self._scattered[fingerprint] = self._client.scatter(excitation, broadcast=True, hash=False)

    def submit(self, fn, /, *args, **kwargs):
        from .evaluation import ExcitationRef
        named = tuple(dict.fromkeys(a.fingerprint for a in args if isinstance(a, ExcitationRef) and a.installed
                                    and a.fingerprint in self._scattered))
        if not named:
            return self._inner.submit(fn, *args, **kwargs)
        return self._inner.submit(_with_scattered, fn, named, *(self._scattered[f] for f in named), *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._inner.shutdown(wait=wait)
        self._scattered.clear()


def dask(address: str, connect_timeout: float = CONNECT_TIMEOUT_S) -> Engine:
    """Evaluate on an existing Dask cluster whose scheduler listens at `address`.

    An address that does not answer within `connect_timeout` seconds, a cluster without
    workers, or workers whose seatrig code or model files differ from this process's raise
    `SeatrigError`. Tasks of a worker that dies are re-run elsewhere (`TASK_RETRIES`), so a
    lost worker costs only those runs.
    """
    distributed = _import_distributed()
    if not isinstance(address, str) or not address.strip():
        raise SeatrigError("--scheduler needs an address such as tcp://HOST:8786")
    address = address.strip()
    if "://" not in address:
        address = "tcp://" + address
    try:
        client = distributed.Client(address, timeout=connect_timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SeatrigError(f"cannot reach the Dask scheduler at {address} within {connect_timeout:g} s "
                           f"({type(exc).__name__}): check the address and that 'dask scheduler' runs there") from None
    notes: list[str] = []
    try:
        threads = _check_workers(client, notes)
    except BaseException:
        client.close()
        raise
    return Engine(_DaskExecutor(client), f"Dask cluster at {address}", threads, notes, closers=[client.close])


def dask_local(n_workers: int) -> Engine:
    """Start a Dask `LocalCluster` of `n_workers` single-threaded processes on 127.0.0.1."""
    distributed = _import_distributed()
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise SeatrigError(f"--dask-local {n_workers!r} is not allowed: need at least 1 worker")
    notes = []
    cores = cpu_count()
    if n_workers > cores:
        notes.append(f"--dask-local {n_workers} capped at {cores}, the number of cores of this machine")
        n_workers = cores
    import logging
    for name in ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker"):
        logging.getLogger(name).setLevel(logging.ERROR)
    import dask
    try:
        # Dask's active memory manager drops replicas that no waiting task needs (ReduceReplicas),
        # which would undo the broadcast of a shared excitation and make workers fetch it again
        # from a peer for later tasks: a local cluster runs without it
        with dask.config.set({"distributed.scheduler.active-memory-manager.start": False}):
            cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                               host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
    except Exception as exc:
        raise SeatrigError(f"cannot start a local Dask cluster: {type(exc).__name__}: {exc}") from None
    client = distributed.Client(cluster, set_as_default=False)
    try:
        _check_workers(client, notes, expected=n_workers, wait_s=LOCAL_WORKERS_WAIT_S)
    except BaseException:
        client.close()
        cluster.close()
        raise
    return Engine(_DaskExecutor(client),
                  f"local Dask cluster of {n_workers} worker process{'es' if n_workers > 1 else ''}",
                  n_workers, notes, closers=[cluster.close, client.close])
