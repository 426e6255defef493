"""A plain (non-editable) install ships the model files and runs from a read-only folder."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.subprocess  # pip and the installed seatrig in child processes


def _unshare_works() -> bool:
    return bool(shutil.which("unshare")) and subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode == 0


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target), str(ROOT)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return target


def test_the_model_files_ship_inside_the_package(installed):
    models = installed / "seatrig" / "models"
    assert (models / "seat_rig.xml").is_file() and (models / "scene.xml").is_file()
    assert (models / "vertical_rig.xml").is_file() and (models / "vertical_scene.xml").is_file()
    assert not (installed / "models").exists()  # inside the package, not a stray top-level folder


def test_every_module_and_template_of_the_source_ships(installed):
    """A sub-package missing from pyproject's `packages` is silently left out of a plain install."""
    def files(root):
        return {p.relative_to(root).as_posix() for p in root.rglob("*")
                if p.is_file() and "__pycache__" not in p.parts and p.suffix in (".py", ".j2", ".css")}
    missing = files(ROOT / "seatrig") - files(installed / "seatrig")
    assert not missing, f"not in a plain install: {sorted(missing)}"


def test_the_model_documentation_ships_inside_the_package(installed):
    """docs/model.md is what every parameter's source cites, so an installed copy carries it."""
    shipped = installed / "seatrig" / "docs" / "model.md"
    assert shipped.read_text(encoding="utf-8") == (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    assert not (installed / "docs").exists()


def test_the_report_templates_ship_inside_the_package(installed, tmp_path):
    """Every template of the report page loads from the installed copy (not this checkout)."""
    code = ("from seatrig.report import page; env = page._environment(); env.get_template('report.html.j2'); "
            "env.get_template('report.css'); env.get_template('seat_test.html.j2'); "
            "[env.get_template(f'sections/{s}.html.j2') for s in (*page.SECTIONS, *page.OPTIONAL_SECTIONS)]; "
            "print(page.__file__)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path,
                       env={"PYTHONPATH": str(installed), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().startswith(str(installed))


# Runs seatrig's CLI with every write under the installed folder refused as a read-only
# filesystem refuses it (EROFS), at Python's write calls: open/os.open for writing, mkdir,
# rename/replace, remove. Python's own .pyc writing happens in C and is not intercepted
# (it tolerates a read-only folder anyway). Each refused attempt is listed on stderr.
READ_ONLY_RUNNER = r"""
import builtins, errno, io, os, sys
ROOT = os.path.realpath(sys.argv[1])
def blocked(path):
    try:
        full = os.path.realpath(os.fsdecode(os.fspath(path)))
    except TypeError:
        return False
    return full == ROOT or full.startswith(ROOT + os.sep)
def refuse(path):
    print(f"READ-ONLY REFUSED {path}", file=sys.stderr)
    raise OSError(errno.EROFS, os.strerror(errno.EROFS), os.fspath(path))
real_open = builtins.open
def guarded_open(file, mode="r", *args, **kwargs):
    if not isinstance(file, int) and any(c in mode for c in "wax+") and blocked(file):
        refuse(file)
    return real_open(file, mode, *args, **kwargs)
builtins.open = io.open = guarded_open
real_os_open = os.open
def guarded_os_open(path, flags, *args, **kwargs):
    if flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT) and blocked(path):
        refuse(path)
    return real_os_open(path, flags, *args, **kwargs)
os.open = guarded_os_open
def guard(name):
    real = getattr(os, name)
    def guarded(*args, **kwargs):
        for path in args[:2]:
            if isinstance(path, (str, bytes, os.PathLike)) and blocked(path):
                refuse(path)
        return real(*args, **kwargs)
    setattr(os, name, guarded)
for name in ("mkdir", "rename", "replace", "remove", "unlink", "rmdir", "chmod"):
    guard(name)
from seatrig.cli import main
import seatrig
print("RAN", seatrig.__file__)
sys.exit(main(sys.argv[2:]))
"""


@pytest.fixture(scope="module")
def user_home(tmp_path_factory):
    """One HOME for both read-only runs: numba's user-wide cache, filled once."""
    return tmp_path_factory.mktemp("home")


def _env_without_test_cache(home):
    """The user's environment: no NUMBA_CACHE_DIR from the test session (tests/conftest.py),
    so numba looks for its cache beside the installed sources as it would for a user."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["HOME"] = str(home)
    return env


@pytest.mark.slow
def test_runs_from_an_installation_it_cannot_write_to(installed, user_home, tmp_path):
    env = _env_without_test_cache(user_home)
    env["PYTHONPATH"] = str(installed)
    before = sorted(str(p.relative_to(installed)) for p in installed.rglob("*"))
    r = subprocess.run([sys.executable, "-c", READ_ONLY_RUNNER, str(installed), "simulate", "--json", "out.json"],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"RAN {installed}" in r.stdout  # the installed copy ran, not the checkout
    data = json.loads((tmp_path / "out.json").read_text())
    assert 0.5 < data["tfe"] < 1.5
    after = sorted(str(p.relative_to(installed)) for p in installed.rglob("*") if "__pycache__" not in p.parts)
    assert after == [p for p in before if "__pycache__" not in p]  # nothing was written into it


@pytest.mark.skipif(not _unshare_works(), reason="a real read-only bind mount needs a mount namespace (unshare -m), "
                    "which this machine does not allow; test_runs_from_an_installation_it_cannot_write_to covers it")
def test_runs_from_a_read_only_installation(installed, user_home, tmp_path):
    home = user_home
    cmd = (f"mount --bind {installed} {installed} && mount -o remount,bind,ro {installed} && "
           f"touch {installed}/probe 2>/dev/null && echo WRITABLE; "
           f"cd {tmp_path} && HOME={home} PYTHONPATH={installed} {sys.executable} -m seatrig.cli simulate "
           f"--json out.json && HOME={home} PYTHONPATH={installed} {sys.executable} -c 'import seatrig; print(seatrig.__file__)'")
    r = subprocess.run(["unshare", "-m", "sh", "-c", cmd], capture_output=True, text=True, timeout=300,
                       cwd=tmp_path, env=_env_without_test_cache(home))
    assert "WRITABLE" not in r.stdout
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().splitlines()[-1].startswith(str(installed))  # the installed copy ran
    data = json.loads((tmp_path / "out.json").read_text())
    assert 0.5 < data["tfe"] < 1.5
