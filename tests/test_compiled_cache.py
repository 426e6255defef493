"""numba's on-disk cache never runs a stale force law: the compiled kernel of
`seatrig/simulation.py` is keyed by the sources of every module with compiled code
(`seatrig.compiled`), so an edit of `seatrig/forces.py` alone is compiled afresh."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from seatrig import compiled

ROOT = Path(__file__).resolve().parents[1]

# 2 s of the default excitation through the full record: is F_k the law `factor` * rate * u,
# and did the kernel come from the cache?
RUN = """
import json, sys
import numpy as np
import seatrig
from seatrig import simulation
from seatrig.excitation import default_excitation
from seatrig.parameters import Parameters
p = Parameters()
r = simulation.simulate(p, default_excitation().segment(0.0, 2.0))
assert np.any(r.u != 0.0)
ratio = r.F_k[r.u != 0.0] / (p.spring_rate * r.u[r.u != 0.0])
print(json.dumps({"file": seatrig.__file__, "factor": float(np.median(ratio)),
                  "exact": bool(np.all(r.F_k == float(np.median(ratio)) * p.spring_rate * r.u)),
                  "cache_hits": sum(simulation._run.stats.cache_hits.values()),
                  "cache_misses": sum(simulation._run.stats.cache_misses.values())}))
"""


def _run_copy(src: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env["PYTHONPATH"] = str(src)
    r = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True, timeout=600, cwd=src, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["file"] == str(src / "seatrig" / "__init__.py")  # the copy ran, not this checkout
    return out


def test_an_edited_force_law_runs_in_the_cached_kernel_and_a_reverted_one_finds_its_entry(tmp_path):
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "seatrig", src / "seatrig", ignore=ignore)
    shutil.copytree(ROOT / "models", src / "models", ignore=ignore)
    forces = src / "seatrig" / "forces.py"
    original = forces.read_text(encoding="utf-8")
    law = "    return rate * u\n"
    assert original.count(law) == 1

    first = _run_copy(src)
    assert first["factor"] == 1.0 and first["exact"] and first["cache_misses"] == 1
    again = _run_copy(src)
    assert again["factor"] == 1.0 and again["cache_hits"] == 1 and again["cache_misses"] == 0  # it does cache

    forces.write_text(original.replace(law, "    return 2.0 * rate * u\n"), encoding="utf-8")
    edited = _run_copy(src)  # simulation.py untouched: numba's own key would load the old kernel
    assert edited["factor"] == 2.0 and edited["exact"] and edited["cache_misses"] == 1

    forces.write_text(original, encoding="utf-8")
    reverted = _run_copy(src)
    assert reverted["factor"] == 1.0 and reverted["exact"] and reverted["cache_hits"] == 1


def test_every_module_with_compiled_code_keys_the_cache():
    """A module that compiles code but is not in COMPILED_MODULES could go stale in the kernel;
    and no function is cached by numba's own `cache=True`, which keys only its own file."""
    package = ROOT / "seatrig"
    compiling = set()
    for path in package.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        assert not re.search(r"jit\([^)]*cache\s*=\s*True", text), f"{path.name}: numba's cache=True; use seatrig.compiled.jit"
        if re.search(r"^\s*@(jit|numba\.\w*jit)\b|numba\.(n?jit|vectorize|cfunc)\(", text, re.M):
            compiling.add(path.relative_to(package).as_posix())
    assert compiling <= set(compiled.COMPILED_MODULES), sorted(compiling - set(compiled.COMPILED_MODULES))
    assert {"forces.py", "simulation.py"} <= compiling
