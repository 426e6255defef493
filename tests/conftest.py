"""Test-session set-up shared by every test file.

numba's on-disk cache (`cache=True`) is invalidated only when the file that defines a
compiled function changes, not when a function it calls from another file does: after an
edit of `seatrig/forces.py` (or its revert) the cached simulation kernel of
`seatrig/simulation.py` still runs the old force laws, silently. The tests must judge the
code as it is, so they keep the compiled kernels in a cache folder named after a digest of
the sources (seatrig/ and the tests' own compiled reference model): any edit gets a fresh
cache, and an unchanged tree reuses its compiled kernels. A NUMBA_CACHE_DIR the user set
is respected. Subprocesses the tests start inherit the setting.
"""

import hashlib
import os
import signal
import tempfile
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]


def _source_digest() -> str:
    h = hashlib.sha256()
    for path in sorted([*(_ROOT / "seatrig").rglob("*.py"), _ROOT / "tests" / "reference_model.py"]):
        h.update(str(path.relative_to(_ROOT)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


# The Ctrl-C tests need SIGINT as an interactive shell leaves it: a script that starts the
# suite as a background job (`pytest &`) starts it with SIGINT ignored, which every child
# process would inherit (they could not be stopped, and the tests would fail for that).
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

if "NUMBA_CACHE_DIR" not in os.environ:  # before anything imports numba
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(), f"seatrig-numba-{getattr(os, 'getuid', lambda: 0)()}",
                                                 _source_digest())


#: Module fixtures that run a whole command (a report, the quick benchmark, a body fit): every
#: test that takes one is marked slow, so that `-m "not slow"` never starts them.
SLOW_FIXTURES = {"report_run", "changed_run", "quick_run", "body_fit"}


def pytest_collection_modifyitems(config, items):
    """Every skip names why (CI prints the reasons with -ra): a skip or skipif mark without a
    reason stops the run here, before it can hide a test silently. Tests on a SLOW_FIXTURES
    fixture are marked slow."""
    import pytest

    for item in items:
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
        for mark in (*item.iter_markers(name="skip"), *item.iter_markers(name="skipif")):
            reason = mark.kwargs.get("reason") or (mark.args[0] if mark.name == "skip" and mark.args else "")
            if not str(reason).strip():
                raise pytest.UsageError(f"{item.nodeid}: @pytest.mark.{mark.name} needs a reason saying why it skips")


def _sigint_state():
    import signal
    return signal.getsignal(signal.SIGINT), signal.pthread_sigmask(signal.SIG_BLOCK, set())


def pytest_runtest_setup(item):
    item._sigint_before = _sigint_state()


def pytest_runtest_teardown(item, nextitem):
    """A test leaves SIGINT as it found it (its handler and the main thread's signal mask):
    an ignored or blocked SIGINT is inherited by every child process the later tests start,
    which then cannot be stopped, and by the in-process Ctrl-C tests, which then see nothing."""
    before = getattr(item, "_sigint_before", None)
    if before is not None and _sigint_state() != before:
        import signal
        handler, mask = before
        now = _sigint_state()
        signal.signal(signal.SIGINT, handler)  # put back, so that the tests after it judge their own code
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        raise AssertionError(f"{item.nodeid} left SIGINT changed: handler, blocked {now} (before: {before})")
