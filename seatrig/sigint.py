"""Holding Ctrl-C (SIGINT) off for the length of a block: one mechanism for the two places
that need it, a worker pool's start-up (`executors`) and a file append with its bookkeeping
(`optimisation.interrupts.interrupts_deferred`).
"""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def sigint_held(block_thread: bool = False):
    """Hold a SIGINT that arrives inside the block until its end, then act on it as the
    handler in place before would (Python's default: KeyboardInterrupt).

    Only the main thread runs Python's signal handlers, so elsewhere (an executor's callback
    thread) nothing is held. `block_thread`: also block SIGINT in this thread for the block,
    so that processes started meanwhile inherit the block through fork and exec; since the
    kernel may then hand the signal to another thread of this process, whose Python handler
    would still raise here, the main thread's handler only records it until the end.
    """
    main = threading.current_thread() is threading.main_thread()
    pending: list[int] = []
    previous = None
    if main:
        try:
            previous = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
        except (ValueError, TypeError):  # not the main interpreter, or a handler Python cannot restore
            main = False
    masked = block_thread and hasattr(signal, "pthread_sigmask")
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if masked else None
    try:
        yield
    finally:
        if masked:
            signal.pthread_sigmask(signal.SIG_SETMASK, before)
        if main:  # (a handler installed outside Python, reported as None, becomes Python's default)
            signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
            if pending:
                if callable(previous):
                    previous(signal.SIGINT, None)
                elif previous != signal.SIG_IGN:
                    raise KeyboardInterrupt
