"""Test-session set-up shared by every test file."""

import signal

import pytest

# The Ctrl-C tests need SIGINT as an interactive shell leaves it: a script that starts the
# suite as a background job (`pytest &`) starts it with SIGINT ignored, which every child
# process would inherit (they could not be stopped, and the tests would fail for that).
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


#: Module fixtures that run a whole command (a report, the quick benchmark, a body fit): every
#: test that takes one is marked slow, so that `-m "not slow"` never starts them.
SLOW_FIXTURES = {"report_run", "changed_run", "quick_run", "body_fit"}

#: The test files that take the longest (each over ~30 s in one process: `pytest -n 0
#: --durations=0`, 2026-12-17), longest first: they run before the others, so that the
#: workers (pytest-xdist, a whole file each) finish together instead of one waiting on the
#: last long file. The order changes when a test runs, never what it checks.
LONGEST_FILES_FIRST = ("test_interruptions.py", "test_front.py", "test_report.py", "test_seat_models.py",
                       "test_identify.py", "test_executors.py", "test_explore.py", "test_bench.py",
                       "test_optimisation.py", "test_cli.py", "test_robustness.py", "test_long_runs.py",
                       "test_your_seat.py")


def pytest_collection_modifyitems(config, items):
    """Every skip names why (CI prints the reasons with -ra): a skip or skipif mark without a
    reason stops the run here, before it can hide a test silently. Tests on a SLOW_FIXTURES
    fixture are marked slow. The LONGEST_FILES_FIRST run first (the rest, and the tests of
    each file, in their own order)."""
    import pytest

    rank = {name: i for i, name in enumerate(LONGEST_FILES_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))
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


@pytest.fixture(scope="session")
def browser_type_launch_args():
    """pytest-playwright's launch, for every browser test: the system's Chromium (never a
    downloaded one), or a skip that says why."""
    from explore_browser import launch_args
    return launch_args()


try:  # pytest-playwright (the test extra) gives the `page` fixture; without it the browser tests skip
    import pytest_playwright  # noqa: F401
except ImportError:
    @pytest.fixture
    def page():
        pytest.skip("pytest-playwright is not installed (pip install \".[test]\")")
