"""Importing seatrig changes nothing for the process: no MUJOCO_GL, no matplotlib backend or
style; rendering and plotting choose what they need when they start, and a user's choice wins.

Each check that is about "what an import does" runs in a fresh interpreter (a subprocess),
since in this test process seatrig, mujoco and matplotlib are long imported.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from seatrig import render

ROOT = Path(__file__).resolve().parents[1]


def _fresh_python(code: str, env_changes: dict[str, str | None], cwd: Path) -> dict:
    """Run `code` in a new interpreter (seatrig from this checkout) and return the JSON it prints last."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "MPLBACKEND")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    for key, value in env_changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


# What the matplotlib backend is, without resolving it (reading rcParams["backend"] would pick one).
_RAW_BACKEND = ("import matplotlib\n"
                "def raw_backend():\n"
                "    value = dict.__getitem__(matplotlib.rcParams, 'backend')\n"
                "    return value if isinstance(value, str) else 'not chosen yet'\n")


@pytest.mark.subprocess
def test_import_seatrig_sets_no_mujoco_gl_and_no_matplotlib_backend_or_style(tmp_path):
    code = _RAW_BACKEND + (
        "import json, os, sys\n"
        "before = raw_backend()\n"
        "import seatrig, seatrig.plots, seatrig.render, seatrig.cli\n"
        "print(json.dumps({'MUJOCO_GL': os.environ.get('MUJOCO_GL'), 'before': before, 'after': raw_backend(),\n"
        "                  'pyplot': 'matplotlib.pyplot' in sys.modules,\n"
        "                  'grid': matplotlib.rcParams['axes.grid'], 'font': matplotlib.rcParams['font.size']}))\n")
    seen = _fresh_python(code, {}, tmp_path)
    assert seen["MUJOCO_GL"] is None
    assert seen["after"] == seen["before"] == "not chosen yet"
    assert not seen["pyplot"]
    import matplotlib
    assert (seen["grid"], seen["font"]) == (matplotlib.rcParamsDefault["axes.grid"],
                                            matplotlib.rcParamsDefault["font.size"])


@pytest.mark.subprocess
def test_drawing_figures_keeps_the_users_backend_and_style(tmp_path):
    """A user who chose a backend (here svg, through MPLBACKEND) keeps it while seatrig draws
    its PNG figures, and matplotlib's settings are theirs again afterwards."""
    code = _RAW_BACKEND + (
        "import json, seatrig\n"
        "from seatrig import plots\n"
        "matplotlib.rcParams['font.size'] = 7.0\n"
        "p = seatrig.Parameters.nominal()\n"
        "paths = plots.force_characteristics(p, 'figs', sweep=False, friction_loops=seatrig.lab.friction_loops([p]))\n"
        "print(json.dumps({'backend': matplotlib.get_backend(), 'font': matplotlib.rcParams['font.size'],\n"
        "                  'grid': matplotlib.rcParams['axes.grid'], 'png': open(paths[0], 'rb').read(4).hex()}))\n")
    seen = _fresh_python(code, {"MPLBACKEND": "svg"}, tmp_path)
    assert seen["backend"] == "svg"
    assert seen["font"] == 7.0 and seen["grid"] is False
    assert seen["png"] == "89504e47"


@pytest.mark.subprocess
@pytest.mark.render
def test_render_works_headless_with_mujoco_gl_unset_and_leaves_it_unset(tmp_path):
    """MUJOCO_GL unset: mujoco (imported by seatrig) picked its GLFW context, which needs a
    display; seatrig render still draws through EGL (Mesa's here), and afterwards neither the
    variable nor MuJoCo's own context class has changed."""
    code = (
        "import json, os\n"
        "import mujoco\n"
        "from seatrig import Parameters, render\n"
        "from seatrig.excitation import sine\n"
        "try:  # where mujoco.Renderer finds its context class (MuJoCo >= 3.4; before: mujoco.gl_context)\n"
        "    from mujoco.rendering.classic import gl_context as module\n"
        "except ImportError:\n"
        "    from mujoco import gl_context as module\n"
        "mujoco_choice = getattr(module, 'GLContext', None)\n"
        "settings = render.VideoSettings(duration=0.3, fps=10, width=64, height=48)\n"
        "info = render.render_video([('', Parameters.nominal())], sine(2.0, 0.02, 2.0), settings, 'rig.gif',\n"
        "                           progress=False)\n"
        "print(json.dumps({'frames': info['frames'], 'backend': info['backend'],\n"
        "                  'MUJOCO_GL': os.environ.get('MUJOCO_GL'),\n"
        "                  'class_kept': getattr(module, 'GLContext', None) is mujoco_choice,\n"
        "                  'mujoco_choice': getattr(mujoco_choice, '__module__', None)}))\n")
    seen = _fresh_python(code, {}, tmp_path)
    assert seen["frames"] == 3 and seen["backend"] == "egl"
    assert seen["MUJOCO_GL"] is None
    assert seen["class_kept"]
    assert (tmp_path / "rig.gif").stat().st_size > 0


@pytest.mark.subprocess
@pytest.mark.render
@pytest.mark.parametrize("choice", ["osmesa", "EGL "])
def test_a_mujoco_gl_the_user_set_wins(tmp_path, choice):
    """MUJOCO_GL=osmesa or egl is used, or refused in one line naming it, never replaced by the
    other (fresh interpreters: a failed OSMesa start leaves PyOpenGL unusable for EGL)."""
    code = (
        "import json, os\n"
        "from seatrig import SeatrigError, render\n"
        "try:\n"
        "    backend = render.offscreen_backend()\n"
        "    seen = {'name': backend.name, 'module': backend.context_class.__module__}\n"
        "except SeatrigError as exc:\n"
        "    seen = {'error': str(exc)}\n"
        "seen['MUJOCO_GL'] = os.environ.get('MUJOCO_GL')\n"
        "print(json.dumps(seen))\n")
    wanted = choice.strip().lower()
    seen = _fresh_python(code, {"MUJOCO_GL": choice, "PYTHONWARNINGS": "ignore"}, tmp_path) \
        if wanted == "egl" or _osmesa_importable(tmp_path) else None
    if seen is None:
        pytest.skip("with MUJOCO_GL=osmesa but no OSMesa library, 'import mujoco' itself fails (MuJoCo's "
                    "own import, before seatrig can say anything)")
    assert seen["MUJOCO_GL"] == choice
    if "error" in seen:
        assert f"MUJOCO_GL={wanted}" in seen["error"] and "\n" not in seen["error"]
        assert all(f"{other} (" not in seen["error"] for other in render.BACKENDS if other != wanted)
    else:
        assert seen["name"] == wanted and seen["module"].startswith(f"mujoco.{wanted}")


def _osmesa_importable(cwd: Path) -> bool:
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["MUJOCO_GL"] = "osmesa"
    return subprocess.run([sys.executable, "-c", "import mujoco"], env=env, cwd=cwd, capture_output=True,
                          timeout=120).returncode == 0


def test_a_backend_seatrig_does_not_manage_is_left_to_mujoco(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    assert render.offscreen_backend() == render.GLBackend("glfw", None)


@pytest.mark.parametrize("value", [None, ""])
def test_mujoco_gl_unset_tries_egl_first(monkeypatch, value):
    if value is None:
        monkeypatch.delenv("MUJOCO_GL", raising=False)
    else:
        monkeypatch.setenv("MUJOCO_GL", value)
    assert render.offscreen_backend().name == "egl"
    assert os.environ.get("MUJOCO_GL") == value
