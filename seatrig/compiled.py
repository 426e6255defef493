"""numba compilation for seatrig's force laws and simulation kernel, with an on-disk cache
that knows what the compiled code is made of.

numba's own on-disk cache (the `cache` option of `numba.njit`) keys a compiled function by its own bytecode
and the source file that defines it, not by the functions it calls from other files: the
simulation kernel of `seatrig.simulation` compiles the force laws of `seatrig.forces` into
itself, so after an edit of `forces.py` numba would load the kernel compiled with the old
laws and run it, silently. `jit` caches through numba's own machinery (`FunctionCache`,
the same files in the same places: beside the sources in `__pycache__`, else the user-wide
cache, or `NUMBA_CACHE_DIR`), and adds to each entry's index key a digest of the contents of
every module that holds compiled code (`COMPILED_MODULES`): a changed force law, kernel or
parameter layout is compiled afresh, and a reverted one finds its old entry again.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import numba
from numba.core.caching import FunctionCache

#: The modules of this package whose code numba compiles (each uses `jit`); their sources
#: key every compiled entry (paths relative to the package). A test checks the list against the package.
COMPILED_MODULES = ("compiled.py", "forces.py", "simulation.py", "vertical/simulation.py",
                    "identification/suspension.py")

_PACKAGE = Path(__file__).resolve().parent


@functools.lru_cache(maxsize=1)
def sources_digest() -> str:
    """SHA-256 (hex) over the names and contents of `COMPILED_MODULES`, read once per process."""
    digest = hashlib.sha256()
    for name in COMPILED_MODULES:
        digest.update(name.encode() + b"\0")
        digest.update(hashlib.sha256((_PACKAGE / name).read_bytes()).digest())
    return digest.hexdigest()


class _SourcesKeyedCache(FunctionCache):
    """numba's `FunctionCache` (signature, target, bytecode), keyed also by `sources_digest`."""

    def _index_key(self, sig, codegen):
        return (*super()._index_key(sig, codegen), sources_digest())


def jit(function):
    """`numba.njit(nogil=True)` with the on-disk cache keyed by `sources_digest`.

    What the `cache` option of `numba.njit` does (`Dispatcher.enable_caching` sets the dispatcher's
    cache to a `FunctionCache` of the function), with `_SourcesKeyedCache` instead.
    """
    dispatcher = numba.njit(nogil=True)(function)
    dispatcher._cache = _SourcesKeyedCache(function)
    return dispatcher
